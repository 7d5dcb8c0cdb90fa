// The taps.csv of job folders: TAPS.csv's columns byte for byte, then the rest; every field
// read back bit for bit; damaged tables refused naming the line and column.
#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "engine/experiment/tap_csv.h"
#include "storage/tap_table.h"

namespace edwards {
namespace {

TapRecord a_tap(std::int32_t k) {
  TapRecord t;
  t.tap = k;
  t.phi = 0.8 + 1.0 / (3.0 * k);
  t.phi_left = std::nextafter(t.phi, 0.0);
  t.phi_right = 1e-310;  // subnormal
  t.kinetic_energy = 1.0 / 7.0 * 1e-12;
  t.at_rest = k % 2 == 1;
  t.stress = std::array<double, 4>{1.0 / 3.0, -2e-300, 3, std::numeric_limits<double>::quiet_NaN()};
  SegregationProfile p;
  p.heights = {0.0, 0.018, 0.05399999999999999};
  p.small_below = {0, 7, 12};
  p.large_below = {1, 6, 12};
  t.segregation = p;
  t.time = 3.0 * k + 1.0 / 3.0;
  t.steps = 18'446'744'073'709'551'615ull - static_cast<std::uint64_t>(k);
  t.relaxation_time = 2.9 - 1.0 / 11.0;
  return t;
}

bool same_bits(double a, double b) {
  return (std::isnan(a) && std::isnan(b)) ||
         std::bit_cast<std::uint64_t>(a) == std::bit_cast<std::uint64_t>(b);
}

void expect_same(const TapRecord& a, const TapRecord& b) {
  EXPECT_EQ(a.tap, b.tap);
  for (const auto& [x, y] : {std::pair{a.phi, b.phi},
                             {a.phi_left, b.phi_left},
                             {a.phi_right, b.phi_right},
                             {a.kinetic_energy, b.kinetic_energy},
                             {a.time, b.time},
                             {a.relaxation_time, b.relaxation_time}}) {
    EXPECT_TRUE(same_bits(x, y)) << x << " " << y;
  }
  EXPECT_EQ(a.at_rest, b.at_rest);
  EXPECT_EQ(a.steps, b.steps);
  ASSERT_EQ(a.stress.has_value(), b.stress.has_value());
  if (a.stress) {
    for (std::size_t k = 0; k < 4; ++k) EXPECT_TRUE(same_bits((*a.stress)[k], (*b.stress)[k]));
  }
  ASSERT_EQ(a.segregation.has_value(), b.segregation.has_value());
  if (a.segregation) {
    EXPECT_EQ(a.segregation->heights, b.segregation->heights);
    EXPECT_EQ(a.segregation->small_below, b.segregation->small_below);
    EXPECT_EQ(a.segregation->large_below, b.segregation->large_below);
  }
}

// `text` with `length` characters at `at` replaced by `by` (appended piece by piece: GCC 12's
// -Wrestrict misfires on std::string::insert and replace here).
std::string edited(const std::string& text, std::size_t at, std::size_t length,
                   const std::string& by) {
  std::string out;
  out.append(text, 0, at);
  out.append(by);
  out.append(text, at + length, std::string::npos);
  return out;
}

std::string error_of(const std::string& text) {
  try {
    parse_tap_table(text);
  } catch (const TapTableError& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(TapTable, DocumentedColumnsAreTapsCsvByteForByte) {
  const TapRecord t = a_tap(3);
  for (const bool stress : {false, true}) {
    for (const bool segregation : {false, true}) {
      std::string row = tap_table_row(t, {stress, segregation});
      std::string csv = TapCsvWriter::row(t, stress);
      csv.pop_back();
      EXPECT_EQ(row.substr(0, csv.size() + 1), csv + ",");
      EXPECT_EQ(
          tap_table_header({stress, segregation}).rfind(TapCsvWriter::header(stress) + ",", 0), 0u);
    }
  }
  EXPECT_EQ(tap_table_header({true, true}),
            "tap,phi,phi_left,phi_right,kinetic_energy,at_rest,sxx,sxy,syx,syy,time,steps,"
            "relaxation_time,segregation");
}

TEST(TapTable, EveryFieldRoundTripsBitForBit) {
  std::vector<TapRecord> taps = {a_tap(1), a_tap(2), a_tap(3), a_tap(4)};
  taps[1].stress.reset();  // not measured for this tap: all four fields empty
  taps[2].segregation.reset();
  taps[3].kinetic_energy = std::numeric_limits<double>::quiet_NaN();
  taps[3].segregation->heights.clear();  // present but empty: not the same as absent
  taps[3].segregation->small_below.clear();
  taps[3].segregation->large_below.clear();
  const std::string text = tap_table(taps, {true, true});
  const TapTable table = parse_tap_table(text);
  EXPECT_TRUE(table.columns.stress);
  EXPECT_TRUE(table.columns.segregation);
  ASSERT_EQ(table.taps.size(), taps.size());
  for (std::size_t i = 0; i < taps.size(); ++i) expect_same(taps[i], table.taps[i]);
  EXPECT_EQ(tap_table(table.taps, table.columns), text);

  TapRecord plain = a_tap(1);
  plain.stress.reset();
  plain.segregation.reset();
  const TapTable without = parse_tap_table(tap_table({plain}, {}));
  EXPECT_FALSE(without.columns.stress);
  EXPECT_FALSE(without.columns.segregation);
  expect_same(plain, without.taps.at(0));
}

TEST(TapTable, DamagedTablesAreRefusedNamingLineAndColumn) {
  const std::string good = tap_table({a_tap(1), a_tap(2)}, {true, true});
  ASSERT_EQ(error_of(good), "(no error)");
  const std::size_t row2 = good.find('\n', good.find('\n') + 1) + 1;  // start of line 3

  EXPECT_EQ(error_of("tap,phi\n1,0.5\n"),
            "line 1: not the header of a tap table (`tap,phi,phi_left,phi_right,kinetic_energy,"
            "at_rest,sxx,sxy,syx,syy,time,steps,relaxation_time,segregation`, stress and "
            "segregation optional)");
  EXPECT_EQ(error_of(good.substr(0, good.size() - 1)),
            "line 3: no newline at its end (the file was cut short)");
  std::string bad = edited(good, good.find(',', row2) + 1, 0, "x");
  EXPECT_EQ(error_of(bad).rfind("line 3, column phi: not a number ('x", 0), 0u) << error_of(bad);
  EXPECT_EQ(error_of(edited(good, row2, 1, "3")), "line 3, column tap: 3 where tap 2 should be");
  bad = edited(good, good.find(",0,", row2) + 1, 0, "nan");  // "nan0" in at_rest
  EXPECT_NE(error_of(bad).find("line 3, column at_rest"), std::string::npos) << error_of(bad);
  EXPECT_EQ(error_of(tap_table_header({}) + "\n1,0.5,0.5,0.5,1e-9,1,2,20000\n"),
            "line 2, column relaxation_time: missing (the row is too short)");
  EXPECT_EQ(error_of(tap_table_header({}) + "\n1,0.5,0.5,0.5,1e-9,1,2,20000,0.5,7\n"),
            "line 2: more fields than the header has columns");
  EXPECT_EQ(error_of(tap_table_header({}) + "\n1,0.5,0.5,inf,1e-9,1,2,20000,0.5\n"),
            "line 2, column phi_right: not a number ('inf')");
  EXPECT_EQ(error_of(tap_table_header({}) + "\n1,0.5,0.5,0.5,1e-9,1,2,-3,0.5\n"),
            "line 2, column steps: not a whole number ('-3')");
  bad = edited(good, good.find("\"heights\"\""), 1, "");  // a lone quote
  EXPECT_NE(error_of(bad).find("line 2, column segregation"), std::string::npos) << error_of(bad);
  bad = edited(good, good.find("heights"), 7, "heighs");
  EXPECT_NE(error_of(bad).find("line 2, column segregation: not a segregation profile"),
            std::string::npos)
      << error_of(bad);
}

}  // namespace
}  // namespace edwards
