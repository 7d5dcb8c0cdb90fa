// Moving-block bootstrap over taps: resamples a series in blocks of consecutive taps so
// that the resampled series keeps the short-range autocorrelation of the original.
#pragma once

#include <cstddef>
#include <cstdint>
#include <random>
#include <span>
#include <string_view>
#include <vector>

namespace edwards::analysis {

/// Block length rule: L = max(ceil(n^(1/3)), ceil(2 τ_int)), never more than n.
/// n^(1/3) is the classical rate for the variance; 2 τ_int keeps a block longer than
/// the correlation of consecutive taps.
std::size_t bootstrap_block_length(std::size_t n, double tau_int);

/// The relative bias of the moving-block bootstrap's variance of a mean with blocks of
/// `block_length` taps on a long AR(1) series of this τ_int: blocks weight the lag-k
/// autocovariance by (1 − k/L) (a Bartlett window), which loses −2 Σ k ρ^k / (L Σ ρ^|k|) =
/// −(4τ² − 1)/(4 τ L) of the variance. 0 for τ_int ≤ 0.5. bench/block_bootstrap_bias measures
/// it (docs/analysis.md); short series lose a further ~L/n.
double block_bootstrap_variance_bias(std::size_t block_length, double tau_int);

/// analyze warns when the bias above is worse than this (its errors then too small).
constexpr double kBlockBiasWarn = -0.10;

/// The generator used for every bootstrap. Block starts are drawn as rng() mod (n - L + 1)
/// rather than with std::uniform_int_distribution, whose algorithm the standard leaves to
/// the library: so a seed gives the same replicates with every compiler.
using BootstrapRng = std::mt19937_64;

/// One replicate of length n: ceil(n/L) blocks with uniformly drawn starts in [0, n-L],
/// concatenated and cut to n.
std::vector<double> block_resample(std::span<const double> x, std::size_t block_length,
                                   BootstrapRng& rng);

/// Bootstrap replicates of one series, each a block_resample of it.
using Replicates = std::vector<std::vector<double>>;

/// `count` replicates drawn from their own generator seeded with `seed`. Drawn once per
/// series and shared by every estimate that uses the series (all pairs, the joint fit), so
/// that estimates sharing a series get a bootstrap covariance, not just variances.
Replicates draw_replicates(std::span<const double> x, std::size_t block_length, std::size_t count,
                           std::uint64_t seed);

/// A 64-bit seed from a base seed and a name (FNV-1a), so that a series' replicates do
/// not depend on the order in which series are given.
std::uint64_t seed_for(std::uint64_t base_seed, std::string_view name);

/// Sample standard deviation of bootstrap replicates of one quantity (non-finite
/// replicates skipped); NaN when fewer than two replicates are finite.
double replicate_std(std::span<const double> replicates);

}  // namespace edwards::analysis
