// Kernel density estimation (paper, appendix B):
//   P(x) = 1/(n h) Σ_i K((x - x_i)/h).
#pragma once

#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace edwards::analysis {

enum class Kernel { kGaussian, kEpanechnikov, kBox };

/// "gaussian", "epanechnikov" or "box"; nullopt for anything else.
std::optional<Kernel> parse_kernel(std::string_view name);
std::string kernel_name(Kernel kernel);

/// The kernel K(u), each integrating to 1:
///   gaussian      exp(-u²/2)/sqrt(2π)  (the paper prints 1/(2π); that does not integrate
///                 to 1, docs/physics.md, decision 4)
///   epanechnikov  3/4 (1 - u²) on [-1, 1]
///   box           1 on [-1/2, 1/2]
double kernel_value(Kernel kernel, double u);

/// Half-width of the kernel's support in units of h (the Gaussian is cut at 8 h, where
/// it is 1.3e-14 of its peak).
double kernel_support(Kernel kernel);

/// Standard deviation of the kernel in units of h: 1, 1/sqrt(5) ≈ 0.447, 1/sqrt(12) ≈ 0.289.
double kernel_std(Kernel kernel);

/// Silverman's rule of thumb as the paper writes it: h = 1.06 σ n^(-1/5) (docs/physics.md,
/// decision 9). Every kernel uses this same h, so the Epanechnikov and box estimates
/// smooth less than the Gaussian one (kernel_std).
double silverman_bandwidth(std::span<const double> x);

/// A density estimate: the sample sorted, the kernel and the bandwidth.
class KernelDensity {
 public:
  KernelDensity(std::span<const double> sample, Kernel kernel, double bandwidth);

  /// P(x), summing only the sample points inside the kernel's support.
  double operator()(double x) const;
  std::vector<double> evaluate(std::span<const double> xs) const;

  double bandwidth() const { return h_; }
  Kernel kernel() const { return kernel_; }
  double min() const { return sorted_.front(); }
  double max() const { return sorted_.back(); }

 private:
  std::vector<double> sorted_;
  Kernel kernel_;
  double h_;
};

/// n equally spaced points from lo to hi inclusive (n >= 2).
std::vector<double> linspace(double lo, double hi, std::size_t n);

}  // namespace edwards::analysis
