#include "engine/geometry/overlap.h"

#include <algorithm>
#include <array>
#include <stdexcept>
#include <string>
#include <utility>

#include "engine/geometry/polygon.h"

namespace edwards {
namespace {

// Room for the clipped polygon: each half-plane adds at most one vertex to a convex polygon,
// so n + m <= 128 suffices; the margin absorbs round-off making it slightly non-convex.
constexpr int kClipCapacity = 4 * kMaxPolygonVertices;

inline int next_index(int i, int n) { return i + 1 == n ? 0 : i + 1; }

// Positive when w is strictly to the left of the directed line through a along e (inside a
// counter-clockwise polygon). Differences first, so that far from the origin only the digits
// of the local geometry count.
inline double side(Vec2 a, Vec2 e, Vec2 w) { return cross(e, w - a); }

void check_size(std::span<const Vec2> poly, const char* name) {
  if (poly.size() < 3 || poly.size() > static_cast<std::size_t>(kMaxPolygonVertices)) {
    throw std::invalid_argument(std::string("convex_overlap: polygon ") + name + " has " +
                                std::to_string(poly.size()) + " vertices, expected 3.." +
                                std::to_string(kMaxPolygonVertices));
  }
}

// Index of a vertex of `other` strictly inside the half-plane of edge i of `poly`, searched
// from `start` on, or -1 if there is none: then edge i is a separating axis (touching counts
// as separated). The warm start and the full search both use this, so they agree bit for bit.
int vertex_inside_edge(std::span<const Vec2> poly, int i, std::span<const Vec2> other, int start) {
  const int n = static_cast<int>(poly.size());
  const int m = static_cast<int>(other.size());
  const Vec2 a = poly[i];
  const Vec2 e = poly[next_index(i, n)] - a;
  int k = start;
  for (int count = 0; count < m; ++count) {
    if (side(a, e, other[k]) > 0.0) return k;
    k = next_index(k, m);
  }
  return -1;
}

// First edge of `poly` that separates it from `other`, or -1. The witness vertex found for one
// edge is where the search for the next edge starts: neighbouring edges usually share it.
int find_separating_edge(std::span<const Vec2> poly, std::span<const Vec2> other) {
  const int n = static_cast<int>(poly.size());
  int witness = 0;
  for (int i = 0; i < n; ++i) {
    witness = vertex_inside_edge(poly, i, other, witness);
    if (witness < 0) return i;
  }
  return -1;
}

// A polygon being clipped; on_clipper[i] says whether its edge from vertex i to vertex i+1
// follows the clipper's boundary (true) or the subject's (false).
struct ClipPolygon {
  // The union leaves v uninitialised: Vec2 zero-initialises itself, and clearing the 4 KB
  // buffer cost more than the clipping does. Only the first `count` entries are ever read.
  ClipPolygon() {}
  union {
    std::array<Vec2, kClipCapacity> v;
  };
  std::array<bool, kClipCapacity> on_clipper;
  int count = 0;
};

// The clipper's vertices in local coordinates, uninitialised for the same reason.
struct LocalVertices {
  LocalVertices() {}
  union {
    std::array<Vec2, kMaxPolygonVertices> v;
  };
};

enum class ClipResult { kUnchanged, kClipped, kEmpty };

// One Sutherland-Hodgman step: keep the part of `in` left of the line through a along e.
// Vertices on the line count as inside and make no new vertex, so a vertex exactly on an edge
// or an edge lying on the line gives no zero-length edges. `inside` is set to a vertex of `in`
// strictly inside, if there is one.
ClipResult clip_half_plane(const ClipPolygon& in, Vec2 a, Vec2 e, ClipPolygon& out, int& inside) {
  std::array<double, kClipCapacity> d;
  bool any_out = false;
  bool any_in = false;
  for (int i = 0; i < in.count; ++i) {
    d[i] = side(a, e, in.v[i]);
    any_out |= d[i] < 0.0;
    any_in |= d[i] > 0.0;
  }
  if (!any_in) return any_out ? ClipResult::kEmpty : ClipResult::kUnchanged;
  inside = 0;
  while (!(d[inside] > 0.0)) ++inside;
  if (!any_out) return ClipResult::kUnchanged;
  if (2 * in.count > kClipCapacity) {
    throw std::logic_error("convex_overlap: clip buffer overflow (non-convex input?)");
  }
  int k = 0;
  for (int i = 0; i < in.count; ++i) {
    const int j = next_index(i, in.count);
    const double da = d[i];
    const double db = d[j];
    if (da >= 0.0) {
      out.v[k] = in.v[i];
      // Leaving from the line towards the outside: the boundary now runs along the clip line.
      out.on_clipper[k] = (da == 0.0 && db < 0.0) ? true : in.on_clipper[i];
      ++k;
      if (da > 0.0 && db < 0.0) {
        // da / (da - db) lies in (0, 1] in floating point too, so the point stays on the edge.
        out.v[k] = in.v[i] + (da / (da - db)) * (in.v[j] - in.v[i]);
        out.on_clipper[k] = true;
        ++k;
      }
    } else if (db > 0.0) {
      out.v[k] = in.v[i] + (da / (da - db)) * (in.v[j] - in.v[i]);
      out.on_clipper[k] = in.on_clipper[i];
      ++k;
    }
  }
  out.count = k;
  return k >= 3 ? ClipResult::kClipped : ClipResult::kEmpty;
}

// Crossings of the clipped polygon: vertices where the boundary switches between subject and
// clipper, with the vertex where the p-chain starts (walking counter-clockwise) as c1.
void find_crossings(const ClipPolygon& poly, bool subject_is_p, Vec2 origin, Overlap& result) {
  std::array<int, kClipCapacity> index;
  std::array<bool, kClipCapacity> starts_p;
  int count = 0;
  for (int i = 0; i < poly.count; ++i) {
    const bool before = poly.on_clipper[i == 0 ? poly.count - 1 : i - 1];
    const bool after = poly.on_clipper[i];
    if (before != after) {
      index[count] = i;
      starts_p[count] = (after == false) == subject_is_p;
      ++count;
    }
  }
  result.crossings = count;
  if (count < 2) return;
  int first = 0;
  int second = 1;
  if (count > 2) {
    double best = -1.0;
    for (int i = 0; i < count; ++i) {
      for (int j = i + 1; j < count; ++j) {
        const double d2 = length_squared(poly.v[index[i]] - poly.v[index[j]]);
        if (d2 > best) {
          best = d2;
          first = i;
          second = j;
        }
      }
    }
  }
  if (!starts_p[first] && starts_p[second]) std::swap(first, second);
  result.c1 = origin + poly.v[index[first]];
  result.c2 = origin + poly.v[index[second]];
}

// A circle about the vertex mean containing the polygon.
void bounding_circle(const ClipPolygon& poly, Vec2& centre, double& radius2) {
  Vec2 sum{0.0, 0.0};
  for (int i = 0; i < poly.count; ++i) sum += poly.v[i];
  centre = (1.0 / poly.count) * sum;
  radius2 = 0.0;
  for (int i = 0; i < poly.count; ++i)
    radius2 = std::max(radius2, length_squared(poly.v[i] - centre));
}

double clipped_area(const ClipPolygon& poly) {
  const Vec2 o = poly.v[0];
  double twice_area = 0.0;
  for (int i = 1; i + 1 < poly.count; ++i) {
    twice_area += cross(poly.v[i] - o, poly.v[i + 1] - o);
  }
  return 0.5 * twice_area;
}

// The overlap of subject and clipper, given that no edge of the subject separates them: clip
// the subject by the clipper's half-planes, skipping those that cannot cut it. Only the
// clipper edges whose half-planes are not skipped get the separating-axis test: a skipped one
// has a subject vertex well inside it. So the result is {} exactly when some edge separates,
// as with the full test on every edge, but without its cost. A separating edge found is
// stored in the cache, as the full test would.
Overlap clip_overlap(std::span<const Vec2> subject, std::span<const Vec2> clipper,
                     bool subject_is_p, OverlapCache& cache) {
  const int n = static_cast<int>(subject.size());
  const int m = static_cast<int>(clipper.size());

  // Local origin at the subject's vertex mean: coordinates are then of the grain's size.
  Vec2 origin{0.0, 0.0};
  for (Vec2 v : subject) origin += v;
  origin = (1.0 / n) * origin;

  std::array<ClipPolygon, 2> buffers;
  ClipPolygon* current = &buffers[0];
  ClipPolygon* spare = &buffers[1];
  double radius2 = 0.0;
  for (int i = 0; i < n; ++i) {
    const Vec2 v = subject[i] - origin;
    current->v[i] = v;
    current->on_clipper[i] = false;
    radius2 = std::max(radius2, length_squared(v));
  }
  current->count = n;
  // World-coordinate scale of the rounding in the separating-axis test, for the skip margin.
  const double world2 = length_squared(origin) + radius2;

  LocalVertices storage;
  std::array<Vec2, kMaxPolygonVertices>& local = storage.v;
  for (int j = 0; j < m; ++j) local[j] = clipper[j] - origin;

  // Start with the clip line that reaches deepest towards the subject's centre: in a light
  // contact that cut leaves a thin sliver, and the sliver's small bounding circle then skips
  // nearly all the other lines. The half-planes' intersection doesn't depend on the order;
  // only the rounding of the vertices does. A rectangle clipper (a wall) needs no search: the
  // circle about the grain already skips its far lines.
  int first = 0;
  if (m > 4) {
    double best_key = 0.0;
    for (int j = 0; j < m; ++j) {
      const Vec2 a = local[j];
      const Vec2 e = local[next_index(j, m)] - a;
      // The origin lies dc / |e| inside line j: rank by the sign-keeping square of that.
      const double dc = cross(a, e);
      const double key = dc * std::abs(dc) / length_squared(e);
      if (j == 0 || key < best_key) {
        first = j;
        best_key = key;
      }
    }
  }

  Vec2 centre{0.0, 0.0};
  bool circle_stale = false;  // after a cut: still a bound, but a loose one
  bool cut = false;           // whether current is no longer the subject's copy
  int witness = 0;            // subject vertex inside the last clipper edge tested
  int j = first;
  for (int count = 0; count < m; ++count, j = next_index(j, m)) {
    const Vec2 a = local[j];
    const Vec2 e = local[next_index(j, m)] - a;
    // The subject lies in the circle of radius^2 radius2 about `centre`: if that circle is well
    // inside this half-plane, clipping would change nothing (a pure shortcut), and the edge
    // has a subject vertex strictly inside it, in the world coordinates of the separating-axis
    // test too. The margins cover the rounding of dc, relative and from the coordinates' size
    // (the line's anchor, and the world origin), a hundred times over.
    auto circle_inside = [&] {
      const double dc = cross(e, centre - a);
      return dc > 0.0 &&
             dc * dc > length_squared(e) *
                           (radius2 * (1.0 + 1e-9) + 1e-24 * (length_squared(centre - a) + world2));
    };
    if (circle_inside()) continue;
    if (circle_stale) {
      bounding_circle(*current, centre, radius2);
      circle_stale = false;
      if (circle_inside()) continue;
    }
    int inside = -1;
    const ClipResult r = clip_half_plane(*current, a, e, *spare, inside);
    if (r == ClipResult::kEmpty) return {};
    // The separating-axis test of this edge: before the first cut the vertex found inside is
    // the subject's own and the test's likely witness; after it, the last witness is.
    if (!cut && inside >= 0) witness = inside;
    witness = vertex_inside_edge(clipper, j, subject, witness);
    if (witness < 0) {
      cache = {static_cast<std::int16_t>(j), !subject_is_p};
      return {};
    }
    if (r == ClipResult::kClipped) {
      cut = true;
      std::swap(current, spare);
      circle_stale = true;
    }
  }

  Overlap result;
  result.area = clipped_area(*current);
  if (!(result.area > 0.0)) return {};
  find_crossings(*current, subject_is_p, origin, result);
  result.contained = result.crossings == 0;
  return result;
}

// Full computation: separating-axis test on the subject's edges, then clipping (which tests
// the clipper's edges). Never reads the cache. Clips the polygon with more vertices (the
// grain, when the other is a wall rectangle) by the one with fewer half-planes.
Overlap full_overlap(std::span<const Vec2> p, std::span<const Vec2> q, OverlapCache& cache) {
  const bool subject_is_p = p.size() >= q.size();
  const std::span<const Vec2> subject = subject_is_p ? p : q;
  const std::span<const Vec2> clipper = subject_is_p ? q : p;
  const int edge = find_separating_edge(subject, clipper);
  if (edge >= 0) {
    cache = {static_cast<std::int16_t>(edge), subject_is_p};
    return {};
  }
  cache = {};
  return clip_overlap(subject, clipper, subject_is_p, cache);
}

}  // namespace

Overlap convex_overlap(std::span<const Vec2> p, std::span<const Vec2> q, OverlapCache& cache) {
  check_size(p, "p");
  check_size(q, "q");
  // Warm start: the axis that separated the pair last time usually still does. The full
  // search would then also find some separating axis and return the same empty overlap.
  const int edge = cache.separating_edge;
  if (edge >= 0) {
    const std::span<const Vec2> poly = cache.axis_of_p ? p : q;
    const std::span<const Vec2> other = cache.axis_of_p ? q : p;
    if (edge < static_cast<int>(poly.size()) && vertex_inside_edge(poly, edge, other, 0) < 0) {
      return {};
    }
  }
  return full_overlap(p, q, cache);
}

Overlap convex_overlap(std::span<const Vec2> p, std::span<const Vec2> q) {
  OverlapCache cache;
  return convex_overlap(p, q, cache);
}

}  // namespace edwards
