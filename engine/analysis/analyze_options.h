// The options of `analyze` (analyze.h), apart so that its result (analysis_result.h) can
// record them.
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "engine/analysis/ideal_quadron.h"
#include "engine/analysis/kde.h"

namespace edwards::analysis {

/// kKde: overlapping histograms; kLogistic: the joint multinomial logistic fit over all
/// series; kLogisticPairwise: one logistic regression per series against the reference.
enum class Method { kKde, kLogistic, kLogisticPairwise };
/// "kde", "logistic" or "logistic-pairwise".
std::optional<Method> parse_method(const std::string& name);
std::string method_name(Method method);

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
  /// Instead of `discard`: each series drops its own transient, found by MSER-5 (transient.h);
  /// each series' `discarded` says how many.
  bool discard_transient = false;
  bool curves = false;
  std::size_t bootstrap = 200;
  std::uint64_t seed = 1;
  std::size_t points = 200;              ///< grid points of Q in the fit range
  double target_mean_half_width = 1e-4;  ///< for taps_needed: half-width of φ̄'s 95 % CI
  double target_std_relative = 0.05;     ///< for taps_needed: relative half-width of σ's CI
  /// Throw SeriesNotAnalysable for the first series that cannot be analysed (too few taps,
  /// constant φ, no overlap), instead of reporting it in the result and analysing the others
  /// (the server: its caller asked for those jobs and can wait for more taps or drop one). A
  /// series that could not be read, or holds a φ that is not finite and positive, is reported
  /// all the same: no more taps change it.
  bool every_series = false;
};

/// Options that do not fit each other or the inputs. `field` names the option as this library
/// does ("series" for the inputs' names, "reference", "references", "grain_area", "test_area",
/// "limits"); the message does not repeat it, so that each caller names it in its own terms
/// (a command-line flag, a request field).
class AnalysisOptionError : public std::invalid_argument {
 public:
  AnalysisOptionError(std::string field, const std::string& message)
      : std::invalid_argument(message), field_(std::move(field)) {}
  const std::string& field() const { return field_; }

 private:
  std::string field_;
};

}  // namespace edwards::analysis
