"""Tap series drawn from one ideal-quadron ensemble: the null hypothesis of protocol
independence made concrete (`scripts/paper_study.py null`, docs/reproduction.md).

The ideal-quadron model (paper, eq. (phiidealquadr)) is N z̄ independent quadrons whose volumes
each range uniformly over an interval of width 2Δ_q, weighted by e^(−β v). Its mean,
  1/φ̄ = 1/φ_rlp − (1/Δ_φ) L(β Δ_q),  L(x) = coth x − 1/x,  Δ_q = V_g (1/Δ_φ) / (N z̄),
is the curve `edwards analyze` fits. Every series drawn here from one ensemble (one N z̄, one
Δ_q) at its own β is, by construction, on one β(φ̄) curve: what the protocol-independence test
must not reject more often than its level. Taps are independent (the study's τ_int is 0.5–0.8).
"""
import math


class QuadronEnsemble:
    def __init__(self, nz_over_vg, grain_area, phi_rlp, phi_rcp):
        if not (nz_over_vg > 0 and grain_area > 0 and 0 < phi_rlp < phi_rcp):
            raise ValueError(f"QuadronEnsemble: nz_over_vg {nz_over_vg}, grain_area {grain_area}, "
                             f"phi_rlp {phi_rlp}, phi_rcp {phi_rcp}: need positive values and "
                             "phi_rlp < phi_rcp")
        self.grain_area = grain_area
        self.phi_rlp = phi_rlp
        self.inverse_delta_phi = 1.0 / phi_rlp - 1.0 / phi_rcp
        # N z̄ is a count: the nearest whole number (≥ 1), Δ_q chosen so that the extremes of
        # 1/φ are the model's 1/φ_rcp and the β = 0 mean its 1/φ_rlp.
        self.quadrons = max(1, round(nz_over_vg * grain_area))
        self.half_width = grain_area * self.inverse_delta_phi / self.quadrons

    def nz_over_vg(self):
        return self.quadrons / self.grain_area

    def quadron_volume(self, beta, rng):
        """One quadron's volume about its β = 0 mean: density ∝ e^(−β v) on [−Δ_q, Δ_q], by the
        inverse of its distribution function."""
        x = beta * self.half_width
        u = rng.random()
        if abs(x) < 1e-9:
            return self.half_width * (2.0 * u - 1.0)
        ex, emx = math.exp(x), math.exp(-x)
        return -math.log(ex - u * (ex - emx)) / beta

    def sample_phi(self, beta, rng):
        v = self.grain_area / self.phi_rlp
        v += math.fsum(self.quadron_volume(beta, rng) for _ in range(self.quadrons))
        return self.grain_area / v

    def mean_volume(self, beta):
        """E[V] = V_g/φ_rlp − N z̄ Δ_q L(β Δ_q); V_g times eq. (phiidealquadr)'s 1/φ̄."""
        x = beta * self.half_width
        lang = x / 3.0 if abs(x) < 1e-6 else 1.0 / math.tanh(x) - 1.0 / x
        return self.grain_area / self.phi_rlp - self.quadrons * self.half_width * lang

    def volume_variance(self, beta):
        """Var V = N z̄ Δ_q² L'(β Δ_q), L'(x) = 1/x² − 1/sinh² x (−∂E[V]/∂β: eq.
        (volflukbetarelation))."""
        x = beta * self.half_width
        dlang = 1.0 / 3.0 if abs(x) < 1e-4 else 1.0 / x**2 - 1.0 / math.sinh(x) ** 2
        return self.quadrons * self.half_width**2 * dlang


def write_series(path, phis):
    """A tap CSV with the columns `edwards analyze` reads (tap, phi)."""
    with open(path, "w") as f:
        f.write("tap,phi\n")
        for i, phi in enumerate(phis, 1):
            f.write(f"{i},{phi!r}\n")
