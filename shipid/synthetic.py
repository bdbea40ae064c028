"""Synthetic PMM campaigns: harmonic PMM kinematics and forces from a model with known coefficients.

Used by the recovery tests and the benchmarks (the bundled sample campaigns are made by
``datasets/generate.py`` from published coefficient sets).  Kinematics follow the PMM tests:
static drift/heel/rudder (constant states), pure sway (v = −aω cos ωt), pure yaw (r = ψa ω cos ωt, with
an optional drift), forced roll (φ = φa sin ωt); accelerations are analytic.
"""
from __future__ import annotations

import numpy as np
import pandas as pd

from shipid.data.campaign import Campaign, Particulars

__all__ = ["standard_test_matrix", "pmm_samples", "synthesize_campaign", "example_particulars"]


def example_particulars(roll: bool = True) -> Particulars:
    """A model-scale container ship (about 1:40, Lpp 4.4 m) for tests."""
    return Particulars(name="synthetic container model", L=4.375, B=0.635, T=0.2125, displacement=0.3316,
                       rho=1000.0, g=9.81, mass=331.6, Ix=10.0, Iz=330.0, xG=0.0, zG=-0.04, GM=0.0075 if roll else 0.05,
                       U0=1.1, scale=40.0, source="shipid.synthetic")


def standard_test_matrix(U0: float, roll: bool = True, rudder: bool = False, speeds=(0.8, 1.0, 1.2), L: float = 4.4) -> pd.DataFrame:
    """A PMM test matrix at several speeds (fractions of U0): one row per run with its descriptors."""
    rows = []
    for f in speeds:
        U = U0 * f
        rows.append(dict(test_type="resistance", U=U))
        for beta in (-10, -5, 5, 10):
            rows.append(dict(test_type="static_drift", U=U, beta_deg=beta))
        for amp, wp in ((0.10, 1.6), (0.18, 2.4)):
            rows.append(dict(test_type="pure_sway", U=U, amplitude=amp * L, omega=wp * U / L))
        for rp, wp in ((0.2, 1.5), (0.4, 1.5), (0.6, 2.2)):
            rows.append(dict(test_type="pure_yaw", U=U, amplitude=rp / wp, omega=wp * U / L))
        for beta in (-6, 6):
            rows.append(dict(test_type="yaw_drift", U=U, beta_deg=beta, amplitude=0.4 / 1.5, omega=1.5 * U / L))
        if roll:
            for phi in (-8, 8):
                rows.append(dict(test_type="static_heel", U=U, phi_deg=phi))
            for beta, phi in ((6, 6), (-6, 6), (8, -8)):
                rows.append(dict(test_type="static_drift", U=U, beta_deg=beta, phi_deg=phi))
            for phia, w in ((6, 2.0), (10, 3.0)):
                rows.append(dict(test_type="pure_roll", U=U, amplitude=np.deg2rad(phia), omega=w))
            rows.append(dict(test_type="pure_roll", U=U, amplitude=np.deg2rad(8), omega=2.5, beta_deg=5))
        if rudder:
            for d in (-20, -10, 10, 20):
                rows.append(dict(test_type="static_rudder", U=U, delta_deg=d))
            rows.append(dict(test_type="static_rudder", U=U, delta_deg=10, beta_deg=6))
            rows.append(dict(test_type="static_rudder", U=U, delta_deg=-15, beta_deg=6))
    runs = pd.DataFrame(rows)
    runs.insert(0, "run", [f"R{i + 1:03d}" for i in range(len(runs))])
    return runs


def pmm_samples(runs: pd.DataFrame, rate: float = 20.0, duration: float | None = None, samples_per_run: int | None = None) -> pd.DataFrame:
    """Kinematics (u, v, p, r, phi, delta and accelerations) of each run, exactly as the PMM imposes them."""
    frames = []
    for row in runs.itertuples(index=False):
        d = row._asdict()
        U = d["U"]
        omega = d.get("omega") if d.get("omega") == d.get("omega") else None
        if samples_per_run is not None:
            n = samples_per_run
            T = (3 * 2 * np.pi / omega) if omega else (duration or 10.0)
            t = np.linspace(0.0, T, n, endpoint=False)
        else:
            T = (3 * 2 * np.pi / omega) if omega else (duration or 10.0)
            t = np.arange(0.0, T, 1.0 / rate)
        beta = np.deg2rad(d.get("beta_deg") if d.get("beta_deg") == d.get("beta_deg") and d.get("beta_deg") is not None else 0.0)
        phi0 = np.deg2rad(d.get("phi_deg") if d.get("phi_deg") == d.get("phi_deg") and d.get("phi_deg") is not None else 0.0)
        delta0 = np.deg2rad(d.get("delta_deg") if d.get("delta_deg") == d.get("delta_deg") and d.get("delta_deg") is not None else 0.0)
        z = np.zeros_like(t)
        u, v, p, r, phi = U * np.cos(beta) + z, -U * np.sin(beta) + z, z.copy(), z.copy(), phi0 + z
        udot, vdot, pdot, rdot = z.copy(), z.copy(), z.copy(), z.copy()
        kind = d["test_type"]
        a = d.get("amplitude")
        if kind == "pure_sway":
            v = -a * omega * np.cos(omega * t)
            vdot = a * omega**2 * np.sin(omega * t)
        elif kind in ("pure_yaw", "yaw_drift"):
            r = a * omega * np.cos(omega * t)
            rdot = -a * omega**2 * np.sin(omega * t)
        elif kind == "pure_roll":
            phi = a * np.sin(omega * t)
            p = a * omega * np.cos(omega * t)
            pdot = -a * omega**2 * np.sin(omega * t)
        frames.append(pd.DataFrame({"run": d["run"], "t": t, "u": u, "v": v, "p": p, "r": r, "phi": phi,
                                    "udot": udot, "vdot": vdot, "pdot": pdot, "rdot": rdot, "delta": delta0 + z}))
    return pd.concat(frames, ignore_index=True)


def synthesize_campaign(model, coefficients, particulars: Particulars, runs: pd.DataFrame, samples: pd.DataFrame,
                        noise: float = 0.0, seed: int = 0, thrust=None, keep_accelerations: bool = True) -> Campaign:
    """A campaign whose forces are ``model`` with ``coefficients`` plus Gaussian noise of ``noise`` times
    each DOF's standard deviation."""
    from shipid.models.base import Kinematics

    samples = samples.copy()
    if thrust is not None:
        samples["thrust"] = thrust(samples)
    column = {c: Kinematics.COLUMNS.get(c, c) for c in Kinematics.SIGNALS}  # the rate is the column n
    k = Kinematics(**{c: samples[column[c]].to_numpy() for c in Kinematics.SIGNALS if column[c] in samples.columns})
    forces = model.forces(coefficients, k, particulars)
    rng = np.random.default_rng(seed)
    for dof in model.dofs:
        f = np.asarray(forces[dof], dtype=float)
        samples[dof] = f + noise * f.std() * rng.standard_normal(len(f))
    if "K" not in model.dofs:
        samples = samples.drop(columns=["p", "phi", "pdot"])
    if not keep_accelerations:
        samples = samples.drop(columns=[c for c in ("udot", "vdot", "pdot", "rdot") if c in samples.columns])
    runs_indexed = runs.set_index("run")
    from shipid.data.derivatives import derive_accelerations

    samples, sources = derive_accelerations(samples, runs_indexed)
    return Campaign(particulars=particulars, runs=runs_indexed, samples=samples, acceleration_source=sources,
                    source="synthetic", content_hash="")
