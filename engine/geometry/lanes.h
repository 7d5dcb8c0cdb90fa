#pragma once

// Two doubles side by side, in one SSE2 register where there is one (plain doubles elsewhere).
// Each operation is the IEEE operation of each lane, rounded as the scalar one: a lane holds
// exactly the bits of the scalar expression it stands for, at about half the instructions. Used
// by the narrow phase and the vertex update, whose results must not depend on the lanes.

#include <bit>
#include <cmath>
#include <cstdint>

#include "engine/geometry/vec2.h"

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

namespace edwards::lanes {

#if defined(__SSE2__)
struct D2 {
  __m128d v;
};
inline D2 operator+(D2 a, D2 b) { return {_mm_add_pd(a.v, b.v)}; }
inline D2 operator-(D2 a, D2 b) { return {_mm_sub_pd(a.v, b.v)}; }
inline D2 operator*(D2 a, D2 b) { return {_mm_mul_pd(a.v, b.v)}; }
inline D2 operator/(D2 a, D2 b) { return {_mm_div_pd(a.v, b.v)}; }
inline D2 splat(double a) { return {_mm_set1_pd(a)}; }
inline D2 pair(double lo, double hi) { return {_mm_setr_pd(lo, hi)}; }
// A point as (x, y).
inline D2 load(const Vec2& a) { return {_mm_loadu_pd(&a.x)}; }
// (a.x, b.x) and (a.y, b.y), loaded as such.
inline D2 xs(const Vec2& a, const Vec2& b) { return {_mm_loadh_pd(_mm_load_sd(&a.x), &b.x)}; }
inline D2 ys(const Vec2& a, const Vec2& b) { return {_mm_loadh_pd(_mm_load_sd(&a.y), &b.y)}; }
inline void store(D2 a, Vec2& out) { _mm_storeu_pd(&out.x, a.v); }
// Two doubles from 16-byte aligned memory: a constant that the operation then reads in place.
inline D2 load_aligned(const double* p) { return {_mm_load_pd(p)}; }
inline double low(D2 a) { return _mm_cvtsd_f64(a.v); }
inline double high(D2 a) { return _mm_cvtsd_f64(_mm_unpackhi_pd(a.v, a.v)); }
// (a.low, b.low) and (a.high, b.high): the x and the y coordinates of two points.
inline D2 lows(D2 a, D2 b) { return {_mm_unpacklo_pd(a.v, b.v)}; }
inline D2 highs(D2 a, D2 b) { return {_mm_unpackhi_pd(a.v, b.v)}; }
// (a.high, a.low)
inline D2 swapped(D2 a) { return {_mm_shuffle_pd(a.v, a.v, 1)}; }
// Clears the sign bits, as std::abs; and is commutative, which saves copies of the mask.
inline D2 abs(D2 a) {
  return {_mm_and_pd(a.v, _mm_castsi128_pd(_mm_set1_epi64x(0x7fffffffffffffff)))};
}
// Negating a lane is exact, so -x > t says exactly x < -t.
inline D2 negate_low(D2 a) { return {_mm_xor_pd(a.v, _mm_set_sd(-0.0))}; }
inline D2 negate_high(D2 a) { return {_mm_xor_pd(a.v, _mm_setr_pd(0.0, -0.0))}; }
// b in the lanes set in `lanes` (bit 0 low, bit 1 high), a in the others.
inline D2 replace(D2 a, D2 b, int lanes) {
  constexpr double kOnes = std::bit_cast<double>(~std::uint64_t{0});
  alignas(16) static constexpr double kMasks[4][2] = {
      {0.0, 0.0}, {kOnes, 0.0}, {0.0, kOnes}, {kOnes, kOnes}};
  const __m128d mask = _mm_load_pd(kMasks[lanes]);
  return {_mm_or_pd(_mm_andnot_pd(mask, a.v), _mm_and_pd(mask, b.v))};
}

struct Mask {
  __m128d v;
};
inline Mask operator&(Mask a, Mask b) { return {_mm_and_pd(a.v, b.v)}; }
inline Mask operator|(Mask a, Mask b) { return {_mm_or_pd(a.v, b.v)}; }
inline Mask greater(D2 a, D2 b) { return {_mm_cmpgt_pd(a.v, b.v)}; }
inline Mask greater_equal(D2 a, D2 b) { return {_mm_cmpge_pd(a.v, b.v)}; }
inline Mask none() { return {_mm_setzero_pd()}; }
inline bool all(Mask m) { return _mm_movemask_pd(m.v) == 3; }
inline bool any(Mask m) { return _mm_movemask_pd(m.v) != 0; }
#else
struct D2 {
  double lo;
  double hi;
};
inline D2 operator+(D2 a, D2 b) { return {a.lo + b.lo, a.hi + b.hi}; }
inline D2 operator-(D2 a, D2 b) { return {a.lo - b.lo, a.hi - b.hi}; }
inline D2 operator*(D2 a, D2 b) { return {a.lo * b.lo, a.hi * b.hi}; }
inline D2 operator/(D2 a, D2 b) { return {a.lo / b.lo, a.hi / b.hi}; }
inline D2 splat(double a) { return {a, a}; }
inline D2 pair(double lo, double hi) { return {lo, hi}; }
inline D2 load(const Vec2& a) { return {a.x, a.y}; }
inline D2 xs(const Vec2& a, const Vec2& b) { return {a.x, b.x}; }
inline D2 ys(const Vec2& a, const Vec2& b) { return {a.y, b.y}; }
inline void store(D2 a, Vec2& out) { out = {a.lo, a.hi}; }
inline D2 load_aligned(const double* p) { return {p[0], p[1]}; }
inline double low(D2 a) { return a.lo; }
inline double high(D2 a) { return a.hi; }
inline D2 lows(D2 a, D2 b) { return {a.lo, b.lo}; }
inline D2 highs(D2 a, D2 b) { return {a.hi, b.hi}; }
inline D2 swapped(D2 a) { return {a.hi, a.lo}; }
inline D2 abs(D2 a) { return {std::abs(a.lo), std::abs(a.hi)}; }
inline D2 negate_low(D2 a) { return {-a.lo, a.hi}; }
inline D2 negate_high(D2 a) { return {a.lo, -a.hi}; }
inline D2 replace(D2 a, D2 b, int lanes) {
  return {(lanes & 1) != 0 ? b.lo : a.lo, (lanes & 2) != 0 ? b.hi : a.hi};
}

struct Mask {
  bool lo;
  bool hi;
};
inline Mask operator&(Mask a, Mask b) { return {a.lo && b.lo, a.hi && b.hi}; }
inline Mask operator|(Mask a, Mask b) { return {a.lo || b.lo, a.hi || b.hi}; }
inline Mask greater(D2 a, D2 b) { return {a.lo > b.lo, a.hi > b.hi}; }
inline Mask greater_equal(D2 a, D2 b) { return {a.lo >= b.lo, a.hi >= b.hi}; }
inline Mask none() { return {false, false}; }
inline bool all(Mask m) { return m.lo && m.hi; }
inline bool any(Mask m) { return m.lo || m.hi; }
#endif

}  // namespace edwards::lanes
