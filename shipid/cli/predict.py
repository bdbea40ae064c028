"""``shipid predict``: forces of a vessel file's model beside the measured ones, for every sample of a campaign."""
from __future__ import annotations

import sys

import numpy as np
import pandas as pd

from shipid.cli.common import RAW
from shipid.errors import InputError

HELP = """Predict the forces of a saved model for every sample of a campaign, beside the measured ones.

Writes a CSV in the campaign's own system of units (SI, or prime for a prime campaign: SNAME,
X' = X/(rho U^2 L^2/2), K', N' with L^3, U the run's speed and L, rho the campaign's, exactly as its files):
  run, t, X, Y, K, N, X_measured, Y_measured, K_measured, N_measured
and beside it OUTPUT.units.json: the unit of every column, the system, the files and R² per DOF.
With --units-in-header the headers carry the units instead, each prediction beside its measurement:
  SI campaign:     run, t [s], X [N], X_measured [N], Y [N], Y_measured [N], ..., N [N m], N_measured [N m]
  prime campaign:  run, t', X', X'_measured, Y', Y'_measured, ...
"Measured" is the campaign's hull force as the model sees it (with rigid-body inertia added back when
the campaign says forces_include_inertia). A DOF only the model has gets no measured column, one only
the campaign has no predicted column, and the command warns: a 3-DOF model (fitted without roll) on a
4-DOF campaign leaves out K and the heel effects in X, Y, N.

example:
  shipid predict models/container_son_nomoto_lagrangian.vessel.json datasets/container_son_nomoto -o predictions.csv
"""

DOFS = ("X", "Y", "K", "N")
_KIND = {"X": "force", "Y": "force", "K": "moment", "N": "moment"}


def register(sub):
    p = sub.add_parser("predict", help="predict forces of a vessel file for a campaign", description=HELP, formatter_class=RAW)
    p.add_argument("vessel", help="vessel file (*.vessel.json)")
    p.add_argument("campaign", help="campaign folder or HDF5 file")
    p.add_argument("-o", "--output", required=True, help="CSV file to write (and OUTPUT.units.json beside it)")
    p.add_argument("--units-in-header", action="store_true",
                   help="headers with units (X [N], X_measured [N], ...; prime: X', X'_measured) instead of the "
                        "plain names run, t, X, Y, K, N, X_measured, ... (default: plain names + OUTPUT.units.json)")
    p.set_defaults(func=run)


def campaign_is_prime(campaign, path) -> bool:
    """Whether the campaign's files are in the prime system (``"prime": true`` in vessel.json or the
    HDF5 root attributes); the in-memory campaign is SI either way."""
    flag = getattr(campaign, "prime", None)
    if flag is not None:
        return bool(flag)
    import json
    from pathlib import Path

    path = Path(path)
    if path.is_dir():
        meta = json.loads((path / "vessel.json").read_text(encoding="utf-8"))
        return bool(meta.get("prime", False))
    import h5py

    with h5py.File(path, "r") as h5:
        return bool(h5.attrs.get("prime", False))


def dof_mismatch(model_dofs, campaign_dofs) -> str | None:
    """A warning naming the likely cause when the model and the campaign do not have the same DOFs."""
    model_dofs, campaign_dofs = tuple(model_dofs), tuple(campaign_dofs)
    if set(model_dofs) == set(campaign_dofs):
        return None
    if "K" in campaign_dofs and "K" not in model_dofs:
        return ("the model has 3 DOF (X, Y, N: fitted to a campaign without roll) and this campaign 4 (it measured p, phi "
                "and K): K is not predicted, and X, Y, N leave out the heel terms the campaign's runs excite. Use a model "
                "fitted to a campaign with roll (shipid fit CAMPAIGN ...) if the heel matters.")
    return ("the model has 4 DOF (X, Y, K, N) and this campaign 3 (no p, phi, K columns): the forces are those of the "
            "upright ship (p = phi = 0) and K has no measured column. Likely a model fitted to another campaign; for "
            "this one, shipid fit CAMPAIGN gives a 3-DOF model.")


def particulars_mismatch(vessel, campaign) -> str | None:
    a, b = vessel.particulars, campaign.particulars
    if abs(a.L - b.L) <= 0.01 * b.L and abs(a.rho - b.rho) <= 0.01 * b.rho:
        return None
    return (f"the model is of {a.name!r} (L = {a.L:g} m, rho = {a.rho:g} kg/m^3), the campaign of {b.name!r} "
            f"(L = {b.L:g} m, rho = {b.rho:g} kg/m^3): the forces are the model's ship at the campaign's motions. "
            "Likely a vessel file of another ship or scale.")


