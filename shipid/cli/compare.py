"""``shipid compare``: fit several models, validate on held-out runs, write the report (or metrics only)."""
from __future__ import annotations

import json
import re
import warnings
from pathlib import Path

from shipid.cli.common import (RAW, add_model_options, add_output_options, estimator_factory, fit_options, cli_model, parse_fix_items,
                               parse_link_items, progress, resolve_assignments)
from shipid.errors import InputError

HELP = """Compare models on held-out runs and write report.html and metrics.json.

Validation is k-fold over whole runs (default 5, stratified by test type and speed) or one hold-out
chosen with --holdout: a condition over the columns of the campaign's run table (run, test_type, U in
m/s and the descriptors beta_deg, phi_deg, delta_deg, amplitude, omega, ...; n, the run's mean
propeller rate in 1/s, when the samples have it). The runs that meet it are held out, the others fitted.

  comparisons  == != < <= > >=  (= is ==; a list after = or != means any of: test_type=pure_sway,pure_yaw)
  logic        and  or  not  ( )        lists  run in (R01, R02)        functions  abs(...)
  arithmetic   + - * /                  text   bare words (pure_yaw, R01) or quoted ('R-01')
  a missing descriptor (empty cell) meets no comparison, so `not abs(beta_deg) < 20` holds out the runs
  without a drift angle too. Quote the whole expression for the shell.

examples:
  shipid compare datasets/container_son_nomoto --models lagrangian abkowitz -o out/compare
  shipid compare datasets/mariner --holdout test_type=pure_yaw -o out/mariner
  shipid compare datasets/kvlcc2_static --holdout "abs(beta_deg) >= 20" --no-report -o out/drift
  shipid compare datasets/mariner --holdout "U >= 8 and test_type != resistance" -o out/fast
  shipid compare campaign.h5 --holdout runs=R010,R011 --estimator ridge -o out/c
  shipid compare campaign.h5 --fix lagrangian.Yvdot=-2.3e7 --fix abkowitz.Yvdot=-0.007 -o out/fixed

--fix values are in each model's own units (lagrangian SI, abkowitz prime): name the model
(MODEL.NAME=VALUE) for a coefficient both models have; a bare name that they read in different units
is an error. --no-report writes metrics.json, summary.csv and the coefficient tables only (no HTML,
no figures, no classic PMM analysis, no zigzag): a fraction of the time.
"""


def register(sub):
    p = sub.add_parser("compare", help="compare models on held-out runs (HTML report)", description=HELP, formatter_class=RAW)
    p.add_argument("campaign", help="campaign folder or HDF5 file")
    p.add_argument("--models", nargs="+", choices=["lagrangian", "abkowitz"], default=["lagrangian", "abkowitz"],
                   help="the models to fit and compare")
    p.add_argument("--holdout", metavar="CONDITION",
                   help="hold out the runs meeting CONDITION, e.g. \"U>=1.1\", \"abs(beta_deg)>=20\", test_type=pure_yaw, "
                        "runs=R01,R02, combined with and/or/not (default: k-fold over runs)")
    p.add_argument("--folds", type=int, default=5, help="folds of the k-fold validation (default 5)")
    p.add_argument("--seed", type=int, default=0, help="seed of the fold assignment")
    add_model_options(p)
    add_output_options(p, required=True)
    p.add_argument("--no-report", action="store_true",
                   help="metrics only: metrics.json, summary.csv and coefficients_MODEL.csv, no HTML or figures")
    p.add_argument("--json", action="store_true", help="print metrics as JSON")
    p.set_defaults(func=run)


_NUMBER = re.compile(r"(?<![A-Za-z0-9_.+-])[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?(?![A-Za-z0-9_.])")


def once_per_place(caught) -> None:
    """Issue the warnings of the fits again, once per place and text apart from its numbers: every fold
    of a cross-validation repeats a caveat (a --fix far off the campaign's own estimate) with that
    fold's numbers; the user needs it once (the first fold's)."""
    seen = set()
    for w in caught:
        key = (w.category, w.filename, w.lineno, _NUMBER.sub("#", str(w.message)))
        if key not in seen:
            seen.add(key)
            warnings.warn_explicit(w.message, w.category, w.filename, w.lineno)


def run(args) -> int:
    from shipid.data import read_campaign
    from shipid.identify.holdout import parse_holdout
    from shipid.workflow.compare import compare_per_model, metrics_of, write_comparison_report, write_metrics_only
    from shipid.workflow.fit import harmonic_analysis
    from shipid.workflow.output import check_output, claim_output

    # every option is checked before the campaign is read and before any fit
    holdout = parse_holdout(args.holdout) if args.holdout else None
    fixes, link_items = parse_fix_items(args.fix), parse_link_items(args.link)
    check_output(args.output, args.overwrite)        # before the fits, not after them
    if holdout is None and args.folds < 2:
        raise InputError(f"{args.folds} folds", column="--folds", expected="at least 2 folds")
    campaign = read_campaign(args.campaign)
    models = {kind: cli_model(kind, campaign, args) for kind in args.models}
    fixed = resolve_assignments(fixes, models, campaign.particulars, "--fix")
    links = resolve_assignments(link_items, models, campaign.particulars, "--link")
    factories = {kind: estimator_factory(args, kind) for kind in args.models}
    if holdout is not None:
        held = holdout.runs_of(campaign)
        if not args.json:
            print(f"hold-out {holdout}: {len(held)} of {len(campaign.runs)} runs held out")
    steps = len(models) * (1 if holdout else args.folds + 1)
    caught = []
    try:
        with progress(steps, "fitting") as bar, warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            comparison = compare_per_model(campaign, models, fixed, links, holdout=holdout, folds=args.folds,
                                           seed=args.seed, progress=bar, factories=factories, **fit_options(args))
    finally:
        once_per_place(caught)     # also when a fit fails: a caveat may be its explanation
    with claim_output(args.output, args.overwrite):
        if args.no_report:
            path = write_metrics_only(comparison, args.output, fixed)
        else:
            path = write_comparison_report(comparison, args.output, *harmonic_analysis(campaign))
    if args.json:
        from shipid.atomic import plain

        print(json.dumps(plain(metrics_of(comparison, fixed)), indent=1, default=float))
    else:
        print(f"{comparison.scheme}:")
        print(f"{'model':12s} {'DOF':3s} {'R2 train':>9s} {'R2 held-out':>11s} {'NRMSE held-out':>14s}")
        for row in comparison.summary_rows():
            print(f"{row['model']:12s} {row['dof']:3s} {row['r2_train']:9.4f} {row['r2_heldout']:11.4f} {row['nrmse_heldout']:14.4f}")
        print(f"\n{'metrics' if args.no_report else 'report'}: {path}")
    return 0
