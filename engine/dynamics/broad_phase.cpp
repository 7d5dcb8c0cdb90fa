#include "engine/dynamics/broad_phase.h"

#include <algorithm>
#include <cmath>
#include <numeric>

namespace edwards {

void BroadPhase::reset(std::span<const double> radius, std::span<const Aabb> walls, double margin) {
  radius_.assign(radius.begin(), radius.end());
  walls_.assign(walls.begin(), walls.end());
  margin_ = margin;
  order_.resize(radius.size());
  std::iota(order_.begin(), order_.end(), 0U);
  boxes_.assign(radius.size(), Aabb{});
  pairs_.clear();
  built_ = false;
}

bool BroadPhase::needs_rebuild(std::span<const double> x, std::span<const double> y) const {
  if (!built_) return true;
  const std::size_t n = x.size();
  bool moved = false;
  // Branch-free so the loop vectorises; the pile at rest walks it to the end anyway.
  for (std::size_t i = 0; i < n; ++i) {
    moved |= std::abs(x[i] - reference_x_[i]) > margin_;
    moved |= std::abs(y[i] - reference_y_[i]) > margin_;
  }
  return moved;
}

void BroadPhase::rebuild(std::span<const double> x, std::span<const double> y) {
  const std::size_t n = x.size();
  reference_x_.assign(x.begin(), x.end());
  reference_y_.assign(y.begin(), y.end());
  for (std::size_t i = 0; i < n; ++i) {
    const double r = radius_[i] + margin_;
    boxes_[i] = Aabb{x[i] - r, y[i] - r, x[i] + r, y[i] + r};
  }
  // Insertion sort by min_x: nearly sorted since the last rebuild. The first build gets the
  // bodies in placement order (row by row), for which insertion sort is quadratic: sort them.
  if (!built_) {
    std::sort(order_.begin(), order_.end(), [&](std::uint32_t p, std::uint32_t q) {
      return boxes_[p].min_x < boxes_[q].min_x || (boxes_[p].min_x == boxes_[q].min_x && p < q);
    });
  }
  for (std::size_t a = 1; a < n; ++a) {
    const std::uint32_t body = order_[a];
    const double key = boxes_[body].min_x;
    std::size_t b = a;
    while (b > 0 && boxes_[order_[b - 1]].min_x > key) {
      order_[b] = order_[b - 1];
      --b;
    }
    order_[b] = body;
  }
  pairs_.clear();
  for (std::size_t a = 0; a < n; ++a) {
    const std::uint32_t i = order_[a];
    const Aabb& box_i = boxes_[i];
    for (std::size_t b = a + 1; b < n; ++b) {
      const std::uint32_t j = order_[b];
      const Aabb& box_j = boxes_[j];
      if (box_j.min_x > box_i.max_x) break;
      if (box_j.min_y <= box_i.max_y && box_i.min_y <= box_j.max_y) {
        pairs_.push_back(i < j ? BodyPair{i, j} : BodyPair{j, i});
      }
    }
    for (std::size_t w = 0; w < walls_.size(); ++w) {
      if (overlaps(box_i, walls_[w])) {
        pairs_.push_back(BodyPair{i, static_cast<std::uint32_t>(n + w)});
      }
    }
  }
  std::sort(pairs_.begin(), pairs_.end(),
            [](const BodyPair& p, const BodyPair& q) { return p.key() < q.key(); });
  ++rebuilds_;
  built_ = true;
}

}  // namespace edwards
