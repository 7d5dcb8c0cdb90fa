#pragma once

// Random pairs of polygons and caches on which convex_overlap must give exactly the bits of
// the reference implementation (overlap_reference.h): shared by the unit test and its long
// version. Every call is made twice, once with each implementation, from equal caches; the
// results and the caches left behind are compared byte for byte.

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <functional>
#include <limits>
#include <numbers>
#include <random>
#include <span>
#include <stdexcept>
#include <string>
#include <typeinfo>
#include <vector>

#include "engine/geometry/overlap.h"
#include "engine/geometry/polygon.h"
#include "tests/unit/overlap_reference.h"

namespace edwards::testing::bitwise {

using Poly = std::vector<Vec2>;

constexpr double kPi = std::numbers::pi;
constexpr double kLarge = 0.009;  // the paper's grains
constexpr double kSmall = 0.00636;

struct Counts {
  long configurations = 0;  // pairs of polygons
  long calls = 0;           // calls compared (each made with both implementations)
  long light = 0;           // results with area > 0 and two crossings
  long deep = 0;            // more than two crossings
  long contained = 0;
  long empty = 0;
  long thrown = 0;  // calls that threw (the same exception from both)
};

// One call's outcome: the overlap, the cache after it, or the exception.
struct Outcome {
  Overlap overlap;
  OverlapCache cache;
  std::string error;  // type and message of an exception, empty if none
};

inline bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

inline bool same(const Outcome& a, const Outcome& b) {
  const Overlap& x = a.overlap;
  const Overlap& y = b.overlap;
  const OverlapCache& c = a.cache;
  const OverlapCache& d = b.cache;
  return same_bits(x.area, y.area) && same_bits(x.c1.x, y.c1.x) && same_bits(x.c1.y, y.c1.y) &&
         same_bits(x.c2.x, y.c2.x) && same_bits(x.c2.y, y.c2.y) && x.crossings == y.crossings &&
         x.contained == y.contained && c.separating_edge == d.separating_edge &&
         c.axis_of_p == d.axis_of_p && c.lens_p_in == d.lens_p_in && c.lens_p_out == d.lens_p_out &&
         c.lens_q_in == d.lens_q_in && c.lens_q_out == d.lens_q_out && a.error == b.error;
}

// Which overload a call uses.
enum class Call { kTwoArguments, kCache, kScale };

template <class F>
Outcome run_one(F&& f, OverlapCache cache) {
  Outcome out;
  try {
    out.overlap = f(cache);
  } catch (const std::exception& e) {
    out.error = std::string(typeid(e).name()) + ": " + e.what();
  }
  out.cache = cache;
  return out;
}

inline std::string describe(const Poly& p, const Poly& q, Call call, double scale,
                            const OverlapCache& cache, const Outcome& now, const Outcome& ref) {
  std::string s;
  char buf[160];
  auto poly = [&](const char* name, const Poly& v) {
    s += name;
    s += " = {";
    for (const Vec2 w : v) {
      std::snprintf(buf, sizeof buf, "{%a, %a}, ", w.x, w.y);
      s += buf;
    }
    s += "}\n";
  };
  poly("p", p);
  poly("q", q);
  std::snprintf(buf, sizeof buf, "call %d scale %a cache {%d, %d, %d, %d, %d, %d}\n",
                static_cast<int>(call), scale, cache.separating_edge, cache.axis_of_p,
                cache.lens_p_in, cache.lens_p_out, cache.lens_q_in, cache.lens_q_out);
  s += buf;
  for (const Outcome* o : {&now, &ref}) {
    std::snprintf(buf, sizeof buf,
                  "%s: area %a c1 {%a, %a} c2 {%a, %a} crossings %d contained %d cache {%d, %d, "
                  "%d, %d, %d, %d} %s\n",
                  o == &now ? "now" : "reference", o->overlap.area, o->overlap.c1.x,
                  o->overlap.c1.y, o->overlap.c2.x, o->overlap.c2.y, o->overlap.crossings,
                  o->overlap.contained, o->cache.separating_edge, o->cache.axis_of_p,
                  o->cache.lens_p_in, o->cache.lens_p_out, o->cache.lens_q_in, o->cache.lens_q_out,
                  o->error.c_str());
    s += buf;
  }
  return s;
}

class Comparer {
 public:
  explicit Comparer(std::string& failure) : failure_(failure) {}

