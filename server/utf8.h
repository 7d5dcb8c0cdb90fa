#pragma once

#include <string_view>

namespace edwards::server {

// Well-formed UTF-8 (RFC 3629: no overlong forms, surrogates or code points past U+10FFFF),
// the rule protobuf applies to string fields: a string that fails it cannot be sent in a
// request message at all.
bool is_utf8(std::string_view text);

}  // namespace edwards::server
