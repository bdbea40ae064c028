"""The Lagrangian low-aspect-ratio manoeuvring model of Ross, Perez & Fossen (dimensional, SI).

τ_H = −M_A ν̇ − C_A(ν)ν − D(ν)ν − g(η)   (paper eq. 28)

* added mass M_A (7 coefficients, symmetric) and its Coriolis-centripetal forces from Kirchhoff's
  equations (eqs. 4-5, 29-32): each added-mass coefficient is ONE parameter whose regressor spans
  X, Y, K and N (acceleration and Coriolis parts together);
* lift and drag of the hull as a low-aspect-ratio wing (eqs. 12-15);
* cross-flow drag (eqs. 18-20; Norrbin's |v|v, |r|v, |v|r, |r|r — the text's "v|r|" is |v|r, since v|r| = |r|v);
* roll as dihedral: X v²φ², Y/K/N u v φ² (eqs. 21-27; see model-equations notes on the X term);
* linear and cubic roll damping, hydrostatic restoring ρ g ∇ GM sin φ from the particulars (not fitted);
* a low-speed linear drag that fades with speed, X_lin e^(−aU) u, Y_lin e^(−aU) v, N_lin e^(−aU) r
  (paper sec. 3.4.1), so the model stays dissipative and exponentially convergent as U → 0.

Extensions beyond the paper, each an option:
* ``rudder``: low-aspect-ratio rudder lift, F ∝ u_R² (C_Lα sin δ + C_nl |sin δ| sin δ), projected on the
  body axes (X ∝ sin²δ, Y/K/N ∝ sin δ cos δ) with inflow u_R² = u² + k·T when thrust is measured;
* ``thrust``: propeller thrust with fitted thrust deduction in X (X_T·T);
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

from shipid.models.base import ManoeuvringModel, NumpyOps, Term
from shipid.kinetics import ADDED_MASS_ENTRIES, added_mass_matrix, inertial_force

__all__ = ["LagrangianModel"]

_ROLL_ADDED_MASS = ("Ypdot", "Kpdot", "Krdot")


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
    rudder, thrust : include rudder / propeller-thrust terms (set from the campaign when None).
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
    transition : U_t / U0, the transition speed of ``low_speed="match"`` and of σ(u).
    dihedral_x : "vvphiphi" (the derivation's v²φ²), "uvphiphi" (eq. 29 as printed) or "both".
    """

    kind = "lagrangian"
    valid_at_low_speed = True
    # at U → 0 only these remain to damp roll and the linear motions: a fit that makes one of them
    # positive would put energy into the ship in DP, so every estimator holds them at ≤ 0
    dissipative_terms = ("Kp", "Kppp", "Xlin", "Ylin", "Nlin")

    def _check_options(self, options):
        opts = {
            "rudder": False, "thrust": False, "heel": True, "low_speed": "match", "decay": None,
            "time_constants": [120.0, 120.0, 60.0], "dihedral_x": "vvphiphi", "transition": 0.1,
        }
        unknown = set(options) - set(opts)
        if unknown:
            raise TypeError(f"unknown option(s) for the lagrangian model: {sorted(unknown)}")
        opts.update({k: v for k, v in options.items() if v is not None or k == "decay"})
        for key in ("rudder", "thrust", "heel"):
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
        opts["time_constants"] = [float(x) for x in opts["time_constants"]]
        if len(self.dofs) == 3:
            opts["heel"] = False
        return opts

    def decay_constant(self, particulars) -> float:
        a = self.options["decay"]
        return 2.0 * np.log(100.0) / particulars.U0 if a is None else float(a)

    def _build_terms(self):
        roll = "K" in self.dofs
        terms = [_added_mass_term(n) for n in ADDED_MASS_ENTRIES if roll or n not in _ROLL_ADDED_MASS]
        au = lambda k, ops: ops.abs(k.u)  # noqa: E731
        # --- lift and drag (eqs. 12-15)
        terms += [
            _t("Xauu", "X", "|u|u", {"u": 2}, lambda k, o: o.abs(k.u) * k.u, "lift and drag", -1),
            _t("Xuuu", "X", "u³", {"u": 3}, lambda k, o: k.u**3, "lift and drag"),
            # the longitudinal component of the hull's lift follows the longitudinal flow: σ(u) =
            # u/√(u² + u_t²) is 1 to within 1.5 % at PMM speeds (the paper's v², r², v r), fades in a
            # beam current and turns with the flow from astern (DP current loads)
            _t("Xvv", "X", "σ(u) v²", {"v": 2}, lambda k, o: k.v**2 * k.sigma_u, "lift and drag"),
            _t("Xrr", "X", "σ(u) r²", {"r": 2}, lambda k, o: k.r**2 * k.sigma_u, "lift and drag"),
            _t("Xvr", "X", "σ(u) v r", {"v": 1, "r": 1}, lambda k, o: k.v * k.r * k.sigma_u, "lift and drag"),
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
                _t(f"{d}vvv", d, "v³", {"v": 3}, lambda k, o: k.v**3, "lift and drag"),
                _t(f"{d}rrr", d, "r³", {"r": 3}, lambda k, o: k.r**3, "lift and drag"),
                _t(f"{d}rrv", d, "r² v", {"r": 2, "v": 1}, lambda k, o: k.r**2 * k.v, "lift and drag"),
                _t(f"{d}vvr", d, "v² r", {"v": 2, "r": 1}, lambda k, o: k.v**2 * k.r, "lift and drag"),
                # cross-flow drag (eqs. 18-20)
                _t(f"{d}avv", d, "|v|v", {"v": 2}, lambda k, o: o.abs(k.v) * k.v, "cross-flow drag", -1 if d == "Y" else 0),
                _t(f"{d}arv", d, "|r|v", {"r": 1, "v": 1}, lambda k, o: o.abs(k.r) * k.v, "cross-flow drag"),
                _t(f"{d}avr", d, "|v|r", {"v": 1, "r": 1}, lambda k, o: o.abs(k.v) * k.r, "cross-flow drag"),
                _t(f"{d}arr", d, "|r|r", {"r": 2}, lambda k, o: o.abs(k.r) * k.r, "cross-flow drag", -1 if d == "N" else 0),
            ]
        # --- roll as dihedral (eqs. 21-27)
        if roll:
            if self.options["dihedral_x"] in ("vvphiphi", "both"):
                terms.append(_t("Xvvphiphi", "X", "σ(u) v² φ²", {"v": 2, "phi": 2}, lambda k, o: k.v**2 * k.phi**2 * k.sigma_u, "dihedral"))
            if self.options["dihedral_x"] in ("uvphiphi", "both"):
                terms.append(_t("Xuvphiphi", "X", "u v φ²", {"u": 1, "v": 1, "phi": 2}, lambda k, o: k.u * k.v * k.phi**2, "dihedral"))
            for d in side:
                terms.append(_t(f"{d}uvphiphi", d, "u v φ²", {"u": 1, "v": 1, "phi": 2}, lambda k, o: k.u * k.v * k.phi**2, "dihedral"))
            # roll damping (eq. 31)
            terms += [
                _t("Kp", "K", "p", {"p": 1}, lambda k, o: k.p, "roll damping", -1),
                _t("Kppp", "K", "p³", {"p": 3}, lambda k, o: k.p**3, "roll damping", -1),
            ]
            if self.options["heel"]:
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
        # --- rudder and propeller
        if self.options["thrust"]:
            terms.append(_t("XT", "X", "T", {"thrust": 1}, lambda k, o: k.thrust, "propeller", +1))
        if self.options["rudder"]:
            terms.append(_t("Xuudd", "X", "u² sin²δ", {"u": 2}, lambda k, o: k.u**2 * o.sin(k.delta) ** 2, "rudder"))
            if self.options["thrust"]:
                terms.append(_t("XTdd", "X", "T sin²δ", {"thrust": 1}, lambda k, o: k.thrust * o.sin(k.delta) ** 2, "rudder"))
            for d in side:
                terms += [
                    _t(f"{d}uud", d, "u² sinδ cosδ", {"u": 2}, lambda k, o: k.u**2 * o.sin(k.delta) * o.cos(k.delta), "rudder"),
                    _t(f"{d}uuadd", d, "u² |sinδ| sinδ cosδ", {"u": 2},
                       lambda k, o: k.u**2 * o.abs(o.sin(k.delta)) * o.sin(k.delta) * o.cos(k.delta), "rudder"),
                ]
                if self.options["thrust"]:
                    terms.append(_t(f"{d}Td", d, "T sinδ cosδ", {"thrust": 1},
                                    lambda k, o: k.thrust * o.sin(k.delta) * o.cos(k.delta), "rudder"))
        return terms

    def transform(self, k, particulars, ops=NumpyOps):
        # a smooth speed (ε = 1 mm/s) inside the fade: e^(−aU) with U = |(u, v)| has no derivative at
        # rest, which gradient-based optimal control (the casadi export) needs exactly there
        smooth_U = ops.sqrt(k.u**2 + k.v**2 + 1e-6)
        k.decay = ops.exp(-self.decay_constant(particulars) * smooth_U)
        u_t = self.options["transition"] * particulars.U0
        k.sigma_u = k.u / ops.sqrt(k.u**2 + u_t**2)  # smooth sign of u, ±1 above the transition speed
        return k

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
