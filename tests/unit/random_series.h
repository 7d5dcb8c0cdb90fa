// Synthetic tap series for the analysis tests: independent Gaussian taps, and AR(1) taps with
// a known correlation (τ_int = (1 + ρ) / (2 (1 − ρ))).
#pragma once

#include <cmath>
#include <cstddef>
#include <random>
#include <vector>

namespace edwards::test_support {

inline std::vector<double> gaussian_sample(std::size_t n, double mu, double sigma,
                                           std::mt19937_64& rng) {
  std::normal_distribution<double> dist(mu, sigma);
  std::vector<double> x(n);
  for (double& v : x) v = dist(rng);
  return x;
}

// x_t = ρ x_{t-1} + sqrt(1 - ρ²) e_t: unit variance; ρ = 0.3 is about the paper pile's lag-1
// correlation of φ between taps.
inline std::vector<double> ar1_sample(std::size_t n, double rho, std::mt19937_64& rng) {
  std::normal_distribution<double> e(0.0, 1.0);
  std::vector<double> x(n);
  double v = e(rng);
  for (std::size_t i = 0; i < n; ++i) {
    v = rho * v + std::sqrt(1.0 - rho * rho) * e(rng);
    x[i] = v;
  }
  return x;
}

}  // namespace edwards::test_support
