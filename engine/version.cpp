#include "engine/version.h"

namespace edwards {

const char* version_string() { return EDWARDS_VERSION_STRING; }

}  // namespace edwards
