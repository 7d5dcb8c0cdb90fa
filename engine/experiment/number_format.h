#pragma once

#include <string>

namespace edwards {

// The shortest decimal text that reads back as exactly `value` (std::to_chars); empty for a
// value that does not exist (NaN, infinity), as CSV files here require.
std::string format_number(double value);

// Appends format_number(value) to `out`.
void append_number(std::string& out, double value);

}  // namespace edwards
