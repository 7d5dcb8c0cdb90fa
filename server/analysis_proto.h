// An analysis as the API's message: the `edwards analyze --json` document in full and its
// main numbers as fields, read from the typed result.
#pragma once

#include "edwards/v1/edwards.pb.h"
#include "engine/analysis/analysis_result.h"

namespace edwards::server {

void to_proto(const analysis::AnalysisResult& result, v1::Analysis* out);

}  // namespace edwards::server
