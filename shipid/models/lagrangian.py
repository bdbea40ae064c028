"""The Lagrangian low-aspect-ratio manoeuvring model of Ross, Perez & Fossen (dimensional, SI).

τ_H = −M_A ν̇ − C_A(ν)ν − D(ν)ν − g(η)   (paper eq. 28)

* added mass M_A (7 coefficients, symmetric) and its Coriolis-centripetal forces from Kirchhoff's
  equations (eqs. 4-5, 29-32): each added-mass coefficient is ONE parameter whose regressor spans
  X, Y, K and N (acceleration and Coriolis parts together);
* lift and drag of the hull as a low-aspect-ratio wing (eqs. 12-15);
* cross-flow drag (eqs. 18-20), by default as the strip integral Norrbin's |v|v, |r|v, |v|r, |r|r approximate
  (option ``crossflow``, below);
* roll as dihedral: X v²φ², Y/K/N u v φ² (eqs. 21-27; see model-equations notes on the X term);
* linear and cubic roll damping, hydrostatic restoring ρ g ∇ GM sin φ from the particulars (not fitted);
* a low-speed linear drag that fades with speed, X_lin e^(−aU) u, Y_lin e^(−aU) v, N_lin e^(−aU) r
  (paper sec. 3.4.1), so the model stays dissipative and exponentially convergent as U → 0.

Speed scaling of the cubic terms (option ``cubic``).  The paper's derivation integrates sectional lift and
drag ½ρU(x)² C(β(x)) with sin β(x) = (v + x r)/U; the induced drag C_Dββ sin²β projected on the body axes
gives −D sin β ∝ (v + x r)³/U in Y, K, N and −D cos β ∝ (v + x r)² u/U in X — the prime system's
Y' = Y'vvv v'³ … made dimensional (½ρL²U²·(v/U)³ = ½ρL² v³/U).  The paper prints v³, r³, v²r, r²v and
uv², urv, ur² without the 1/U, so a fit at PMM speeds extrapolates them wrongly in speed and yaw rate.
``cubic="over_U"`` (default) writes them as the derivation and the prime system imply, with 1/U replaced by
g = U_e³/(U_e⁴ + U_t⁴): U_e = √(u² + v² + (rL/2)² + ε²) is the rms flow speed at bow and stern (U to 1 % at
PMM yaw rates r' ≤ 0.3, |r|L/2 for a hull turning at rest, where the cubic terms become quadratic yaw
damping) and U_t = ``transition``·U0; g is 1/U_e to 0.2 % above 5 U_t (half the nominal speed; 6 % off at 2 U_t),
at most 0.57/U_t, and → 0 at rest
(lift needs forward speed), so the model stays finite at DP speeds.  ``cubic="plain"`` keeps the printed
polynomial (vessel files of earlier versions).

Cross-flow drag (option ``crossflow``).  ``"strip"`` (default) integrates −½ρ C_D T(x) |v + x r|(v + x r) over
the length with the lateral area linear in x, T₀ + T₁ x/L (Hooft 1994): Y and K get J₀, J₁, N gets J₁, J₂
(J_m = ∫(x/L)^m |v + xr|(v + xr) dx/L, :func:`crossflow_integrals`): one coefficient ties the drag in drift
(J₀ = |v|v), in yaw (J₁ ∝ |r|r) and in combined motion.  Norrbin's four separate terms per DOF
(``"norrbin"``, as printed) leave the yaw derivative at zero drift to a split a campaign without pure yaw
cannot make: the Mariner campaign with its pure-yaw runs held out gave Y R² −3.2 (|v|r against v²r, fitted
from two drift levels).  The same goes for the large-drift force: |u|v (lift, U² sin β cos β), |v|v
(cross-flow, U² sin²β) and v³/U (induced drag, U² sin³β) all scale as U² at a given drift angle, so static
drift runs separate them only through the drift angles, and with two or three of them below the range to
predict the split is noise (KVLCC2 hull, drift ≤ 10° fitted, 20°–30° predicted: Y R² −10⁵).  By
low-aspect-ratio theory the induced drag is an order below the cross-flow drag (C_Di = C_L²/(πA), A = 2T/L ≈
0.1), so by default the cross-flow drag carries the large-drift force and v³/U is left out (``sway_cubic``
adds it); the yaw-coupled cubic terms stay (harmonic yaw runs sweep r within each run).

Physical signs (Term.sign; the default estimator imposes them where they cost nothing in-sample): the
induced drag integrated over the length makes its even-moment terms ≤ 0 — Y_vvv, Y_rrv (r²v), N_vvr (v²r),
N_rrr — and the cross-flow drag Y_cf0, N_cf1 (the T₀ terms) ≤ 0; in X the induced drag u v²/U, u r²/U ≤ 0 and the forward
suction of the lift σ(u) v² ≥ 0; the resistance |u|u ≤ 0 only when the propeller is a term of its own.

Extensions beyond the paper, each an option:
* ``rudder``: low-aspect-ratio rudder lift F_N ∝ u_R² sin α_R (C_Lα sin δ + C_nl |sin δ| sin δ), projected on
  the body axes (X ∝ sin²δ, Y/K/N ∝ sin δ cos δ), with ``rudder_drift`` the drift-rudder terms of the angle of
  attack α_R = δ − atan(v_R/u_R) (X: u_R v sinδcosδ, u_R r sinδcosδ; Y/K/N: u_R v sin²δ, u_R r sin²δ);
  ``rudder_inflow``: "u" (u_R = |u|, plus the thrust twins T sin²δ, T sinδcosδ when thrust is measured) or
  "slipstream" (the MMG inflow with the propeller slipstream, from u and the thrust);
* ``propeller``: "none", "thrust" (X_T·T, T measured; the legacy option ``thrust=True``) or "kt" (the
  thrust from the rate n by the open-water curve K_T(J)); see :mod:`shipid.models.propulsion`;
* ``heel``: heeled-hull resistance u²φ² in X, asymmetry and roll-rate lift u²φ, v²φ, |u|p in Y, K and N
  (the Son & Nomoto Xφφ, Yφ, Yvvφ, Yp terms in dimensional form).
In the lift terms u enters as |u| (identical at forward speed) so that a current from astern still gives
lift that opposes the cross flow; surge drag is |u|u so it opposes the motion both ways; the longitudinal
component of the lift (Xvv, Xrr, Xvr, Xvvφφ) carries σ(u) = u/√(u² + u_t²), u_t = ``transition``·U0, which is
1 to within 1.5 % at PMM speeds and makes it fade in a beam current and act along the flow from astern
(DP current loads).
"""
from __future__ import annotations

