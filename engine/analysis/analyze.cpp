#include "engine/analysis/analyze.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <iomanip>
#include <limits>
#include <map>
#include <set>
#include <span>
#include <sstream>
#include <stdexcept>

#include "engine/analysis/block_bootstrap.h"
#include "engine/analysis/logistic.h"
#include "engine/analysis/multinomial_logistic.h"
#include "engine/analysis/normality.h"
#include "engine/analysis/overlap_histogram.h"
#include "engine/analysis/protocol_independence.h"
#include "engine/analysis/reference_consistency.h"
#include "engine/analysis/stats.h"
#include "engine/analysis/tap_series.h"
#include "engine/analysis/transient.h"

namespace edwards::analysis {

std::optional<Method> parse_method(const std::string& name) {
  if (name == "kde") return Method::kKde;
  if (name == "logistic") return Method::kLogistic;
  if (name == "logistic-pairwise") return Method::kLogisticPairwise;
  return std::nullopt;
}

std::string method_name(Method method) {
  switch (method) {
    case Method::kKde:
      return "kde";
    case Method::kLogistic:
      return "logistic";
    case Method::kLogisticPairwise:
      return "logistic-pairwise";
  }
  return "";
}

namespace {

struct SeriesState {
  const SeriesInput* input = nullptr;
  SeriesResult* out = nullptr;
  std::vector<double> phi;  ///< after discarding
  std::vector<double> v;    ///< V = V_g/φ
  Replicates replicates;    ///< of v, shared by every estimate that uses this series
  bool ok = false;
  const SeriesStatistics& stats() const { return out->statistics->summary; }
};

PhiStatistics phi_statistics(std::span<const double> phi, const AnalyzeOptions& options) {
  PhiStatistics p;
  p.summary = series_statistics(phi);
  p.precision = precision_curve(phi);
  p.taps_needed.phi_mean =
      taps_needed_for_mean(p.summary.std, p.summary.tau_int_mean, options.target_mean_half_width);
  p.taps_needed.phi_std = taps_needed_for_std(p.summary.tau_int_var, options.target_std_relative);
  p.normality = chi_square_normality(phi);
  return p;
}

PhiDensity phi_density(std::span<const double> phi, Kernel kernel) {
  const KernelDensity kde(phi, kernel, silverman_bandwidth(phi));
  const double h = kde.bandwidth();
  PhiDensity d;
  d.phi = linspace(kde.min() - 3.0 * h, kde.max() + 3.0 * h, 200);
  d.pdf = kde.evaluate(d.phi);
  d.bandwidth = h;
  return d;
}

// One series against one reference with a pairwise estimator (kde or logistic-pairwise).
std::optional<OverlapEstimate> pairwise(const SeriesState& s, const SeriesState& ref,
                                        const AnalyzeOptions& options, Method method) {
  OverlapOptions o;
  o.kernel = options.kernel;
  o.points = options.points;
  return method == Method::kKde ? kde_overlap(s.v, ref.v, o, s.replicates, ref.replicates)
                                : logistic_overlap(s.v, ref.v, o, s.replicates, ref.replicates);
}

// The pairwise estimator that the reference-consistency check uses: for the joint fit the
// check would be empty (its β_rel differ by a constant for every choice of reference by
// construction), so it tests the data with the pairwise logistic regressions instead.
Method pairwise_method(Method method) {
  return method == Method::kKde ? Method::kKde : Method::kLogisticPairwise;
}

// β relative to the primary reference P and to `other` (R) for every series that has both;
// d_i = β_i|P - β_i|R must be one constant, β_R - β_P. Series i = R enters with
// d_R = β_R|P; P itself is left out (its d would be the same number again: both pairwise
// estimators are antisymmetric in the pair).
ReferenceCheck reference_check(const std::vector<SeriesState>& states, std::size_t primary,
                               const std::string& other, const AnalyzeOptions& options) {
  const Method method = pairwise_method(options.method);
  ReferenceCheck c;
  c.reference = other;
  c.primary_reference = options.reference;
  c.method = method;
  std::size_t r = 0;
  while (states[r].input->name != other) ++r;
  if (!states[r].ok) {
    c.error = "the reference '" + other +
              "' cannot be analysed: " + states[r].out->error.value_or("unknown reason");
    return c;
  }
  std::vector<double> d;
  std::vector<std::vector<double>> d_replicates;
  for (std::size_t i = 0; i < states.size(); ++i) {
    const SeriesState& s = states[i];
    if (i == primary || !s.ok) continue;
    // The primary-side estimate: the output's own when it is the same estimator.
    std::optional<OverlapEstimate> own =
        method == options.method ? s.out->overlap : pairwise(s, states[primary], options, method);
    if (!own) {
      c.skipped.push_back(
          {s.input->name, "no overlap with the primary reference '" + options.reference + "'"});
      continue;
    }
    std::vector<double> rep(own->slope_replicates.size());
    ReferenceCheckSeries row;
    row.name = s.input->name;
    if (i == r) {
      row.difference = -own->slope;
      for (std::size_t b = 0; b < rep.size(); ++b) rep[b] = -own->slope_replicates[b];
    } else {
      const auto vs = pairwise(s, states[r], options, method);
      if (!vs) {
        c.skipped.push_back({s.input->name, "no overlap with '" + other + "'"});
        continue;
      }
      row.difference = vs->slope - own->slope;
      row.beta_rel = -vs->slope;
      row.beta_rel_stderr = vs->slope_stderr;
      rep.resize(std::min(rep.size(), vs->slope_replicates.size()));
      for (std::size_t b = 0; b < rep.size(); ++b) {
        rep[b] = vs->slope_replicates[b] - own->slope_replicates[b];
      }
    }
    d.push_back(row.difference);
    c.series.push_back(std::move(row));
    d_replicates.push_back(std::move(rep));
  }
  std::string error;
  c.test = constant_offset_test(d, d_replicates, &error);
  if (!c.test) {
    c.error = "reference '" + other + "': " + error;
    c.series.clear();  // no test, no rows
  }
  return c;
}

// Records why a series is left out, or throws it when every series must be analysed.
void refuse_series(SeriesState& s, const std::string& message, const AnalyzeOptions& options) {
  if (options.every_series) throw SeriesNotAnalysable(s.input->name, message);
  s.out->error = message;
}

// The first φ of the input that is not a volume fraction (tap k is the k-th value, before
// discarding), as the tap-series reader words it.
std::optional<std::string> bad_phi(const SeriesInput& in) {
  for (std::size_t i = 0; i < in.phi.size(); ++i) {
    char text[32];
    const auto end = std::to_chars(text, text + sizeof(text), in.phi[i]).ptr;
    if (const auto problem = phi_problem(in.phi[i], std::string_view(text, end - text))) {
      return "series '" + in.name + "' (" + in.source + "): tap " + std::to_string(i + 1) + ": " +
             *problem;
    }
  }
  return std::nullopt;
}

void validate(const std::vector<SeriesInput>& inputs, const AnalyzeOptions& options) {
  std::set<std::string> names;
  for (const auto& in : inputs) {
    if (!names.insert(in.name).second) {
      throw AnalysisOptionError("series", "the name '" + in.name + "' is given twice");
    }
  }
  if (!names.count(options.reference)) {
    throw AnalysisOptionError("reference", "no series is named '" + options.reference + "'");
  }
  std::set<std::string> further;
  for (const auto& r : options.references) {
    if (!names.count(r)) throw AnalysisOptionError("references", "no series is named '" + r + "'");
    if (r == options.reference) {
      throw AnalysisOptionError("references",
                                "'" + r + "' is the primary reference; give the others");
    }
    if (!further.insert(r).second) {
      throw AnalysisOptionError("references", "'" + r + "' is given twice");
    }
  }
  if (options.grain_area.has_value() == options.test_area.has_value()) {
    throw AnalysisOptionError("grain_area", "give exactly one of grain_area and test_area");
  }
  const double area = options.grain_area ? *options.grain_area : *options.test_area;
  if (!(area > 0.0) || !std::isfinite(area)) {
    throw AnalysisOptionError(options.grain_area ? "grain_area" : "test_area",
                              "must be a positive number");
  }
  if (!(options.limits.phi_rcp > options.limits.phi_rlp) || !(options.limits.phi_rlp > 0.0)) {
    throw AnalysisOptionError("limits", "need 0 < phi_rlp < phi_rcp");
  }
}

// β_rel of a series with a point in the quadron fit: 0 for the reference.
double beta_rel_of(const SeriesState& s) { return s.out->overlap ? -s.out->overlap->slope : 0.0; }

}  // namespace

AnalysisResult analyze(const std::vector<SeriesInput>& inputs, const AnalyzeOptions& options) {
  validate(inputs, options);
  AnalysisResult result;
  result.options = options;
  result.series.resize(inputs.size());

  std::vector<SeriesState> states(inputs.size());
  std::size_t ref_index = 0;
  for (std::size_t i = 0; i < inputs.size(); ++i) {
    SeriesState& s = states[i];
    s.input = &inputs[i];
    s.out = &result.series[i];
    s.out->name = inputs[i].name;
    s.out->path = inputs[i].source;
    s.out->protocol = inputs[i].protocol;
    if (inputs[i].name == options.reference) ref_index = i;
    // A series that is not one of volume fractions is reported even with every_series: no
    // more taps can change it (so the server answers as `edwards analyze` does).
    if (inputs[i].error) {
      s.out->error = *inputs[i].error;
      continue;
    }
    if (const auto why = bad_phi(inputs[i])) {
      s.out->error = *why;
      continue;
    }
    const std::size_t total = inputs[i].phi.size();
    const std::size_t discard =
        options.discard_transient ? mser_transient(inputs[i].phi).discard : options.discard;
    s.out->discarded = discard;
    if (total < discard + kMinTaps) {
      const std::size_t left = total > discard ? total - discard : 0;
      std::ostringstream msg;
      msg << "series '" << inputs[i].name << "' (" << inputs[i].source << "): " << total
          << " taps, " << left << " after discarding " << discard << "; at least " << kMinTaps
          << " are needed";
      s.out->n = left;
      refuse_series(s, msg.str(), options);
      continue;
    }
    s.phi.assign(inputs[i].phi.begin() + static_cast<std::ptrdiff_t>(discard), inputs[i].phi.end());
    s.out->statistics = phi_statistics(s.phi, options);
    s.out->n = s.stats().n;
    if (is_constant(s.stats().mean, s.stats().std)) {
      refuse_series(s,
                    "series '" + inputs[i].name + "' (" + inputs[i].source +
                        "): phi is constant; no density can be estimated",
                    options);
      continue;
    }
    if (inputs[i].not_at_rest > 0) {
      s.out->warnings.push_back(std::to_string(inputs[i].not_at_rest) +
                                " taps were not at rest (at_rest = 0) when phi was measured");
    }
    s.ok = true;
    if (options.curves) s.out->density = phi_density(s.phi, options.kernel);
  }

  SeriesState& ref = states[ref_index];
  if (!ref.ok) {
    result.error = "the reference series '" + options.reference +
                   "' cannot be analysed, so no beta_rel, ln_z_rel or quadron fit: " +
                   ref.out->error.value_or("unknown reason");
    result.grain_area = options.grain_area;
    return result;
  }
  const double grain_area =
      options.grain_area ? *options.grain_area : *options.test_area * ref.stats().mean;
  result.grain_area = grain_area;
  for (auto& s : states) {
    if (!s.ok) continue;
    s.v.resize(s.phi.size());
    std::transform(s.phi.begin(), s.phi.end(), s.v.begin(),
                   [grain_area](double p) { return grain_area / p; });
    // One set of replicates per series, seeded by its name: the same whatever the order
    // of --series, and shared by all its pairs and the joint fit.
    const double tau = s.stats().tau_int_mean;
    const std::size_t block = bootstrap_block_length(s.v.size(), tau);
    s.replicates =
        draw_replicates(s.v, block, options.bootstrap, seed_for(options.seed, s.input->name));
    if (const double bias = block_bootstrap_variance_bias(block, tau);
        options.bootstrap > 0 && bias < kBlockBiasWarn) {
      std::ostringstream msg;
      msg << "block_bootstrap_bias: tau_int " << std::setprecision(3) << tau << " with blocks of "
          << block << " taps: bootstrap variances about " << std::setprecision(2) << -100.0 * bias
          << " % low, errors about " << 100.0 * (1.0 - std::sqrt(1.0 + bias))
          << " % small (AR(1) estimate; it shrinks as the series grows)";
      s.out->warnings.push_back(msg.str());
    }
  }

  // The joint fit: the reference and every series that overlaps it by the KDE rule (so
  // that all methods accept the same series).
  std::vector<std::optional<OverlapEstimate>> joint(states.size());
  std::string joint_error;
  if (options.method == Method::kLogistic) {
    std::vector<std::size_t> members;
    std::vector<std::span<const double>> samples;
    std::vector<const Replicates*> replicates;
    std::vector<Range> ranges;
    std::size_t joint_reference = 0;
    for (std::size_t i = 0; i < states.size(); ++i) {
      if (!states[i].ok) continue;
      Range range;
      if (i != ref_index) {
        const auto p = kde_overlap_point(states[i].v, ref.v, options.kernel, options.points);
        if (!p) continue;
        range = p->range;
      } else {
        joint_reference = members.size();
      }
      members.push_back(i);
      samples.emplace_back(states[i].v);
      replicates.push_back(&states[i].replicates);
      ranges.push_back(range);
    }
    if (members.size() >= 2) {
      auto fit = multinomial_overlap(samples, joint_reference, replicates);
      if (fit) {
        for (std::size_t k = 0; k < members.size(); ++k) {
          (*fit)[k].v_range = ranges[k];
          joint[members[k]] = std::move((*fit)[k]);
        }
      } else {
        joint_error = " (the joint logistic fit has no estimate: some series are separable)";
      }
    }
  }

  std::vector<QuadronPoint> points;
  std::vector<std::size_t> point_series;
  for (std::size_t i = 0; i < states.size(); ++i) {
    SeriesState& s = states[i];
    if (!s.ok) continue;
    if (i == ref_index) {
      s.out->compactivity = Compactivity{};
    } else {
      s.out->overlap = options.method == Method::kLogistic
                           ? joint[i]
                           : pairwise(s, ref, options, options.method);
      if (!s.out->overlap) {
        refuse_series(s,
                      "series '" + s.input->name + "' (" + s.input->source +
                          ") does not overlap the reference '" + options.reference +
                          "': fewer than " + std::to_string(kMinTapsInOverlap) +
                          " taps of either lie where both densities exceed 5 % of their maxima"
                          " (or the samples are separable)" +
                          joint_error,
                      options);
        continue;
      }
      const OverlapEstimate& o = *s.out->overlap;
      s.out->compactivity =
          Compactivity{-o.slope, o.slope_stderr, -o.intercept, o.intercept_stderr};
      for (const auto& w : o.warnings) s.out->warnings.push_back(w);
      if (!std::isfinite(o.slope_stderr)) continue;  // no error, no weight
    }
    if (options.curves && i != ref_index) {
      const auto p = kde_overlap_point(s.v, ref.v, options.kernel, options.points);
      if (p) s.out->q_curve = p->curve;
    }
    // Standard error of φ̄ corrected for autocorrelation: s sqrt(2 τ_int / n).
    const SeriesStatistics& st = s.stats();
    const double sem = st.std * std::sqrt(2.0 * st.tau_int_mean / static_cast<double>(st.n));
    QuadronPoint q;
    q.beta_rel = beta_rel_of(s);
    q.beta_rel_stderr = i == ref_index ? 0.0 : s.out->overlap->slope_stderr;
    q.inverse_phi = 1.0 / st.mean;
    q.inverse_phi_stderr = sem / (st.mean * st.mean);
    // The same replicates as β_rel's: 1/φ̄ of replicate b, φ = V_g/V.
    for (std::size_t b = 0; b < s.replicates.size(); ++b) {
      double sum = 0.0;
      for (const double v : s.replicates[b]) sum += grain_area / v;
      q.inverse_phi_replicates.push_back(static_cast<double>(s.replicates[b].size()) / sum);
      q.beta_rel_replicates.push_back(i == ref_index ? 0.0 : -s.out->overlap->slope_replicates[b]);
    }
    points.push_back(q);
    point_series.push_back(i);
  }

  std::string quadron_error;
  result.ideal_quadron = fit_ideal_quadron(points, options.limits, &quadron_error);
  if (const auto& fit = result.ideal_quadron) {
    if (options.curves) {
      // The model along β for plots (edwards plot): over the series' β, widened by a quarter
      // of their span each side, kept at β > 0 where the model is defined.
      double lo = std::numeric_limits<double>::infinity(), hi = -lo;
      for (const std::size_t i : point_series) {
        const double b = beta_rel_of(states[i]) + fit->beta0;
        lo = std::min(lo, b);
        hi = std::max(hi, b);
      }
      const double margin = 0.25 * std::max(hi - lo, 0.05 * std::abs(hi));
      lo = std::max(lo - margin, 1e-3 * std::abs(hi));
      hi += margin;
      QuadronCurve curve;
      curve.beta = linspace(lo, hi, 100);
      for (const double b : curve.beta) {
        curve.phi_mean.push_back(1.0 / quadron_inverse_phi(b, fit->nz_over_vg, options.limits));
        curve.phi_std.push_back(quadron_phi_std(b, fit->nz_over_vg, grain_area, options.limits));
        curve.ln_z_rel.push_back(quadron_ln_z_rel(b - fit->beta0, fit->beta0, fit->nz_over_vg,
                                                  grain_area, options.limits));
      }
      result.ideal_quadron_curve = std::move(curve);
    }
    for (const std::size_t i : point_series) {
      const double beta_rel = beta_rel_of(states[i]);
      QuadronPrediction p;
      p.beta = beta_rel + fit->beta0;
      p.phi_mean = 1.0 / quadron_inverse_phi(p.beta, fit->nz_over_vg, options.limits);
      p.phi_std = quadron_phi_std(p.beta, fit->nz_over_vg, grain_area, options.limits);
      p.ln_z_rel =
          quadron_ln_z_rel(beta_rel, fit->beta0, fit->nz_over_vg, grain_area, options.limits);
      states[i].out->predicted = p;
    }
  } else {
    result.ideal_quadron_error = quadron_error;
  }

  // Protocol independence: one quadron fit per protocol label.
  std::map<std::string, std::vector<QuadronPoint>> by_protocol;
  for (std::size_t k = 0; k < point_series.size(); ++k) {
    const auto& label = states[point_series[k]].input->protocol;
    if (label) by_protocol[*label].push_back(points[k]);
  }
  if (!by_protocol.empty()) {
    result.protocol_independence = protocol_independence(by_protocol, options.limits);
  }

  for (const auto& name : options.references) {
    result.reference_consistency.push_back(reference_check(states, ref_index, name, options));
  }
  return result;
}

}  // namespace edwards::analysis
