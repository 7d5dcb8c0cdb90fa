#include "storage/tap_row.h"

#include <nlohmann/json.hpp>

#include "storage/segregation_json.h"

namespace edwards {

TapRecord tap_from_row(const sqlite::Statement& s) {
  TapRecord r;
  r.tap = static_cast<std::int32_t>(s.column_int64(0));
  r.phi = s.column_double(1);
  r.phi_left = s.column_double(2);
  r.phi_right = s.column_double(3);
  r.kinetic_energy = s.column_double(4);
  r.at_rest = s.column_int64(5) != 0;
  if (!(s.is_null(6) && s.is_null(7) && s.is_null(8) && s.is_null(9))) {
    r.stress = std::array<double, 4>{s.column_double(6), s.column_double(7), s.column_double(8),
                                     s.column_double(9)};
  }
  if (!s.is_null(10)) {
    r.segregation = segregation_from_json(nlohmann::json::parse(s.column_text(10)));
  }
  r.time = s.column_double(11);
  r.steps = static_cast<std::uint64_t>(s.column_int64(12));
  r.relaxation_time = s.column_double(13);
  return r;
}

}  // namespace edwards
