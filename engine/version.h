#pragma once

namespace edwards {

// The code version stored with every run: project version + `git describe`.
const char* version_string();

}  // namespace edwards
