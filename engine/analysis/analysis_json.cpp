#include "engine/analysis/analysis_json.h"

#include <cmath>
#include <optional>
#include <span>

#include "engine/analysis/kde.h"

namespace edwards::analysis {

using nlohmann::json;

namespace {

// A number, or null when it does not exist (never NaN or infinity in the output).
json number(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }
json number(const std::optional<double>& v) { return v ? number(*v) : json(nullptr); }
json pair(double a, double b) { return json::array({number(a), number(b)}); }
json pair(const Interval& i) { return pair(i.lo, i.hi); }
json numbers(std::span<const double> v) {
  json out = json::array();
  for (const double x : v) out.push_back(number(x));
  return out;
}

void add_statistics(const PhiStatistics& p, const AnalyzeOptions& options, json& j) {
  const SeriesStatistics& s = p.summary;
  j["phi_mean"] = number(s.mean);
  j["phi_mean_ci95"] = pair(s.mean_ci95);
  j["phi_std"] = number(s.std);
  j["phi_std_ci95"] = pair(s.std_ci95);
  j["phi_mean_ci95_autocorr"] = pair(s.mean_ci95_autocorr);
  j["phi_std_ci95_autocorr"] = pair(s.std_ci95_autocorr);
  j["tau_int"] = number(s.tau_int_mean);
  j["tau_int_var"] = number(s.tau_int_var);
  j["n_eff"] = number(s.n_eff_mean);
  j["n_eff_var"] = number(s.n_eff_var);
  j["phi_mean_ci95_blocking"] = pair(s.mean_ci95_blocking);
  j["phi_std_ci95_blocking"] = pair(s.std_ci95_blocking);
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
  const PrecisionCurve& c = p.precision;
  j["precision"] = {{"taps", c.taps},
                    {"phi_mean_half_width", numbers(c.mean_half_width)},
                    {"phi_std_half_width", numbers(c.std_half_width)},
                    {"phi_mean_half_width_textbook", numbers(c.mean_half_width_textbook)},
                    {"phi_std_half_width_textbook", numbers(c.std_half_width_textbook)}};
  j["taps_needed"] = {{"phi_mean_half_width", number(options.target_mean_half_width)},
                      {"phi_mean", p.taps_needed.phi_mean},
                      {"phi_std_relative_half_width", number(options.target_std_relative)},
                      {"phi_std", p.taps_needed.phi_std}};
  const NormalityTest& t = p.normality;
  j["normality"] = {{"test", "chi2"},
                    {"statistic", number(t.statistic)},
                    {"dof", t.dof},
                    {"bins", t.bins},
                    {"p_value", number(t.p_value)},
                    {"rejected_at_5pct", t.rejected_at_5pct}};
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

// `compared`: the reference was analysed, so every series says how it compares to it.
json series_json(const SeriesResult& s, const AnalyzeOptions& options, bool compared) {
  json j = {{"name", s.name}, {"path", s.path}, {"discarded", s.discarded}};
  if (s.protocol) j["protocol"] = *s.protocol;
  if (s.n) j["n"] = *s.n;
  if (s.statistics) add_statistics(*s.statistics, options, j);
  if (s.density) {
    j["density"] = {{"phi", numbers(s.density->phi)},
                    {"pdf", numbers(s.density->pdf)},
                    {"bandwidth", number(s.density->bandwidth)}};
  }
  if (compared) {
    j["overlap"] = s.overlap ? overlap_json(*s.overlap) : json(nullptr);
    j["beta_rel"] = nullptr;
    j["ln_z_rel"] = nullptr;
    if (const auto& c = s.compactivity) {
      j["beta_rel"] = number(c->beta_rel);
      j["beta_rel_stderr"] = number(c->beta_rel_stderr);
      j["ln_z_rel"] = number(c->ln_z_rel);
      j["ln_z_rel_stderr"] = number(c->ln_z_rel_stderr);
    }
  }
  if (s.q_curve) j["q_curve"] = {{"v", numbers(s.q_curve->v)}, {"q", numbers(s.q_curve->q)}};
  if (const auto& p = s.predicted) {
    j["beta"] = number(p->beta);
    j["phi_mean_predicted"] = number(p->phi_mean);
    j["phi_std_predicted"] = number(p->phi_std);
    j["ln_z_rel_predicted"] = number(p->ln_z_rel);
  }
  // The document has always listed empty warnings when the reference could not be analysed,
  // and left them out otherwise.
  if (!compared || !s.warnings.empty()) j["warnings"] = s.warnings;
  if (s.error) j["error"] = *s.error;
  return j;
}

json reference_check_json(const ReferenceCheck& c) {
  json j = {{"reference", c.reference},
            {"primary_reference", c.primary_reference},
            {"method", method_name(c.method)},
            {"skipped", json::array()}};
  for (const SkippedSeries& s : c.skipped) {
    j["skipped"].push_back({{"name", s.name}, {"reason", s.reason}});
  }
  if (c.error) j["error"] = *c.error;
  if (!c.test) return j;
  const ConstantOffsetTest& t = *c.test;
  j["offset"] = number(t.offset);
  j["offset_stderr"] = number(t.offset_stderr);
  j["rms_deviation_sigma"] = number(t.rms_deviation_sigma);
  j["max_deviation_sigma"] = number(t.max_deviation_sigma);
  j["max_deviation_series"] = c.series[t.max_deviation_index].name;
  j["chi2"] = number(t.chi2);
  j["dof"] = t.dof;
  j["p_value"] = number(t.p_value);
  j["consistent_at_5pct"] = t.p_value ? json(*t.p_value >= 0.05) : json(nullptr);
  j["replicates"] = t.replicates;
  j["series"] = json::array();
  for (std::size_t k = 0; k < c.series.size(); ++k) {
    const ReferenceCheckSeries& s = c.series[k];
    j["series"].push_back({{"name", s.name},
                           {"beta_rel", number(s.beta_rel)},
                           {"beta_rel_stderr", number(s.beta_rel_stderr)},
                           {"difference", number(s.difference)},
                           {"deviation_sigma", number(t.deviation_sigma[k])}});
  }
  return j;
}

json protocol_independence_json(const ProtocolIndependence& p) {
  json out = {{"protocols", json::array()}, {"comparisons", json::array()}};
  for (const ProtocolFit& f : p.protocols) {
    json j = {{"protocol", f.protocol}, {"series", f.series}};
    if (f.fit) {
      j["nz_over_vg"] = number(f.fit->nz_over_vg);
      j["nz_over_vg_stderr"] = number(f.fit->nz_over_vg_stderr);
      j["beta0"] = number(f.fit->beta0);
      j["beta0_stderr"] = number(f.fit->beta0_stderr);
      j["phi_range"] = pair(f.phi_lo, f.phi_hi);
    }
    if (f.error) j["error"] = *f.error;
    out["protocols"].push_back(j);
  }
  if (p.joint_error) out["joint_error"] = *p.joint_error;
  for (const ProtocolComparison& c : p.comparisons) {
    out["comparisons"].push_back(
        {{"a", c.a},
         {"b", c.b},
         {"joint", c.joint},
         {"nz_over_vg_difference", number(c.nz_over_vg_difference)},
         {"beta0_difference", number(c.beta0_difference)},
         {"z_nz_over_vg", number(c.z_nz_over_vg)},
         {"z_beta0", number(c.z_beta0)},
         {"mahalanobis", number(c.mahalanobis)},
         {"p_value", number(c.p_value)},
         {"curve_max_z", c.curves_overlap ? number(c.curve_max_z) : json(nullptr)},
         {"curve_max_z_phi", c.curves_overlap ? number(c.curve_max_z_phi) : json(nullptr)}});
  }
  return out;
}

json quadron_json(const QuadronFit& fit, const std::optional<QuadronCurve>& curve,
                  const PackingLimits& limits) {
  json j = {{"nz_over_vg", number(fit.nz_over_vg)},
            {"nz_over_vg_stderr", number(fit.nz_over_vg_stderr)},
            {"beta0", number(fit.beta0)},
            {"beta0_stderr", number(fit.beta0_stderr)},
            {"covariance_nz_beta0", number(fit.covariance_nz_beta0)},
            {"phi_rlp", number(limits.phi_rlp)},
            {"phi_rcp", number(limits.phi_rcp)},
            {"residual_rms", number(fit.residual_rms)},
            {"chi2", number(fit.chi2)},
            {"dof", fit.dof},
            {"points", fit.points},
            {"errors", fit.correlated ? "bootstrap_covariance" : "effective_variances"}};
  if (curve) {
    j["curve"] = {{"beta", numbers(curve->beta)},
                  {"phi_mean", numbers(curve->phi_mean)},
                  {"phi_std", numbers(curve->phi_std)},
                  {"ln_z_rel", numbers(curve->ln_z_rel)}};
  }
  return j;
}

}  // namespace

json to_json(const AnalysisResult& r) {
  const AnalyzeOptions& o = r.options;
  const bool compared = !r.error;
  json out;
  out["reference"] = o.reference;
  out["method"] = method_name(o.method);
  out["kernel"] = kernel_name(o.kernel);
  out["discarded"] = o.discard_transient ? 0 : o.discard;  // with mser-5: each series' own
  out["discard_rule"] = o.discard_transient ? "mser-5" : "fixed";
  out["bootstrap"] = {{"replicates", o.bootstrap},
                      {"seed", o.seed},
                      {"block_length_rule", "max(ceil(n^(1/3)), ceil(2 tau_int))"},
                      {"shared", true}};
  out["phi_rlp"] = number(o.limits.phi_rlp);
  out["phi_rcp"] = number(o.limits.phi_rcp);
  out["warnings"] = json::array();  // the document's place for analysis-wide warnings: none yet
  if (r.error) out["error"] = *r.error;
  out["grain_area"] = number(r.grain_area);
  if (compared) {
    out["grain_area_source"] = o.grain_area ? "grain_area" : "test_area";
    if (o.test_area) out["test_area"] = number(*o.test_area);
  }
  out["ideal_quadron"] =
      r.ideal_quadron ? quadron_json(*r.ideal_quadron, r.ideal_quadron_curve, o.limits) : json();
  if (r.ideal_quadron_error) out["ideal_quadron_error"] = *r.ideal_quadron_error;
  if (r.protocol_independence) {
    out["protocol_independence"] = protocol_independence_json(*r.protocol_independence);
  }
  if (!r.reference_consistency.empty()) {
    out["reference_consistency"] = json::array();
    for (const ReferenceCheck& c : r.reference_consistency) {
      out["reference_consistency"].push_back(reference_check_json(c));
    }
  }
  out["series"] = json::array();
  for (const SeriesResult& s : r.series) out["series"].push_back(series_json(s, o, compared));
  return out;
}

}  // namespace edwards::analysis
