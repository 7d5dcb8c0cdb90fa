#pragma once

#include <cstdint>
#include <cstdio>
#include <memory>
#include <string>

#include "engine/experiment/tap_record.h"

namespace edwards {

// Writes TAPS.csv (docs/running.md): header `tap,phi,phi_left,phi_right,kinetic_energy,
// at_rest` and, when the scene measures stress, `,sxx,sxy,syx,syy`; one row per tap. Each row is
// flushed as it is written, so a killed run keeps every finished tap. Numbers round-trip; a
// value that does not exist (non-finite, or stress missing from a record) is an empty field.
class TapCsvWriter : public TapSink {
 public:
  // Creates or truncates `path` and writes the header.
  TapCsvWriter(const std::string& path, bool with_stress);
  // For a run resumed from the checkpoint after tap `taps_to_keep`: keeps the header and the
  // rows of taps 1..taps_to_keep of the existing file, drops the rest (they will be measured
  // again) and appends from there. Throws if the file is missing, has another header or fewer
  // rows, since the CSV would then lack taps.
  static TapCsvWriter open_for_append(const std::string& path, bool with_stress,
                                      std::int32_t taps_to_keep);

  TapCsvWriter(TapCsvWriter&&) noexcept = default;
  TapCsvWriter& operator=(TapCsvWriter&&) noexcept = default;
  ~TapCsvWriter() override = default;

  static std::string header(bool with_stress);
  // One row, with its newline (the same text the writer appends to its file).
  static std::string row(const TapRecord& tap, bool with_stress);

  void on_tap(const TapRecord& tap) override;
  // The CSV holds no state: resuming is driven by the run file.
  void on_checkpoint(std::int32_t tap, const std::string& blob) override;

  // Flushes and closes; reports a write error as std::runtime_error.
  void close();

 private:
  struct FileCloser {
    void operator()(std::FILE* f) const { std::fclose(f); }
  };
  TapCsvWriter(std::string path, bool with_stress, std::FILE* file);

  std::string path_;
  bool with_stress_ = false;
  std::unique_ptr<std::FILE, FileCloser> file_;
};

}  // namespace edwards
