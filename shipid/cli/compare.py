"""``shipid compare``: fit several models, validate on held-out runs, write the HTML report."""
from __future__ import annotations

import json

from shipid.cli.common import (RAW, add_model_options, estimator_factory, fit_options, model_options, parse_assignments,
                               parse_links, progress)

HELP = """Compare models on held-out runs and write report.html and metrics.json.

Validation is k-fold over whole runs (default 5) or a named hold-out.

examples:
  shipid compare datasets/container_son_nomoto --models lagrangian abkowitz -o out/compare
  shipid compare datasets/mariner --holdout test_type=pure_yaw -o out/mariner
  shipid compare campaign.h5 --holdout runs=R010,R011 --estimator ridge -o out/c
"""


def register(sub):
    p = sub.add_parser("compare", help="compare models on held-out runs (HTML report)", description=HELP, formatter_class=RAW)
    p.add_argument("campaign", help="campaign folder or HDF5 file")
    p.add_argument("--models", nargs="+", choices=["lagrangian", "abkowitz"], default=["lagrangian", "abkowitz"])
    p.add_argument("--holdout", help="test_type=TYPE[,TYPE] or runs=ID[,ID] (default: k-fold over runs)")
    p.add_argument("--folds", type=int, default=5, help="folds of the k-fold validation (default 5)")
    p.add_argument("--seed", type=int, default=0, help="seed of the fold assignment")
    add_model_options(p)
    p.add_argument("-o", "--output", required=True, help="report folder to write")
    p.add_argument("--json", action="store_true", help="print metrics as JSON")
    p.set_defaults(func=run)


def run(args) -> int:
    from shipid.data import read_campaign
    from shipid.identify.harmonic import harmonic_derivatives, summarise_harmonic
    from shipid.identify.validate import compare_models, parse_holdout
    from shipid.models import model_for_campaign
    from shipid.report.compare import write_comparison_report

    holdout = parse_holdout(args.holdout) if args.holdout else None
    campaign = read_campaign(args.campaign)
    models = {kind: model_for_campaign(kind, campaign, **model_options(kind, args)) for kind in args.models}
    factories = {kind: estimator_factory(args, kind) for kind in args.models}
    steps = len(models) * (1 if holdout else args.folds + 1)
    with progress(steps, "fitting") as bar:
        comparison = compare_models(campaign, models, None, holdout=holdout, folds=args.folds, seed=args.seed,
                                    progress=bar, factories=factories, fixed=parse_assignments(args.fix, "--fix"),
                                    links=parse_links(args.link), **fit_options(args))
    harmonic = harmonic_derivatives(campaign)
    path = write_comparison_report(comparison, args.output, harmonic, summarise_harmonic(harmonic))
    if args.json:
        print(json.dumps(comparison.to_json(), indent=1, default=float))
    else:
        print(f"{comparison.scheme}:")
        print(f"{'model':12s} {'DOF':3s} {'R2 train':>9s} {'R2 held-out':>11s} {'NRMSE held-out':>14s}")
        for row in comparison.summary_rows():
            print(f"{row['model']:12s} {row['dof']:3s} {row['r2_train']:9.4f} {row['r2_heldout']:11.4f} {row['nrmse_heldout']:14.4f}")
        print(f"\nreport: {path}")
    return 0
