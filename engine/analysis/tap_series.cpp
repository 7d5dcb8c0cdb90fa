#include "engine/analysis/tap_series.h"

#include <charconv>
#include <cmath>
#include <fstream>
#include <sstream>
#include <string_view>

namespace edwards::analysis {

namespace {

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r')) {
    s.remove_suffix(1);
  }
  return s;
}

std::vector<std::string_view> split(std::string_view line) {
  std::vector<std::string_view> fields;
  std::size_t start = 0;
  while (true) {
    const std::size_t comma = line.find(',', start);
    fields.push_back(trim(line.substr(start, comma - start)));
    if (comma == std::string_view::npos) break;
    start = comma + 1;
  }
  return fields;
}

}  // namespace

std::optional<std::string> phi_problem(double phi, std::string_view text) {
  // Appended rather than concatenated: GCC 12 warns (-Wrestrict) on "'" + std::string(text).
  std::string why;
  if (!std::isfinite(phi)) return why.append("'").append(text).append("' is not finite");
  if (!(phi > 0.0)) return why.append(text).append(" is not positive");
  return std::nullopt;
}

TapSeries parse_tap_series_csv(const std::string& text, const std::string& source) {
  std::istringstream in(text);
  std::string line;
  std::size_t line_no = 0;
  if (!std::getline(in, line)) throw TapSeriesError(source + ": empty file, no header line");
  ++line_no;
  const std::vector<std::string_view> header = split(line);
  std::size_t phi_col = header.size(), rest_col = header.size();
  for (std::size_t i = 0; i < header.size(); ++i) {
    if (header[i] == "phi") phi_col = i;
    if (header[i] == "at_rest") rest_col = i;
  }
  if (phi_col == header.size()) {
    throw TapSeriesError(source + ": the header has no 'phi' column (header: '" +
                         std::string(trim(line)) + "')");
  }
  TapSeries series;
  while (std::getline(in, line)) {
    ++line_no;
    if (trim(line).empty()) continue;
    const std::vector<std::string_view> fields = split(line);
    const std::string where = source + ", line " + std::to_string(line_no) + ", field 'phi'";
    if (phi_col >= fields.size()) throw TapSeriesError(where + ": missing (row too short)");
    const std::string_view f = fields[phi_col];
    if (f.empty()) throw TapSeriesError(where + ": empty (a missing value)");
    double v = 0.0;
    const auto [end, ec] = std::from_chars(f.data(), f.data() + f.size(), v);
    if (ec != std::errc() || end != f.data() + f.size()) {
      throw TapSeriesError(where + ": '" + std::string(f) + "' is not a number");
    }
    if (const auto problem = phi_problem(v, f)) throw TapSeriesError(where + ": " + *problem);
    series.phi.push_back(v);
    if (rest_col < fields.size() && fields[rest_col] == "0") ++series.not_at_rest;
  }
  return series;
}

TapSeries read_tap_series_csv(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw TapSeriesError(path + ": cannot open the file");
  std::ostringstream text;
  text << in.rdbuf();
  return parse_tap_series_csv(text.str(), path);
}

}  // namespace edwards::analysis
