#include "engine/version.h"

#include "edwards_version.h"  // generated at build time by cmake/version.cmake

namespace edwards {

const char* version_string() { return EDWARDS_VERSION_STRING; }

}  // namespace edwards
