"""Fit speed against the physical limit: one least-squares solve of the same design matrix.

Campaign: 100 runs x 2000 samples (4 DOF, synthetic, harmonic PMM kinematics).  The limit is the
cheapest exact solve of the same problem: the normal equations AᵀA x = Aᵀy of the stacked, weighted
design matrix by Cholesky (scipy.linalg.cho_factor / cho_solve, columns scaled) — forming AᵀA is the O(n p²) work any
solver must do once.  (numpy.linalg.lstsq, an SVD of A, is printed too: the fit beats it, so it is not
the limit.)  Reported, as ratios to the Cholesky solve:
  fit (ols)    — shipid's whole fit (design matrix, two weighted solves with refinement, covariance,
                 diagnostics, result) with OLS;
  fit (auto)   — the same with the default estimator (OLS, physical signs where they cost nothing);
  design       — building the design matrix alone;
  read / pandas — read_campaign on the CSV folder over pandas.read_csv of the same timeseries.csv;
  envelope     — the validity-envelope check of Vessel.forces on 10 000 rows inside the envelope, as a
                 fraction of the forces call without it (the fitted vessel of each model kind; budget 5 %).
The main figures go to benchmarks/results.json (``record("fit", ...)``, see results.py).
Usage: python benchmarks/bench_fit.py [--runs 100] [--samples 2000] [--repeat 3]
(on a shared machine set OPENBLAS_NUM_THREADS=1: thread contention makes small LAPACK calls erratic)
"""
from __future__ import annotations

import argparse
import json
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import pandas as pd
import scipy.linalg

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from shipid.data import read_campaign, write_campaign_csv  # noqa: E402
from shipid.synthetic import example_particulars, pmm_samples, standard_test_matrix, synthesize_campaign  # noqa: E402
from shipid.identify import OLS, AutoLS, fit_model  # noqa: E402
from shipid.identify.fit import build_design  # noqa: E402
from shipid.models import make_model  # noqa: E402

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))
from helpers import plausible_coefficients  # noqa: E402

sys.path.insert(0, str(Path(__file__).resolve().parent))
from results import record  # noqa: E402


def best_of(fn, repeat):
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return min(times)


def campaign_of(n_runs, n_samples, kind):
    part = example_particulars()
    base = standard_test_matrix(part.U0, rudder=True, L=part.L, speeds=(0.7, 0.85, 1.0, 1.15))
    runs = base.sample(n=n_runs, replace=n_runs > len(base), random_state=0).reset_index(drop=True)
    runs["run"] = [f"R{i + 1:03d}" for i in range(n_runs)]
    samples = pmm_samples(runs, samples_per_run=n_samples)
    model = make_model(kind, rudder=True)
    truth = plausible_coefficients(model, part, samples, magnitude=100.0 if kind == "lagrangian" else 1.0)
    return synthesize_campaign(model, truth, part, runs, samples, noise=0.01), model, runs, samples