import numpy as np

from shipid.errors import ModelSpecError
from shipid.kinetics import ADDED_MASS_ENTRIES, added_mass_matrix, inertial_force
from shipid.models.base import ManoeuvringModel, NumpyOps, Term
from shipid.models.propulsion import (PROPELLER_MODES, RUDDER_INFLOWS, propeller_terms, propulsion_constants, rudder_terms,
                                      slipstream_inflow_squared, thrust_from_rate)

__all__ = ["LagrangianModel", "crossflow_integrals"]

_ROLL_ADDED_MASS = ("Ypdot", "Kpdot", "Krdot")
# Gauss-Legendre nodes on [0, ½] of a 32-node rule on [−½, ½] (its nodes come in pairs ±x) for the strip
# integrals: their integrand is C¹ with one kink of the second derivative (where v + x r = 0), which 32
# nodes integrate to 1e-5 of the integral's scale; summed in pairs, the odd moments are exactly 0 at r = 0
_NODES, _WEIGHTS = np.polynomial.legendre.leggauss(32)
_NODES, _WEIGHTS = 0.5 * _NODES[_NODES > 0], 0.5 * _WEIGHTS[_NODES > 0]


def crossflow_integrals(v, r, L: float, highest: int = 2, ops=NumpyOps) -> list:
    """J_m = (1/L) ∫_{−L/2}^{L/2} (x/L)^m |v + x r|(v + x r) dx (m²/s²) for m = 0 … ``highest``, for sway
    velocity v (m/s) and yaw rate r (rad/s): the cross-flow drag of strip theory with a lateral area
    polynomial in x (J₀ = |v|v at r = 0, J₁ = |r|r L²/32 at v = 0; the odd J_m are exactly 0 at r = 0, the
    even ones at v = 0).  Vectorised over samples, one pass per node pair; works with casadi symbols too."""
    out = [0.0 * v for _ in range(highest + 1)]
    for xi, wi in zip(_NODES, _WEIGHTS):
        ahead, astern = v + (xi * L) * r, v - (xi * L) * r
        fa, fb = ops.abs(ahead) * ahead, ops.abs(astern) * astern
        even, odd = fa + fb, fa - fb
        for m in range(highest + 1):
            out[m] = out[m] + (wi * xi**m) * (odd if m % 2 else even)
    return out


