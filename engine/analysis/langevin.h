// The Langevin function and its relatives, as they enter the ideal-quadron solution
// (paper, eqs. (meanvolumeideal), (phiidealquadr)):
//   1/β - Δ coth(βΔ) = -Δ L(βΔ),  L(x) = coth x - 1/x.
// Each uses its Taylor series near x = 0, where the closed form cancels catastrophically.
#pragma once

namespace edwards::analysis {

/// L(x) = coth x - 1/x; odd, in (-1, 1).
double langevin(double x);

/// L'(x) = 1/x² - 1/sinh² x; even, in (0, 1/3].
double langevin_derivative(double x);

/// ln(sinh x / x); even, >= 0. (ln Z per cell up to terms linear in β, eq. (iqZ).)
double log_sinhc(double x);

/// The x with L(x) = y, for |y| < 1 (Newton on a bracketed interval).
double inverse_langevin(double y);

}  // namespace edwards::analysis
