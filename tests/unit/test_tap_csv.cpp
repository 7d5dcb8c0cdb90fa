// TAPS.csv: columns, exact round trip of numbers, empty fields, truncation on resume.
#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <vector>

#include "engine/experiment/tap_csv.h"
#include "temp_dir.h"

namespace edwards {
namespace {

std::vector<std::string> read_lines(const std::string& path) {
  std::ifstream in(path);
  std::vector<std::string> lines;
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> fields;
  std::size_t start = 0;
  for (;;) {
    const std::size_t comma = line.find(',', start);
    fields.push_back(line.substr(start, comma - start));
    if (comma == std::string::npos) return fields;
    start = comma + 1;
  }
}

double parse(const std::string& field) {
  char* end = nullptr;
  const double value = std::strtod(field.c_str(), &end);
  EXPECT_EQ(*end, '\0') << field;
  return value;
}

TapRecord record(std::int32_t tap, double phi) {
  TapRecord r;
  r.tap = tap;
  r.phi = phi;
  r.phi_left = phi - 1e-3 / 3.0;
  r.phi_right = phi + 1e-3 / 7.0;
  r.kinetic_energy = 1.2345678901234567e-9 * tap;
  r.at_rest = tap % 2 == 0;
  return r;
}

TEST(TapCsv, HeaderWithoutAndWithStress) {
  test_support::TempDir dir;
  {
    TapCsvWriter w(dir.file("a.csv"), false);
    w.close();
  }
  EXPECT_EQ(read_lines(dir.file("a.csv")),
            std::vector<std::string>{"tap,phi,phi_left,phi_right,kinetic_energy,at_rest"});
  {
    TapCsvWriter w(dir.file("b.csv"), true);
    w.close();
  }
  EXPECT_EQ(read_lines(dir.file("b.csv")),
            std::vector<std::string>{
                "tap,phi,phi_left,phi_right,kinetic_energy,at_rest,sxx,sxy,syx,syy"});
}

TEST(TapCsv, NumbersReadBackBitForBit) {
  test_support::TempDir dir;
  const std::string path = dir.file("taps.csv");
  std::vector<TapRecord> taps;
  for (std::int32_t k = 1; k <= 5; ++k) {
    TapRecord r = record(k, 0.8 + 0.1 / (3.0 * k));
    r.stress = std::array<double, 4>{-1.0 / 3.0 * k, 2e-300, -5e300, std::nextafter(1.0, 2.0)};
    taps.push_back(r);
  }
  TapCsvWriter w(path, true);
  for (const TapRecord& r : taps) w.on_tap(r);
  w.close();

  const auto lines = read_lines(path);
  ASSERT_EQ(lines.size(), taps.size() + 1);
  for (std::size_t k = 0; k < taps.size(); ++k) {
    const auto f = split(lines[k + 1]);
    ASSERT_EQ(f.size(), 10u) << lines[k + 1];
    const TapRecord& r = taps[k];
    EXPECT_EQ(f[0], std::to_string(r.tap));
    EXPECT_EQ(f[5], r.at_rest ? "1" : "0");
    const double expected[] = {r.phi,          r.phi_left,     r.phi_right,    r.kinetic_energy,
                               (*r.stress)[0], (*r.stress)[1], (*r.stress)[2], (*r.stress)[3]};
    const std::size_t columns[] = {1, 2, 3, 4, 6, 7, 8, 9};
    for (std::size_t c = 0; c < 8; ++c) {
      EXPECT_EQ(std::bit_cast<std::uint64_t>(parse(f[columns[c]])),
                std::bit_cast<std::uint64_t>(expected[c]))
          << "row " << k + 1 << " column " << columns[c] << ": " << f[columns[c]];
    }
  }
}

TEST(TapCsv, ValuesThatDoNotExistAreEmptyFields) {
  test_support::TempDir dir;
  const std::string path = dir.file("taps.csv");
  TapCsvWriter w(path, true);
  TapRecord r = record(1, std::numeric_limits<double>::quiet_NaN());
  r.kinetic_energy = std::numeric_limits<double>::infinity();
  w.on_tap(r);  // no stress in the record: four empty fields
  r.tap = 2;
  r.stress = std::array<double, 4>{1.0, std::nan(""), 0.5, 2.0};
  w.on_tap(r);
  w.close();
  const auto lines = read_lines(path);
  ASSERT_EQ(lines.size(), 3u);
  const auto f1 = split(lines[1]);
  ASSERT_EQ(f1.size(), 10u);
  EXPECT_EQ(f1[1], "");
  EXPECT_EQ(f1[4], "");
  for (std::size_t c = 6; c < 10; ++c) EXPECT_EQ(f1[c], "");
  const auto f2 = split(lines[2]);
  EXPECT_EQ(f2[6], "1");
  EXPECT_EQ(f2[7], "");
  EXPECT_EQ(f2[8], "0.5");
}

TEST(TapCsv, RowsAreOnDiskBeforeClose) {
  test_support::TempDir dir;
  const std::string path = dir.file("taps.csv");
  TapCsvWriter w(path, false);
  w.on_tap(record(1, 0.81));
  EXPECT_EQ(read_lines(path).size(), 2u);  // flushed per tap, not at close
}

TEST(TapCsv, ResumingKeepsTheFirstTapsAndDropsTheRest) {
  test_support::TempDir dir;
  const std::string path = dir.file("taps.csv");
  {
    TapCsvWriter w(path, false);
    for (std::int32_t k = 1; k <= 7; ++k) w.on_tap(record(k, 0.8 + 0.001 * k));
    w.close();
  }
  // A partly written row of a killed run must go too.
  {
    std::ofstream out(path, std::ios::app);
    out << "8,0.81";
  }
  const auto before = read_lines(path);
  {
    TapCsvWriter w = TapCsvWriter::open_for_append(path, false, 4);
    for (std::int32_t k = 5; k <= 9; ++k) w.on_tap(record(k, 0.9 + 0.001 * k));
    w.close();
  }
  const auto after = read_lines(path);
  ASSERT_EQ(after.size(), 10u);
  for (std::size_t k = 0; k <= 4; ++k) EXPECT_EQ(after[k], before[k]);
  for (std::size_t k = 1; k < after.size(); ++k) {
    EXPECT_EQ(split(after[k])[0], std::to_string(k)) << "each tap exactly once, in order";
  }
  EXPECT_EQ(split(after[5])[1], "0.905");
}

TEST(TapCsv, ResumingToZeroTapsKeepsOnlyTheHeader) {
  test_support::TempDir dir;
  const std::string path = dir.file("taps.csv");
  {
    TapCsvWriter w(path, true);
    w.on_tap(record(1, 0.8));
  }
  TapCsvWriter::open_for_append(path, true, 0).close();
  EXPECT_EQ(read_lines(path).size(), 1u);
}

TEST(TapCsv, ResumingRefusesAMissingShortOrForeignFile) {
  test_support::TempDir dir;
  const std::string path = dir.file("taps.csv");
  try {
    TapCsvWriter::open_for_append(path, false, 0);
    FAIL() << "expected an error for a missing file";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
  }
  {
    TapCsvWriter w(path, false);
    w.on_tap(record(1, 0.8));
    w.on_tap(record(2, 0.8));
  }
  EXPECT_THROW(TapCsvWriter::open_for_append(path, false, 3), std::runtime_error);
  EXPECT_THROW(TapCsvWriter::open_for_append(path, true, 1), std::runtime_error);  // header
  EXPECT_EQ(read_lines(path).size(), 3u) << "a refused resume leaves the file alone";
}

TEST(TapCsv, AnUnwritablePathIsNamedInTheError) {
  test_support::TempDir dir;
  const std::string path = dir.file("no-such-dir/taps.csv");
  try {
    TapCsvWriter w(path, false);
    FAIL() << "expected an error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace edwards