  // Calls both implementations from `cache` and compares; on success `cache` becomes the cache
  // both left behind.
  bool check(const Poly& p, const Poly& q, Call call, double scale, OverlapCache& cache) {
    auto now = [&](OverlapCache& c) {
      switch (call) {
        case Call::kTwoArguments:
          return convex_overlap(p, q);
        case Call::kCache:
          return convex_overlap(p, q, c);
        case Call::kScale:
          return convex_overlap(p, q, scale, c);
      }
      return Overlap{};
    };
    auto ref = [&](OverlapCache& c) {
      switch (call) {
        case Call::kTwoArguments:
          return reference::convex_overlap(p, q);
        case Call::kCache:
          return reference::convex_overlap(p, q, c);
        case Call::kScale:
          return reference::convex_overlap(p, q, scale, c);
      }
      return Overlap{};
    };
    const Outcome a = run_one(now, cache);
    const Outcome b = run_one(ref, cache);
    ++counts.calls;
    if (!same(a, b)) {
      failure_ = describe(p, q, call, scale, cache, a, b);
      return false;
    }
    if (!a.error.empty()) {
      ++counts.thrown;
    } else if (a.overlap.contained) {
      ++counts.contained;
    } else if (a.overlap.crossings > 2) {
      ++counts.deep;
    } else if (a.overlap.area > 0.0) {
      ++counts.light;
    } else {
      ++counts.empty;
    }
    cache = a.cache;
    return true;
  }

  Counts counts;

 private:
  std::string& failure_;
};

// ---------------------------------------------------------------------------------------------
// Shapes and placements.

inline Poly placed(const Poly& base, double angle, Vec2 centre) {
  Poly out;
  out.reserve(base.size());
  const double c = std::cos(angle);
  const double s = std::sin(angle);
  for (const Vec2 v : base) out.push_back(centre + rotate(v, c, s));
  return out;
}

inline Poly rectangle(Vec2 lo, Vec2 hi) { return {lo, {hi.x, lo.y}, hi, {lo.x, hi.y}}; }

// Counter-clockwise convex hull (Andrew's monotone chain), collinear points dropped.
inline Poly hull_of(Poly points) {
  std::sort(points.begin(), points.end(),
            [](Vec2 a, Vec2 b) { return a.x < b.x || (a.x == b.x && a.y < b.y); });
  points.erase(std::unique(points.begin(), points.end(),
                           [](Vec2 a, Vec2 b) { return a.x == b.x && a.y == b.y; }),
               points.end());
  if (points.size() < 3) return points;
  Poly h(2 * points.size());
  std::size_t k = 0;
  auto turn = [](Vec2 o, Vec2 a, Vec2 b) { return cross(a - o, b - o); };
  for (std::size_t i = 0; i < points.size(); ++i) {
    while (k >= 2 && turn(h[k - 2], h[k - 1], points[i]) <= 0.0) --k;
    h[k++] = points[i];
  }
  for (std::size_t i = points.size() - 1, t = k + 1; i > 0; --i) {
    while (k >= t && turn(h[k - 2], h[k - 1], points[i - 1]) <= 0.0) --k;
    h[k++] = points[i - 1];
  }
  h.resize(k - 1);
  return h;
}

// Largest s at which q + s u still meets p (both convex): q coming from far along u touches p
// there. Exact up to rounding, by the separating-axis theorem on both polygons' edge normals.
inline double touching_shift(const Poly& p, const Poly& q, Vec2 u) {
  double hi = std::numeric_limits<double>::infinity();
  auto axes = [&](const Poly& poly) {
    const std::size_t n = poly.size();
    for (std::size_t i = 0; i < n; ++i) {
      const Vec2 e = poly[(i + 1) % n] - poly[i];
      const Vec2 axis{e.y, -e.x};
      double pmin = HUGE_VAL, pmax = -HUGE_VAL, qmin = HUGE_VAL, qmax = -HUGE_VAL;
      for (const Vec2 v : p) {
        pmin = std::min(pmin, dot(v, axis));
        pmax = std::max(pmax, dot(v, axis));
      }
      for (const Vec2 v : q) {
        qmin = std::min(qmin, dot(v, axis));
        qmax = std::max(qmax, dot(v, axis));
      }
      const double k = dot(u, axis);
      if (k > 0.0) hi = std::min(hi, (pmax - qmin) / k);
      if (k < 0.0) hi = std::min(hi, (pmin - qmax) / k);
    }
  };
  axes(p);
  axes(q);
  return std::isfinite(hi) ? hi : 0.0;
}

inline Poly shifted(const Poly& base, Vec2 d) {
  Poly out = base;
  for (Vec2& v : out) v += d;
  return out;
}

// base moved along u until it touches p, then sunk by `depth` (negative: a gap).
inline Poly sunk(const Poly& p, const Poly& base, Vec2 u, double depth) {
  return shifted(base, (touching_shift(p, base, u) - depth) * u);
}

inline Vec2 unit_vector(double angle) { return {std::cos(angle), std::sin(angle)}; }

// ---------------------------------------------------------------------------------------------
// The generator.

class Generator {
 public:
  explicit Generator(std::uint64_t seed) : rng_(seed) {}