def _added_mass_term(name: str) -> Term:
    unit_matrix = -added_mass_matrix({name: 1.0})  # M_A for the derivative = 1

    def regressor(k, ops):
        # τ_A = −(M_A ν̇ + C_A ν) = Σ θ_k (E_k ν̇ + C_Ek ν) with M_A = −Σ θ_k E_k
        return inertial_force(unit_matrix, k.u, k.v, k.p, k.r, k.udot, k.vdot, k.pdot, k.rdot)

    formulas = {  # the regressor of each derivative in X, Y, K, N (checked symbolically with casadi)
        "Xudot": ("u̇", "u r", "0", "−u v"),
        "Yvdot": ("−v r", "v̇", "0", "u v"),
        "Ypdot": ("−p r", "ṗ", "v̇", "u p"),
        "Yrdot": ("−r²", "ṙ", "0", "v̇ + u r"),
        "Kpdot": ("0", "0", "ṗ", "0"),
        "Krdot": ("0", "0", "ṙ", "ṗ"),
        "Nrdot": ("0", "0", "0", "ṙ"),
    }[name]
    accel = {"Xudot": "udot", "Yvdot": "vdot", "Ypdot": "pdot", "Yrdot": "rdot", "Kpdot": "pdot", "Krdot": "rdot", "Nrdot": "rdot"}[name]
    # diagonal added masses are positive (derivative ≤ 0); the couplings may have either sign
    sign = -1 if name in ("Xudot", "Yvdot", "Kpdot", "Nrdot") else 0
    return Term(name, ("X", "Y", "K", "N"), regressor, formulas, powers={accel: 1}, group="added mass", sign=sign)


def _t(name, dof, formula, powers, fn, group, sign=0):
    return Term(name, (dof,), lambda k, ops, fn=fn: (fn(k, ops),), (formula,), powers, group, sign)