def prediction_table(vessel, campaign, prime: bool, units_in_header: bool = True) -> pd.DataFrame:
    """run, t and the predicted and measured forces, SI or prime (see HELP): with ``units_in_header`` each
    prediction beside its measurement with the unit in the header, else the plain names of the design
    (run, t, X, Y, K, N, then X_measured, ...)."""
    from shipid.units import UNITS, PrimeSystem

    predicted = vessel.forces_of_campaign(campaign)
    samples = campaign.samples
    U = campaign.runs["U"].reindex(samples["run"]).to_numpy(dtype=float)
    system = PrimeSystem(campaign.particulars.L, campaign.particulars.rho)

    def own(values, kind):
        values = np.asarray(values, dtype=float)
        return system.to_prime(values, kind, U) if prime else values

    def header(name, kind, suffix=""):
        if not units_in_header:
            return f"{name}{suffix}"
        return f"{name}'{suffix}" if prime else f"{name}{suffix} [{UNITS[kind]}]"

    frame = {"run": samples["run"].to_numpy(), header("t", "time"): own(samples["t"], "time")}
    measured = {}
    for dof in DOFS:
        if dof in vessel.dofs:
            frame[header(dof, _KIND[dof])] = own(np.broadcast_to(predicted[dof], len(samples)), _KIND[dof])
        if dof in campaign.dofs:
            (frame if units_in_header else measured)[header(dof, _KIND[dof], "_measured")] = own(campaign.column(dof), _KIND[dof])
    frame.update(measured)
    return pd.DataFrame(frame)


def column_units(columns, prime: bool) -> dict:
    """The unit of each plain-named column (prime: "-" for forces and t' = tU/L)."""
    from shipid.units import UNITS

    out = {}
    for c in columns:
        base = c.replace("_measured", "")
        if c == "run":
            out[c] = "id"
        elif base == "t":
            out[c] = "- (t' = t U/L)" if prime else UNITS["time"]
        else:
            out[c] = "- (prime, SNAME)" if prime else UNITS[_KIND[base]]
    return out


def run(args) -> int:
    from shipid.atomic import atomic_path
    from shipid.data import read_campaign
    from shipid.identify.metrics import dof_metrics
    from shipid.vessel import load_vessel

    vessel = load_vessel(args.vessel)
    vessel.require_model("shipid predict (forces from the identified model)")
    campaign = read_campaign(args.campaign)
    options = vessel.model.options
    for option, column in (("thrust", "thrust"), ("rudder", "delta")):
        if options.get(option) and column not in campaign.samples.columns:
            raise InputError(f"the model has {option} terms but the campaign has no {column!r} column",
                             file=args.campaign, column=column, expected=f"a {column} column, or a model fitted without {option} terms")
    prime = campaign_is_prime(campaign, args.campaign)
    for warning in (dof_mismatch(vessel.dofs, campaign.dofs), particulars_mismatch(vessel, campaign)):
        if warning:
            print(f"shipid predict: warning: {warning}", file=sys.stderr)
    frame = prediction_table(vessel, campaign, prime, units_in_header=args.units_in_header)
    pairs = [(c, c.replace("_measured", "")) for c in frame.columns if "_measured" in c]
    r2 = {p.split()[0].rstrip("'"): dof_metrics(frame[m].to_numpy(), frame[p].to_numpy())["r2"]
          for m, p in pairs if p in frame.columns}
    fit = ", ".join(f"{d} {v:.4f}" for d, v in r2.items())
    units_file = None
    if not args.units_in_header:
        from pathlib import Path

        from shipid.atomic import atomic_write_json

        units_file = Path(f"{args.output}").with_suffix("").with_suffix(".units.json") \
            if str(args.output).endswith(".csv") else Path(f"{args.output}.units.json")
        info = {"system": "prime" if prime else "SI", "units": column_units(frame.columns, prime),
                "vessel": str(args.vessel), "campaign": str(args.campaign), "r2": r2}
    with atomic_path(args.output, suffix=".csv") as tmp:
        frame.to_csv(tmp, index=False, float_format="%.10g")
        if units_file is not None:
            atomic_write_json(units_file, info)
    print(f"wrote {args.output} ({len(frame)} samples, {len(campaign.runs)} runs, {'prime' if prime else 'SI'} units"
          + (f"; R² {fit}" if fit else "") + ")")
    return 0