  double uniform() { return unit_(rng_); }
  double uniform(double a, double b) { return a + (b - a) * uniform(); }
  int integer(int lo, int hi) { return lo + static_cast<int>(uniform() * (hi - lo + 1)); }
  double log_uniform(double lo_exp, double hi_exp) {
    return std::pow(10.0, uniform(lo_exp, hi_exp));
  }
  double angle() { return 2 * kPi * uniform(); }
  double radius() { return uniform() < 0.5 ? kLarge : kSmall; }
  Vec2 position(double spread) { return {spread * (uniform() - 0.5), spread * (uniform() - 0.5)}; }

  Poly decagon(double r) { return placed(regular_polygon(10, r), angle(), position(0.5)); }

  // Depth of a light contact: 1e-9 to 1e-1 of r, now and then at round-off level or a gap.
  double light_depth(double r) {
    const double x = uniform();
    if (x < 0.85) return r * log_uniform(-9.0, -1.0);
    if (x < 0.95) return r * log_uniform(-17.0, -9.0);  // slivers
    return -r * log_uniform(-17.0, -3.0);               // just apart
  }

  // Random convex polygon with 3..12 vertices about the origin.
  Poly hull(double size) {
    const int kind = integer(0, 2);
    Poly v;
    if (kind == 0) {
      // Points on an ellipse in angular order: convex, sometimes nearly degenerate.
      const int count = integer(3, 12);
      std::vector<double> t(count);
      for (double& a : t) a = angle();
      std::sort(t.begin(), t.end());
      const double a = size * uniform(0.2, 1.0);
      const double b = size * uniform(0.05, 1.0);
      const double turn = angle();
      for (const double x : t)
        v.push_back(rotate({a * std::cos(x), b * std::sin(x)}, std::cos(turn), std::sin(turn)));
      if (v.size() >= 3 && is_convex_ccw(v)) return v;
      return regular_polygon(count, size);
    }
    if (kind == 1) return regular_polygon(integer(3, 12), size);
    for (int attempt = 0; attempt < 20; ++attempt) {
      Poly cloud;
      const int count = integer(3, 20);
      for (int i = 0; i < count; ++i) cloud.push_back(position(size));
      v = hull_of(cloud);
      if (v.size() >= 3 && v.size() <= 12) return v;
    }
    return regular_polygon(7, size);
  }

  // A small lattice polygon: exact coincidences (vertex on edge, collinear edges, shared
  // vertices) once two of them are placed on the same lattice.
  Poly lattice_polygon(double cell) {
    for (;;) {
      Poly cloud;
      const int count = integer(3, 8);
      for (int i = 0; i < count; ++i) {
        cloud.push_back({cell * integer(0, 6), cell * integer(0, 6)});
      }
      Poly h = hull_of(cloud);
      if (h.size() >= 3) return h;
    }
  }

