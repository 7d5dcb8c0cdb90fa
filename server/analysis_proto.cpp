#include "server/analysis_proto.h"

#include <cmath>
#include <optional>

#include "engine/analysis/analysis_json.h"

namespace edwards::server {

namespace {

// The document's numbers that do not exist, or are not finite, are null: left unset here.
std::optional<double> finite(double v) {
  return std::isfinite(v) ? std::optional<double>(v) : std::nullopt;
}

}  // namespace

void to_proto(const analysis::AnalysisResult& r, v1::Analysis* out) {
  out->set_json(analysis::to_json(r).dump());
  out->set_reference(r.options.reference);
  if (r.grain_area && std::isfinite(*r.grain_area)) out->set_grain_area(*r.grain_area);
  for (const analysis::SeriesResult& s : r.series) {
    v1::SeriesAnalysis* series = out->add_series();
    series->set_name(s.name);
    if (s.n) series->set_n(static_cast<std::int32_t>(*s.n));
    if (s.statistics) {
      if (const auto v = finite(s.statistics->summary.mean)) series->set_phi_mean(*v);
      if (const auto v = finite(s.statistics->summary.std)) series->set_phi_std(*v);
    }
    if (s.compactivity) {
      if (const auto v = finite(s.compactivity->beta_rel)) series->set_beta_rel(*v);
      if (const auto v = finite(s.compactivity->beta_rel_stderr)) series->set_beta_rel_stderr(*v);
    }
    if (s.error) series->set_error(*s.error);
  }
  const auto& fit = r.ideal_quadron;
  if (fit && std::isfinite(fit->nz_over_vg) && std::isfinite(fit->beta0)) {
    v1::IdealQuadronFit* f = out->mutable_ideal_quadron();
    f->set_nz_over_vg(fit->nz_over_vg);
    f->set_nz_over_vg_stderr(finite(fit->nz_over_vg_stderr).value_or(0.0));
    f->set_beta0(fit->beta0);
    f->set_beta0_stderr(finite(fit->beta0_stderr).value_or(0.0));
  }
}

}  // namespace edwards::server
