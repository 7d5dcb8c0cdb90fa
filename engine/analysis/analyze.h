// `edwards analyze`: the whole Edwards analysis of a set of tap series, as the JSON
// document of interfaces.md ("Analysing tap series"), plus documented extra keys
// (docs/analysis.md).
#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "engine/analysis/ideal_quadron.h"
#include "engine/analysis/kde.h"

namespace edwards::analysis {

/// Fewer taps than this (after --discard) and a series is not analysed: below about 50 the
/// χ² test has too few bins (4) and the variance is too uncertain to be of use (the paper
/// needs thousands).
inline constexpr std::size_t kMinTaps = 50;

/// kKde: overlapping histograms; kLogistic: the joint multinomial logistic fit over all
/// series; kLogisticPairwise: one logistic regression per series against the reference.
enum class Method { kKde, kLogistic, kLogisticPairwise };
/// "kde", "logistic" or "logistic-pairwise".
std::optional<Method> parse_method(const std::string& name);
std::string method_name(Method method);

struct SeriesInput {
  std::string name;
  std::string source;                   ///< file path (for messages and the output)
  std::vector<double> phi;              ///< all taps, before discarding
  std::size_t not_at_rest = 0;          ///< rows flagged at_rest = 0 in the input
  std::optional<std::string> error;     ///< the series could not be read
  std::optional<std::string> protocol;  ///< label for the protocol-independence comparison
};

struct AnalyzeOptions {
  std::string reference;  ///< defines beta_rel, ln_z_rel and (with test_area) V_g
  /// Further references for the check that β relative to each differs from β relative to
  /// `reference` only by a constant ("reference_consistency").
  std::vector<std::string> references;
  std::optional<double> grain_area;  ///< V_g in m²
  std::optional<double> test_area;   ///< A_t in m²: V_g = A_t × φ̄ of the reference
  PackingLimits limits;
  Kernel kernel = Kernel::kGaussian;
  Method method = Method::kKde;
  std::size_t discard = 0;
  bool curves = false;
  std::size_t bootstrap = 200;
  std::uint64_t seed = 1;
  std::size_t points = 200;              ///< grid points of Q in the fit range
  double target_mean_half_width = 1e-4;  ///< for taps_needed: half-width of φ̄'s 95 % CI
  double target_std_relative = 0.05;     ///< for taps_needed: relative half-width of σ's CI
  /// Throw SeriesNotAnalysable for the first series that cannot be analysed, instead of
  /// reporting it in the document and analysing the others (the server: its caller asked for
  /// those jobs and can wait for more taps or drop one).
  bool every_series = false;
};

/// A series that the data do not let the analysis use: unreadable, fewer than kMinTaps taps
/// after discarding, constant φ, or no overlap with the reference. A state of the data, not an
/// inconsistent option (those are std::invalid_argument).
class SeriesNotAnalysable : public std::runtime_error {
 public:
  SeriesNotAnalysable(std::string series, const std::string& message)
      : std::runtime_error(message), series_(std::move(series)) {}
  const std::string& series() const { return series_; }

 private:
  std::string series_;
};

struct AnalyzeResult {
  nlohmann::json json;
  bool usable = false;  ///< false when not even the reference could be analysed
};

/// Runs the analysis. Throws std::invalid_argument for inconsistent options (unknown
/// reference name, both or neither of grain_area/test_area, duplicate names, a further
/// reference that is unknown or the primary one), and with `every_series`
/// SeriesNotAnalysable.
AnalyzeResult analyze(const std::vector<SeriesInput>& inputs, const AnalyzeOptions& options);

}  // namespace edwards::analysis
