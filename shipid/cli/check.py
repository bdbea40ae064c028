"""``shipid check CAMPAIGN``: validate a campaign without fitting, and summarise its test matrix."""
from __future__ import annotations

from shipid.cli.common import RAW

HELP = """Validate a campaign (folder or HDF5 file, time series or static table) without fitting anything.

Prints the particulars, the degrees of freedom the campaign can fit, the test matrix (runs per test type
and speed), the ranges of drift angle, rudder angle, yaw rate (prime), heel and propeller rate, how the
accelerations were obtained, what the reader did to the data, and every plausibility warning (rates that
look like deg/s, angles that look like radians, ...).  A campaign the reader refuses exits with status 2
and the error names the file, run or row and column.

examples:
  shipid check datasets/container_son_nomoto
  shipid check datasets/kvlcc2_static --json
  shipid check campaign.h5
"""


def register(sub):
    p = sub.add_parser("check", help="validate a campaign and summarise its test matrix (no fit)", description=HELP,
                       formatter_class=RAW)
    p.add_argument("campaign", help="campaign folder or HDF5 file")
    p.add_argument("--json", action="store_true", help="print the summary as JSON (default: text)")
    p.set_defaults(func=run)


def campaign_summary(campaign, warnings_seen=()) -> dict:
    """What ``shipid check`` reports, as plain data (units in the keys' names: deg, m/s, 1/s, prime)."""
    import numpy as np

    runs = campaign.runs
    s = campaign.samples
    part = campaign.particulars
    u, v, r = (s[c].to_numpy(float) for c in ("u", "v", "r"))
    U = np.hypot(u, v)
    moving = U > 1e-9
    beta = np.degrees(np.arctan2(-v[moving], u[moving]))
    r_prime = r[moving] * part.L / U[moving]

    def span(x):
        x = np.asarray(x, float)
        x = x[np.isfinite(x)]
        return [float(x.min()), float(x.max())] if len(x) else None

    matrix = {}
    for (kind, speed), group in runs.groupby([runs["test_type"], runs["U"].round(4)], sort=True):
        matrix.setdefault(kind, {})[f"{speed:g}"] = int(len(group))
    sources: dict = {}
    for value in campaign.acceleration_source.values():
        sources[value] = sources.get(value, 0) + 1
    return {
        "source": campaign.source, "name": part.name, "L_m": part.L, "U0_m_s": part.U0,
        "dofs": list(campaign.dofs), "runs": int(len(runs)), "samples": int(len(s)),
        "static_runs": len(campaign.static_runs) if hasattr(campaign, "static_runs") else 0,
        "speeds_m_s": sorted(float(x) for x in runs["U"].round(4).unique()),
        "test_matrix": matrix,
        "ranges": {
            "beta_deg": span(beta), "r_prime": span(r_prime),
            "delta_deg": span(np.degrees(s["delta"].to_numpy(float))) if "delta" in s else None,
            "phi_deg": span(np.degrees(s["phi"].to_numpy(float))) if "phi" in s else None,
            "n_1_s": span(s["n"].to_numpy(float)) if "n" in s else None,
        },
        "measured": {"thrust": "thrust" in s, "n": "n" in s, "rudder": bool(campaign.has_rudder)},
        "acceleration_source": sources,
        "ignored_columns": list(campaign.ignored_columns),
        "notes": list(getattr(campaign, "notes", ())),
        "warnings": [str(w) for w in warnings_seen],
    }


def run(args) -> int:
    import json
    import warnings

    from shipid.data import read_campaign

    with warnings.catch_warnings(record=True) as seen:
        warnings.simplefilter("always")
        campaign = read_campaign(args.campaign)
    info = campaign_summary(campaign, [w.message for w in seen])
    if args.json:
        print(json.dumps(info, indent=1))
        return 0
    print(f"{args.campaign}: valid; {info['name']}; L = {info['L_m']:g} m, U0 = {info['U0_m_s']:g} m/s")
    print(f"  {len(info['dofs'])} DOF ({', '.join(info['dofs'])}); {info['runs']} runs, {info['samples']} samples"
          + (f"; {info['static_runs']} static run(s), one row of means each" if info["static_runs"] else ""))
    speeds = info["speeds_m_s"]
    width = max([len(k) for k in info["test_matrix"]] + [9])
    print(f"  runs per test type and speed U [m/s]:")
    print("    " + f"{'test type':{width}s} " + " ".join(f"{x:>7g}" for x in speeds))
    for kind, row in info["test_matrix"].items():
        print("    " + f"{kind:{width}s} " + " ".join(f"{row.get(f'{x:g}', ''):>7}" for x in speeds))
    labels = {"beta_deg": "drift angle β [deg]", "r_prime": "yaw rate r′ [-]", "delta_deg": "rudder δ [deg]",
              "phi_deg": "heel φ [deg]", "n_1_s": "propeller rate n [1/s]"}
    for key, text in labels.items():
        rng = info["ranges"][key]
        if rng is not None:
            print(f"  {text}: {rng[0]:.4g} … {rng[1]:.4g}")
    print("  accelerations: " + ", ".join(f"{k} ({n} run{'s' if n != 1 else ''})" for k, n in info["acceleration_source"].items()))
    for col in info["ignored_columns"]:
        print(f"  note: column '{col}' is kept but used by no model")
    for note in info["notes"]:
        print(f"  note: {note}")
    for w in info["warnings"]:
        print(f"  warning: {w}")
    return 0
