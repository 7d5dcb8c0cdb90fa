#pragma once

#include <cstdint>
#include <span>
#include <vector>

namespace edwards {

// An axis-aligned box.
struct Aabb {
  double min_x = 0.0;
  double min_y = 0.0;
  double max_x = 0.0;
  double max_y = 0.0;
};

inline bool overlaps(const Aabb& a, const Aabb& b) {
  return a.min_x <= b.max_x && b.min_x <= a.max_x && a.min_y <= b.max_y && b.min_y <= a.max_y;
}

// A candidate pair (i, j), i < j; j >= body count names wall j - body count. Pairs compare by
// (i, j), the canonical order in which contact forces are summed.
struct BodyPair {
  std::uint32_t i = 0;
  std::uint32_t j = 0;
  std::uint64_t key() const { return (std::uint64_t{i} << 32) | j; }
};

// Bounding boxes with incremental sort-and-sweep (paper, "Simulation method"). Each body gets a
// fat box: its circumcircle's box grown by `margin`. The candidate list is rebuilt only when some
// body has moved farther than the margin from where it was at the last rebuild, so at rest (most
// of a tapping run) the broad phase costs one comparison per coordinate. On a rebuild the
// bodies, still ordered by their boxes' lower x from the last one, are re-sorted by insertion
// sort, which is linear for the small changes between rebuilds.
class BroadPhase {
 public:
  // `radius` is each body's circumradius; `walls` are fixed boxes.
  void reset(std::span<const double> radius, std::span<const Aabb> walls, double margin);

  // True if some body left its fat box since the last rebuild.
  bool needs_rebuild(std::span<const double> x, std::span<const double> y) const;

  // Rebuilds the candidate pairs (sorted by key) for the bodies at (x, y).
  void rebuild(std::span<const double> x, std::span<const double> y);

  const std::vector<BodyPair>& pairs() const { return pairs_; }
  std::uint64_t rebuild_count() const { return rebuilds_; }
  double margin() const { return margin_; }

 private:
  std::vector<double> radius_;
  std::vector<Aabb> walls_;
  double margin_ = 0.0;
  std::vector<double> reference_x_;
  std::vector<double> reference_y_;
  std::vector<Aabb> boxes_;
  std::vector<std::uint32_t> order_;  // bodies by box min_x
  std::vector<BodyPair> pairs_;
  std::uint64_t rebuilds_ = 0;
  bool built_ = false;
};

}  // namespace edwards
