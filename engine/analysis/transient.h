// The transient before a tap series' steady state, found by a stated, automatic rule: MSER-5
// (White 1997; Franklin & White 2008). The series is cut into batches of 5 taps; for each
// candidate number d of leading batches dropped, MSER(d) = Σ_{j>d} (Z_j − Z̄_d)² / (m − d)² over
// the m batch means Z_j, the squared standard error of the mean that remains, up to a constant.
// The rule drops the d that minimises it, looking at most at the first half of the series: a
// transient pulls the early means away and drops out, a steady series keeps nearly everything.
#pragma once

#include <cstddef>
#include <span>

namespace edwards::analysis {

inline constexpr std::size_t kMserBatch = 5;

struct TransientEstimate {
  std::size_t discard = 0;  ///< taps to drop from the start: kMserBatch × d
  std::size_t batches = 0;  ///< m, the whole batches of the series (a trailing part is ignored)
  /// False when the minimum lies at the end of the searched half, the sign that the series does
  /// not reach a steady state within it (or is too short): the discard is then only a bound.
  bool settled = true;
};

/// MSER-5 on φ (any tap series). Fewer than 4 batches: nothing discarded, `settled` false.
TransientEstimate mser_transient(std::span<const double> series, std::size_t batch = kMserBatch);

}  // namespace edwards::analysis
