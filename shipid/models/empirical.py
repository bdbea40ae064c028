"""Empirical added-mass estimates from the main particulars, for what a campaign cannot identify.

All values are prime (SNAME) derivatives, about the body origin at midship on the waterline:
X_u̇′, Y_v̇′ = ·/(½ρL³); Y_ṙ′, N_v̇′, Y_ṗ′, K_v̇′ = ·/(½ρL⁴); N_ṙ′, K_ṗ′, K_ṙ′, N_ṗ′ = ·/(½ρL⁵).
A model turns them into its own units with its prime factors (:meth:`ManoeuvringModel.added_mass_estimates`).

Sources
-------
* **Sway and yaw** — Clarke, D., Gedling, P. & Hine, G. (1983), "The application of manoeuvring criteria
  in hull design using linear theory", Trans. RINA 125:45–68: multiple linear regressions over PMM data of
  merchant hulls, with S = π (T/L)²:
      Y_v̇′ = −S (1 + 0.16 C_B B/T − 5.1 (B/L)²)      Y_ṙ′ = −S (0.67 B/L − 0.0033 (B/T)²)
      N_v̇′ = −S (1.1 B/L − 0.041 B/T)                  N_ṙ′ = −S (1/12 + 0.017 C_B B/T − 0.33 B/L)
  (the same regressions as Fossen's MSS ``clarke83.m``).  A model with a symmetric added-mass matrix
  (the Lagrangian one: one coefficient for Y_ṙ and N_v̇) takes their mean.
* **Surge** — Söding, H. (1982), "Prediction of ship steering capabilities", Schiffstechnik 29:3–29:
  X_u̇ = −2.7 ρ ∇^(5/3) / L² (as MSS ``addedMassSurge.m``).
* **Roll** — K_ṗ = −r₄₄ I_x with r₄₄ = 0.3, Fossen's "added moment of inertia in roll A₄₄ = r₄₄ I_x"
  (Fossen 2021, Handbook of Marine Craft Hydrodynamics and Motion Control, 2nd ed.; MSS vehicle models),
  I_x about the CG.  The sway-roll and yaw-roll couplings by strip theory: each section's sway added
  mass acts at its centre of pressure, for a vertical plate section of draught T (double-body limit of
  manoeuvring) at z_a = 4T/(3π) below the waterline (the moment of the plate's sway potential, Newman
  1977, Marine Hydrodynamics, §4.13), so that K_v̇ = Y_ṗ = −z_a Y_v̇, K_ṙ = −z_a Y_ṙ and N_ṗ = −z_a N_v̇.

Checked against published sets in tests/test_added_mass_estimate.py (Mariner, Son & Nomoto container,
KVLCC2): the diagonal sway and yaw terms within 30 %, surge within a factor 2.5, roll within a factor 2.
The couplings are the least reliable (Clarke's Y_ṙ′, N_v̇′ are small differences of large numbers).
"""
from __future__ import annotations

import numpy as np

__all__ = ["clarke_1983", "soding_surge", "prime_added_mass", "SOURCES", "R44", "hull_form_note"]

R44 = 0.3
"""Fossen's ratio of the added moment of inertia in roll to I_x."""

SOURCES = {
    "clarke": "Clarke, Gedling & Hine (1983) regression on L, B, T, C_B",
    "clarke_mean": "Clarke, Gedling & Hine (1983) regression on L, B, T, C_B (mean of their Y_rdot and N_vdot: "
                   "one coefficient of the symmetric added-mass matrix)",
    "soding": "Söding (1982): X_udot = -2.7 rho displacement^(5/3) / L^2",
    "roll": f"Fossen (2021): added roll inertia {R44:g} Ix (A44 = r44 Ix, r44 = {R44:g})",
    "strip": "strip theory: the sway added mass acting at z_a = 4T/(3 pi) below the waterline (vertical plate "
             "sections, Newman 1977 sec. 4.13)",
}