  // A polygon breaking the contract (not convex, clockwise, repeated vertices, wrong size,
  // non-finite coordinates): both implementations must still agree, exception included.
  Poly garbage(double size) {
    switch (integer(0, 6)) {
      case 0: {  // random points: non-convex, self-intersecting
        Poly v;
        const int count = integer(3, 12);
        for (int i = 0; i < count; ++i) v.push_back(position(size));
        return v;
      }
      case 1: {  // clockwise
        Poly v = hull(size);
        std::reverse(v.begin(), v.end());
        return v;
      }
      case 2: {  // a repeated vertex
        Poly v = hull(size);
        const std::size_t i = static_cast<std::size_t>(integer(0, static_cast<int>(v.size()) - 1));
        v.insert(v.begin() + static_cast<std::ptrdiff_t>(i), v[i]);
        return v;
      }
      case 3:  // the largest size, or one too many or too few
        return regular_polygon(integer(0, 3) == 0 ? kMaxPolygonVertices + 1 : kMaxPolygonVertices,
                               size);
      case 4:
        return Poly{{0.0, 0.0}, {size, 0.0}};
      case 5: {  // a non-finite coordinate
        Poly v = hull(size);
        const double bad = integer(0, 2) == 0   ? std::numeric_limits<double>::quiet_NaN()
                           : integer(0, 1) == 0 ? HUGE_VAL
                                                : -HUGE_VAL;
        (integer(0, 1) == 0 ? v[0].x : v[v.size() - 1].y) = bad;
        return v;
      }
      default: {  // all vertices on one line
        Poly v;
        const int count = integer(3, 6);
        for (int i = 0; i < count; ++i) v.push_back({size * i, 0.5 * size * i});
        return v;
      }
    }
  }

  // A cache with arbitrary content: in-range and out-of-range edges and crossing edges.
  OverlapCache random_cache() {
    OverlapCache c;
    auto byte = [&] {
      const double x = uniform();
      if (x < 0.7) return static_cast<std::int8_t>(integer(0, 12));
      if (x < 0.8) return static_cast<std::int8_t>(-1);
      return static_cast<std::int8_t>(integer(-128, 127));
    };
    c.separating_edge = static_cast<std::int8_t>(uniform() < 0.5 ? -1 : integer(-3, 70));
    c.axis_of_p = uniform() < 0.5;
    c.lens_p_in = byte();
    c.lens_p_out = byte();
    c.lens_q_in = byte();
    c.lens_q_out = byte();
    return c;
  }

  // A correct-looking lens hint off by one in some entries (valid indices).
  OverlapCache nudged(OverlapCache c, int n, int m) {
    auto nudge = [&](std::int8_t& v, int size) {
      if (v < 0 || uniform() < 0.5) return;
      v = static_cast<std::int8_t>((v + (uniform() < 0.5 ? 1 : size - 1)) % size);
    };
    nudge(c.lens_p_in, n);
    nudge(c.lens_p_out, n);
    nudge(c.lens_q_in, m);
    nudge(c.lens_q_out, m);
    return c;
  }

