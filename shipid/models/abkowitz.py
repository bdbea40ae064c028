"""Abkowitz baseline: third-order Taylor expansion with port/starboard symmetry, in the prime system.

Variables (all non-dimensional): Δu' = (u − U0)/U (the Mariner form, U0 the nominal speed), v' = v/U,
r' = rL/U, p' = pL/U, φ, δ, T' = T/(½ρU²L²); accelerations u̇' = u̇L/U², ṙ' = ṙL²/U², ...  Forces are
X' = X/(½ρU²L²), K', N' with L³, U the instantaneous total speed.  The 3-DOF term set follows the Mariner
(Chislett & Strøm-Tejsen), the 4-DOF roll-coupling terms Son & Nomoto's container ship.  X is even in
(v, r, p, φ, δ) jointly, Y, K, N odd; the optional propeller-asymmetry terms Y0, Y0u, ... break that on
purpose (a single-screw ship).  The scaling by U² makes the model singular as U → 0: it is not valid at
low speed and the vessel file says so.
"""
from __future__ import annotations

import numpy as np

from shipid.models.base import ManoeuvringModel, NumpyOps, Term

__all__ = ["AbkowitzModel"]


def _m(name, dof, factors, group, sign=0):
    """A monomial term: ``factors`` is a tuple of kinematic names (repeats for powers)."""
    def fn(k, ops, factors=factors):
        value = 1.0 + 0.0 * k.v
        for f in factors:
            value = value * getattr(k, f)
        return (value,)

    pretty = {"du": "Δu", "vp": "v", "rp": "r", "pp": "p", "phi": "φ", "delta": "δ", "thr": "T",
              "udp": "u̇", "vdp": "v̇", "pdp": "ṗ", "rdp": "ṙ"}
    counts = {}
    for f in factors:
        counts[f] = counts.get(f, 0) + 1
    sup = {1: "", 2: "²", 3: "³"}
    formula = " ".join(pretty[f] + sup[c] for f, c in counts.items()) or "1"
    phys = {"du": "u", "vp": "v", "rp": "r", "pp": "p", "phi": "phi", "delta": "delta", "thr": "thrust",
            "udp": "udot", "vdp": "vdot", "pdp": "pdot", "rdp": "rdot"}
    powers = {phys[f]: c for f, c in counts.items()} or {"1": 1}
    return Term(name, (dof,), fn, (formula + "  (prime)",), powers, group, sign)


