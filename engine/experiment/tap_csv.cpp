#include "engine/experiment/tap_csv.h"

#include <cerrno>
#include <charconv>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <stdexcept>
#include <utility>

#include "engine/experiment/number_format.h"

namespace edwards {
namespace {

[[noreturn]] void fail(const std::string& what, const std::string& path) {
  throw std::runtime_error(what + " " + path + ": " + std::strerror(errno));
}

}  // namespace

std::string TapCsvWriter::header(bool with_stress) {
  std::string h = "tap,phi,phi_left,phi_right,kinetic_energy,at_rest";
  if (with_stress) h += ",sxx,sxy,syx,syy";
  return h;
}

std::string TapCsvWriter::row(const TapRecord& tap, bool with_stress) {
  std::string line = std::to_string(tap.tap);
  for (double value : {tap.phi, tap.phi_left, tap.phi_right, tap.kinetic_energy}) {
    line += ',';
    append_number(line, value);
  }
  line += tap.at_rest ? ",1" : ",0";
  if (with_stress) {
    for (std::size_t k = 0; k < 4; ++k) {
      line += ',';
      if (tap.stress) append_number(line, (*tap.stress)[k]);
    }
  }
  line += '\n';
  return line;
}

TapCsvWriter::TapCsvWriter(std::string path, bool with_stress, std::FILE* file)
    : path_(std::move(path)), with_stress_(with_stress), file_(file) {}

TapCsvWriter::TapCsvWriter(const std::string& path, bool with_stress)
    : path_(path), with_stress_(with_stress) {
  file_.reset(std::fopen(path.c_str(), "w"));
  if (!file_) fail("cannot write tap file", path);
  const std::string h = header(with_stress) + '\n';
  if (std::fputs(h.c_str(), file_.get()) < 0 || std::fflush(file_.get()) != 0) {
    fail("cannot write tap file", path);
  }
}

TapCsvWriter TapCsvWriter::open_for_append(const std::string& path, bool with_stress,
                                           std::int32_t taps_to_keep) {
  std::string text;
  {
    std::ifstream in(path, std::ios::binary);
    if (!in) fail("cannot resume tap file", path);
    text.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
    if (in.bad()) fail("cannot read tap file", path);
  }
  const std::string expected = header(with_stress);
  std::size_t end = text.find('\n');
  if (end == std::string::npos || text.compare(0, end, expected) != 0) {
    throw std::runtime_error("cannot resume tap file " + path + ": its header is not `" + expected +
                             "`");
  }
  ++end;
  // Keep whole rows 1..taps_to_keep, checking their tap numbers so that a CSV of another run
  // is not silently extended.
  for (std::int32_t k = 1; k <= taps_to_keep; ++k) {
    const std::size_t row_end = text.find('\n', end);
    std::int32_t tap = 0;
    const auto parsed = std::from_chars(text.data() + end, text.data() + text.size(), tap);
    if (row_end == std::string::npos || parsed.ec != std::errc() || tap != k ||
        *parsed.ptr != ',') {
      throw std::runtime_error("cannot resume tap file " + path + ": expected the row of tap " +
                               std::to_string(k) + " at line " + std::to_string(k + 1));
    }
    end = row_end + 1;
  }
  std::error_code ec;
  std::filesystem::resize_file(path, end, ec);
  if (ec) throw std::runtime_error("cannot truncate tap file " + path + ": " + ec.message());
  std::FILE* file = std::fopen(path.c_str(), "a");
  if (file == nullptr) fail("cannot append to tap file", path);
  return TapCsvWriter(path, with_stress, file);
}

void TapCsvWriter::on_tap(const TapRecord& tap) {
  if (!file_) throw std::logic_error("tap file " + path_ + " is closed");
  const std::string line = row(tap, with_stress_);
  // Flushed per row: a run killed later still has this tap on disk.
  if (std::fwrite(line.data(), 1, line.size(), file_.get()) != line.size() ||
      std::fflush(file_.get()) != 0) {
    fail("cannot write tap file", path_);
  }
}

void TapCsvWriter::on_checkpoint(std::int32_t /*tap*/, const std::string& /*blob*/) {}

void TapCsvWriter::close() {
  if (!file_) return;
  std::FILE* f = file_.release();
  const bool failed = std::fflush(f) != 0 || std::ferror(f) != 0;
  if (std::fclose(f) != 0 || failed) fail("cannot write tap file", path_);
}

}  // namespace edwards
