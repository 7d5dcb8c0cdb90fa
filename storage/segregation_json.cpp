#include "storage/segregation_json.h"

namespace edwards {

nlohmann::json segregation_to_json(const SegregationProfile& p) {
  return {{"heights", p.heights}, {"small_below", p.small_below}, {"large_below", p.large_below}};
}

SegregationProfile segregation_from_json(const nlohmann::json& j) {
  SegregationProfile p;
  j.at("heights").get_to(p.heights);
  j.at("small_below").get_to(p.small_below);
  j.at("large_below").get_to(p.large_below);
  return p;
}

}  // namespace edwards
