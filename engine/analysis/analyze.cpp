#include "engine/analysis/analyze.h"

#include <algorithm>
#include <cmath>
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

namespace edwards::analysis {

using nlohmann::json;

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

// A number, or null when it does not exist (never NaN or infinity in the output).
json number(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }
json number(const std::optional<double>& v) { return v ? number(*v) : json(nullptr); }
json pair(double a, double b) { return json::array({number(a), number(b)}); }
json numbers(std::span<const double> v) {
  json out = json::array();
  for (const double x : v) out.push_back(number(x));
  return out;
}

struct SeriesState {
  const SeriesInput* input = nullptr;
  std::vector<double> phi;  ///< after discarding
  std::vector<double> v;    ///< V = V_g/φ
  Replicates replicates;    ///< of v, shared by every estimate that uses this series
  SeriesStatistics stats;
  bool ok = false;
  std::optional<OverlapEstimate> overlap;
  json out;
};

json statistics_json(const SeriesStatistics& s, std::span<const double> phi,
                     const AnalyzeOptions& options) {
  json j;
  j["n"] = s.n;
  j["phi_mean"] = number(s.mean);
  j["phi_mean_ci95"] = pair(s.mean_ci95.lo, s.mean_ci95.hi);
  j["phi_std"] = number(s.std);
  j["phi_std_ci95"] = pair(s.std_ci95.lo, s.std_ci95.hi);
  j["phi_mean_ci95_autocorr"] = pair(s.mean_ci95_autocorr.lo, s.mean_ci95_autocorr.hi);
  j["phi_std_ci95_autocorr"] = pair(s.std_ci95_autocorr.lo, s.std_ci95_autocorr.hi);
  j["tau_int"] = number(s.tau_int_mean);
  j["tau_int_var"] = number(s.tau_int_var);
  j["n_eff"] = number(s.n_eff_mean);
  j["n_eff_var"] = number(s.n_eff_var);
  j["phi_mean_ci95_blocking"] = pair(s.mean_ci95_blocking.lo, s.mean_ci95_blocking.hi);
  j["phi_std_ci95_blocking"] = pair(s.std_ci95_blocking.lo, s.std_ci95_blocking.hi);
  j["blocking"] = {{"level", s.blocking.level},
                   {"block_length", s.blocking.block_length},
                   {"blocks", s.blocking.blocks},
                   {"phi_mean_stderr", number(s.blocking.stderr_mean)},
                   {"phi_mean_stderr_error", number(s.blocking.stderr_error)},
                   {"lag1", number(s.blocking.lag1)},
                   {"plateau", s.blocking.plateau},
                   {"phi_mean_stderr_by_level", numbers(s.blocking.stderr_by_level)},
                   {"n_eff", number(s.n_eff_blocking)},
                   {"n_eff_var", number(s.n_eff_var_blocking)},
                   {"var_level", s.blocking_var.level},
                   {"var_plateau", s.blocking_var.plateau}};
  const PrecisionCurve c = precision_curve(phi);
  j["precision"] = {{"taps", c.taps},
                    {"phi_mean_half_width", numbers(c.mean_half_width)},
                    {"phi_std_half_width", numbers(c.std_half_width)},
                    {"phi_mean_half_width_textbook", numbers(c.mean_half_width_textbook)},
                    {"phi_std_half_width_textbook", numbers(c.std_half_width_textbook)}};
  j["taps_needed"] = {
      {"phi_mean_half_width", number(options.target_mean_half_width)},
      {"phi_mean", taps_needed_for_mean(s.std, s.tau_int_mean, options.target_mean_half_width)},
      {"phi_std_relative_half_width", number(options.target_std_relative)},
      {"phi_std", taps_needed_for_std(s.tau_int_var, options.target_std_relative)}};
  const NormalityTest t = chi_square_normality(phi);
  j["normality"] = {{"test", "chi2"},
                    {"statistic", number(t.statistic)},
                    {"dof", t.dof},
                    {"bins", t.bins},
                    {"p_value", number(t.p_value)},
                    {"rejected_at_5pct", t.rejected_at_5pct}};
  return j;
}

json overlap_json(const OverlapEstimate& e) {
  return {{"method", e.method},
          {"slope", number(e.slope)},
          {"slope_stderr", number(e.slope_stderr)},
          {"intercept", number(e.intercept)},
          {"intercept_stderr", number(e.intercept_stderr)},
          {"r2", number(e.r2)},
          {"v_range", pair(e.v_range.lo, e.v_range.hi)},
          {"points", e.points},
          {"curvature", number(e.curvature)},
          {"curvature_stderr", number(e.curvature_stderr)},
          {"slope_stderr_fisher", number(e.slope_stderr_fisher)},
          {"bootstrap_replicates", e.bootstrap_replicates}};
}

json density_json(std::span<const double> phi, Kernel kernel) {
  const KernelDensity kde(phi, kernel, silverman_bandwidth(phi));
  const double h = kde.bandwidth();
  const std::vector<double> grid = linspace(kde.min() - 3.0 * h, kde.max() + 3.0 * h, 200);
  return {{"phi", numbers(grid)}, {"pdf", numbers(kde.evaluate(grid))}, {"bandwidth", number(h)}};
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
json reference_consistency_json(const std::vector<SeriesState>& states, std::size_t primary,
                                const std::string& other, const AnalyzeOptions& options) {
  const Method method = pairwise_method(options.method);
  json j = {{"reference", other},
            {"primary_reference", options.reference},
            {"method", method_name(method)}};
  j["skipped"] = json::array();
  std::size_t r = 0;
  while (states[r].input->name != other) ++r;
  if (!states[r].ok) {
    j["error"] = "the reference '" + other + "' cannot be analysed: " +
                 states[r].out.value("error", std::string("unknown reason"));
    return j;
  }
  std::vector<std::string> names;
  std::vector<double> d, beta_rel_other, beta_rel_other_stderr;
  std::vector<std::vector<double>> d_replicates;
  for (std::size_t i = 0; i < states.size(); ++i) {
    const SeriesState& s = states[i];
    if (i == primary || !s.ok) continue;
    // The primary-side estimate: the output's own when it is the same estimator.
    std::optional<OverlapEstimate> own =
        method == options.method ? s.overlap : pairwise(s, states[primary], options, method);
    if (!own) {
      j["skipped"].push_back(
          {{"name", s.input->name},
           {"reason", "no overlap with the primary reference '" + options.reference + "'"}});
      continue;
    }
    std::vector<double> rep(own->slope_replicates.size());
    double di = 0.0, br = 0.0, br_se = 0.0;
    if (i == r) {
      di = -own->slope;
      for (std::size_t b = 0; b < rep.size(); ++b) rep[b] = -own->slope_replicates[b];
    } else {
      const auto vs = pairwise(s, states[r], options, method);
      if (!vs) {
        j["skipped"].push_back(
            {{"name", s.input->name}, {"reason", "no overlap with '" + other + "'"}});
        continue;
      }
      di = vs->slope - own->slope;
      br = -vs->slope;
      br_se = vs->slope_stderr;
      rep.resize(std::min(rep.size(), vs->slope_replicates.size()));
      for (std::size_t b = 0; b < rep.size(); ++b) {
        rep[b] = vs->slope_replicates[b] - own->slope_replicates[b];
      }
    }
    names.push_back(s.input->name);
    d.push_back(di);
    beta_rel_other.push_back(br);
    beta_rel_other_stderr.push_back(br_se);
    d_replicates.push_back(std::move(rep));
  }
  std::string error;
  const auto t = constant_offset_test(d, d_replicates, &error);
  if (!t) {
    j["error"] = "reference '" + other + "': " + error;
    return j;
  }
  j["offset"] = number(t->offset);
  j["offset_stderr"] = number(t->offset_stderr);
  j["rms_deviation_sigma"] = number(t->rms_deviation_sigma);
  j["max_deviation_sigma"] = number(t->max_deviation_sigma);
  j["max_deviation_series"] = names[t->max_deviation_index];
  j["chi2"] = number(t->chi2);
  j["dof"] = t->dof;
  j["p_value"] = number(t->p_value);
  j["consistent_at_5pct"] = t->p_value ? json(*t->p_value >= 0.05) : json(nullptr);
  j["replicates"] = t->replicates;
  j["series"] = json::array();
  for (std::size_t k = 0; k < names.size(); ++k) {
    j["series"].push_back({{"name", names[k]},
                           {"beta_rel", number(beta_rel_other[k])},
                           {"beta_rel_stderr", number(beta_rel_other_stderr[k])},
                           {"difference", number(d[k])},
                           {"deviation_sigma", number(t->deviation_sigma[k])}});
  }
  return j;
}

// Records why a series is left out, or throws it when every series must be analysed.
void refuse_series(SeriesState& s, const std::string& message, const AnalyzeOptions& options) {
  if (options.every_series) throw SeriesNotAnalysable(s.input->name, message);
  s.out["error"] = message;
}

void validate(const std::vector<SeriesInput>& inputs, const AnalyzeOptions& options) {
  std::set<std::string> names;
  for (const auto& in : inputs) {
    if (!names.insert(in.name).second) {
      throw std::invalid_argument("--series: the name '" + in.name + "' is given twice");
    }
  }
  if (!names.count(options.reference)) {
    throw std::invalid_argument("--reference: no series is named '" + options.reference + "'");
  }
  std::set<std::string> further;
  for (const auto& r : options.references) {
    if (!names.count(r)) {
      throw std::invalid_argument("--references: no series is named '" + r + "'");
    }
    if (r == options.reference) {
      throw std::invalid_argument("--references: '" + r +
                                  "' is the primary --reference; give the others");
    }
    if (!further.insert(r).second) {
      throw std::invalid_argument("--references: '" + r + "' is given twice");
    }
  }
  if (options.grain_area.has_value() == options.test_area.has_value()) {
    throw std::invalid_argument("give exactly one of --grain-area and --test-area");
  }
  const double area = options.grain_area ? *options.grain_area : *options.test_area;
  if (!(area > 0.0) || !std::isfinite(area)) {
    throw std::invalid_argument(std::string(options.grain_area ? "--grain-area" : "--test-area") +
                                " must be a positive number");
  }
  if (!(options.limits.phi_rcp > options.limits.phi_rlp) || !(options.limits.phi_rlp > 0.0)) {
    throw std::invalid_argument("--rlp and --rcp: need 0 < phi_rlp < phi_rcp");
  }
}

}  // namespace

AnalyzeResult analyze(const std::vector<SeriesInput>& inputs, const AnalyzeOptions& options) {
  validate(inputs, options);
  AnalyzeResult result;
  json& out = result.json;
  out["reference"] = options.reference;
  out["method"] = method_name(options.method);
  out["kernel"] = kernel_name(options.kernel);
  out["discarded"] = options.discard;
  out["bootstrap"] = {{"replicates", options.bootstrap},
                      {"seed", options.seed},
                      {"block_length_rule", "max(ceil(n^(1/3)), ceil(2 tau_int))"},
                      {"shared", true}};
  out["phi_rlp"] = options.limits.phi_rlp;
  out["phi_rcp"] = options.limits.phi_rcp;
  out["warnings"] = json::array();

  std::vector<SeriesState> states(inputs.size());
  std::size_t ref_index = 0;
  for (std::size_t i = 0; i < inputs.size(); ++i) {
    SeriesState& s = states[i];
    s.input = &inputs[i];
    s.out = {{"name", inputs[i].name}, {"path", inputs[i].source}, {"discarded", options.discard}};
    s.out["warnings"] = json::array();
    if (inputs[i].protocol) s.out["protocol"] = *inputs[i].protocol;
    if (inputs[i].name == options.reference) ref_index = i;
    if (inputs[i].error) {
      refuse_series(s, *inputs[i].error, options);
      continue;
    }
    const std::size_t total = inputs[i].phi.size();
    if (total < options.discard + kMinTaps) {
      std::ostringstream msg;
      msg << "series '" << inputs[i].name << "' (" << inputs[i].source << "): " << total
          << " taps, " << (total > options.discard ? total - options.discard : 0)
          << " after discarding " << options.discard << "; at least " << kMinTaps << " are needed";
      s.out["n"] = total > options.discard ? total - options.discard : 0;
      refuse_series(s, msg.str(), options);
      continue;
    }
    s.phi.assign(inputs[i].phi.begin() + static_cast<std::ptrdiff_t>(options.discard),
                 inputs[i].phi.end());
    s.stats = series_statistics(s.phi);
    s.out.update(statistics_json(s.stats, s.phi, options));
    if (!(s.stats.std > 0.0)) {
      refuse_series(s,
                    "series '" + inputs[i].name + "' (" + inputs[i].source +
                        "): phi is constant; no density can be estimated",
                    options);
      continue;
    }
    if (inputs[i].not_at_rest > 0) {
      s.out["warnings"].push_back(std::to_string(inputs[i].not_at_rest) +
                                  " taps were not at rest (at_rest = 0) when phi was measured");
    }
    s.ok = true;
    if (options.curves) s.out["density"] = density_json(s.phi, options.kernel);
  }

  SeriesState& ref = states[ref_index];
  if (!ref.ok) {
    out["error"] = "the reference series '" + options.reference +
                   "' cannot be analysed, so no beta_rel, ln_z_rel or quadron fit: " +
                   ref.out.value("error", std::string("unknown reason"));
    out["grain_area"] = number(options.grain_area.value_or(std::nan("")));
    for (auto& s : states) out["series"].push_back(s.out);
    out["ideal_quadron"] = nullptr;
    return result;
  }
  result.usable = true;
  const double grain_area =
      options.grain_area ? *options.grain_area : *options.test_area * ref.stats.mean;
  out["grain_area"] = grain_area;
  out["grain_area_source"] = options.grain_area ? "grain_area" : "test_area";
  if (options.test_area) out["test_area"] = *options.test_area;
  for (auto& s : states) {
    if (!s.ok) continue;
    s.v.resize(s.phi.size());
    std::transform(s.phi.begin(), s.phi.end(), s.v.begin(),
                   [grain_area](double p) { return grain_area / p; });
    // One set of replicates per series, seeded by its name: the same whatever the order
    // of --series, and shared by all its pairs and the joint fit.
    s.replicates = draw_replicates(s.v, bootstrap_block_length(s.v.size(), s.stats.tau_int_mean),
                                   options.bootstrap, seed_for(options.seed, s.input->name));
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
    if (!s.ok) {
      s.out["overlap"] = nullptr;
      s.out["beta_rel"] = nullptr;
      s.out["ln_z_rel"] = nullptr;
      continue;
    }
    if (i == ref_index) {
      s.out["overlap"] = nullptr;
      s.out["beta_rel"] = 0.0;
      s.out["beta_rel_stderr"] = 0.0;
      s.out["ln_z_rel"] = 0.0;
      s.out["ln_z_rel_stderr"] = 0.0;
    } else {
      s.overlap = options.method == Method::kLogistic ? joint[i]
                                                      : pairwise(s, ref, options, options.method);
      if (!s.overlap) {
        s.out["overlap"] = nullptr;
        s.out["beta_rel"] = nullptr;
        s.out["ln_z_rel"] = nullptr;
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
      s.out["overlap"] = overlap_json(*s.overlap);
      s.out["beta_rel"] = number(-s.overlap->slope);
      s.out["beta_rel_stderr"] = number(s.overlap->slope_stderr);
      s.out["ln_z_rel"] = number(-s.overlap->intercept);
      s.out["ln_z_rel_stderr"] = number(s.overlap->intercept_stderr);
      for (const auto& w : s.overlap->warnings) s.out["warnings"].push_back(w);
      if (!std::isfinite(s.overlap->slope_stderr)) continue;  // no error, no weight
    }
    if (options.curves && i != ref_index) {
      const auto p = kde_overlap_point(s.v, ref.v, options.kernel, options.points);
      if (p) s.out["q_curve"] = {{"v", numbers(p->curve.v)}, {"q", numbers(p->curve.q)}};
    }
    // Standard error of φ̄ corrected for autocorrelation: s sqrt(2 τ_int / n).
    const double sem =
        s.stats.std * std::sqrt(2.0 * s.stats.tau_int_mean / static_cast<double>(s.stats.n));
    QuadronPoint q;
    q.beta_rel = i == ref_index ? 0.0 : -s.overlap->slope;
    q.beta_rel_stderr = i == ref_index ? 0.0 : s.overlap->slope_stderr;
    q.inverse_phi = 1.0 / s.stats.mean;
    q.inverse_phi_stderr = sem / (s.stats.mean * s.stats.mean);
    // The same replicates as β_rel's: 1/φ̄ of replicate b, φ = V_g/V.
    for (std::size_t b = 0; b < s.replicates.size(); ++b) {
      double sum = 0.0;
      for (const double v : s.replicates[b]) sum += grain_area / v;
      q.inverse_phi_replicates.push_back(static_cast<double>(s.replicates[b].size()) / sum);
      q.beta_rel_replicates.push_back(i == ref_index ? 0.0 : -s.overlap->slope_replicates[b]);
    }
    points.push_back(q);
    point_series.push_back(i);
  }

  std::string quadron_error;
  const auto fit = fit_ideal_quadron(points, options.limits, &quadron_error);
  if (fit) {
    out["ideal_quadron"] = {
        {"nz_over_vg", number(fit->nz_over_vg)},
        {"nz_over_vg_stderr", number(fit->nz_over_vg_stderr)},
        {"beta0", number(fit->beta0)},
        {"beta0_stderr", number(fit->beta0_stderr)},
        {"covariance_nz_beta0", number(fit->covariance_nz_beta0)},
        {"phi_rlp", options.limits.phi_rlp},
        {"phi_rcp", options.limits.phi_rcp},
        {"residual_rms", number(fit->residual_rms)},
        {"chi2", number(fit->chi2)},
        {"dof", fit->dof},
        {"points", fit->points},
        {"errors", fit->correlated ? "bootstrap_covariance" : "effective_variances"}};
    if (options.curves) {
      // The model along β for plots (edwards plot): over the series' β, widened by a quarter
      // of their span each side, kept at β > 0 where the model is defined.
      double lo = std::numeric_limits<double>::infinity(), hi = -lo;
      for (const std::size_t i : point_series) {
        const double b = (i == ref_index ? 0.0 : -states[i].overlap->slope) + fit->beta0;
        lo = std::min(lo, b);
        hi = std::max(hi, b);
      }
      const double margin = 0.25 * std::max(hi - lo, 0.05 * std::abs(hi));
      lo = std::max(lo - margin, 1e-3 * std::abs(hi));
      hi += margin;
      json beta = json::array(), phi = json::array(), std_phi = json::array(), ln_z = json::array();
      for (const double b : linspace(lo, hi, 100)) {
        beta.push_back(number(b));
        phi.push_back(number(1.0 / quadron_inverse_phi(b, fit->nz_over_vg, options.limits)));
        std_phi.push_back(number(quadron_phi_std(b, fit->nz_over_vg, grain_area, options.limits)));
        ln_z.push_back(number(quadron_ln_z_rel(b - fit->beta0, fit->beta0, fit->nz_over_vg,
                                               grain_area, options.limits)));
      }
      out["ideal_quadron"]["curve"] = {
          {"beta", beta}, {"phi_mean", phi}, {"phi_std", std_phi}, {"ln_z_rel", ln_z}};
    }
    for (const std::size_t i : point_series) {
      SeriesState& s = states[i];
      const double beta_rel = i == ref_index ? 0.0 : -s.overlap->slope;
      const double beta = beta_rel + fit->beta0;
      s.out["beta"] = number(beta);
      s.out["phi_mean_predicted"] =
          number(1.0 / quadron_inverse_phi(beta, fit->nz_over_vg, options.limits));
      s.out["phi_std_predicted"] =
          number(quadron_phi_std(beta, fit->nz_over_vg, grain_area, options.limits));
      s.out["ln_z_rel_predicted"] = number(
          quadron_ln_z_rel(beta_rel, fit->beta0, fit->nz_over_vg, grain_area, options.limits));
    }
  } else {
    out["ideal_quadron"] = nullptr;
    out["ideal_quadron_error"] = quadron_error;
  }

  // Protocol independence: one quadron fit per protocol label.
  std::map<std::string, std::vector<QuadronPoint>> by_protocol;
  for (std::size_t k = 0; k < point_series.size(); ++k) {
    const auto& label = states[point_series[k]].input->protocol;
    if (label) by_protocol[*label].push_back(points[k]);
  }
  if (!by_protocol.empty()) {
    out["protocol_independence"] = protocol_independence_json(by_protocol, options.limits);
  }

  if (!options.references.empty()) {
    out["reference_consistency"] = json::array();
    for (const auto& name : options.references) {
      out["reference_consistency"].push_back(
          reference_consistency_json(states, ref_index, name, options));
    }
  }

  out["series"] = json::array();
  for (auto& s : states) {
    if (s.out["warnings"].empty()) s.out.erase("warnings");
    out["series"].push_back(s.out);
  }
  return result;
}

}  // namespace edwards::analysis
