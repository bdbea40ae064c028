"""``shipid fit``: fit one model to a campaign and export the vessel file."""
from __future__ import annotations

import json
import sys
from pathlib import Path

from shipid.cli.common import (RAW, add_model_options, estimator_factory, fit_options, model_options, parse_assignments,
                               parse_links)

HELP = """Fit a manoeuvring model to a PMM campaign and write the vessel file.

examples:
  shipid fit datasets/container_son_nomoto --model lagrangian -o models/container.vessel.json
  shipid fit datasets/mariner --model abkowitz --estimator ridge -o mariner.vessel.json
  shipid fit campaign.h5 --model lagrangian --fix Yvdot=-1.2e7 --estimator constrained -o m.vessel.json
  shipid fit datasets/container_son_nomoto --model lagrangian --no-auto-links -o free_rudder.vessel.json

When the campaign's rudder runs are all at one propeller loading (it cannot separate the rudder's thrust
terms from its u² terms) and the propeller diameter is known, the thrust terms are linked to the u² terms
by momentum theory and the fit says so in a warning; --no-auto-links fits them freely, --link/--fix sets
another split.
"""


def register(sub):
    p = sub.add_parser("fit", help="fit a model to a campaign, write a vessel file", description=HELP, formatter_class=RAW)
    p.add_argument("campaign", help="campaign folder (vessel.json, runs.csv, timeseries.csv) or HDF5 file")
    p.add_argument("--model", choices=["lagrangian", "abkowitz"], default="lagrangian")
    add_model_options(p)
    p.add_argument("-o", "--output", required=True, help="vessel file to write (*.vessel.json)")
    p.add_argument("--json", action="store_true", help="print the fit summary as JSON instead of the text report")
    p.set_defaults(func=run)


def fit_from_args(args, campaign=None):
    from shipid.data import read_campaign
    from shipid.identify import fit_model
    from shipid.models import model_for_campaign

    campaign = read_campaign(args.campaign) if campaign is None else campaign
    if campaign.ignored_columns:
        print("note: columns not used by the models: " + ", ".join(campaign.ignored_columns), file=sys.stderr)
    model = model_for_campaign(args.model, campaign, **model_options(args.model, args))
    estimator = estimator_factory(args, args.model)()
    return fit_model(campaign, model, estimator, fixed=parse_assignments(args.fix, "--fix"), links=parse_links(args.link),
                     **fit_options(args))


def run(args) -> int:
    result = fit_from_args(args)
    vessel = result.to_vessel()
    vessel.save(Path(args.output))
    if args.json:
        print(json.dumps({"output": str(args.output), "metrics": result.metrics, "aic": result.statistics["aic"],
                          "bic": result.statistics["bic"], "warnings": result.diagnostics["warnings"]}, indent=1))
    else:
        print(result.report())
        print(f"\nwrote {args.output}")
    return 0
