"""``shipid capability``: DP capability polar plots (CPPP) and the DNV-ST-0111 Level 1 notation."""
from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from shipid.cli.common import RAW, add_output_options, scheduler_of
from shipid.errors import InputError

__all__ = ["register", "run"]

EXAMPLE = """examples:
  shipid capability models/container_son_nomoto_lagrangian.vessel.json \\
      --thrusters pipelines/container_thrusters.toml --method cppp --current 0,0.5,1.0 --failures -o out/cap
  shipid capability models/container_son_nomoto_lagrangian.vessel.json \\
      --thrusters pipelines/container_thrusters.toml --method dnv-l1 --failures groups -o out/l1
  shipid vessel new --name "PSV 80" --L 80 --B 18 --T 6 --displacement 6200 \\
      --hull frontal_wind_area=300 --hull lateral_wind_area=900 -o psv.vessel.json
  shipid capability psv.vessel.json --thrusters psv_thrusters.toml --method dnv-l1 --failures -o out/psv
  shipid capability --surrogate models/container_son_nomoto_lagrangian.surrogate.json --query 2.0,0.5,45

Directions are where wind, waves and current come FROM, clockwise from the bow (0 = head-on).
Outputs in OUT: capability.csv, allocation.csv, loads.csv (units in the headers: 'max_wind [m/s]'),
summary.json (with where each hull quantity came from), polar.png/.svg, report.html.  Where each hull
quantity came from is printed on stderr.
"""


def _floats(text: str, what: str) -> list[float]:
    try:
        return [float(x) for x in text.split(",") if x.strip()]
    except ValueError as exc:
        raise InputError(f"{what} must be comma-separated numbers, got '{text}'", column=what, expected="e.g. 0,0.5,1.0") from exc


def register(subparsers) -> argparse.ArgumentParser:
    p = subparsers.add_parser("capability", help="DP capability polar plots (CPPP) and DNV-ST-0111 Level 1",
                              description=__doc__, epilog=EXAMPLE, formatter_class=RAW)
    p.add_argument("vessel", nargs="?", help="vessel file (models/NAME.vessel.json)")
    p.add_argument("--thrusters", help="thruster layout TOML ([[thruster]], optional [hull])")
    p.add_argument("--method", choices=["cppp", "dnv-l1"], default="cppp")
    p.add_argument("--current", default=None, help="current speeds for cppp, m/s (default 0,0.5,1.0)")
    p.add_argument("--waves", default=None, help="wind-sea (Hs = 0.21 V²/g, default) | none | Hs in m")
    p.add_argument("--tp", type=float, default=None, help="peak period for a fixed Hs, s (default Pierson–Moskowitz)")
    p.add_argument("--step", type=float, default=10.0, help="heading step, deg (default 10)")
    p.add_argument("--failures", nargs="?", const="all", default=None, metavar="KINDS",
                   help="failure cases: single (each thruster), groups (each redundancy group), power (each [[power]] "
                        "source), all (the three; the flag alone), none, or a comma list, e.g. groups,power")
    p.add_argument("--force", action="store_true",
                   help="accept a [hull] that disagrees with the vessel file by more than 5 %% and thrusters outside "
                        "|x| ≤ 0.6 L, |y| ≤ 0.6 B (each is reported; the vessel file's values are used)")
    p.add_argument("--wind", choices=["dnv", "blocks", "coefficients"], default="dnv", help="wind load model (cppp)")
    p.add_argument("--current-model", choices=["model", "dnv", "coefficients"], default=None,
                   help="current loads: the vessel's identified model (default with a vessel) or DNV's formula")
    p.add_argument("--drift", choices=["paper", "paper-regular", "dnv"], default="paper", help="wave drift formula (cppp)")
    p.add_argument("--tol", type=float, default=0.01, help="tolerance on the limiting wind, m/s")
    p.add_argument("--train-surrogate", action="store_true", help="train the MLP surrogate (written to OUT/surrogate.json)")
    p.add_argument("--surrogate", metavar="FILE", help="answer --query from a trained surrogate instead of computing")
    p.add_argument("--query", metavar="HS,CURRENT,DIR", help="with --surrogate: Hs (m), current (m/s), direction (deg)")
    add_output_options(p, execution=True)
    p.set_defaults(func=run)
    return p


def run(args) -> int:
    if args.surrogate:
        from shipid.workflow.capability import query_surrogate

        if not args.query:
            raise InputError("--surrogate needs --query HS,CURRENT,DIR", column="--query", expected="e.g. --query 2.0,0.5,45")
        q = _floats(args.query, "query")
        if len(q) != 3:
            raise InputError("--query takes three numbers", column="--query", expected="HS,CURRENT,DIR")
        print(json.dumps(query_surrogate(args.surrogate, *q)))      # capped at the training range, flagged in the output
        return 0
    if not args.output:
        raise InputError("no output folder", column="--output", expected="-o OUT")
    if not args.thrusters:
        raise InputError("no thruster file", column="--thrusters", expected="--thrusters FILE.toml")
    opts = {"vessel": args.vessel, "thrusters": args.thrusters, "method": args.method,
            "currents": _floats(args.current, "current") if args.current is not None else [0.0, 0.5, 1.0],
            "waves": args.waves if args.waves is not None else "wind-sea", "tp": args.tp, "step_deg": args.step,
            "failures": args.failures or False, "force": args.force, "wind": args.wind, "drift": args.drift, "tol": args.tol,
            "current_model": args.current_model or ("model" if args.vessel else "dnv"),
            "surrogate": args.train_surrogate, "scheduler": scheduler_of(args)}
    given = {k for k, v in (("currents", args.current), ("waves", args.waves), ("tp", args.tp),
                            ("surrogate", args.train_surrogate or None)) if v is not None}
    if args.current is not None and not opts["currents"]:
        raise InputError(f"--current needs at least one speed, got '{args.current}'", column="--current", expected="e.g. 0,0.5,1.0")
    from shipid.workflow.capability import run_capability
    from shipid.workflow.output import claim_output

    with claim_output(args.output, args.overwrite):
        summary = run_capability(opts, Path.cwd(), Path(args.output), progress=sys.stderr.isatty(), given=given)
    out = Path(args.output)
    line = f"capability written to {out} (polar: {out / 'polar.png'})"
    if "notation" in summary:
        line += f"; {summary['notation']}"
    print(line)
    return 0
