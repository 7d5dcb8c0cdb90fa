// What `analyze` finds, as plain data. to_json (analysis_json.h) prints it as the
// `edwards analyze --json` document (docs/analysis.md); the server converts it to its proto.
// An empty optional is a value that does not exist (null in the document), unless its comment
// says the key is left out.
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include "engine/analysis/analyze_options.h"
#include "engine/analysis/ideal_quadron.h"
#include "engine/analysis/normality.h"
#include "engine/analysis/overlap_histogram.h"
#include "engine/analysis/protocol_independence.h"
#include "engine/analysis/reference_consistency.h"
#include "engine/analysis/stats.h"

namespace edwards::analysis {

/// Taps predicted to reach the options' targets (target_mean_half_width, target_std_relative).
struct TapsNeeded {
  std::size_t phi_mean = 0;
  std::size_t phi_std = 0;
};

/// Everything measured on a series' φ alone.
struct PhiStatistics {
  SeriesStatistics summary;
  PrecisionCurve precision;
  TapsNeeded taps_needed;
  NormalityTest normality;
};

/// The kernel density of φ on 200 points (with `curves`).
struct PhiDensity {
  std::vector<double> phi;
  std::vector<double> pdf;
  double bandwidth = 0.0;
};

/// β_rel and ln Z_rel against the reference: −slope and −intercept of Q's line, 0 for the
/// reference itself.
struct Compactivity {
  double beta_rel = 0.0;
  double beta_rel_stderr = 0.0;
  double ln_z_rel = 0.0;
  double ln_z_rel_stderr = 0.0;
};

/// The ideal-quadron model at the series' β = β_rel + β0.
struct QuadronPrediction {
  double beta = 0.0;
  double phi_mean = 0.0;
  double phi_std = 0.0;
  double ln_z_rel = 0.0;
};

struct SeriesResult {
  std::string name;
  std::string path;  ///< SeriesInput::source
  std::size_t discarded = 0;
  std::optional<std::string> protocol;  ///< left out of the document when absent
  /// Taps after discarding; left out when the series could not be read.
  std::optional<std::size_t> n;
  /// Left out below kMinTaps taps.
  std::optional<PhiStatistics> statistics;
  std::optional<PhiDensity> density;  ///< with `curves`; left out otherwise
  /// The estimator's fit against the reference: none for the reference itself and for a
  /// series without estimate. Like `compactivity`, in the document only when the reference
  /// was analysed.
  std::optional<OverlapEstimate> overlap;
  std::optional<Compactivity> compactivity;    ///< none: no estimate against the reference
  std::optional<QCurve> q_curve;               ///< with `curves`, KDE's Q; left out otherwise
  std::optional<QuadronPrediction> predicted;  ///< left out without a quadron fit
  std::vector<std::string> warnings;
  std::optional<std::string> error;  ///< why (part of) the series was not analysed
};

/// The fitted model along β (with `curves`): 100 points.
struct QuadronCurve {
  std::vector<double> beta;
  std::vector<double> phi_mean;
  std::vector<double> phi_std;
  std::vector<double> ln_z_rel;  ///< relative to the reference's β0
};

/// One series of a reference-consistency check: β relative to the further reference and
/// d = β|primary − β|further. Its deviation is ReferenceCheck::test->deviation_sigma[k].
struct ReferenceCheckSeries {
  std::string name;
  double beta_rel = 0.0;
  double beta_rel_stderr = 0.0;
  double difference = 0.0;
};

struct SkippedSeries {
  std::string name;
  std::string reason;
};

/// The check of one further reference (docs/analysis.md, "Several references").
struct ReferenceCheck {
  std::string reference;
  std::string primary_reference;
  Method method = Method::kKde;  ///< the pairwise estimator the check used
  std::vector<SkippedSeries> skipped;
  std::optional<ConstantOffsetTest> test;  ///< none: `error` says why
  std::vector<ReferenceCheckSeries> series;
  std::optional<std::string> error;
};

/// The analysis of a set of series against one reference.
struct AnalysisResult {
  AnalyzeOptions options;  ///< what was asked; the document repeats part of it
  /// The reference could not be analysed (so nothing relative to it exists): why.
  std::optional<std::string> error;
  /// V_g in m²: the given one, or A_t × φ̄ of the reference (none when that is unknown).
  std::optional<double> grain_area;
  std::vector<SeriesResult> series;  ///< in the order of the inputs
  std::optional<QuadronFit> ideal_quadron;
  std::optional<QuadronCurve> ideal_quadron_curve;  ///< with `curves` and a fit
  std::optional<std::string> ideal_quadron_error;   ///< why there is no fit (reference analysed)
  /// With protocol labels (and the reference analysed); left out otherwise.
  std::optional<ProtocolIndependence> protocol_independence;
  std::vector<ReferenceCheck> reference_consistency;  ///< one per further reference
};

}  // namespace edwards::analysis
