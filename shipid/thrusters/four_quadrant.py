"""Four-quadrant propeller characteristics as Fourier series in the hydrodynamic pitch angle β.

    β = atan2(Va, 0.7·π·n·D),   V_0.7² = Va² + (0.7·π·n·D)²
    C_T(β) = Σ_k A_T(k) cos kβ + B_T(k) sin kβ,   C_Q likewise
    T = C_T·½ρ·V_0.7²·πR²,   Q = C_Q·½ρ·V_0.7²·πR²·D     (R = D/2; N, N·m)

At Va = 0 (bollard) this is T = K_T0·ρ·n²·D⁴ with K_T0 = C_T(0)·(π/8)(0.7π)² (ahead, n > 0) and the reverse
K_T0r = −C_T(π)·(π/8)(0.7π)² (n < 0).  β runs over all four quadrants: ahead with inflow (0..90°), braking
(90..180°, n < 0 with Va > 0), astern (180..270°), and ahead against inflow (−90..0°).

The default set (:data:`SMOGELI`) is the 21-term set labelled "Thruster values from Smogeli2006" in
NTNU-MCS/MarPowSim ``Example/DrillingRigMSStoolbox/Files/thrusterInit.m`` (a ducted DP thruster,
D = 4 m, K_T0 = 0.445, K_Q0 = 0.0666, K_T0r = 0.347, K_Q0r = 0.0628; transcribed in
shared/reference/dp-capability-and-simulation.md §5).  It is used non-dimensionally for every thruster
with a diameter, scaled by that diameter.

For the symbolic step the series is not evaluated with trigonometric calls: with c = cos β and s = sin β
(available from the velocities without atan2), cos kβ = T_k(c) and sin kβ = s·U_{k−1}(c), so
C_T = P(c) + s·Q(c) with two ordinary polynomials evaluated by Horner's rule (about 4 instructions per
degree).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.polynomial import chebyshev as npcheb

__all__ = ["FourQuadrant", "SMOGELI", "BOLLARD_FACTOR"]

# K_T = C_T·(π/8)(0.7π)² at Va = 0: from T = C_T·½ρ(0.7πnD)²·πD²/4
BOLLARD_FACTOR = math.pi / 8.0 * (0.7 * math.pi) ** 2

_A_T = (2.5350e-02, 1.7820e-01, 1.4674e-02, 2.8054e-02, -1.6328e-02, -5.3041e-02, 6.0605e-04, 3.6823e-02,
        -2.5429e-03, -1.7680e-02, 2.7331e-03, 2.1436e-02, -2.4782e-03, 1.2317e-03, 5.0980e-03, 7.8076e-03,
        -3.7816e-03, 3.5353e-03, 5.3014e-03, 2.1940e-03, -2.8306e-03)
_B_T = (0.0, -7.4777e-01, -1.3822e-02, 1.0077e-01, -1.1318e-02, 4.7186e-02, 1.0666e-02, -9.0239e-03,
        -7.8452e-03, 2.3941e-02, 8.0787e-03, -1.4942e-04, -3.1925e-03, 9.2620e-03, 1.5527e-03, -6.5683e-03,
        -6.1655e-04, 5.1033e-03, -6.0263e-04, -8.2244e-03, -6.3789e-04)
_A_Q = (2.4645e-03, 2.6718e-02, 1.6056e-03, 6.5822e-03, -2.2497e-03, -7.8062e-03, 2.4126e-04, 6.1475e-03,
        -1.6065e-03, -3.3291e-03, 1.2311e-03, 3.1123e-03, -1.2559e-03, 1.3948e-03, 8.8397e-04, 5.0358e-05,
        -7.9990e-04, 1.3345e-03, 1.1928e-03, -1.3556e-04, -7.0825e-04)
_B_Q = (0.0, -1.1081e-01, 1.5909e-04, 1.6455e-02, -2.0601e-03, 8.5343e-03, 8.7856e-04, -3.1327e-03,
        -9.6650e-04, 4.3190e-03, 1.2453e-03, 9.5986e-05, -7.9986e-04, 1.5073e-03, 2.4595e-04, -1.6918e-03,
        5.1603e-04, 1.1504e-03, -4.7976e-04, -1.4566e-03, 2.3280e-04)


def _sine_poly(b: np.ndarray) -> np.ndarray:
    """Monomial coefficients q (ascending) with Σ_{k≥1} b_k sin kβ = sin β · q(cos β)."""
    out = np.zeros(max(len(b) - 1, 1))
    u_prev, u = np.array([0.0]), np.array([1.0])           # U_{-1}, U_0
    for k in range(1, len(b)):
        out[: len(u)] += b[k] * u
        u_next = np.zeros(len(u) + 1)
        u_next[1:] += 2.0 * u
        u_next[: len(u_prev)] -= u_prev
        u_prev, u = u, u_next
    return out


def _horner(coeffs: np.ndarray, x):
    acc = float(coeffs[-1])
    for c in coeffs[-2::-1]:
        acc = acc * x + float(c)
    return acc


@dataclass(frozen=True)
class FourQuadrant:
    """A four-quadrant set: Fourier coefficients (k = 0..N) of C_T and C_Q in β (rad)."""

    a_t: tuple
    b_t: tuple
    a_q: tuple
    b_q: tuple
    name: str = "user"

    def __post_init__(self):
        lens = {len(self.a_t), len(self.b_t), len(self.a_q), len(self.b_q)}
        if len(lens) != 1 or min(lens) < 2:
            raise ValueError("four-quadrant arrays A_T, B_T, A_Q, B_Q must have one common length ≥ 2")
        arrays = [np.asarray(v, float) for v in (self.a_t, self.b_t, self.a_q, self.b_q)]
        if not all(np.all(np.isfinite(a)) for a in arrays):
            raise ValueError("four-quadrant coefficients must be finite")
        if self.kt0 <= 0 or self.kt0_reverse <= 0:
            raise ValueError("a four-quadrant set must give positive bollard thrust ahead (β = 0) and astern (β = π)")

    # -------------------------------------------------------------- numpy
    def ct(self, beta) -> np.ndarray:
        """C_T(β) (β in rad, any quadrant)."""
        return self._series(self.a_t, self.b_t, beta)

    def cq(self, beta) -> np.ndarray:
        """C_Q(β)."""
        return self._series(self.a_q, self.b_q, beta)

    @staticmethod
    def _series(a, b, beta):
        beta = np.asarray(beta, float)[..., None]
        k = np.arange(len(a))
        return (np.asarray(a) * np.cos(k * beta) + np.asarray(b) * np.sin(k * beta)).sum(axis=-1)

    # the bollard values come from the same polynomials the symbolic step evaluates, so that the shaft
    # speed found from them gives the commanded thrust back to rounding (the series agrees to ~1e-11)
    @property
    def kt0(self) -> float:
        """Bollard thrust coefficient ahead, K_T(J = 0) = C_T(0)·(π/8)(0.7π)²."""
        return float(self.coefficients(1.0, 0.0, torque=False)[0]) * BOLLARD_FACTOR

    @property
    def kt0_reverse(self) -> float:
        """Bollard thrust coefficient astern (positive number): −C_T(π)·(π/8)(0.7π)²."""
        return -float(self.coefficients(-1.0, 0.0, torque=False)[0]) * BOLLARD_FACTOR

    @property
    def kq0(self) -> float:
        return float(self.coefficients(1.0, 0.0)[1]) * BOLLARD_FACTOR

    @property
    def kq0_reverse(self) -> float:
        return -float(self.coefficients(-1.0, 0.0)[1]) * BOLLARD_FACTOR

    def rps_for_bollard(self, thrust, rho: float, diameter: float):
        """Shaft speed n (1/s, signed) that gives ``thrust`` (N, signed) at Va = 0 (numpy or SX)."""
        import casadi as ca

        if isinstance(thrust, (ca.SX, ca.MX)):
            k = ca.if_else(thrust >= 0, self.kt0, self.kt0_reverse)
            mag = ca.sqrt(ca.fabs(thrust) / (k * rho * diameter ** 4))
            return ca.if_else(thrust >= 0, mag, -mag)
        thrust = np.asarray(thrust, float)
        k = np.where(thrust >= 0, self.kt0, self.kt0_reverse)
        return np.sign(thrust) * np.sqrt(np.abs(thrust) / (k * rho * diameter ** 4))

    def thrust_torque(self, n, va, rho: float, diameter: float):
        """Open-water (T N, Q N·m) at shaft speed ``n`` (1/s) and advance speed ``va`` (m/s), numpy."""
        n, va = np.asarray(n, float), np.asarray(va, float)
        w = 0.7 * math.pi * n * diameter
        beta = np.arctan2(va, w)
        q = 0.5 * rho * (va * va + w * w) * math.pi * diameter ** 2 / 4.0
        return self.ct(beta) * q, self.cq(beta) * q * diameter

    # -------------------------------------------------------------- symbolic
    def _polys(self):
        cache = self.__dict__.get("_poly_cache")
        if cache is None:
            cache = (npcheb.cheb2poly(np.asarray(self.a_t, float)), _sine_poly(np.asarray(self.b_t, float)),
                     npcheb.cheb2poly(np.asarray(self.a_q, float)), _sine_poly(np.asarray(self.b_q, float)))
            object.__setattr__(self, "_poly_cache", cache)
        return cache

    def coefficients(self, cos_beta, sin_beta, torque: bool = True):
        """(C_T, C_Q) from cos β and sin β (SX or float), by two polynomials in cos β each; C_Q is None
        when ``torque`` is False."""
        pt, qt, pq, qq = self._polys()
        ct = _horner(pt, cos_beta) + sin_beta * _horner(qt, cos_beta)
        cq = _horner(pq, cos_beta) + sin_beta * _horner(qq, cos_beta) if torque else None
        return ct, cq


SMOGELI = FourQuadrant(_A_T, _B_T, _A_Q, _B_Q, name="Smogeli (2006) via NTNU-MCS/MarPowSim thrusterInit.m")
