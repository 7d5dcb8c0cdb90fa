#pragma once

#include "edwards/v1/edwards.pb.h"
#include "engine/experiment/tap_record.h"

namespace edwards::convert {

// A measured tap as the API's edwards.v1.Tap (the server's ListTaps) and back (its clients:
// the edwards command line, the HTTP gateway's CSV). to_record(to_proto(t)) == t, every field.
void to_proto(const TapRecord& tap, v1::Tap* out);
TapRecord to_record(const v1::Tap& tap);

}  // namespace edwards::convert