 private:
  std::mt19937_64 rng_;
  std::uniform_real_distribution<double> unit_{0.0, 1.0};
};

// A pair, its natural scale (the world's 4 (r_i + r_j), 8 r for a wall, or a size of it), and
// whether it stands for a grain contact that may drift from step to step.
struct Pair {
  Poly p;
  Poly q;
  double scale = 0.0;
};

inline Poly wall_at(Generator& g) {
  // The 0.05 x 2 m walls of the box, upright or lying, sometimes turned.
  Poly w = rectangle({-0.025, -1.0}, {0.025, 1.0});
  const double x = g.uniform();
  const double turn = x < 0.4 ? 0.0 : x < 0.8 ? kPi / 2 : g.angle();
  return placed(w, turn, g.position(1.0));
}

inline Pair make_pair(Generator& g, int kind) {
  Pair pair;
  switch (kind) {
    case 0: {  // two grains, light contact, from any direction
      const double r1 = g.radius();
      const double r2 = g.radius();
      pair.p = g.decagon(r1);
      const Poly base = placed(regular_polygon(10, r2), g.angle(), {});
      const Vec2 anchor = polygon_centroid(pair.p);
      const Vec2 u = unit_vector(g.angle());
      pair.q = sunk(pair.p, shifted(base, anchor), u, g.light_depth(std::min(r1, r2)));
      pair.scale = 4.0 * (r1 + r2);
      break;
    }
    case 1: {  // two grains face to face, parallel or nearly, offset along the face
      const double r1 = g.radius();
      const double r2 = g.radius();
      pair.p = g.decagon(r1);
      const int i = g.integer(0, 9);
      const Vec2 e = pair.p[(i + 1) % 10] - pair.p[i];
      const double face = std::atan2(e.y, e.x);
      // q's edge j turned to run against p's edge i, tilted by 0 or a small angle.
      const int j = g.integer(0, 9);
      const Poly q0 = regular_polygon(10, r2);
      const Vec2 f = q0[(j + 1) % 10] - q0[j];
      const double tilt = g.uniform() < 0.3 ? 0.0 : (g.uniform() - 0.5) * g.log_uniform(-15, -1);
      const double turn = face + kPi - std::atan2(f.y, f.x) + tilt;
      const Vec2 normal{e.y / length(e), -e.x / length(e)};
      const Vec2 mid = 0.5 * (pair.p[i] + pair.p[(i + 1) % 10]);
      const Vec2 along = (g.uniform(-1.2, 1.2) * 0.5) * e;
      const Poly base = placed(q0, turn, {});
      pair.q = sunk(pair.p, shifted(base, mid + along - 3.0 * r2 * normal), normal,
                    g.light_depth(std::min(r1, r2)));
      pair.scale = 4.0 * (r1 + r2);
      break;
    }
    case 2: {  // a grain on a wall, either order
      const Poly wall = wall_at(g);
      const double r = g.radius();
      const Poly deca = placed(regular_polygon(10, r), g.angle(), {});
      // Mostly against a long face, near its middle or a corner, sometimes the short face.
      const Vec2 long_side = wall[2] - wall[1];
      const Vec2 short_side = wall[1] - wall[0];
      const Vec2 centre = 0.5 * (wall[0] + wall[2]);
      const double x = g.uniform();
      Vec2 u;
      Vec2 anchor;
      if (x < 0.8) {
        u = (g.uniform() < 0.5 ? 1.0 : -1.0) * (1.0 / length(short_side)) * short_side;
        anchor = centre + g.uniform(-0.52, 0.52) * long_side;
      } else {
        u = (g.uniform() < 0.5 ? 1.0 : -1.0) * (1.0 / length(long_side)) * long_side;
        anchor = centre + g.uniform(-0.7, 0.7) * short_side;
      }
      const double tilt = (g.uniform() - 0.5) * (g.uniform() < 0.2 ? 3.0 : 0.2);
      u = rotate(u, std::cos(tilt), std::sin(tilt));
      const Poly q = sunk(wall, shifted(deca, anchor - 2.0 * u), u, g.light_depth(r));
      if (g.uniform() < 0.5) {
        pair.p = q;
        pair.q = wall;
      } else {
        pair.p = wall;
        pair.q = q;
      }
      pair.scale = 8.0 * r;
      break;
    }
    case 3: {  // deep overlaps: many crossings, containment
      const double r1 = g.uniform() < 0.7 ? g.radius() : kLarge * g.log_uniform(-1.0, 0.5);
      const double r2 = g.uniform() < 0.7 ? g.radius() : kLarge * g.log_uniform(-1.0, 0.5);
      const int n1 = g.uniform() < 0.6 ? 10 : g.integer(3, 12);
      const int n2 = g.uniform() < 0.6 ? 10 : g.integer(3, 12);
      const Vec2 c = g.position(0.5);
      pair.p = placed(regular_polygon(n1, r1), g.angle(), c);
      pair.q = placed(regular_polygon(n2, r2), g.angle(),
                      c + (g.uniform() * (r1 + r2)) * unit_vector(g.angle()));
      pair.scale = 4.0 * (r1 + r2);
      break;
    }
    case 4: {  // random convex hulls, light to deep, or just apart
      const double s1 = kLarge * g.log_uniform(-1.0, 1.0);
      const double s2 = kLarge * g.log_uniform(-1.0, 1.0);
      pair.p = shifted(g.hull(s1), g.position(0.5));
      const Vec2 anchor = polygon_centroid(pair.p);
      const double size = std::min(s1, s2);
      const double x = g.uniform();
      const double depth = x < 0.6    ? size * g.log_uniform(-12.0, -1.0)
                           : x < 0.85 ? size * g.log_uniform(-1.0, 0.3)
                                      : -size * g.log_uniform(-16.0, -2.0);
      pair.q = sunk(pair.p, shifted(g.hull(s2), anchor), unit_vector(g.angle()), depth);
      pair.scale = 2.0 * (s1 + s2);
      break;
    }
    case 5: {  // lattice polygons: exact coincidences
      const double cell = std::ldexp(1.0, -g.integer(0, 9));
      pair.p = g.lattice_polygon(cell);
      pair.q = shifted(g.lattice_polygon(cell), {cell * g.integer(-6, 6), cell * g.integer(-6, 6)});
      pair.scale = 24.0 * cell;
      break;
    }
    default: {  // contract broken on one side or both
      const double size = kLarge * g.log_uniform(-1.0, 1.0);
      pair.p = g.uniform() < 0.5 ? g.garbage(size) : shifted(g.hull(size), g.position(size));
      pair.q = g.uniform() < 0.5 ? g.garbage(size) : shifted(g.hull(size), g.position(size));
      if (g.uniform() < 0.5) std::swap(pair.p, pair.q);
      pair.scale = 4.0 * size;
      break;
    }
  }
  return pair;
}

// The scale argument: mostly the world's, sometimes 0 (the exact extent), a wrong size or a
// value the code must treat as 0.
inline double scale_argument(Generator& g, double natural) {
  const double x = g.uniform();
  if (x < 0.7) return natural;
  if (x < 0.8) return 0.0;
  if (x < 0.9) return natural * g.log_uniform(-3.0, 3.0);
  switch (g.integer(0, 4)) {
    case 0:
      return -natural;
    case 1:
      return std::numeric_limits<double>::quiet_NaN();
    case 2:
      return HUGE_VAL;
    case 3:
      return std::numeric_limits<double>::denorm_min();
    default:
      return -0.0;
  }
}

// Compares the two implementations on `configurations` pairs; false (with `failure` set to a
// description of the first difference) at the first difference.
inline bool compare_with_reference(std::uint64_t seed, long configurations, Counts& counts,
                                   std::string& failure) {
  Generator g(seed);
  Comparer cmp(failure);
  OverlapCache stale;  // carried over from the previous pair
  auto done = [&](bool ok) {
    counts = cmp.counts;
    return ok;
  };
  for (long k = 0; k < configurations; ++k) {
    // Light contacts of grains and walls most of the time, as in a pile.
    const double x = g.uniform();
    const int kind = x < 0.3    ? 0
                     : x < 0.45 ? 1
                     : x < 0.65 ? 2
                     : x < 0.75 ? 3
                     : x < 0.87 ? 4
                     : x < 0.97 ? 5
                                : 6;
    Pair pair = make_pair(g, kind);
    ++cmp.counts.configurations;
    const int n = static_cast<int>(pair.p.size());
    const int m = static_cast<int>(pair.q.size());

    // A fresh cache through each overload; what the call stores is the warm start of the next.
    OverlapCache fresh;
    if (!cmp.check(pair.p, pair.q, Call::kTwoArguments, 0.0, fresh)) return done(false);
    OverlapCache warm;
    if (!cmp.check(pair.p, pair.q, Call::kCache, 0.0, warm)) return done(false);
    const double scale = scale_argument(g, pair.scale);
    OverlapCache scaled;
    if (!cmp.check(pair.p, pair.q, Call::kScale, scale, scaled)) return done(false);
    // The stored caches again (the warm path), a nudged hint, an arbitrary cache, the cache of
    // the previous pair.
    OverlapCache again = scaled;
    if (!cmp.check(pair.p, pair.q, Call::kScale, scale, again)) return done(false);
    if (!cmp.check(pair.p, pair.q, Call::kCache, 0.0, warm)) return done(false);
    OverlapCache nudged = g.nudged(scaled, n, m);
    if (!cmp.check(pair.p, pair.q, Call::kScale, scale, nudged)) return done(false);
    OverlapCache garbage = g.random_cache();
    const Call call = g.uniform() < 0.5 ? Call::kCache : Call::kScale;
    if (!cmp.check(pair.p, pair.q, call, scale, garbage)) return done(false);
    if (!cmp.check(pair.p, pair.q, Call::kScale, scale, stale)) return done(false);

    // Grain contacts drift for a few steps with the caches carried, as in the world.
    if (kind <= 2 && g.uniform() < 0.3) {
      const int steps = g.integer(2, 12);
      const double step = (g.uniform() < 0.5 ? 1e-3 : 1e-1) * kSmall * g.log_uniform(-6.0, 0.0);
      OverlapCache plain = warm;
      OverlapCache world = scaled;
      Poly q = pair.q;
      Vec2 centre{0.0, 0.0};
      for (const Vec2 v : q) centre += v;
      centre = (1.0 / static_cast<double>(q.size())) * centre;
      for (int s = 0; s < steps; ++s) {
        const Vec2 move = step * Vec2{g.uniform() - 0.5, g.uniform() - 0.5};
        const double spin = (g.uniform() - 0.5) * step / kSmall;
        const double c = std::cos(spin);
        const double sn = std::sin(spin);
        for (Vec2& v : q) v = centre + move + rotate(v - centre, c, sn);
        centre += move;
        if (!cmp.check(pair.p, q, Call::kCache, 0.0, plain)) return done(false);
        if (!cmp.check(pair.p, q, Call::kScale, pair.scale, world)) return done(false);
      }
    }
    stale = g.uniform() < 0.5 ? scaled : garbage;
  }
  return done(true);
}

// ---------------------------------------------------------------------------------------------
// Pairs on the edge of a decision: bisection along a one-parameter family of pairs down to two
// neighbouring parameters where the reference stores a different cache (a lens certified or
// not, or another lens). There some sign test of the direct construction sits within a few
// rounding steps of its margin, which random pairs almost never reach.

inline std::uint64_t cache_key(const OverlapCache& c) {
  return (static_cast<std::uint64_t>(static_cast<std::uint8_t>(c.separating_edge)) << 40) |
         (static_cast<std::uint64_t>(c.axis_of_p) << 32) |
         (static_cast<std::uint64_t>(static_cast<std::uint8_t>(c.lens_p_in)) << 24) |
         (static_cast<std::uint64_t>(static_cast<std::uint8_t>(c.lens_p_out)) << 16) |
         (static_cast<std::uint64_t>(static_cast<std::uint8_t>(c.lens_q_in)) << 8) |
         static_cast<std::uint64_t>(static_cast<std::uint8_t>(c.lens_q_out));
}

// The reference's cache after a fresh call with the world's scale.
inline std::uint64_t decision(const Poly& p, const Poly& q, double scale) {
  OverlapCache c;
  reference::convex_overlap(p, q, scale, c);
  return cache_key(c);
}

// Neighbouring doubles lo < hi in [a, b] (0 <= a < b) with different decisions, if the ends
// differ; bisection on the bit patterns, which order non-negative doubles.
template <class Make>
bool bisect(const Make& make, double scale, double a, double b, double& lo, double& hi) {
  auto key = [&](double x) {
    const Pair pair = make(x);
    return decision(pair.p, pair.q, scale);
  };
  const std::uint64_t ka = key(a);
  if (key(b) == ka) return false;
  std::uint64_t ia = std::bit_cast<std::uint64_t>(a);
  std::uint64_t ib = std::bit_cast<std::uint64_t>(b);
  while (ib - ia > 1) {
    const std::uint64_t im = ia + (ib - ia) / 2;
    (key(std::bit_cast<double>(im)) == ka ? ia : ib) = im;
  }
  lo = std::bit_cast<double>(ia);
  hi = std::bit_cast<double>(ib);
  return true;
}

// Compares the implementations on `families` bisected pairs; as compare_with_reference.
inline bool compare_on_boundaries(std::uint64_t seed, long families, Counts& counts,
                                  std::string& failure) {
  Generator g(seed);
  Comparer cmp(failure);
  long found = 0;
  for (long k = 0; k < families; ++k) {
    // A grain against a grain or a wall, near the origin or away from it (the rounding steps
    // of the coordinates set how close to a margin the bisection can get).
    const bool wall = g.uniform() < 0.3;
    const double r1 = g.radius();
    const double r2 = g.radius();
    const Vec2 centre = g.uniform() < 0.5 ? g.position(0.002) : g.position(0.5);
    const Poly p = wall ? placed(rectangle({-0.025, -1.0}, {0.025, 1.0}),
                                 g.uniform() < 0.5 ? 0.0 : g.angle(), centre + Vec2{-0.025, 0.0})
                        : placed(regular_polygon(10, r1), g.angle(), centre);
    const double scale = wall ? 8.0 * r2 : 4.0 * (r1 + r2);
    // Towards a wall's long face, or from any direction for a grain.
    Vec2 u = unit_vector(g.angle());
    Vec2 anchor = polygon_centroid(p);
    if (wall) {
      const Vec2 e = p[2] - p[1];
      u = (1.0 / length(e)) * Vec2{e.y, -e.x};  // outward normal of the long face 1-2
      anchor = 0.5 * (p[1] + p[2]) + g.uniform(-0.01, 0.01) * (p[2] - p[1]);
    }
    // q: a grain mostly, else a random hull or a thin triangle, whose sharp corners make the
    // order of the crossings along an edge the test that decides.
    const double shape = g.uniform();
    Poly q_shape = regular_polygon(10, r2);
    if (shape > 0.9) {
      const double w = r2 * g.log_uniform(-3.0, -0.5);
      q_shape = {{-w, -r2}, {w, -r2}, {0.0, r2}};
    } else if (shape > 0.6) {
      q_shape = g.hull(2.0 * r2);
      q_shape = shifted(q_shape, -1.0 * polygon_centroid(q_shape));
    }
    const Poly base = placed(q_shape, g.angle(), anchor);
    const double s0 = touching_shift(p, base, u);
    const Vec2 v = perp(u);
    // Either polygon as p: each has its own tests (the order of the crossings along p's edge
    // or q's, say).
    const bool swap = g.uniform() < 0.5;
    auto ordered = [=](const Poly& a, const Poly& b) {
      return swap ? Pair{b, a, scale} : Pair{a, b, scale};
    };
    const int family = g.integer(0, 2);
    double a = 0.0;
    double b = 0.0;
    std::function<Pair(double)> make;
    if (family == 0) {  // depth: certified deep enough, not at the touching point
      b = std::min(r1, r2) * g.log_uniform(-9.0, -4.0);
      make = [=](double x) { return ordered(p, shifted(base, (s0 - x) * u)); };
    } else if (family == 1) {  // sliding along the face at a light depth: the lens changes
      const double depth = std::min(r1, r2) * g.log_uniform(-7.0, -2.0);
      const Poly start = shifted(base, (s0 - depth) * u);
      b = 0.5 * r2 * g.uniform(0.05, 1.0);
      make = [=](double x) { return ordered(p, shifted(start, x * v)); };
    } else {  // turning about q's centre at a light depth: crossing angles and chains change
      const double depth = std::min(r1, r2) * g.log_uniform(-7.0, -2.0);
      const Vec2 at = anchor + (s0 - depth) * u;
      const Poly q0 = shifted(base, -1.0 * anchor);
      b = g.log_uniform(-4.0, -0.5);
      make = [=](double x) { return ordered(p, placed(q0, x, at)); };
    }
    double lo = 0.0;
    double hi = 0.0;
    if (!bisect(make, scale, a, b, lo, hi)) continue;
    ++found;
    const Pair x = make(lo);
    const Pair y = make(hi);
    ++cmp.counts.configurations;
    for (const Pair* pair : {&x, &y}) {
      const Pair* other = pair == &x ? &y : &x;
      OverlapCache fresh;
      if (!cmp.check(pair->p, pair->q, Call::kScale, scale, fresh)) break;
      OverlapCache plain;
      if (!cmp.check(pair->p, pair->q, Call::kCache, 0.0, plain)) break;
      if (!cmp.check(pair->p, pair->q, Call::kTwoArguments, 0.0, plain)) break;
      // The other side's cache: the lens certified a rounding step away.
      OverlapCache carried;
      if (!cmp.check(other->p, other->q, Call::kScale, scale, carried)) break;
      if (!cmp.check(pair->p, pair->q, Call::kScale, scale, carried)) break;
      OverlapCache carried_plain;
      if (!cmp.check(other->p, other->q, Call::kCache, 0.0, carried_plain)) break;
      if (!cmp.check(pair->p, pair->q, Call::kCache, 0.0, carried_plain)) break;
      OverlapCache nudged =
          g.nudged(fresh, static_cast<int>(pair->p.size()), static_cast<int>(pair->q.size()));
      if (!cmp.check(pair->p, pair->q, Call::kScale, scale, nudged)) break;
    }
    if (!failure.empty()) break;
  }
  counts = cmp.counts;
  counts.configurations = found;
  return failure.empty();
}

}  // namespace edwards::testing::bitwise
