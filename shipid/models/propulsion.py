"""Propeller and rudder terms of the Lagrangian model (MMG-style), linear in their coefficients.

Propeller (option ``propeller``):

* ``"none"`` — no propeller term: the hull's surge force includes the propeller (a campaign run at the
  self-propulsion point measures X ≈ 0 and cannot tell resistance from thrust);
* ``"thrust"`` — X_P = X_T·T with T the measured thrust (N, the campaign's ``thrust`` column; in a
  simulation the thrust input): X_T = 1 − t, t the thrust deduction;
* ``"kt"`` — X_P = X_T·T with the thrust computed from the rate n (1/s, the campaign's ``n`` column) by
  the open-water curve (MMG, Yasukawa & Yoshimura 2015):

      T = ρ n|n| D⁴ K_T(J),   J = u (1 − w)/(n D),   K_T = k₀ + k₁ J + k₂ J² (+ ...)

  with D, w and the k's from the model options or ``particulars.hull`` (``propeller_diameter``,
  ``wake_fraction``, ``KT``).  Below J = 0 and above the J where K_T = 0 the curve is not extrapolated:
  K_T⁺ = max(K_T, 0), so n = 0 gives no thrust.  A thrust input (what the simulators pass: they hold
  the rate and compute the thrust with the vessel file's propeller model) is added to it, so the same
  vessel file is driven either by n or by T — give one of the two, never both (a fit refuses both).

Rudder inflow (option ``rudder_inflow``):

* ``"u"`` — the rudder sees the ship's speed: regressors in u² (and, with a thrust term, the same in T:
  u_R² = u² + k·T, with k fitted or linked by :mod:`shipid.identify.autolinks`);
* ``"slipstream"`` — the MMG inflow velocity with the propeller slipstream (Yasukawa & Yoshimura 2015):

      u_R = ε u (1 − w) √( η [1 + κ (√(1 + 8 K_T/(π J²)) − 1)]² + (1 − η) ),   η = D/H_R

  written with the thrust, 8 K_T/(π J²) = 8 T/(ρ π D² u_A²) with u_A = (1 − w)|u|, so that it stays
  finite at u → 0 (bollard pull: u_R² → η κ² 8T/(ρπD²), the rudder still steers in the slipstream):

      u_R²/ε² = η (u_A + κ (V_P − u_A))² + (1 − η) u_A²,   V_P = √(u_A² + 8 T⁺/(ρ π D²))

  ε² is absorbed into the fitted coefficients.  κ (default 0.5, the MMG standard value) and
  η = D/H_R (H_R from ``hull.rudder_height`` or ``rudder_span``, or √(``rudder_area`` or ``AR`` times
  ``rudder_aspect_ratio``)) are set,
  not fitted: they enter nonlinearly.

The rudder's normal force F_N ∝ U_R² sin α_R with α_R = δ − atan(v_R/u_R) and v_R the lateral inflow
(straightened by the hull, ∝ v + x_R r) gives, with U_R ≈ u_R,
U_R² sin α_R ≈ u_R² sin δ − u_R v_R cos δ, projected as X_R = −(1 − t_R) F_N sin δ and
Y_R, N_R, K_R ∝ F_N cos δ:

    X:  u_R² sin²δ,  u_R v sinδ cosδ,  u_R r sinδ cosδ
    Y, K, N:  u_R² sinδ cosδ,  u_R² |sinδ| sinδ cosδ (low-aspect-ratio non-linear lift),
              u_R v sin²δ,  u_R r sin²δ

(u_R v cos²δ = u_R v − u_R v sin²δ: the δ-independent part is the hull's |u| v; only the sin²δ part
is a rudder term, excited by drift with rudder).  With ``rudder_inflow="u"`` the same terms use |u|
for u_R.  Every term is zero in the zero state and has the port/starboard symmetry (X even, Y/K/N odd
in v, r, δ, p, φ).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from shipid.models.base import Term

__all__ = ["PropulsionConstants", "propulsion_constants", "thrust_from_rate", "slipstream_inflow_squared",
           "propeller_terms", "rudder_terms", "PROPELLER_MODES", "RUDDER_INFLOWS", "DEFAULT_KAPPA", "N_EPS"]

PROPELLER_MODES = ("none", "thrust", "kt")
RUDDER_INFLOWS = ("u", "slipstream")
DEFAULT_KAPPA = 0.5
"""κ of the slipstream at the rudder when neither the options nor the hull data give one (MMG standard value,
KVLCC2: Yasukawa & Yoshimura 2015)."""
N_EPS = 1e-6
"""(1/s) regularises J = u_A/(|n| D) at n = 0 (where n|n| K_T⁺ → 0)."""


@dataclass(frozen=True)
class PropulsionConstants:
    """What the propeller and slipstream terms need (SI): D (m), w, η, κ, the K_T polynomial (constant
    first, in J = u(1 − w)/(nD)) and where each value came from."""

    diameter: float | None
    wake: float
    eta: float | None
    kappa: float
    kt: tuple | None
    sources: dict

    @property
    def kappa_given(self) -> bool:
        """Whether κ came from the options or the hull data (not the MMG standard value)."""
        return not self.sources.get("slipstream_kappa", "").startswith("MMG standard")

    def missing_for(self, propeller: str, inflow: str) -> list:
        """Names of the hull data a mode needs but the constants lack."""
        out = []
        if (propeller == "kt" or inflow == "slipstream") and not self.diameter:
            out.append("propeller_diameter")
        if propeller == "kt" and not self.kt:
            out.append("KT")
        if inflow == "slipstream" and not self.eta:
            out.append("rudder_height (or rudder_area and rudder_aspect_ratio)")
        return out


def _positive(value):
    try:
        value = float(value)
    except (TypeError, ValueError):
        return None
    return value if np.isfinite(value) and value > 0 else None


def propulsion_constants(options: dict, particulars) -> PropulsionConstants:
    """The constants of the propeller and slipstream terms: model options first, then ``particulars.hull``."""
    hull = dict(getattr(particulars, "hull", None) or {})
    sources = {}

    def pick(option, *keys):
        if options.get(option) is not None:
            sources[option] = "model option"
            return options[option]
        for key in keys:
            if hull.get(key) is not None:
                sources[option] = f"hull.{key}"
                return hull[key]
        return None

    D = _positive(pick("propeller_diameter", "propeller_diameter"))
    w_raw = pick("wake_fraction", "wake_fraction")
    w = float(w_raw) if w_raw is not None and 0.0 <= float(w_raw) < 1.0 else 0.0
    if w_raw is None:
        sources["wake_fraction"] = "none given: w = 0"
    kappa = _positive(pick("slipstream_kappa", "slipstream_kappa", "kappa"))
    if kappa is None:
        kappa = DEFAULT_KAPPA
        sources["slipstream_kappa"] = f"MMG standard value {DEFAULT_KAPPA}"
    eta = _positive(pick("rudder_eta", "rudder_eta"))
    if eta is None and D:
        height_key = next((k for k in ("rudder_height", "rudder_span") if _positive(hull.get(k))), None)
        area_key = next((k for k in ("rudder_area", "AR") if _positive(hull.get(k))), None)
        H = _positive(hull.get(height_key)) if height_key else None
        if H is None and area_key and _positive(hull.get("rudder_aspect_ratio")):
            H = float(np.sqrt(float(hull[area_key]) * float(hull["rudder_aspect_ratio"])))
            sources["rudder_eta"] = f"D/H_R, H_R = sqrt(hull.{area_key} * hull.rudder_aspect_ratio)"
        elif H is not None:
            sources["rudder_eta"] = f"D/hull.{height_key}"
        if H is not None:
            eta = min(D / H, 1.0)  # a propeller larger than the rudder: the whole rudder is in the slipstream
    kt = pick("kt", "KT")
    if kt is not None:
        kt = tuple(float(a) for a in kt)
        if len(kt) < 1 or not all(np.isfinite(kt)) or not kt[0] > 0:
            kt = None
    return PropulsionConstants(D, w, eta, float(kappa), kt, sources)


def _positive_part(x, ops):
    return 0.5 * (x + ops.abs(x))


def thrust_from_rate(n, u, c: PropulsionConstants, rho: float, ops):
    """T = ρ n|n| D⁴ K_T⁺(J) (N) from the rate ``n`` (1/s) and the surge speed ``u`` (m/s)."""
    D = c.diameter
    an = ops.abs(n)
    J = (1.0 - c.wake) * u * an / (D * (n * n + N_EPS**2))
    kt = 0.0 * J + c.kt[-1]
    for a in reversed(c.kt[:-1]):
        kt = kt * J + a
    return rho * D**4 * n * an * _positive_part(kt, ops)


def slipstream_inflow_squared(u, T, c: PropulsionConstants, rho: float, ops):
    """u_R²/ε² (m²/s²) of the MMG inflow with the slipstream, from u (m/s) and the thrust T (N)."""
    uA = (1.0 - c.wake) * ops.abs(u)
    VP = ops.sqrt(uA * uA + 8.0 * _positive_part(T, ops) / (rho * np.pi * c.diameter**2))
    jet = uA + c.kappa * (VP - uA)
    return c.eta * jet * jet + (1.0 - c.eta) * uA * uA


def _t(name, dof, formula, powers, fn, group, sign=0):
    return Term(name, (dof,), lambda k, ops, fn=fn: (fn(k, ops),), (formula,), powers, group, sign)


def propeller_terms(mode: str) -> list:
    """X_T·T (thrust measured, or from n by K_T); k.T_prop is set by the model's transform."""
    if mode == "none":
        return []
    formula = "T" if mode == "thrust" else "T(n, u) = ρ n|n| D⁴ K_T⁺(J)"
    return [_t("XT", "X", formula, {"thrust": 1}, lambda k, o: k.T_prop, "propeller", +1)]


