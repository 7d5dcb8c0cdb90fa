// Reading a tap series: a CSV file whose header line has a `phi` column (other columns,
// e.g. tap, phi_left, kinetic_energy, at_rest, are ignored; interfaces.md).
#pragma once

#include <cstddef>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace edwards::analysis {

/// A tap series that cannot be used; the message names the file, line and field.
class TapSeriesError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct TapSeries {
  std::vector<double> phi;
  std::size_t not_at_rest = 0;  ///< rows whose `at_rest` column (when present) is 0
};

/// Why `phi` is not a measured volume fraction (not finite, or not positive: an empty test
/// square measures 0), or nothing. `text` is the value as its input wrote it.
std::optional<std::string> phi_problem(double phi, std::string_view text);

/// Parses CSV text. Every φ must be a finite positive number; an empty field (a value that
/// does not exist) is an error too. `source` names the input in messages.
TapSeries parse_tap_series_csv(const std::string& text, const std::string& source);

/// Reads and parses a CSV file.
TapSeries read_tap_series_csv(const std::string& path);

}  // namespace edwards::analysis
