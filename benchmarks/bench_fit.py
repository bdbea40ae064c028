"""Fit speed against the physical limit: one least-squares solve of the same design matrix.

Campaign: 100 runs x 2000 samples (4 DOF, synthetic, harmonic PMM kinematics).  Reported:
  fit / lstsq   — shipid's whole fit (design matrix, two weighted solves with refinement, covariance,
                  diagnostics, result) over a bare numpy.linalg.lstsq on the stacked, weighted design
                  matrix of the same problem (goal: <= 3, and well under a second);
  read / pandas — read_campaign on the CSV folder over pandas.read_csv of the same timeseries.csv.
Usage: python benchmarks/bench_fit.py [--runs 100] [--samples 2000] [--repeat 3]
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

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from shipid.data import read_campaign, write_campaign_csv  # noqa: E402
from shipid.synthetic import example_particulars, pmm_samples, standard_test_matrix, synthesize_campaign  # noqa: E402
from shipid.identify import OLS, fit_model  # noqa: E402
from shipid.identify.fit import build_design  # noqa: E402
from shipid.models import make_model  # noqa: E402

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))
from helpers import plausible_coefficients  # noqa: E402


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
        design = build_design(model, campaign)
        weights = {d: 1.0 / np.mean(design.target[d] ** 2) for d in model.dofs}
        A, y = design.dense(weights)
        lstsq_time = best_of(lambda: np.linalg.lstsq(A, y, rcond=None), args.repeat)
        design_time = best_of(lambda: build_design(model, campaign), args.repeat)
        report[kind] = {"rows": int(A.shape[0]), "columns": int(A.shape[1]), "fit_s": fit_time, "design_s": design_time,
                        "lstsq_s": lstsq_time, "fit_over_lstsq": fit_time / lstsq_time}
        print(f"{kind:10s}: design {A.shape[0]}x{A.shape[1]}  fit {fit_time * 1e3:7.1f} ms  "
              f"(design {design_time * 1e3:6.1f} ms)  lstsq {lstsq_time * 1e3:7.1f} ms  ratio fit/lstsq = {fit_time / lstsq_time:.2f}")
    with tempfile.TemporaryDirectory() as tmp:
        folder = write_campaign_csv(Path(tmp) / "c", campaign.particulars.to_dict(), runs,
                                    campaign.samples.drop(columns=["udot", "vdot", "pdot", "rdot"]), float_format="%.8g")
        read_time = best_of(lambda: read_campaign(folder), args.repeat)
        pandas_time = best_of(lambda: pd.read_csv(folder / "timeseries.csv"), args.repeat)
    report["read"] = {"read_campaign_s": read_time, "pandas_read_csv_s": pandas_time, "read_over_pandas": read_time / pandas_time}
    print(f"read      : read_campaign {read_time * 1e3:7.1f} ms  pandas.read_csv {pandas_time * 1e3:7.1f} ms  "
          f"ratio = {read_time / pandas_time:.2f}")
    print(json.dumps(report, indent=1))
    return report


if __name__ == "__main__":
    main()
