#pragma once

#include <cmath>
#include <cstdint>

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

}  // namespace edwards
