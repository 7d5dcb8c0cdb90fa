#include "storage/tap_table.h"

#include <array>
#include <charconv>
#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>

#include "engine/experiment/number_format.h"
#include "engine/experiment/tap_csv.h"
#include "storage/segregation_json.h"

namespace edwards {
namespace {

std::string quoted(const std::string& text) {
  std::string out = "\"";
  for (const char c : text) {
    if (c == '"') out += '"';
    out += c;
  }
  return out + '"';
}

// One row being read: its fields in order, each checked and converted with its column's name
// in the error.
class RowReader {
 public:
  RowReader(std::string_view line, int line_number) : line_(line), line_number_(line_number) {}

  [[noreturn]] void fail(const std::string& column, const std::string& what) const {
    throw TapTableError("line " + std::to_string(line_number_) + ", column " + column + ": " +
                        what);
  }

  // The next comma-separated field (unquoted).
  std::string_view field(const std::string& column) {
    if (pos_ > line_.size()) fail(column, "missing (the row is too short)");
    const std::size_t comma = line_.find(',', pos_);
    const std::size_t end = comma == std::string_view::npos ? line_.size() : comma;
    const std::string_view f = line_.substr(pos_, end - pos_);
    pos_ = end + 1;
    return f;
  }

  // The rest of the line as one field, quoted or empty.
  std::string quoted_rest(const std::string& column) {
    if (pos_ > line_.size()) fail(column, "missing (the row is too short)");
    const std::string_view rest = line_.substr(pos_);
    pos_ = line_.size() + 1;
    if (rest.empty()) return "";
    if (rest.size() < 2 || rest.front() != '"' || rest.back() != '"') {
      fail(column, "not a quoted field");
    }
    std::string text;
    for (std::size_t i = 1; i + 1 < rest.size(); ++i) {
      if (rest[i] == '"') {
        if (i + 2 >= rest.size() || rest[i + 1] != '"') fail(column, "a lone quote inside");
        ++i;
      }
      text += rest[i];
    }
    return text;
  }

  void end() const {
    if (pos_ <= line_.size()) {
      throw TapTableError("line " + std::to_string(line_number_) +
                          ": more fields than the header has columns");
    }
  }

  // A number as format_number writes it; empty: NaN.
  double number(const std::string& column) {
    const std::string_view f = field(column);
    if (f.empty()) return std::numeric_limits<double>::quiet_NaN();
    // from_chars would also take "nan" and "inf", which format_number never writes.
    if (f.find_first_not_of("0123456789+-.eE") != std::string_view::npos) {
      fail(column, "not a number ('" + std::string(f) + "')");
    }
    double value = 0.0;
    const auto [end, ec] = std::from_chars(f.data(), f.data() + f.size(), value);
    if (ec != std::errc() || end != f.data() + f.size() || !std::isfinite(value)) {
      fail(column, "not a number ('" + std::string(f) + "')");
    }
    return value;
  }

  template <typename Int>
  Int integer(const std::string& column) {
    const std::string_view f = field(column);
    Int value = 0;
    const auto [end, ec] = std::from_chars(f.data(), f.data() + f.size(), value);
    if (f.empty() || ec != std::errc() || end != f.data() + f.size()) {
      fail(column, "not a whole number ('" + std::string(f) + "')");
    }
    return value;
  }

 private:
  std::string_view line_;
  int line_number_;
  std::size_t pos_ = 0;
};

TapRecord read_row(std::string_view line, int line_number, TapTableColumns columns) {
  RowReader r(line, line_number);
  TapRecord t;
  t.tap = r.integer<std::int32_t>("tap");
  t.phi = r.number("phi");
  t.phi_left = r.number("phi_left");
  t.phi_right = r.number("phi_right");
  t.kinetic_energy = r.number("kinetic_energy");
  const std::string_view at_rest = r.field("at_rest");
  if (at_rest != "0" && at_rest != "1") {
    r.fail("at_rest", "not 0 or 1 ('" + std::string(at_rest) + "')");
  }
  t.at_rest = at_rest == "1";
  if (columns.stress) {
    constexpr std::array<const char*, 4> kNames = {"sxx", "sxy", "syx", "syy"};
    std::array<double, 4> s{};
    bool any = false;
    for (std::size_t k = 0; k < 4; ++k) {
      s[k] = r.number(kNames[k]);
      any = any || !std::isnan(s[k]);
    }
    // All four empty: not measured (the stores' NULLs); otherwise NaN where one is empty.
    if (any) t.stress = s;
  }
  t.time = r.number("time");
  t.steps = r.integer<std::uint64_t>("steps");
  t.relaxation_time = r.number("relaxation_time");
  if (columns.segregation) {
    const std::string json = r.quoted_rest("segregation");
    if (!json.empty()) {
      try {
        t.segregation = segregation_from_json(nlohmann::json::parse(json));
      } catch (const nlohmann::json::exception& e) {
        r.fail("segregation", std::string("not a segregation profile: ") + e.what());
      }
    }
  }
  r.end();
  return t;
}

}  // namespace

std::string tap_table_header(TapTableColumns columns) {
  std::string h = TapCsvWriter::header(columns.stress) + ",time,steps,relaxation_time";
  if (columns.segregation) h += ",segregation";
  return h;
}

std::string tap_table_row(const TapRecord& tap, TapTableColumns columns) {
  std::string line = TapCsvWriter::row(tap, columns.stress);
  line.pop_back();  // its newline
  line += ',';
  append_number(line, tap.time);
  line += ',' + std::to_string(tap.steps) + ',';
  append_number(line, tap.relaxation_time);
  if (columns.segregation) {
    line += ',';
    if (tap.segregation) line += quoted(segregation_to_json(*tap.segregation).dump());
  }
  line += '\n';
  return line;
}

std::string tap_table(const std::vector<TapRecord>& taps, TapTableColumns columns) {
  std::string text = tap_table_header(columns) + '\n';
  for (const TapRecord& t : taps) text += tap_table_row(t, columns);
  return text;
}

TapTable parse_tap_table(std::string_view text) {
  TapTable table;
  const std::size_t header_end = text.find('\n');
  const std::string_view header = text.substr(0, header_end);
  bool known = false;
  for (const bool stress : {false, true}) {
    for (const bool segregation : {false, true}) {
      if (header == tap_table_header({stress, segregation})) {
        table.columns = {stress, segregation};
        known = true;
      }
    }
  }
  if (!known || header_end == std::string_view::npos) {
    throw TapTableError("line 1: not the header of a tap table (`" +
                        tap_table_header({true, true}) + "`, stress and segregation optional)");
  }
  std::size_t pos = header_end + 1;
  int line_number = 1;
  while (pos < text.size()) {
    ++line_number;
    const std::size_t end = text.find('\n', pos);
    if (end == std::string_view::npos) {
      throw TapTableError("line " + std::to_string(line_number) +
                          ": no newline at its end (the file was cut short)");
    }
    TapRecord t = read_row(text.substr(pos, end - pos), line_number, table.columns);
    const auto expected = static_cast<std::int32_t>(table.taps.size()) + 1;
    if (t.tap != expected) {
      throw TapTableError("line " + std::to_string(line_number) +
                          ", column tap: " + std::to_string(t.tap) + " where tap " +
                          std::to_string(expected) + " should be");
    }
    table.taps.push_back(std::move(t));
    pos = end + 1;
  }
  return table;
}

}  // namespace edwards