class LagrangianModel(ManoeuvringModel):
    """Ross-Perez-Fossen model.

    Parameters
    ----------
    dofs : ("X","Y","K","N") or ("X","Y","N") (then roll terms and roll added masses are left out).
    rudder, thrust : include rudder / measured-thrust terms (set from the campaign when None; ``thrust=True``
        is ``propeller="thrust"``).
    propeller : "none", "thrust" (X_T·T, T measured) or "kt" (T from the rate n by the open-water curve K_T(J));
        None: "thrust" when ``thrust`` else "none".
    rudder_inflow : "u" (the rudder sees |u|) or "slipstream" (MMG u_R with the propeller slipstream; needs the
        thrust — measured or from n — the propeller diameter and η = D/H_R).
    rudder_drift : add the drift-rudder terms of the rudder's angle of attack (u_R v, u_R r with sinδcosδ, sin²δ).
    cubic : "over_U" (default: the cubic lift-and-drag terms scale as 1/U, as the derivation and the prime system
        imply, fading below the transition speed) or "plain" (v³, r³, u v², … as printed in the paper).
    crossflow : "strip" (default: the cross-flow drag as strip integrals J_m = ∫(x/L)^m |v + x r|(v + x r) dx/L over
        −L/2 ≤ x ≤ L/2: J₀, J₁ in Y and K, J₁, J₂ in N) or "norrbin" (its four-term expansion |v|v, |r|v, |v|r, |r|r
        in each DOF, as printed).
    sway_cubic : also the induced drag of pure sway, v³/U in Y, K, N (with ``crossflow="strip"``; always with
        "norrbin").  Off by default: the strip cross-flow drag carries the large-drift force, and static drift
        runs cannot tell v³/U from it (see the module text).
    propeller_diameter (m), wake_fraction, rudder_eta (D/H_R), slipstream_kappa, kt (K_T coefficients in
        J = u(1 − w)/(nD), constant first) : the propulsion constants; None: from ``particulars.hull``
        (``propeller_diameter``, ``wake_fraction``, ``rudder_height`` or ``rudder_area``·``rudder_aspect_ratio``,
        ``slipstream_kappa``, ``KT``), κ = 0.5 and w = 0 when not given.
    heel : include the heeled-hull terms (4 DOF only).
    low_speed : how the low-speed linear drag is obtained, since forward-speed PMM runs hardly see it:
        "match" (default) — set after the fit so that at the transition speed U_t = ``transition``·U0
        the linear term alone equals the identified drag of the model there (surge |u|u … at u = U_t,
        sway at v = U_t, yaw at r = 2U_t/L, with zero forward speed), i.e. the model's own drag
        continued linearly to U = 0; "set" — from time constants, X_lin = −m/T_u, Y_lin = −m/T_v,
        N_lin = −I_z/T_r; "fit" — fitted (needs slow runs), with the decay constant by NonlinearLS.
    decay : the decay constant a (s/m) of the low-speed drag; None: 2 ln(100)/U0, so that 1 % is left at
        half the nominal speed and the set term does not bias the forward-speed fit (at 1 m/s in DP it
        still gives most of its value).
    time_constants : (T_u, T_v, T_r) in s for ``low_speed="set"``.
    transition : U_t / U0, the transition speed of ``low_speed="match"``, of σ(u) and of the 1/U fade.
    dihedral_x : "vvphiphi" (the derivation's v²φ²), "uvphiphi" (eq. 29 as printed) or "both".
    """

    kind = "lagrangian"
    valid_at_low_speed = True
    # at U → 0 only these remain to damp roll and the linear motions: a fit that makes one of them
    # positive would put energy into the ship in DP, so every estimator holds them at ≤ 0
    dissipative_terms = ("Kp", "Kppp", "Xlin", "Ylin", "Nlin")
    #: the options a spec written before they existed had (their terms as then): see :meth:`legacy_options`
    LEGACY = {"cubic": "plain", "rudder_drift": False, "rudder_inflow": "u", "crossflow": "norrbin", "sway_cubic": True}
    PROPULSION_KEYS = ("propeller_diameter", "wake_fraction", "rudder_eta", "slipstream_kappa", "kt")

    @classmethod
    def legacy_options(cls, options: dict) -> dict:
        """Options of a spec (vessel file) written before ``cubic``, ``crossflow``, ``sway_cubic``,
        ``rudder_inflow`` and ``rudder_drift`` existed (it has none of them): they take the values that
        reproduce its terms, so such a file evaluates bit for bit as when it was written."""
        out = dict(options)
        if "cubic" not in out:
            for key, value in cls.LEGACY.items():
                out.setdefault(key, value)
        return out

    def _check_options(self, options):
        opts = {
            "rudder": False, "thrust": False, "propeller": None, "rudder_inflow": "u", "rudder_drift": True,
            "cubic": "over_U", "crossflow": "strip", "sway_cubic": False, "heel": True, "low_speed": "match", "decay": None,
            "time_constants": [120.0, 120.0, 60.0], "dihedral_x": "vvphiphi", "transition": 0.1,
            **{key: None for key in self.PROPULSION_KEYS},
        }
        unknown = set(options) - set(opts)
        if unknown:
            raise TypeError(f"unknown option(s) for the lagrangian model: {sorted(unknown)}")
        opts.update({k: v for k, v in options.items() if v is not None or k == "decay"})
        for key in ("rudder", "thrust", "heel", "rudder_drift", "sway_cubic"):
            if not isinstance(opts[key], bool):
                raise TypeError(f"option {key} must be true or false, got {opts[key]!r}")
        if opts["decay"] is not None and (isinstance(opts["decay"], bool) or not isinstance(opts["decay"], (int, float))
                                          or not opts["decay"] > 0):
            raise ValueError(f"the decay constant must be a positive number (s/m), got {opts['decay']!r}")
        if opts["low_speed"] not in ("match", "set", "fit"):
            raise ValueError("low_speed must be 'match', 'set' or 'fit'")
        opts["transition"] = float(opts["transition"])
        if not opts["transition"] > 0:
            raise ValueError("the transition speed ratio must be positive")
        if opts["dihedral_x"] not in ("vvphiphi", "uvphiphi", "both"):
            raise ValueError("dihedral_x must be 'vvphiphi', 'uvphiphi' or 'both'")
        if opts["cubic"] not in ("over_U", "plain"):
            raise ValueError(f"cubic must be 'over_U' or 'plain', got {opts['cubic']!r}")
        if opts["crossflow"] not in ("strip", "norrbin"):
            raise ValueError(f"crossflow must be 'strip' or 'norrbin', got {opts['crossflow']!r}")
        if opts["propeller"] is None:
            opts["propeller"] = "thrust" if opts["thrust"] else "none"
        if opts["propeller"] not in PROPELLER_MODES:
            raise ValueError(f"propeller must be one of {', '.join(PROPELLER_MODES)}, got {opts['propeller']!r}")
        if opts["thrust"] and opts["propeller"] != "thrust":
            raise ValueError(f"thrust=True (a measured thrust) contradicts propeller={opts['propeller']!r}")
        opts["thrust"] = opts["propeller"] == "thrust"
        if opts["rudder_inflow"] not in RUDDER_INFLOWS:
            raise ValueError(f"rudder_inflow must be one of {', '.join(RUDDER_INFLOWS)}, got {opts['rudder_inflow']!r}")
        if opts["rudder_inflow"] == "slipstream" and opts["propeller"] == "none":
            raise ValueError("rudder_inflow='slipstream' needs the propeller's thrust: propeller 'thrust' or 'kt'")
        for key in ("propeller_diameter", "rudder_eta", "slipstream_kappa"):
            if opts[key] is not None and (isinstance(opts[key], bool) or not float(opts[key]) > 0):
                raise ValueError(f"{key} must be a positive number, got {opts[key]!r}")
        if opts["wake_fraction"] is not None and not 0.0 <= float(opts["wake_fraction"]) < 1.0:
            raise ValueError(f"wake_fraction must be in [0, 1), got {opts['wake_fraction']!r}")
        if opts["kt"] is not None:
            kt = [float(a) for a in opts["kt"]]
            if not 1 <= len(kt) <= 4 or not all(np.isfinite(kt)) or not kt[0] > 0:
                raise ValueError(f"kt must be 1 to 4 finite K_T coefficients with a positive constant, got {opts['kt']!r}")
            opts["kt"] = kt
        for key in ("propeller_diameter", "wake_fraction", "rudder_eta", "slipstream_kappa"):
            if opts[key] is not None:
                opts[key] = float(opts[key])
        opts["time_constants"] = [float(x) for x in opts["time_constants"]]
        if len(self.dofs) == 3:
            opts["heel"] = False
        return opts

    def decay_constant(self, particulars) -> float:
        a = self.options["decay"]
        return 2.0 * np.log(100.0) / particulars.U0 if a is None else float(a)

    def _build_terms(self):
        roll = "K" in self.dofs
        o = self.options
        over_U = o["cubic"] == "over_U"
        terms = [_added_mass_term(n) for n in ADDED_MASS_ENTRIES if roll or n not in _ROLL_ADDED_MASS]
        # --- lift and drag (eqs. 12-15)
        terms += [
            # resistance only when the propeller is modelled: without it, X is resistance minus thrust
            _t("Xauu", "X", "|u|u", {"u": 2}, lambda k, o: o.abs(k.u) * k.u, "lift and drag",
               -1 if o["propeller"] != "none" or not over_U else 0),
            _t("Xuuu", "X", "u³", {"u": 3}, lambda k, o: k.u**3, "lift and drag"),
            # the longitudinal component of the hull's lift follows the longitudinal flow: σ(u) =
            # u/√(u² + u_t²) is 1 to within 1.5 % at PMM speeds (the paper's v², r², v r), fades in a
            # beam current and turns with the flow from astern (DP current loads)
            _t("Xvv", "X", "σ(u) v²", {"v": 2}, lambda k, o: k.v**2 * k.sigma_u, "lift and drag", +1 if over_U else 0),
            _t("Xrr", "X", "σ(u) r²", {"r": 2}, lambda k, o: k.r**2 * k.sigma_u, "lift and drag"),
            _t("Xvr", "X", "σ(u) v r", {"v": 1, "r": 1}, lambda k, o: k.v * k.r * k.sigma_u, "lift and drag"),
        ]
        if over_U:
            # the induced drag C_Dββ sin²β along the flow, −D cos β: (v + x r)² u/U
            terms += [
                _t("Xuvv", "X", "u v²/U", {"u": 1, "v": 2, "U": -1}, lambda k, o: k.u * k.v**2 * k.inv_U, "lift and drag", -1),
                _t("Xurv", "X", "u r v/U", {"u": 1, "r": 1, "v": 1, "U": -1}, lambda k, o: k.u * k.r * k.v * k.inv_U, "lift and drag"),
                _t("Xurr", "X", "u r²/U", {"u": 1, "r": 2, "U": -1}, lambda k, o: k.u * k.r**2 * k.inv_U, "lift and drag", -1),
            ]
        else:
            terms += [
                _t("Xuvv", "X", "u v²", {"u": 1, "v": 2}, lambda k, o: k.u * k.v**2, "lift and drag"),
                _t("Xurv", "X", "u r v", {"u": 1, "r": 1, "v": 1}, lambda k, o: k.u * k.r * k.v, "lift and drag"),
                _t("Xurr", "X", "u r²", {"u": 1, "r": 2}, lambda k, o: k.u * k.r**2, "lift and drag"),
            ]
        side = ("Y", "K", "N") if roll else ("Y", "N")
        for d in side:
            terms += [
                _t(f"{d}auv", d, "|u|v", {"u": 1, "v": 1}, lambda k, o: o.abs(k.u) * k.v, "lift and drag"),
                _t(f"{d}aur", d, "|u|r", {"u": 1, "r": 1}, lambda k, o: o.abs(k.u) * k.r, "lift and drag"),
                _t(f"{d}uur", d, "u² r", {"u": 2, "r": 1}, lambda k, o: k.u**2 * k.r, "lift and drag"),
                _t(f"{d}uuv", d, "u² v", {"u": 2, "v": 1}, lambda k, o: k.u**2 * k.v, "lift and drag"),
            ]
            if over_U:
                # (v + x r)³/U integrated over the length: the even moments (∫1, ∫x² for Y; ∫x², ∫x⁴ for N) ≤ 0
                if o["sway_cubic"] or o["crossflow"] != "strip":
                    terms.append(_t(f"{d}vvv", d, "v³/U", {"v": 3, "U": -1}, lambda k, o: k.v**3 * k.inv_U, "lift and drag",
                                    -1 if d == "Y" else 0))
                terms += [
                    _t(f"{d}rrr", d, "r³/U", {"r": 3, "U": -1}, lambda k, o: k.r**3 * k.inv_U, "lift and drag", -1 if d == "N" else 0),
                    _t(f"{d}rrv", d, "r² v/U", {"r": 2, "v": 1, "U": -1}, lambda k, o: k.r**2 * k.v * k.inv_U, "lift and drag",
                       -1 if d == "Y" else 0),
                    _t(f"{d}vvr", d, "v² r/U", {"v": 2, "r": 1, "U": -1}, lambda k, o: k.v**2 * k.r * k.inv_U, "lift and drag",
                       -1 if d == "N" else 0),
                ]
            else:
                terms += [
                    _t(f"{d}vvv", d, "v³", {"v": 3}, lambda k, o: k.v**3, "lift and drag"),
                    _t(f"{d}rrr", d, "r³", {"r": 3}, lambda k, o: k.r**3, "lift and drag"),
                    _t(f"{d}rrv", d, "r² v", {"r": 2, "v": 1}, lambda k, o: k.r**2 * k.v, "lift and drag"),
                    _t(f"{d}vvr", d, "v² r", {"v": 2, "r": 1}, lambda k, o: k.v**2 * k.r, "lift and drag"),
                ]
            if o["crossflow"] == "strip":
                # cross-flow drag as the strip integral it approximates (Hooft 1994): −½ρ C_D ∫ T(x) |v + x r|(v + x r) dx
                # with a lateral area T₀ + T₁ x/L: Y, K ∝ T₀ J₀ + T₁ J₁, N ∝ T₀ J₁ + T₁ J₂ (J₁ in N: the yaw damping,
                # |r|r at zero drift and |v|r in drift with one coefficient; J₂: the moment of the drift drag)
                for m in ((1, 2) if d == "N" else (0, 1)):
                    sign = -1 if (d, m) in (("Y", 0), ("N", 1)) else 0
                    terms.append(_t(f"{d}cf{m}", d, f"J{m} = ∫(x/L)^{m} |v + x r|(v + x r) dx/L", {"v": 2},
                                    lambda k, o, m=m: k.crossflow[m], "cross-flow drag", sign))
            else:
                # Norrbin's expansion (eqs. 18-20)
                terms += [
                    _t(f"{d}avv", d, "|v|v", {"v": 2}, lambda k, o: o.abs(k.v) * k.v, "cross-flow drag", -1 if d == "Y" else 0),
                    _t(f"{d}arv", d, "|r|v", {"r": 1, "v": 1}, lambda k, o: o.abs(k.r) * k.v, "cross-flow drag"),
                    _t(f"{d}avr", d, "|v|r", {"v": 1, "r": 1}, lambda k, o: o.abs(k.v) * k.r, "cross-flow drag"),
                    _t(f"{d}arr", d, "|r|r", {"r": 2}, lambda k, o: o.abs(k.r) * k.r, "cross-flow drag", -1 if d == "N" else 0),
                ]
        # --- roll as dihedral (eqs. 21-27)
        if roll:
            if o["dihedral_x"] in ("vvphiphi", "both"):
                terms.append(_t("Xvvphiphi", "X", "σ(u) v² φ²", {"v": 2, "phi": 2}, lambda k, o: k.v**2 * k.phi**2 * k.sigma_u, "dihedral"))
            if o["dihedral_x"] in ("uvphiphi", "both"):
                terms.append(_t("Xuvphiphi", "X", "u v φ²", {"u": 1, "v": 1, "phi": 2}, lambda k, o: k.u * k.v * k.phi**2, "dihedral"))
            for d in side:
                terms.append(_t(f"{d}uvphiphi", d, "u v φ²", {"u": 1, "v": 1, "phi": 2}, lambda k, o: k.u * k.v * k.phi**2, "dihedral"))
            # roll damping (eq. 31)
            terms += [
                _t("Kp", "K", "p", {"p": 1}, lambda k, o: k.p, "roll damping", -1),
                _t("Kppp", "K", "p³", {"p": 3}, lambda k, o: k.p**3, "roll damping", -1),
            ]
            if o["heel"]:
                terms.append(_t("Xuuphiphi", "X", "u² φ²", {"u": 2, "phi": 2}, lambda k, o: k.u**2 * k.phi**2, "heel"))
                for d in side:
                    terms += [
                        _t(f"{d}uuphi", d, "u² φ", {"u": 2, "phi": 1}, lambda k, o: k.u**2 * k.phi, "heel"),
                        _t(f"{d}vvphi", d, "v² φ", {"v": 2, "phi": 1}, lambda k, o: k.v**2 * k.phi, "heel"),
                        _t(f"{d}aup", d, "|u| p", {"u": 1, "p": 1}, lambda k, o: o.abs(k.u) * k.p, "heel"),
                    ]
        # --- low-speed linear drag (sec. 3.4.1); k.decay = exp(-a U) is set by transform()
        terms += [
            _t("Xlin", "X", "e^(−aU) u", {"u": 1}, lambda k, o: k.decay * k.u, "low-speed drag", -1),
            _t("Ylin", "Y", "e^(−aU) v", {"v": 1}, lambda k, o: k.decay * k.v, "low-speed drag", -1),
            _t("Nlin", "N", "e^(−aU) r", {"r": 1}, lambda k, o: k.decay * k.r, "low-speed drag", -1),
        ]
        # --- rudder and propeller (shipid.models.propulsion)
        terms += propeller_terms(o["propeller"])
        if o["rudder"]:
            terms += rudder_terms(side, o["rudder_inflow"], o["thrust"], o["rudder_drift"])
        return terms

    def constants(self, particulars):
        """The propulsion constants (:class:`~shipid.models.propulsion.PropulsionConstants`) of this model."""
        return propulsion_constants(self.options, particulars)

    def _check_constants(self, c):
        missing = c.missing_for(self.options["propeller"], self.options["rudder_inflow"] if self.options["rudder"] else "u")
        if missing:
            raise ModelSpecError(f"the lagrangian model with propeller={self.options['propeller']!r}, rudder_inflow="
                                 f"{self.options['rudder_inflow']!r} needs {', '.join(missing)} (model options or "
                                 "particulars.hull)")

    def transform(self, k, particulars, ops=NumpyOps):
        o = self.options
        # a smooth speed (ε = 1 mm/s) inside the fades: e^(−aU) with U = |(u, v)| has no derivative at
        # rest, which gradient-based optimal control (the casadi export) needs exactly there
        smooth_U = ops.sqrt(k.u**2 + k.v**2 + 1e-6)
        k.decay = ops.exp(-self.decay_constant(particulars) * smooth_U)
        u_t = o["transition"] * particulars.U0
        k.sigma_u = k.u / ops.sqrt(k.u**2 + u_t**2)  # smooth sign of u, ±1 above the transition speed
        if o["cubic"] == "over_U":
            # 1/U of the prime system with U the rms flow speed at bow and stern, √(u² + v² + (rL/2)²) (the
            # section speeds of the derivation; U at PMM yaw rates to 1 %, |r|L/2 for a hull turning at rest),
            # faded below U_t: U³/(U⁴ + U_t⁴) is 1/U to 0.2 % above 5 U_t, at most 0.57/U_t and 0 at rest
            half_L = 0.5 * particulars.L
            Ue = ops.sqrt(k.u**2 + k.v**2 + (half_L * k.r) ** 2 + 1e-6)
            U3 = Ue**3
            k.inv_U = U3 / (U3 * Ue + u_t**4)
        if o["crossflow"] == "strip":
            k.crossflow = crossflow_integrals(k.v, k.r, particulars.L, 2, ops)
        propeller, rudder = o["propeller"], o["rudder"]
        inflow = o["rudder_inflow"] if rudder else "u"
        if propeller == "kt" or inflow == "slipstream":
            c = self.constants(particulars)
            self._check_constants(c)
        if propeller == "thrust":
            k.T_prop = k.thrust
        elif propeller == "kt":
            # the simulators' thrust input adds to it (they pass T with n = 0, for which T(n) = 0)
            k.T_prop = thrust_from_rate(k.rps, k.u, c, particulars.rho, ops) + k.thrust
        if rudder:
            if inflow == "slipstream":
                k.uR2 = slipstream_inflow_squared(k.u, k.T_prop, c, particulars.rho, ops)
                k.uR = ops.sqrt(k.uR2)
            else:
                k.uR2 = k.u**2
                k.uR = ops.abs(k.u)
        return k

    def design(self, k, particulars, forces=None, runs=None):
        if self.options["propeller"] == "kt" and np.any(np.asarray(k.thrust) != 0) and np.any(np.asarray(k.rps) != 0):
            raise ModelSpecError("propeller='kt' computes the thrust from the rate n, and these data also give the "
                                 "thrust: fit with propeller='thrust' (the measured thrust) instead, or drop one")
        return super().design(k, particulars, forces, runs)

    def _known_text(self, dof):
        return " − ρ g ∇ GM sin φ" if dof == "K" else ""

    def default_fixed(self, particulars, kinematics=None) -> dict:
        fixed = super().default_fixed(particulars, kinematics)
        if self.options["low_speed"] == "set":
            Tu, Tv, Tr = self.options["time_constants"]
            Iz_origin = particulars.Iz + particulars.mass * particulars.xG**2
            fixed.update({"Xlin": -particulars.mass / Tu, "Ylin": -particulars.mass / Tv, "Nlin": -Iz_origin / Tr})
        elif self.options["low_speed"] == "match":
            fixed.update({"Xlin": 0.0, "Ylin": 0.0, "Nlin": 0.0})  # placeholders until matched_fixed
        return fixed

    def matched_fixed(self, values: dict, particulars) -> dict:
        """The low-speed drag of ``low_speed="match"``: at the transition speed the linear term equals
        the fitted model's drag (never anti-damping: a model whose drag there has the wrong sign
        gets no linear term)."""
        if self.options["low_speed"] != "match":
            return {}
        from shipid.models.base import Kinematics

        Ut = self.options["transition"] * particulars.U0
        a = self.decay_constant(particulars)
        theta = dict(values, Xlin=0.0, Ylin=0.0, Nlin=0.0)
        rt = 2.0 * Ut / particulars.L
        surge = self.forces(theta, Kinematics(u=np.array([Ut])), particulars)["X"][0]
        sway = self.forces(theta, Kinematics(v=np.array([Ut])), particulars)["Y"][0]
        yaw = self.forces(theta, Kinematics(r=np.array([rt])), particulars)["N"][0]
        grow = np.exp(a * Ut)  # undo the fade at U_t (yaw at zero speed does not fade)
        return {"Xlin": min(surge, 0.0) / Ut * grow, "Ylin": min(sway, 0.0) / Ut * grow, "Nlin": min(yaw, 0.0) / rt}

    def _unit_of(self, term):
        if term.group == "added mass":
            # coefficient of an acceleration: kg for translations, kg m for coupling, kg m^2 for rotations
            return {"Xudot": "kg", "Yvdot": "kg", "Ypdot": "kg m", "Yrdot": "kg m", "Kpdot": "kg m^2",
                    "Krdot": "kg m^2", "Nrdot": "kg m^2"}[term.name]
        return super()._unit_of(term)
