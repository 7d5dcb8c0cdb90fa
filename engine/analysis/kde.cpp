#include "engine/analysis/kde.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

#include "engine/analysis/stats.h"

namespace edwards::analysis {

std::optional<Kernel> parse_kernel(std::string_view name) {
  if (name == "gaussian") return Kernel::kGaussian;
  if (name == "epanechnikov") return Kernel::kEpanechnikov;
  if (name == "box") return Kernel::kBox;
  return std::nullopt;
}

std::string kernel_name(Kernel kernel) {
  switch (kernel) {
    case Kernel::kGaussian:
      return "gaussian";
    case Kernel::kEpanechnikov:
      return "epanechnikov";
    case Kernel::kBox:
      return "box";
  }
  return "gaussian";
}

double kernel_value(Kernel kernel, double u) {
  switch (kernel) {
    case Kernel::kGaussian:
      return std::exp(-0.5 * u * u) * std::numbers::inv_sqrtpi / std::numbers::sqrt2;
    case Kernel::kEpanechnikov:
      return std::abs(u) <= 1.0 ? 0.75 * (1.0 - u * u) : 0.0;
    case Kernel::kBox:
      return std::abs(u) <= 0.5 ? 1.0 : 0.0;
  }
  return 0.0;
}

double kernel_support(Kernel kernel) {
  switch (kernel) {
    case Kernel::kGaussian:
      return 8.0;
    case Kernel::kEpanechnikov:
      return 1.0;
    case Kernel::kBox:
      return 0.5;
  }
  return 8.0;
}

double kernel_std(Kernel kernel) {
  switch (kernel) {
    case Kernel::kGaussian:
      return 1.0;
    case Kernel::kEpanechnikov:
      return 1.0 / std::sqrt(5.0);
    case Kernel::kBox:
      return 1.0 / std::sqrt(12.0);
  }
  return 1.0;
}

double silverman_bandwidth(std::span<const double> x) {
  return 1.06 * standard_deviation(x) * std::pow(static_cast<double>(x.size()), -0.2);
}

KernelDensity::KernelDensity(std::span<const double> sample, Kernel kernel, double bandwidth)
    : sorted_(sample.begin(), sample.end()), kernel_(kernel), h_(bandwidth) {
  if (sorted_.empty()) throw std::invalid_argument("kernel density of an empty sample");
  if (!(h_ > 0.0) || !std::isfinite(h_)) {
    throw std::invalid_argument("kernel density needs a positive bandwidth");
  }
  std::sort(sorted_.begin(), sorted_.end());
}

double KernelDensity::operator()(double x) const {
  const double reach = kernel_support(kernel_) * h_;
  const auto first = std::lower_bound(sorted_.begin(), sorted_.end(), x - reach);
  const auto last = std::upper_bound(first, sorted_.end(), x + reach);
  double sum = 0.0;
  for (auto it = first; it != last; ++it) sum += kernel_value(kernel_, (x - *it) / h_);
  return sum / (static_cast<double>(sorted_.size()) * h_);
}

std::vector<double> KernelDensity::evaluate(std::span<const double> xs) const {
  std::vector<double> out(xs.size());
  std::transform(xs.begin(), xs.end(), out.begin(), [this](double x) { return (*this)(x); });
  return out;
}

std::vector<double> linspace(double lo, double hi, std::size_t n) {
  if (n < 2) throw std::invalid_argument("linspace needs two points");
  std::vector<double> out(n);
  const double step = (hi - lo) / static_cast<double>(n - 1);
  for (std::size_t i = 0; i < n; ++i) out[i] = lo + step * static_cast<double>(i);
  out.back() = hi;
  return out;
}

}  // namespace edwards::analysis
