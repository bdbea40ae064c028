"""``shipid predict``: forces of a vessel file's model for the samples of a campaign."""
from __future__ import annotations

import sys

import pandas as pd

from shipid.cli.common import RAW

HELP = """Predict the forces of a saved model for every sample of a campaign.

Writes a CSV with columns run, t, X, Y, K, N (K is 0 for a 3-DOF model).

example:
  shipid predict models/container_son_nomoto_lagrangian.vessel.json datasets/container_son_nomoto -o predictions.csv
"""


def register(sub):
    p = sub.add_parser("predict", help="predict forces of a vessel file for a campaign", description=HELP, formatter_class=RAW)
    p.add_argument("vessel", help="vessel file (*.vessel.json)")
    p.add_argument("campaign", help="campaign folder or HDF5 file")
    p.add_argument("-o", "--output", required=True, help="CSV file to write")
    p.set_defaults(func=run)


def run(args) -> int:
    from shipid.atomic import atomic_path
    from shipid.data import read_campaign
    from shipid.vessel import load_vessel

    from shipid.errors import InputError

    vessel = load_vessel(args.vessel)
    vessel.require_model("shipid predict (forces from the identified model)")
    campaign = read_campaign(args.campaign)
    options = vessel.model.options
    for option, column in (("thrust", "thrust"), ("rudder", "delta")):
        if options.get(option) and column not in campaign.samples.columns:
            raise InputError(f"the model has {option} terms but the campaign has no {column!r} column",
                             file=args.campaign, column=column, expected=f"a {column} column, or a model fitted without {option} terms")
    if set(vessel.dofs) != set(campaign.dofs):
        print(f"note: the model has {len(vessel.dofs)} DOF ({', '.join(vessel.dofs)}), the campaign {len(campaign.dofs)}; "
              "DOFs the model does not have are written as 0", file=sys.stderr)
    forces = vessel.forces_of_campaign(campaign)
    frame = pd.DataFrame({"run": campaign.samples["run"], "t": campaign.samples["t"]})
    for dof in ("X", "Y", "K", "N"):
        frame[dof] = forces.get(dof, 0.0)
    with atomic_path(args.output, suffix=".csv") as tmp:
        frame.to_csv(tmp, index=False, float_format="%.10g")
    print(f"wrote {args.output} ({len(frame)} samples, {len(campaign.runs)} runs)")
    return 0
