"""The model basin's classic analysis of harmonic PMM runs: first-harmonic in-phase and quadrature
components give the linear derivatives.

For a run driven at ω, each signal s(t) is reduced to its first-harmonic phasor S (least squares on
[1, cos ωt, sin ωt] over the whole run).  With the motion variable x (v in pure sway, r in pure yaw,
p in forced roll) and its rate ẋ = iωx, a linear force F = F_x x + F_ẋ ẋ has S_F = (F_x + iω F_ẋ) S_x,
so F_x = Re(S_F/S_x) (in phase) and F_ẋ = Im(S_F/S_x)/ω (quadrature).  Forced roll first has the
hydrostatic restoring (ρ g ∇ GM sin φ, from the particulars) removed.  Values are given in the prime
system of the run speed, as basins report them.  At large amplitudes the cubic terms leak into the
first harmonic, which is how the classic method has always behaved.
"""
from __future__ import annotations

import numpy as np
import pandas as pd

from shipid.data.derivatives import dominant_frequency

__all__ = ["harmonic_derivatives", "summarise_harmonic"]

_MOTION = {"pure_sway": ("v", "vdot"), "pure_yaw": ("r", "rdot"), "pure_roll": ("p", "pdot")}


def _phasor(t, s, omega):
    A = np.column_stack([np.ones_like(t), np.cos(omega * t), np.sin(omega * t)])
    c, *_ = np.linalg.lstsq(A, s, rcond=None)
    return complex(c[1], -c[2])


def _prime_factor(dof, var, U, L, rho):
    force = 0.5 * rho * U**2 * L ** (2 if dof in ("X", "Y") else 3)
    x = {"v": U, "r": U / L, "p": U / L}[var]
    return x / force


def harmonic_derivatives(campaign, forces: dict | None = None) -> pd.DataFrame:
    """One row per harmonic run (pure sway / yaw / roll without drift): its linear derivatives (prime).

    ``forces`` (dof -> array over the campaign's samples, SI) analyses those forces instead of the
    measured ones — e.g. a fitted model's predictions, which puts the model through exactly the same
    analysis as the tank data (the classic Kṗ of forced roll, for one, holds every moment in phase with
    ṗ, hydrodynamic heel moments included, and is comparable only that way).
    """
    part = campaign.particulars
    rows = []
    for run_id, info in campaign.runs.iterrows():
        kind = info["test_type"]
        if kind not in _MOTION:
            continue
        if kind == "pure_roll" and not campaign.has_roll:
            continue
        beta = info.get("beta_deg", np.nan)
        if np.isfinite(beta) and beta != 0:
            continue  # with drift the first harmonic mixes in v-coupled terms
        sel = campaign.samples["run"].to_numpy() == run_id
        s = campaign.samples.loc[sel]
        t = s["t"].to_numpy()
        var, rate = _MOTION[kind]
        x = s[var].to_numpy()
        omega = info.get("omega", np.nan)
        if not np.isfinite(omega) or omega <= 0:
            omega = dominant_frequency(t, x)
        Sx = _phasor(t, x, omega)
        if abs(Sx) == 0:
            continue
        U = float(info["U"])  # basins make the derivatives non-dimensional with the carriage speed
        row = {"run": run_id, "test_type": kind, "U": round(float(info["U"]), 6), "omega": omega,
               "omega_prime": omega * part.L / U, "amplitude": abs(Sx)}
        dofs = ("K",) if kind == "pure_roll" else tuple(d for d in ("Y", "N") if d in campaign.dofs)
        if kind != "pure_roll" and campaign.has_roll:
            dofs = dofs + ("K",)
        for dof in dofs:
            F = s[dof].to_numpy() if forces is None else np.asarray(forces[dof])[sel]
            if dof == "K":
                F = F + part.restoring_coefficient * np.sin(s["phi"].to_numpy())
            H = _phasor(t, F, omega) / Sx
            f = _prime_factor(dof, var, U, part.L, part.rho)
            row[f"{dof}{var}"] = H.real * f
            row[f"{dof}{rate}"] = H.imag / omega * f * (U / part.L)
        rows.append(row)
    return pd.DataFrame(rows)


def summarise_harmonic(table: pd.DataFrame) -> pd.DataFrame:
    """Mean and spread of each derivative per test type and speed."""
    if table.empty:
        return table
    value_columns = [c for c in table.columns if c not in ("run", "test_type", "U", "omega", "omega_prime", "amplitude")]
    out = []
    for (kind, U), group in table.groupby(["test_type", "U"]):
        for column in value_columns:
            values = group[column].dropna()
            if values.empty:
                continue
            out.append({"test_type": kind, "U": U, "derivative": column, "mean": values.mean(),
                        "std": values.std(ddof=1) if len(values) > 1 else np.nan, "runs": len(values)})
    return pd.DataFrame(out)
