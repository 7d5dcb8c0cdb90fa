#include "engine/analysis/block_bootstrap.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace edwards::analysis {

std::size_t bootstrap_block_length(std::size_t n, double tau_int) {
  const double by_n = std::ceil(std::cbrt(static_cast<double>(n)));
  const double by_tau = std::ceil(2.0 * tau_int);
  const auto l = static_cast<std::size_t>(std::max({by_n, by_tau, 1.0}));
  return std::min(l, n);
}

double block_bootstrap_variance_bias(std::size_t block_length, double tau_int) {
  if (!(tau_int > 0.5) || block_length == 0) return 0.0;
  return -(4.0 * tau_int * tau_int - 1.0) / (4.0 * tau_int * static_cast<double>(block_length));
}

std::vector<double> block_resample(std::span<const double> x, std::size_t block_length,
                                   BootstrapRng& rng) {
  const std::size_t n = x.size();
  const std::uint64_t starts = n - block_length + 1;
  std::vector<double> out;
  out.reserve(n + block_length);
  while (out.size() < n) {
    const auto s = static_cast<std::size_t>(rng() % starts);
    out.insert(out.end(), x.begin() + static_cast<std::ptrdiff_t>(s),
               x.begin() + static_cast<std::ptrdiff_t>(s + block_length));
  }
  out.resize(n);
  return out;
}

Replicates draw_replicates(std::span<const double> x, std::size_t block_length, std::size_t count,
                           std::uint64_t seed) {
  BootstrapRng rng(seed);
  Replicates out;
  out.reserve(count);
  for (std::size_t b = 0; b < count; ++b) out.push_back(block_resample(x, block_length, rng));
  return out;
}

std::uint64_t seed_for(std::uint64_t base_seed, std::string_view name) {
  std::uint64_t h = 14695981039346656037ULL ^ base_seed;
  for (const char c : name) {
    h ^= static_cast<unsigned char>(c);
    h *= 1099511628211ULL;
  }
  return h;
}

double replicate_std(std::span<const double> replicates) {
  double sum = 0.0;
  double sum2 = 0.0;
  std::size_t k = 0;
  for (const double r : replicates) {
    if (!std::isfinite(r)) continue;
    sum += r;
    ++k;
  }
  if (k < 2) return std::numeric_limits<double>::quiet_NaN();
  const double m = sum / static_cast<double>(k);
  for (const double r : replicates) {
    if (std::isfinite(r)) sum2 += (r - m) * (r - m);
  }
  return std::sqrt(sum2 / static_cast<double>(k - 1));
}

}  // namespace edwards::analysis
