#include "engine/analysis/langevin.h"

#include <cmath>
#include <limits>
#include <stdexcept>

namespace edwards::analysis {

double langevin(double x) {
  const double ax = std::abs(x);
  if (ax < 1e-3) {
    const double x2 = x * x;  // x/3 - x³/45 + 2x⁵/945
    return x * (1.0 / 3.0 - x2 * (1.0 / 45.0 - x2 * 2.0 / 945.0));
  }
  if (ax > 20.0) return std::copysign(1.0, x) - 1.0 / x;  // coth x = ±1 to 1e-17
  return 1.0 / std::tanh(x) - 1.0 / x;
}

double langevin_derivative(double x) {
  const double ax = std::abs(x);
  if (ax < 1e-2) {
    const double x2 = x * x;  // 1/3 - x²/15 + 2x⁴/189
    return 1.0 / 3.0 - x2 * (1.0 / 15.0 - x2 * 2.0 / 189.0);
  }
  if (ax > 350.0) return 1.0 / (x * x);
  const double s = std::sinh(x);
  return 1.0 / (x * x) - 1.0 / (s * s);
}

double log_sinhc(double x) {
  const double ax = std::abs(x);
  if (ax < 1e-3) {
    const double x2 = x * x;  // x²/6 - x⁴/180
    return x2 * (1.0 / 6.0 - x2 / 180.0);
  }
  // ln(sinh x / x) = x + ln((1 - e^{-2x})/2) - ln x, stable for large x.
  return ax + std::log1p(-std::exp(-2.0 * ax)) - std::log(2.0) - std::log(ax);
}

double inverse_langevin(double y) {
  if (!(std::abs(y) < 1.0)) throw std::domain_error("inverse_langevin: |y| must be < 1");
  if (y == 0.0) return 0.0;
  const double target = std::abs(y);
  double lo = 0.0;
  double hi = 1.0 / (1.0 - target) + 3.0 * target;  // L(hi) > target: L(x) > 1 - 1/x for x>1
  double x = 3.0 * target;
  for (int i = 0; i < 200; ++i) {
    const double f = langevin(x) - target;
    if (f > 0.0) {
      hi = x;
    } else {
      lo = x;
    }
    double next = x - f / langevin_derivative(x);
    if (!(next > lo && next < hi)) next = 0.5 * (lo + hi);
    if (std::abs(next - x) <= 1e-15 * std::max(1.0, x)) {
      x = next;
      break;
    }
    x = next;
  }
  return std::copysign(x, y);
}

}  // namespace edwards::analysis
