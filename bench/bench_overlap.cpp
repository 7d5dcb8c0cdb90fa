// Narrow-phase cost per call: separated pair with a warm cache, a typical light contact of two
// grains, and a grain on a wall; the contacts also with the world's scale argument (as World
// calls it) and with a fresh cache every call (the search from scratch).

#include <benchmark/benchmark.h>

#include <cmath>
#include <numbers>
#include <random>
#include <vector>

#include "engine/geometry/overlap.h"
#include "engine/geometry/polygon.h"

namespace {

using edwards::Vec2;
using Poly = std::vector<Vec2>;

constexpr double kLarge = 0.009;
constexpr double kSmall = 0.00636;
constexpr int kPairs = 256;  // cycled through so that branch history can't memorise one pair

Poly placed(const Poly& base, double angle, Vec2 centre) {
  Poly out;
  for (const Vec2 v : base)
    out.push_back(centre + edwards::rotate(v, std::cos(angle), std::sin(angle)));
  return out;
}

// Moves q along u until it just touches p, then sinks it by depth (bisection on the area).
Poly in_contact(const Poly& p, const Poly& q_base, Vec2 u, double depth) {
  double lo = 0.0;
  double hi = 1.0;
  auto at = [&](double s) {
    Poly q = q_base;
    for (Vec2& v : q) v += s * u;
    return q;
  };
  for (int i = 0; i < 100; ++i) {
    const double mid = 0.5 * (lo + hi);
    (edwards::convex_overlap(p, at(mid)).area > 0.0 ? lo : hi) = mid;
  }
  return at(hi - depth);
}

struct Pair {
  Poly p;
  Poly q;
  double scale = 0.0;  // what World passes: 4 (r_i + r_j), 8 r for a wall
  edwards::OverlapCache cache;
};

std::vector<Pair> make_pairs(int kind) {
  std::mt19937_64 rng(42);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const double two_pi = 2 * std::numbers::pi;
  std::vector<Pair> pairs;
  const Poly wall{{-0.025, -1.0}, {0.025, -1.0}, {0.025, 1.0}, {-0.025, 1.0}};
  for (int i = 0; i < kPairs; ++i) {
    const double a = two_pi * unit(rng);
    const Vec2 u{std::cos(a), std::sin(a)};
    Pair pair;
    if (kind == 2) {
      // Grain pressed onto the wall's long face, overlap depth 1e-4 r.
      pair.p = placed(edwards::regular_polygon(10, kLarge), two_pi * unit(rng), {0.0, 0.0});
      pair.q = wall;
      for (Vec2& v : pair.q) v += Vec2{0.025 + kLarge, 1.5 * (unit(rng) - 0.5)};
      pair.q = in_contact(pair.p, pair.q, {-1.0, 0.0}, 1e-4 * kLarge);
      pair.scale = 8.0 * kLarge;
    } else {
      pair.p = placed(edwards::regular_polygon(10, kLarge), two_pi * unit(rng), {0.0, 0.0});
      const Poly q = placed(edwards::regular_polygon(10, kSmall), two_pi * unit(rng), {0.0, 0.0});
      pair.q = in_contact(pair.p, q, u, kind == 1 ? 1e-4 * kLarge : -0.2 * kSmall);
      pair.scale = 4.0 * (kLarge + kSmall);
    }
    edwards::convex_overlap(pair.p, pair.q, pair.cache);  // warm the cache
    pairs.push_back(std::move(pair));
  }
  return pairs;
}

enum class Call { kWarm, kWorldScale, kFresh };

void run(benchmark::State& state, int kind, Call call) {
  std::vector<Pair> pairs = make_pairs(kind);
  std::size_t i = 0;
  for (auto _ : state) {
    Pair& pair = pairs[i];
    if (call == Call::kWarm) {
      benchmark::DoNotOptimize(edwards::convex_overlap(pair.p, pair.q, pair.cache));
    } else if (call == Call::kWorldScale) {
      benchmark::DoNotOptimize(edwards::convex_overlap(pair.p, pair.q, pair.scale, pair.cache));
    } else {
      edwards::OverlapCache fresh;
      benchmark::DoNotOptimize(edwards::convex_overlap(pair.p, pair.q, pair.scale, fresh));
    }
    i = i + 1 == pairs.size() ? 0 : i + 1;
  }
  state.SetItemsProcessed(state.iterations());
}

void BM_SeparatedDecagonsWarmCache(benchmark::State& state) { run(state, 0, Call::kWarm); }
void BM_LightContactDecagons(benchmark::State& state) { run(state, 1, Call::kWarm); }
void BM_DecagonOnWall(benchmark::State& state) { run(state, 2, Call::kWarm); }
void BM_LightContactDecagonsWorldScale(benchmark::State& state) {
  run(state, 1, Call::kWorldScale);
}
void BM_DecagonOnWallWorldScale(benchmark::State& state) { run(state, 2, Call::kWorldScale); }
void BM_LightContactDecagonsFreshCache(benchmark::State& state) { run(state, 1, Call::kFresh); }

BENCHMARK(BM_SeparatedDecagonsWarmCache);
BENCHMARK(BM_LightContactDecagons);
BENCHMARK(BM_DecagonOnWall);
BENCHMARK(BM_LightContactDecagonsWorldScale);
BENCHMARK(BM_DecagonOnWallWorldScale);
BENCHMARK(BM_LightContactDecagonsFreshCache);

}  // namespace

BENCHMARK_MAIN();
