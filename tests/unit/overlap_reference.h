#pragma once

// The previous convex_overlap, kept as the reference that the current one must equal bit for
// bit (overlap_reference.cpp). Same contract as engine/geometry/overlap.h.

#include <span>

#include "engine/geometry/overlap.h"

namespace edwards::reference {

Overlap convex_overlap(std::span<const Vec2> p, std::span<const Vec2> q, OverlapCache& cache);
Overlap convex_overlap(std::span<const Vec2> p, std::span<const Vec2> q, double scale,
                       OverlapCache& cache);
Overlap convex_overlap(std::span<const Vec2> p, std::span<const Vec2> q);

}  // namespace edwards::reference
