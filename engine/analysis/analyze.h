// `edwards analyze`: the whole Edwards analysis of a set of tap series, as a typed result
// (analysis_result.h) that to_json (analysis_json.h) prints as the documented JSON document
// (docs/analysis.md).
#pragma once

#include <cstddef>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "engine/analysis/analysis_result.h"
#include "engine/analysis/analyze_options.h"

namespace edwards::analysis {

/// Fewer taps than this (after --discard) and a series is not analysed: below about 50 the
/// χ² test has too few bins (4) and the variance is too uncertain to be of use (the paper
/// needs thousands).
inline constexpr std::size_t kMinTaps = 50;

struct SeriesInput {
  std::string name;
  std::string source;                   ///< file path (for messages and the output)
  std::vector<double> phi;              ///< all taps, before discarding
  std::size_t not_at_rest = 0;          ///< rows flagged at_rest = 0 in the input
  std::optional<std::string> error;     ///< the series could not be read
  std::optional<std::string> protocol;  ///< label for the protocol-independence comparison
};

/// A series that the data do not let the analysis use (with `every_series`): fewer than
/// kMinTaps taps after discarding, constant φ, or no overlap with the reference. A state of the
/// data, not an inconsistent option (those are AnalysisOptionError).
class SeriesNotAnalysable : public std::runtime_error {
 public:
  SeriesNotAnalysable(std::string series, const std::string& message)
      : std::runtime_error(message), series_(std::move(series)) {}
  const std::string& series() const { return series_; }

 private:
  std::string series_;
};

/// Runs the analysis. Throws AnalysisOptionError for inconsistent options (duplicate names,
/// unknown reference name, a further reference that is unknown, repeated or the primary one,
/// both or neither of grain_area/test_area or one not positive, limits out of order), in that
/// order of checks, and with `every_series` SeriesNotAnalysable.
AnalysisResult analyze(const std::vector<SeriesInput>& inputs, const AnalyzeOptions& options);

}  // namespace edwards::analysis