class AbkowitzModel(ManoeuvringModel):
    """Abkowitz (Taylor-series) model, prime system.

    Parameters
    ----------
    dofs : ("X","Y","K","N") or ("X","Y","N").
    rudder, thrust : include rudder / thrust terms (set from the campaign when None).
    asymmetry : include the propeller-asymmetry terms Y0, Y0u, Y0uu (and K, N).
    """

    kind = "abkowitz"
    valid_at_low_speed = False

    def _check_options(self, options):
        opts = {"rudder": False, "thrust": False, "asymmetry": False}
        unknown = set(options) - set(opts)
        if unknown:
            raise TypeError(f"unknown option(s) for the abkowitz model: {sorted(unknown)}")
        opts.update({k: v for k, v in options.items() if v is not None})
        for key, value in opts.items():
            if not isinstance(value, bool):
                raise TypeError(f"option {key} must be true or false, got {value!r}")
        return opts

    def _build_terms(self):
        roll = "K" in self.dofs
        o = self.options
        T = []
        # surge
        T += [_m("X0", "X", (), "resistance"), _m("Xu", "X", ("du",), "surge", -1), _m("Xuu", "X", ("du", "du"), "surge"),
              _m("Xuuu", "X", ("du", "du", "du"), "surge"), _m("Xvv", "X", ("vp", "vp"), "hull"),
              _m("Xrr", "X", ("rp", "rp"), "hull"), _m("Xvr", "X", ("vp", "rp"), "hull")]
        if roll:
            T += [_m("Xphiphi", "X", ("phi", "phi"), "heel")]
        if o["thrust"]:
            T += [_m("XT", "X", ("thr",), "propeller")]
        if o["rudder"]:
            T += [_m("Xdd", "X", ("delta", "delta"), "rudder"), _m("Xudd", "X", ("du", "delta", "delta"), "rudder"),
                  _m("Xvd", "X", ("vp", "delta"), "rudder"), _m("Xuvd", "X", ("du", "vp", "delta"), "rudder")]
        T += [_m("Xudot", "X", ("udp",), "added mass", -1)]
        side = ("Y", "K", "N") if roll else ("Y", "N")
        for d in side:
            if o["asymmetry"]:
                T += [_m(f"{d}0", d, (), "asymmetry"), _m(f"{d}0u", d, ("du",), "asymmetry"),
                      _m(f"{d}0uu", d, ("du", "du"), "asymmetry")]
            T += [_m(f"{d}v", d, ("vp",), "hull", -1 if d == "Y" else 0), _m(f"{d}r", d, ("rp",), "hull", -1 if d == "N" else 0),
                  _m(f"{d}vvv", d, ("vp",) * 3, "hull"), _m(f"{d}rrr", d, ("rp",) * 3, "hull"),
                  _m(f"{d}vvr", d, ("vp", "vp", "rp"), "hull"), _m(f"{d}vrr", d, ("vp", "rp", "rp"), "hull"),
                  _m(f"{d}uv", d, ("du", "vp"), "hull"), _m(f"{d}ur", d, ("du", "rp"), "hull")]
            if roll:
                T += [_m(f"{d}p", d, ("pp",), "roll", -1 if d == "K" else 0), _m(f"{d}phi", d, ("phi",), "roll"),
                      _m(f"{d}vvphi", d, ("vp", "vp", "phi"), "roll"), _m(f"{d}vphiphi", d, ("vp", "phi", "phi"), "roll"),
                      _m(f"{d}rrphi", d, ("rp", "rp", "phi"), "roll"), _m(f"{d}rphiphi", d, ("rp", "phi", "phi"), "roll")]
                if d == "K":
                    T += [_m("Kppp", "K", ("pp",) * 3, "roll", -1)]
            if o["rudder"]:
                T += [_m(f"{d}d", d, ("delta",), "rudder"), _m(f"{d}ddd", d, ("delta",) * 3, "rudder"),
                      _m(f"{d}ud", d, ("du", "delta"), "rudder"), _m(f"{d}uud", d, ("du", "du", "delta"), "rudder"),
                      _m(f"{d}vdd", d, ("vp", "delta", "delta"), "rudder"), _m(f"{d}vvd", d, ("vp", "vp", "delta"), "rudder")]
            T += [_m(f"{d}vdot", d, ("vdp",), "added mass", -1 if d == "Y" else 0)]
            if roll:
                T += [_m(f"{d}pdot", d, ("pdp",), "added mass", -1 if d == "K" else 0)]
            T += [_m(f"{d}rdot", d, ("rdp",), "added mass", -1 if d == "N" else 0)]
        return T

    def transform(self, k, particulars, ops=NumpyOps):
        L, U = particulars.L, k.U
        z = type("PrimeKinematics", (), {})()
        du = k.u - particulars.U0
        if ops is NumpyOps:
            # runs at the nominal speed have Δu = 0 exactly, not round-off: a round-off column would
            # otherwise be scaled up and fitted as if it carried information
            du = np.where(np.abs(du) <= 1e-9 * particulars.U0, 0.0, du)
        z.du = du / U
        z.vp = k.v / U
        z.rp = k.r * L / U
        z.pp = k.p * L / U
        z.phi = k.phi
        z.delta = k.delta
        z.thr = k.thrust / (0.5 * particulars.rho * U**2 * L**2)
        z.udp = k.udot * L / U**2
        z.vdp = k.vdot * L / U**2
        z.pdp = k.pdot * L**2 / U**2
        z.rdp = k.rdot * L**2 / U**2
        z.v = z.vp
        return z

    def regression_scale(self, k, particulars, ops=NumpyOps):
        q = 0.5 * particulars.rho * k.U**2 * particulars.L**2
        return {dof: (q if dof in ("X", "Y") else q * particulars.L) for dof in self.dofs}

    def _known_text(self, dof):
        return " − ρ g ∇ GM sin φ / (½ρU²L³)" if dof == "K" else ""

    def surge_added_mass_estimate(self, particulars) -> float:
        """Söding's estimate in the prime system: X_u̇' = X_u̇ / (½ρL³)."""
        return super().surge_added_mass_estimate(particulars) / (0.5 * particulars.rho * particulars.L**3)

    def prime_factor(self, term, particulars, U=None) -> float:
        return 1.0  # the coefficients are prime already

    def _unit_of(self, term):
        return "- (prime)"
