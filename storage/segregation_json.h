#pragma once

#include <nlohmann/json.hpp>

#include "engine/experiment/tap_record.h"

namespace edwards {

// The segregation profile of a tap as stored in SQLite (run files and the server's store):
// {"heights": [...], "small_below": [...], "large_below": [...]}.
nlohmann::json segregation_to_json(const SegregationProfile& profile);
// Throws nlohmann::json::exception for a malformed document.
SegregationProfile segregation_from_json(const nlohmann::json& j);

}  // namespace edwards
