#include "storage/tap_row.h"

#include <nlohmann/json.hpp>

#include "storage/segregation_json.h"

namespace edwards {

std::string tap_placeholders(int first) {
  std::string out;
  for (int k = 0; k < kTapColumnCount; ++k) {
    if (k > 0) out.append(", ");
    out.push_back('?');  // (not "?" + to_string: GCC 12 warns falsely, -Wrestrict)
    out.append(std::to_string(first + k));
  }
  return out;
}

void bind_tap(sqlite::Statement& s, int first, const TapRecord& tap) {
  s.bind_int64(first, tap.tap)
      .bind_double(first + 1, tap.phi)
      .bind_double(first + 2, tap.phi_left)
      .bind_double(first + 3, tap.phi_right)
      .bind_double(first + 4, tap.kinetic_energy)
      .bind_int64(first + 5, tap.at_rest ? 1 : 0);
  for (int k = 0; k < 4; ++k) {
    if (tap.stress) {
      s.bind_double(first + 6 + k, (*tap.stress)[static_cast<std::size_t>(k)]);
    } else {
      s.bind_null(first + 6 + k);
    }
  }
  if (tap.segregation) {
    s.bind_text(first + 10, segregation_to_json(*tap.segregation).dump());
  } else {
    s.bind_null(first + 10);
  }
  s.bind_double(first + 11, tap.time)
      .bind_int64(first + 12, static_cast<std::int64_t>(tap.steps))
      .bind_double(first + 13, tap.relaxation_time);
}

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
