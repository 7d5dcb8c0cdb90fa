#include "engine/analysis/quadron_ensemble.h"

#include <cmath>
#include <stdexcept>

#include "engine/analysis/langevin.h"

namespace edwards::analysis {

QuadronEnsemble QuadronEnsemble::from_packing_limits(std::size_t cells, double grain_area,
                                                     double phi_rlp, double phi_rcp) {
  if (!(phi_rcp > phi_rlp)) throw std::invalid_argument("need phi_rcp > phi_rlp");
  QuadronEnsemble e;
  e.cells = cells;
  e.grain_area = grain_area;
  const double n = static_cast<double>(cells);
  e.v0 = grain_area / (n * phi_rlp);
  e.delta = e.v0 - grain_area / (n * phi_rcp);
  return e;
}

double QuadronEnsemble::log_partition(double beta) const {
  return static_cast<double>(cells) * (log_sinhc(beta * delta) - beta * v0);
}

double QuadronEnsemble::mean_volume(double beta) const {
  return static_cast<double>(cells) * (v0 - delta * langevin(beta * delta));
}

double QuadronEnsemble::volume_variance(double beta) const {
  return static_cast<double>(cells) * delta * delta * langevin_derivative(beta * delta);
}

double QuadronEnsemble::cell_volume(double beta, double u) const {
  const double a = v0 - delta;
  const double width = 2.0 * delta;
  const double k = beta * width;
  if (std::abs(k) < 1e-12) return a + u * width;
  // CDF F(v) = (1 - e^{-β(v-a)}) / (1 - e^{-β·2Δ}); solve F(v) = u.
  return a - std::log1p(u * std::expm1(-k)) / beta;
}

std::vector<double> QuadronEnsemble::sample_phi(double beta, std::size_t taps,
                                                std::uint64_t seed) const {
  std::mt19937_64 rng(seed);
  std::vector<double> phi(taps);
  for (std::size_t t = 0; t < taps; ++t) {
    double w = 0.0;
    for (std::size_t c = 0; c < cells; ++c) {
      const double u = static_cast<double>(rng() >> 11) * 0x1.0p-53;  // [0, 1), portable
      w += cell_volume(beta, u);
    }
    phi[t] = grain_area / w;
  }
  return phi;
}

}  // namespace edwards::analysis
