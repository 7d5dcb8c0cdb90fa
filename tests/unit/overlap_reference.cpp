// The narrow phase as it was before the warm path was restructured (commit 2b20c9f's
// engine/geometry/overlap.cpp, renamed into edwards::reference): the bitwise reference of
// test_overlap_bitwise.cpp. Test code only; the engine never calls it.
#include "tests/unit/overlap_reference.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>
#include <string>
#include <utility>

#include "engine/geometry/polygon.h"

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

namespace edwards::reference {
namespace {

// Room for the clipped polygon: each half-plane adds at most one vertex to a convex polygon,
// so n + m <= 128 suffices; the margin absorbs round-off making it slightly non-convex.
constexpr int kClipCapacity = 4 * kMaxPolygonVertices;

inline int next_index(int i, int n) { return i + 1 == n ? 0 : i + 1; }
inline int prev_index(int i, int n) { return i == 0 ? n - 1 : i - 1; }

// Positive when w is strictly to the left of the directed line through a along e (inside a
// counter-clockwise polygon). Differences first, so that far from the origin only the digits
// of the local geometry count.
inline double side(Vec2 a, Vec2 e, Vec2 w) { return cross(e, w - a); }

[[noreturn]] [[gnu::noinline, gnu::cold]] void size_error(std::size_t size, const char* name) {
  throw std::invalid_argument(std::string("convex_overlap: polygon ") + name + " has " +
                              std::to_string(size) + " vertices, expected 3.." +
                              std::to_string(kMaxPolygonVertices));
}

// Inline, with the throw out of line: it runs twice per contact and step.
inline void check_size(std::span<const Vec2> poly, const char* name) {
  if (poly.size() < 3 || poly.size() > static_cast<std::size_t>(kMaxPolygonVertices)) [[unlikely]] {
    size_error(poly.size(), name);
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
    if (r == ClipResult::kEmpty) {
      // Likely a separating axis: worth remembering, as the warm start verifies it first.
      cache = {static_cast<std::int8_t>(j), !subject_is_p};
      return {};
    }
    // The separating-axis test of this edge: before the first cut the vertex found inside is
    // the subject's own and the test's likely witness; after it, the last witness is.
    if (!cut && inside >= 0) witness = inside;
    witness = vertex_inside_edge(clipper, j, subject, witness);
    if (witness < 0) {
      cache = {static_cast<std::int8_t>(j), !subject_is_p};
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

// ---------------------------------------------------------------------------------------------
// Direct construction for the simple case. When the boundaries cross exactly twice, at X1
// (where p enters q) and X2 (where p leaves q), the overlap is bounded by p's chain from X1 to
// X2 and q's chain from X2 to X1. Conversely, if X1 and X2 lie on both boundaries, p's vertices
// between them are inside q and q's vertices between them are inside p, then the two chains
// are the overlap's whole boundary: the chord X1-X2 cuts each polygon into a cap lying in the
// other polygon and a rest lying on the far side of the chord. Every sign that proves this is
// demanded with a margin far above the rounding, here and in the clipper, so the certified
// crossing edges are those of the exact geometry: unique, so that a guess from the cache and a
// fresh search accept the same edges and give the same bits, and the clipper would have found
// the same overlap, crossings and no separating axis (each cap has a vertex a margin deep).

// Sign margin, relative to the coordinates' extent: the rounding is ~1e-16 of it.
constexpr double kLensMargin = 1e-10;
// Smallest sine of the angle at which two edges may cross: the crossing point is then good to
// ~1e-13 of the extent, as good as the clipper's.
constexpr double kMinCrossingSine = 1e-3;

inline double norm1(Vec2 a) { return std::abs(a.x) + std::abs(a.y); }

// The crossing edges: p enters q through edge p_in of p and edge q_out of q (at X1), and leaves
// through edge p_out of p and q_in of q (at X2).
struct Lens {
  int p_in;
  int p_out;
  int q_in;
  int q_out;
};

// Whether the vertices of `chain` from index `first` to `last` (cyclic) lie inside
// conv(v[a], v[b], v[c], v[d]) (counter-clockwise; b == c or d == a allowed) by the margin: a
// part of polygon v that holds the other polygon's cap in a light contact. Inside it by the
// margin means inside v by the margin.
bool chain_in_quad(std::span<const Vec2> chain, int first, int last, std::span<const Vec2> v, int a,
                   int b, int c, int d, double margin) {
  const Vec2 va = v[a];
  const Vec2 vb = v[b];
  const Vec2 vc = v[c];
  const Vec2 vd = v[d];
  const Vec2 eab = vb - va;
  const Vec2 ebc = vc - vb;
  const Vec2 ecd = vd - vc;
  const Vec2 eda = va - vd;
  const double tab = margin * norm1(eab);
  // A degenerate side gets an infinitely negative margin, so that it never fails.
  const double tbc = b != c ? margin * norm1(ebc) : -HUGE_VAL;
  const double tcd = margin * norm1(ecd);
  const double tda = d != a ? margin * norm1(eda) : -HUGE_VAL;
  const int n = static_cast<int>(chain.size());
  for (int k = first;; k = next_index(k, n)) {
    const Vec2 w = chain[k];
    if (!(side(va, eab, w) > tab && side(vb, ebc, w) > tbc && side(vc, ecd, w) > tcd &&
          side(vd, eda, w) > tda)) {
      return false;
    }
    if (k == last) return true;
  }
}

// Checks that `lens` is the overlap's structure with every sign clear, and computes the result
// from it. Depends on nothing but the polygons, the margin and `lens`.
bool lens_overlap(std::span<const Vec2> p, std::span<const Vec2> q, double margin, Lens lens,
                  Overlap& result) {
  const int n = static_cast<int>(p.size());
  const int m = static_cast<int>(q.size());
  const int i1 = lens.p_in;
  const int i2 = lens.p_out;
  const int ja = lens.q_out;
  const int jb = lens.q_in;
  const bool p_chain = i1 != i2;  // whether p has vertices inside q
  const bool q_chain = ja != jb;
  if (!p_chain && !q_chain) return false;
  const int i1n = next_index(i1, n);
  const int i2n = next_index(i2, n);
  const int jan = next_index(ja, m);
  const int jbn = next_index(jb, m);
  // X1: p's edge i1 crosses q's line ja inwards, q's edge ja crosses p's line i1 outwards.
  const Vec2 ep1 = p[i1n] - p[i1];
  const Vec2 eqa = q[jan] - q[ja];
  const double tp1 = margin * norm1(ep1);
  const double tqa = margin * norm1(eqa);
  const double a1 = side(q[ja], eqa, p[i1]);
  const double b1 = side(q[ja], eqa, p[i1n]);
  const double c1 = side(p[i1], ep1, q[ja]);
  const double d1 = side(p[i1], ep1, q[jan]);
  if (!(a1 < -tqa && b1 > tqa && c1 > tp1 && d1 < -tp1)) return false;
  // X2: p's edge i2 crosses q's line jb outwards, q's edge jb crosses p's line i2 inwards.
  const Vec2 ep2 = p[i2n] - p[i2];
  const Vec2 eqb = q[jbn] - q[jb];
  const double tp2 = margin * norm1(ep2);
  const double tqb = margin * norm1(eqb);
  const double a2 = side(q[jb], eqb, p[i2]);
  const double b2 = side(q[jb], eqb, p[i2n]);
  const double c2 = side(p[i2], ep2, q[jb]);
  const double d2 = side(p[i2], ep2, q[jbn]);
  if (!(a2 > tqb && b2 < -tqb && c2 < -tp2 && d2 > tp2)) return false;
  // Crossing angles: b1 - a1 is cross(p's edge, q's edge), and the 1-norms bound the lengths.
  if (!(b1 - a1 >= kMinCrossingSine * norm1(ep1) * norm1(eqa) &&
        a2 - b2 >= kMinCrossingSine * norm1(ep2) * norm1(eqb))) {
    return false;
  }
  // Where the crossings lie along p's edges.
  const double t1 = a1 / (a1 - b1);
  const double t2 = a2 / (a2 - b2);
  if (p_chain) {
    const bool in = q_chain ? chain_in_quad(p, i1n, i2, q, ja, jan, jb, jbn, margin)
                            : chain_in_quad(p, i1n, i2, q, prev_index(ja, m), ja, jan,
                                            next_index(jan, m), margin);
    if (!in) return false;
  } else if (!((t2 - t1) * norm1(ep1) > 2.0 * margin)) {
    return false;  // X1 must come before X2 along the edge
  }
  if (q_chain) {
    const bool in = p_chain ? chain_in_quad(q, jbn, ja, p, i2, i2n, i1, i1n, margin)
                            : chain_in_quad(q, jbn, ja, p, prev_index(i1, n), i1, i1n,
                                            next_index(i1n, n), margin);
    if (!in) return false;
  } else {
    const double s1 = c1 / (c1 - d1);
    const double s2 = c2 / (c2 - d2);
    if (!((s1 - s2) * norm1(eqa) > 2.0 * margin)) {
      return false;  // X2 must come before X1 along the edge
    }
  }

  // Shoelace over X1, p's chain, X2, q's chain: a fan from X1, in coordinates about p[i1].
  const Vec2 o = p[i1];
  const Vec2 x1 = t1 * ep1;
  const Vec2 x2 = (p[i2] - o) + t2 * ep2;
  double twice_area = 0.0;
  Vec2 prev = x2 - x1;
  if (p_chain) {
    prev = p[i1n] - o - x1;
    for (int k = i1n; k != i2;) {
      k = next_index(k, n);
      const Vec2 r = p[k] - o - x1;
      twice_area += cross(prev, r);
      prev = r;
    }
    const Vec2 r = x2 - x1;
    twice_area += cross(prev, r);
    prev = r;
  }
  if (q_chain) {
    for (int k = jbn;; k = next_index(k, m)) {
      const Vec2 r = q[k] - o - x1;
      twice_area += cross(prev, r);
      prev = r;
      if (k == ja) break;
    }
  }
  const double area = 0.5 * twice_area;
  if (!(area > 0.0)) return false;
  result.area = area;
  result.c1 = o + x1;
  result.c2 = o + x2;
  result.crossings = 2;
  result.contained = false;
  return true;
}

// A polygon's edges with the margin of each edge's side test, for the search from scratch.
struct EdgeSet {
  EdgeSet(std::span<const Vec2> vertices, double margin) : v(vertices) {
    const int n = static_cast<int>(v.size());
    for (int i = 0; i < n; ++i) {
      e[i] = v[next_index(i, n)] - v[i];
      tol[i] = margin * norm1(e[i]);
    }
  }
  bool inside(int i, Vec2 w) const { return side(v[i], e[i], w) > tol[i]; }
  bool outside(int i, Vec2 w) const { return side(v[i], e[i], w) < -tol[i]; }
  int size() const { return static_cast<int>(v.size()); }
  // Whether w is inside every edge by the margin, testing from edge `start` on; on failure
  // `start` becomes the edge that failed, where the next nearby vertex likely fails too.
  bool inside_all(Vec2 w, int& start) const {
    const int n = size();
    int i = start;
    for (int count = 0; count < n; ++count) {
      if (!inside(i, w)) {
        start = i;
        return false;
      }
      i = next_index(i, n);
    }
    return true;
  }

  std::span<const Vec2> v;
  union {  // uninitialised, as the clip buffers
    std::array<Vec2, kMaxPolygonVertices> e;
  };
  std::array<double, kMaxPolygonVertices> tol;
};

// The cyclic run of set flags, as the index before it and its last index; false unless there
// is exactly one run, neither empty nor everything.
bool single_run(const std::array<bool, kMaxPolygonVertices>& flag, int n, int& before, int& last) {
  int runs = 0;
  for (int i = 0; i < n; ++i) {
    const int prev = prev_index(i, n);
    if (flag[i] && !flag[prev]) {
      before = prev;
      ++runs;
    }
    if (flag[i] && !flag[next_index(i, n)]) last = i;
  }
  return runs == 1;
}

// Finds the overlap's structure from scratch and computes it, or returns false. Whatever
// lens_overlap accepts, this finds: the vertices it puts inside the other polygon are inside
// it by the margin, so pass this test with half the margin, and no vertex outside can pass it;
// the candidates for an edge crossed twice include the one lens_overlap accepts.
bool find_lens(std::span<const Vec2> p, std::span<const Vec2> q, double margin, Lens& lens,
               Overlap& result) {
  const EdgeSet ep(p, 0.5 * margin);
  const EdgeSet eq(q, 0.5 * margin);
  const int n = ep.size();
  const int m = eq.size();
  std::array<bool, kMaxPolygonVertices> p_in_q;
  std::array<bool, kMaxPolygonVertices> q_in_p;
  bool any_p = false;
  bool any_q = false;
  int start = 0;
  for (int i = 0; i < n; ++i) {
    p_in_q[i] = eq.inside_all(p[i], start);
    any_p |= p_in_q[i];
  }
  start = 0;
  for (int j = 0; j < m; ++j) {
    q_in_p[j] = ep.inside_all(q[j], start);
    any_q |= q_in_p[j];
  }
  if (!any_p && !any_q) return false;
  if (any_p && !single_run(p_in_q, n, lens.p_in, lens.p_out)) return false;
  if (any_q && !single_run(q_in_p, m, lens.q_in, lens.q_out)) return false;
  if (any_p && any_q) return lens_overlap(p, q, margin, lens, result);
  if (any_p) {
    // q's edge crossed twice has both of p's vertices next to the chain beyond it.
    const Vec2 before = p[lens.p_in];
    const Vec2 after = p[next_index(lens.p_out, n)];
    const int i1 = lens.p_in;
    for (int j = 0; j < m; ++j) {
      // lens_overlap's first signs, with the half margin: the edge crosses p's edge i1.
      if (!eq.outside(j, before) || !eq.outside(j, after) || !ep.inside(i1, q[j]) ||
          !ep.outside(i1, q[next_index(j, m)])) {
        continue;
      }
      lens.q_in = lens.q_out = j;
      if (lens_overlap(p, q, margin, lens, result)) return true;
    }
    return false;
  }
  const Vec2 before = q[lens.q_in];
  const Vec2 after = q[next_index(lens.q_out, m)];
  const int ja = lens.q_out;
  for (int i = 0; i < n; ++i) {
    if (!ep.outside(i, before) || !ep.outside(i, after) || !eq.outside(ja, p[i]) ||
        !eq.inside(ja, p[next_index(i, n)])) {
      continue;
    }
    lens.p_in = lens.p_out = i;
    if (lens_overlap(p, q, margin, lens, result)) return true;
  }
  return false;
}

// Bounds every coordinate difference between vertices of p and q: the L1 size of their
// bounding box. Minima and maxima are exact, so the SSE2 version gives the same bits.
double extent(std::span<const Vec2> p, std::span<const Vec2> q) {
#if defined(__SSE2__)
  __m128d lo = _mm_loadu_pd(&p[0].x);
  __m128d hi = lo;
  const auto grow = [&](std::span<const Vec2> poly) {
    for (const Vec2& v : poly) {
      const __m128d w = _mm_loadu_pd(&v.x);
      lo = _mm_min_pd(lo, w);
      hi = _mm_max_pd(hi, w);
    }
  };
  grow(p);
  grow(q);
  const __m128d size = _mm_sub_pd(hi, lo);
  return _mm_cvtsd_f64(size) + _mm_cvtsd_f64(_mm_unpackhi_pd(size, size));
#else
  Vec2 lo = p[0];
  Vec2 hi = p[0];
  for (const std::span<const Vec2> poly : {p, q}) {
    for (const Vec2 v : poly) {
      lo = {std::min(lo.x, v.x), std::min(lo.y, v.y)};
      hi = {std::max(hi.x, v.x), std::max(hi.y, v.y)};
    }
  }
  return (hi.x - lo.x) + (hi.y - lo.y);
#endif
}

// The lens's crossing edges as the cache keeps them (a guess, verified before use).
Lens cached_lens(const OverlapCache& cache, int n, int m) {
  const Lens lens{cache.lens_p_in, cache.lens_p_out, cache.lens_q_in, cache.lens_q_out};
  const bool valid = lens.p_in >= 0 && lens.p_in < n && lens.p_out >= 0 && lens.p_out < n &&
                     lens.q_in >= 0 && lens.q_in < m && lens.q_out >= 0 && lens.q_out < m;
  return valid ? lens : Lens{-1, -1, -1, -1};
}

void store_lens(Lens lens, OverlapCache& cache) {
  cache = {};
  cache.lens_p_in = static_cast<std::int8_t>(lens.p_in);
  cache.lens_p_out = static_cast<std::int8_t>(lens.p_out);
  cache.lens_q_in = static_cast<std::int8_t>(lens.q_in);
  cache.lens_q_out = static_cast<std::int8_t>(lens.q_out);
}

// Full computation: the crossing edges from the cache if they prove the simple case; else the
// separating-axis test on the subject's edges, the direct construction from scratch, and
// clipping (which tests the clipper's edges) for anything else. A certified lens leaves every
// edge a vertex of the other polygon a margin inside, so no separating axis exists and the
// order of these steps doesn't matter. Clips the polygon with more vertices (the grain, when
// the other is a wall rectangle) by the one with fewer half-planes.
Overlap full_overlap(std::span<const Vec2> p, std::span<const Vec2> q, double scale,
                     OverlapCache& cache) {
  Overlap result;
  Lens lens = cached_lens(cache, static_cast<int>(p.size()), static_cast<int>(q.size()));
  const bool hint = lens.p_in >= 0;
  // scale 0: the exact L1 size, computed here so that separated pairs never pay for it.
  const double margin = kLensMargin * (scale > 0.0 ? scale : extent(p, q));
  if (hint) {
    if (lens_overlap(p, q, margin, lens, result)) {
      store_lens(lens, cache);
      return result;
    }
  }
  const bool subject_is_p = p.size() >= q.size();
  const std::span<const Vec2> subject = subject_is_p ? p : q;
  const std::span<const Vec2> clipper = subject_is_p ? q : p;
  const int edge = find_separating_edge(subject, clipper);
  if (edge >= 0) {
    cache = {static_cast<std::int8_t>(edge), subject_is_p};
    return {};
  }
  if (find_lens(p, q, margin, lens, result)) {
    store_lens(lens, cache);
    return result;
  }
  cache = {};
  return clip_overlap(subject, clipper, subject_is_p, cache);
}

}  // namespace

Overlap convex_overlap(std::span<const Vec2> p, std::span<const Vec2> q, double scale,
                       OverlapCache& cache) {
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
  return full_overlap(p, q, scale, cache);
}

Overlap convex_overlap(std::span<const Vec2> p, std::span<const Vec2> q, OverlapCache& cache) {
  return reference::convex_overlap(p, q, 0.0, cache);  // not edwards:: found by ADL
}

Overlap convex_overlap(std::span<const Vec2> p, std::span<const Vec2> q) {
  OverlapCache cache;
  return reference::convex_overlap(p, q, cache);
}

}  // namespace edwards::reference
