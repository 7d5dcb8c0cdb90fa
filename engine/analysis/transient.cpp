#include "engine/analysis/transient.h"

#include <limits>
#include <stdexcept>
#include <vector>

namespace edwards::analysis {

TransientEstimate mser_transient(std::span<const double> series, std::size_t batch) {
  if (batch == 0) throw std::invalid_argument("batch: must be at least 1");
  TransientEstimate out;
  const std::size_t m = series.size() / batch;
  out.batches = m;
  if (m < 4) {
    out.settled = false;
    return out;
  }
  // Batch means, taken about the series' mean so that the sums below lose no digits to φ ≈ 0.8.
  std::vector<double> z(m);
  double origin = 0.0;
  for (std::size_t k = 0; k < m * batch; ++k) origin += series[k];
  origin /= static_cast<double>(m * batch);
  for (std::size_t j = 0; j < m; ++j) {
    double s = 0.0;
    for (std::size_t k = 0; k < batch; ++k) s += series[j * batch + k] - origin;
    z[j] = s / static_cast<double>(batch);
  }
  // Suffix sums of Z and Z²: MSER(d) = (S2 − S1²/(m − d)) / (m − d)².
  std::vector<double> s1(m + 1, 0.0);
  std::vector<double> s2(m + 1, 0.0);
  for (std::size_t j = m; j-- > 0;) {
    s1[j] = s1[j + 1] + z[j];
    s2[j] = s2[j + 1] + z[j] * z[j];
  }
  const std::size_t last = m / 2;  // at most half the series is dropped
  double best = std::numeric_limits<double>::infinity();
  std::size_t best_d = 0;
  for (std::size_t d = 0; d <= last; ++d) {
    const auto k = static_cast<double>(m - d);
    const double mser = (s2[d] - s1[d] * s1[d] / k) / (k * k);
    if (mser < best) {  // ties: the earliest, dropping least
      best = mser;
      best_d = d;
    }
  }
  out.discard = best_d * batch;
  out.settled = best_d < last;
  return out;
}

}  // namespace edwards::analysis
