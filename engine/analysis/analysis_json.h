// The `edwards analyze --json` document of an analysis (keys: docs/analysis.md). Numbers that
// do not exist, or are not finite, are null.
#pragma once

#include <nlohmann/json.hpp>

#include "engine/analysis/analysis_result.h"

namespace edwards::analysis {

nlohmann::json to_json(const AnalysisResult& result);

}  // namespace edwards::analysis
