#pragma once

#include <cmath>
#include <cstdint>

#include "engine/geometry/lanes.h"

namespace edwards {

// sin and cos of one angle, for the vertex update of every body and step: the same bits on
// every x86-64 (plain double arithmetic, no FMA contraction under the project's flags) and
// about a third of libm's sincos, which also keeps a per-call branch on the argument's size.
// Reduction by pi/2 in three parts (Cody-Waite, fdlibm's split: k * part is exact for
// |k| < 2^20), then fdlibm's minimax kernels on [-pi/4, pi/4]. Error within 2 ulp of the true
// values for |a| < 8e5 (tests/unit/test_sin_cos.cpp); larger or non-finite angles go to libm.
inline void sin_cos(double a, double& s, double& c) {
  constexpr double kTwoOverPi = 6.36619772367581382433e-01;
  constexpr double kPio2Part1 = 1.57079632673412561417e+00;  // first 33 bits of pi/2
  constexpr double kPio2Part2 = 6.07710050630396597660e-11;  // next 33 bits
  constexpr double kPio2Part3 = 2.02226624879595063154e-21;  // the rest
  constexpr double kRoundShift = 6755399441055744.0;         // 1.5 * 2^52: rounds to integer
  if (!(std::abs(a) < 8.0e5)) {
    s = std::sin(a);
    c = std::cos(a);
    return;
  }
  const double k = (a * kTwoOverPi + kRoundShift) - kRoundShift;
  const double r = ((a - k * kPio2Part1) - k * kPio2Part2) - k * kPio2Part3;
  const double z = r * r;
  const double sin_r =
      r + r * z *
              (-1.66666666666666324348e-01 +
               z * (8.33333333332248946124e-03 +
                    z * (-1.98412698298579493134e-04 +
                         z * (2.75573137070700676789e-06 + z * (-2.50507602534068634195e-08 +
                                                                z * 1.58969099521155010221e-10)))));
  const double p =
      z * z *
      (4.16666666666666019037e-02 +
       z * (-1.38888888888741095749e-03 +
            z * (2.48015872894767294178e-05 +
                 z * (-2.75573143513906633035e-07 +
                      z * (2.08757232129817482790e-09 + z * -1.13596475577881948265e-11)))));
  const double hz = 0.5 * z;
  const double w = 1.0 - hz;
  const double cos_r = w + (((1.0 - w) - hz) + p);
  // The quadrant without branches: angles are random, so a switch would be mispredicted half
  // of the time. Multiplying by -1 is exact.
  const auto q = static_cast<std::int64_t>(k);
  const double pair[2] = {sin_r, cos_r};
  const double flip[2] = {1.0, -1.0};
  s = flip[(q >> 1) & 1] * pair[q & 1];
  c = flip[((q + 1) >> 1) & 1] * pair[(q + 1) & 1];
}

// sin_cos's constants, each twice (one per lane of sin_cos_2), in sin_cos.cpp: defined out of
// sight, they are read in place by the packed operations; visible, the compiler rebuilds each
// pair from one scalar (two instructions per constant).
alignas(16) extern const double kSinCosPairs[19][2];

// sin_cos of two angles at once, one per lane of D2 (engine/geometry/lanes.h): each lane takes
// sin_cos's operations in its order, so the results are its bits
// (SinCos.TwoLanesGiveTheBitsOfOne), at about half the instructions per angle.
inline void sin_cos_2(double a0, double a1, double s[2], double c[2]) {
  if (!(std::abs(a0) < 8.0e5) || !(std::abs(a1) < 8.0e5)) {
    sin_cos(a0, s[0], c[0]);
    sin_cos(a1, s[1], c[1]);
    return;
  }
  using namespace lanes;
  const auto K = [](int index) { return load_aligned(kSinCosPairs[index]); };
  const D2 a = pair(a0, a1);
  const D2 shifted = a * K(0) + K(1);  // k's integer in the low bits of the mantissa
  const D2 k = shifted - K(1);
  const D2 r = ((a - k * K(2)) - k * K(3)) - k * K(4);
  const D2 z = r * r;
  const D2 sin_r =
      r + r * z * (K(5) + z * (K(6) + z * (K(7) + z * (K(8) + z * (K(9) + z * K(10))))));
  const D2 p = z * z * (K(11) + z * (K(12) + z * (K(13) + z * (K(14) + z * (K(15) + z * K(16))))));
  const D2 hz = K(17) * z;
  const D2 w = K(18) - hz;
  const D2 cos_r = w + (((K(18) - w) - hz) + p);
#if defined(__SSE2__)
  // The quadrant in the lanes: the low two bits of k (two's complement) are those of
  // `shifted`'s pattern, as 1.5 * 2^52 is a multiple of 4 ulps there. sin_cos's factor -1 is
  // the sign bit flipped (the values are finite). q odd swaps sine and cosine; the sine's
  // sign is bit 1 of q, the cosine's bit 1 of q + 1, that is bit 1 xor bit 0.
  const __m128i bits = _mm_castpd_si128(shifted.v);
  const __m128i bit0 = _mm_slli_epi64(bits, 63);  // bit 0 of q in the sign's place
  const __m128i bit1 = _mm_slli_epi64(_mm_srli_epi64(bits, 1), 63);
  const __m128d odd = _mm_castsi128_pd(_mm_srai_epi32(_mm_shuffle_epi32(bit0, 0xF5), 31));
  const __m128d sin_sign = _mm_castsi128_pd(bit1);
  const __m128d cos_sign = _mm_castsi128_pd(_mm_xor_si128(bit1, bit0));
  const __m128d sv = _mm_or_pd(_mm_and_pd(odd, cos_r.v), _mm_andnot_pd(odd, sin_r.v));
  const __m128d cv = _mm_or_pd(_mm_and_pd(odd, sin_r.v), _mm_andnot_pd(odd, cos_r.v));
  _mm_storeu_pd(s, _mm_xor_pd(sv, sin_sign));
  _mm_storeu_pd(c, _mm_xor_pd(cv, cos_sign));
#else
  // The quadrant of each lane as in sin_cos.
  const double flip[2] = {1.0, -1.0};
  const double ks[2] = {low(k), high(k)};
  const double sins[2] = {low(sin_r), high(sin_r)};
  const double coss[2] = {low(cos_r), high(cos_r)};
  for (int lane = 0; lane < 2; ++lane) {
    const auto q = static_cast<std::int64_t>(ks[lane]);
    const double both[2] = {sins[lane], coss[lane]};
    s[lane] = flip[(q >> 1) & 1] * both[q & 1];
    c[lane] = flip[((q + 1) >> 1) & 1] * both[(q + 1) & 1];
  }
#endif
}

}  // namespace edwards