def rudder_terms(side, inflow: str, thrust: bool, drift: bool) -> list:
    """The rudder terms (see the module text); k.uR2 (u_R², m²/s²) and k.uR are set by the transform.

    side : the sway-like DOFs ("Y", "N") or ("Y", "K", "N"); inflow : "u" or "slipstream";
    thrust : with ``inflow="u"``, add the thrust twins of the lift terms (T sin²δ, T sinδcosδ);
    drift : add the drift-rudder terms from the rudder's angle of attack.
    """
    sd = lambda o, k: o.sin(k.delta)  # noqa: E731
    cd = lambda o, k: o.cos(k.delta)  # noqa: E731
    terms = []
    if inflow == "slipstream":
        names = {"dd": "XRdd", "d": "{d}Rd", "add": "{d}Radd", "vd": "XRvd", "rd": "XRrd", "vdd": "{d}Rvdd", "rdd": "{d}Rrdd"}
        sq, lin, powers2, powers1 = "u_R²", "u_R", {"u": 2}, {"u": 1}
    else:
        names = {"dd": "Xuudd", "d": "{d}uud", "add": "{d}uuadd", "vd": "Xauvd", "rd": "Xaurd", "vdd": "{d}auvdd",
                 "rdd": "{d}aurdd"}
        sq, lin, powers2, powers1 = "u²", "|u|", {"u": 2}, {"u": 1}
    terms.append(_t(names["dd"], "X", f"{sq} sin²δ", powers2, lambda k, o: k.uR2 * sd(o, k) ** 2, "rudder"))
    if thrust and inflow == "u":
        terms.append(_t("XTdd", "X", "T sin²δ", {"thrust": 1}, lambda k, o: k.thrust * sd(o, k) ** 2, "rudder"))
    if drift:
        terms += [
            _t(names["vd"], "X", f"{lin} v sinδ cosδ", {**powers1, "v": 1}, lambda k, o: k.uR * k.v * sd(o, k) * cd(o, k), "rudder"),
            _t(names["rd"], "X", f"{lin} r sinδ cosδ", {**powers1, "r": 1}, lambda k, o: k.uR * k.r * sd(o, k) * cd(o, k), "rudder"),
        ]
    for d in side:
        terms += [
            _t(names["d"].format(d=d), d, f"{sq} sinδ cosδ", powers2, lambda k, o: k.uR2 * sd(o, k) * cd(o, k), "rudder"),
            _t(names["add"].format(d=d), d, f"{sq} |sinδ| sinδ cosδ", powers2,
               lambda k, o: k.uR2 * o.abs(sd(o, k)) * sd(o, k) * cd(o, k), "rudder"),
        ]
        if thrust and inflow == "u":
            terms.append(_t(f"{d}Td", d, "T sinδ cosδ", {"thrust": 1}, lambda k, o: k.thrust * sd(o, k) * cd(o, k), "rudder"))
        if drift:
            terms += [
                _t(names["vdd"].format(d=d), d, f"{lin} v sin²δ", {**powers1, "v": 1}, lambda k, o: k.uR * k.v * sd(o, k) ** 2, "rudder"),
                _t(names["rdd"].format(d=d), d, f"{lin} r sin²δ", {**powers1, "r": 1}, lambda k, o: k.uR * k.r * sd(o, k) ** 2, "rudder"),
            ]
    return terms