def clarke_1983(L: float, B: float, T: float, CB: float) -> dict:
    """Clarke, Gedling & Hine (1983) prime acceleration derivatives Yvdot, Yrdot, Nvdot, Nrdot (-)."""
    S = np.pi * (T / L) ** 2
    return {
        "Yvdot": -S * (1.0 + 0.16 * CB * B / T - 5.1 * (B / L) ** 2),
        "Yrdot": -S * (0.67 * B / L - 0.0033 * (B / T) ** 2),
        "Nvdot": -S * (1.1 * B / L - 0.041 * B / T),
        "Nrdot": -S * (1.0 / 12.0 + 0.017 * CB * B / T - 0.33 * B / L),
    }


def soding_surge(rho: float, displacement: float, L: float) -> float:
    """Söding's surge added mass X_u̇ = −2.7 ρ ∇^(5/3) / L² (kg)."""
    return -2.7 * rho * displacement ** (5.0 / 3.0) / L**2


def hull_form_note(particulars) -> str:
    """'' for a conventional ship-shaped hull, else why the regressions are a rough guess for it."""
    p = particulars
    CB = p.displacement / (p.L * p.B * p.T)
    out = []
    if not 3.0 <= p.L / p.B <= 10.0:
        out.append(f"L/B = {p.L / p.B:.3g}")
    if not 1.5 <= p.B / p.T <= 6.0:
        out.append(f"B/T = {p.B / p.T:.3g}")
    if not 0.35 <= CB <= 0.9:
        out.append(f"C_B = {CB:.3g}")
    return ("outside the ship-shaped hulls of the regressions (" + ", ".join(out) + "): a rough guess") if out else ""


def prime_added_mass(particulars, symmetric: bool) -> dict:
    """Every prime added-mass derivative a model may have: name -> (value, source text).

    ``symmetric``: the model has one coefficient per symmetric pair (Yrdot = Nvdot, Ypdot = Kvdot,
    Krdot = Npdot, named Yrdot, Ypdot, Krdot); else both of each pair are given.
    """
    p = particulars
    L, B, T = p.L, p.B, p.T
    CB = p.displacement / (L * B * T)
    c = clarke_1983(L, B, T, CB)
    half_rho = 0.5 * p.rho
    za = 4.0 * T / (3.0 * np.pi) / L       # prime lever of the sway added mass below the waterline
    note = hull_form_note(p)
    tail = f"; {note}" if note else ""
    out = {
        "Xudot": (soding_surge(p.rho, p.displacement, L) / (half_rho * L**3), SOURCES["soding"]),
        "Yvdot": (c["Yvdot"], SOURCES["clarke"] + tail),
        "Nrdot": (c["Nrdot"], SOURCES["clarke"] + tail),
        "Kpdot": (-R44 * p.Ix / (half_rho * L**5), SOURCES["roll"]),
    }
    strip = SOURCES["strip"] + tail
    if symmetric:
        yr = 0.5 * (c["Yrdot"] + c["Nvdot"])
        out["Yrdot"] = (yr, SOURCES["clarke_mean"] + tail)
        out["Ypdot"] = (-za * c["Yvdot"], strip + " x Y_vdot")
        out["Krdot"] = (-za * yr, strip + " x Y_rdot")
    else:
        out["Yrdot"] = (c["Yrdot"], SOURCES["clarke"] + tail)
        out["Nvdot"] = (c["Nvdot"], SOURCES["clarke"] + tail)
        out["Ypdot"] = (-za * c["Yvdot"], strip + " x Y_vdot")
        out["Kvdot"] = (-za * c["Yvdot"], strip + " x Y_vdot")
        out["Krdot"] = (-za * c["Yrdot"], strip + " x Y_rdot")
        out["Npdot"] = (-za * c["Nvdot"], strip + " x N_vdot")
    return {name: (float(v), s) for name, (v, s) in out.items()}