def envelope_overhead(vessel, repeat, n=10_000):
    """(forces s, forces with the envelope check s) on ``n`` rows inside the vessel's envelope, best of ``repeat``."""
    env, L = vessel.envelope, vessel.particulars.L
    rng = np.random.default_rng(0)
    U = rng.uniform(*env["U"], n)
    vp = rng.uniform(-0.5, 0.5, n) * max(map(abs, env["v_prime"]))
    rp = rng.uniform(-0.5, 0.5, n) * max(map(abs, env["r_prime"]))
    nu = np.column_stack([U * np.sqrt(1 - vp**2), U * vp, np.zeros(n), rp * U / L])
    delta = 0.5 * max(map(abs, env["delta"]))
    off = best_of(lambda: vessel.forces(nu, delta=delta, check_envelope=False), max(repeat, 10))
    on = best_of(lambda: vessel.forces(nu, delta=delta), max(repeat, 10))
    return off, on


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--runs", type=int, default=100)
    ap.add_argument("--samples", type=int, default=2000)
    ap.add_argument("--repeat", type=int, default=3)
    args = ap.parse_args(argv)
    report = {}
    for kind in ("lagrangian", "abkowitz"):
        campaign, model, runs, samples = campaign_of(args.runs, args.samples, kind)
        fit_time = best_of(lambda: fit_model(campaign, model, OLS()), args.repeat)
        auto_time = best_of(lambda: fit_model(campaign, model, AutoLS()), args.repeat)
        design = build_design(model, campaign)
        weights = {d: 1.0 / np.mean(design.target[d] ** 2) for d in model.dofs}
        A, y = design.dense(weights)
        excited = np.any(A != 0.0, axis=0)  # an unexcited column would make AᵀA singular
        A = np.asfortranarray(A[:, excited])

        def cholesky():
            # columns scaled to unit norm (O(p²), free) so that the factorisation does not fail on scale
            # alone; a 1e-12 jitter on the unit diagonal keeps it defined where the campaign leaves a
            # direction undetermined (the fit handles those by its rank tolerance instead)
            G = A.T @ A
            d = 1.0 / np.sqrt(np.diag(G))
            factor = scipy.linalg.cho_factor(G * np.outer(d, d) + 1e-12 * np.eye(len(d)))
            return d * scipy.linalg.cho_solve(factor, d * (A.T @ y))

        chol_time = best_of(cholesky, args.repeat)
        lstsq_time = best_of(lambda: np.linalg.lstsq(A, y, rcond=None), args.repeat)
        design_time = best_of(lambda: build_design(model, campaign), args.repeat)
        forces_off, forces_on = envelope_overhead(fit_model(campaign, model, OLS()).to_vessel(), args.repeat)
        report[kind] = {"rows": int(A.shape[0]), "columns": int(A.shape[1]), "fit_s": fit_time, "fit_auto_s": auto_time,
                        "design_s": design_time, "cholesky_s": chol_time, "lstsq_s": lstsq_time,
                        "fit_over_cholesky": fit_time / chol_time, "fit_auto_over_cholesky": auto_time / chol_time,
                        "design_over_cholesky": design_time / chol_time, "lstsq_over_cholesky": lstsq_time / chol_time,
                        "forces_10k_s": forces_off, "envelope_check_fraction": forces_on / forces_off - 1.0}
        print(f"{kind:10s}: design {A.shape[0]}x{A.shape[1]}  Cholesky of AᵀA {chol_time * 1e3:7.1f} ms  ratios to it: "
              f"fit (ols) {fit_time / chol_time:5.2f}  fit (auto) {auto_time / chol_time:5.2f}  "
              f"design alone {design_time / chol_time:5.2f}  lstsq {lstsq_time / chol_time:5.2f}  "
              f"(fit {fit_time * 1e3:.1f} ms, auto {auto_time * 1e3:.1f} ms)")
        print(f"{'':10s}  forces on 10 000 rows {forces_off * 1e3:.2f} ms; the envelope check adds "
              f"{100 * (forces_on / forces_off - 1.0):+.1f} % (budget 5 %)")
    with tempfile.TemporaryDirectory() as tmp:
        folder = write_campaign_csv(Path(tmp) / "c", campaign.particulars.to_dict(), runs,
                                    campaign.samples.drop(columns=["udot", "vdot", "pdot", "rdot"]), float_format="%.8g")
        read_time = best_of(lambda: read_campaign(folder), args.repeat)
        pandas_time = best_of(lambda: pd.read_csv(folder / "timeseries.csv"), args.repeat)
    report["read"] = {"read_campaign_s": read_time, "pandas_read_csv_s": pandas_time, "read_over_pandas": read_time / pandas_time}
    print(f"read      : read_campaign {read_time * 1e3:7.1f} ms  pandas.read_csv {pandas_time * 1e3:7.1f} ms  "
          f"ratio = {read_time / pandas_time:.2f}")
    print(json.dumps(report, indent=1))
    figures = {"read_over_pandas": report["read"]["read_over_pandas"], "read_campaign_s": read_time}
    for kind in ("lagrangian", "abkowitz"):
        figures.update({f"{kind}_{key}": report[kind][key] for key in (
            "fit_s", "fit_auto_s", "fit_over_cholesky", "fit_auto_over_cholesky", "design_over_cholesky",
            "lstsq_over_cholesky", "forces_10k_s", "envelope_check_fraction")})
    figures["workload"] = f"{args.runs} runs x {args.samples} samples, 4 DOF, best of {args.repeat}"
    record("fit", figures)
    return report


if __name__ == "__main__":
    main()
