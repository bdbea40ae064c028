"""``shipid mooring``: the AHP-K study (active mooring, DP, active hybrid position keeping)."""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

from shipid.cli.common import RAW, add_output_options
from shipid.errors import InputError

__all__ = ["register", "run"]

EXAMPLE = """examples:
  shipid mooring pipelines/ahpk-barents.toml -o out/ahpk
  shipid mooring pipelines/ahpk-barents.toml --modes ahpk dp --duration-scale 0.1 -o out/ahpk_quick
  shipid run pipelines/ahpk-barents.toml -o out/ahpk             # the same

The scenario file's [mooring] section names the rig's vessel file, the modes, the weather cases
([[mooring.weather]]: hs, wind, duration, ...), the ropes and winches ([mooring.layout]) and the cost model.
Outputs in OUT: table3.csv (mode, mdo_t, cost_usd, co2_t, nox_kg, max_offset_m, thruster_active_s,
holds_until_wind_mps, holds_until_hs_m), table3_paper.csv, summary.json, timeseries_<mode>.h5 (1 Hz),
cost_energy.png, position.png, ahpk.png, report.html.
"""


def register(subparsers) -> argparse.ArgumentParser:
    p = subparsers.add_parser("mooring", help="AHP-K study: HMPE ropes on active winches plus DP, fuel, cost, emissions",
                              description=__doc__, epilog=EXAMPLE, formatter_class=RAW)
    p.add_argument("scenario", help="scenario TOML with a [mooring] section (e.g. pipelines/ahpk-barents.toml)")
    p.add_argument("--modes", nargs="+", choices=["active", "ahpk", "dp"], help="modes to run (default: the file's)")
    p.add_argument("--duration-scale", type=float, default=None, help="multiply every weather case's duration (quick looks)")
    add_output_options(p)
    p.set_defaults(func=run)
    return p


def run(args) -> int:
    from shipid.workflow.mooring import run_mooring
    from shipid.validation import load_toml as load_pipeline

    if not args.output:
        raise InputError("no output folder", column="--output", expected="-o OUT")
    path = Path(args.scenario)
    config = load_pipeline(path)
    section = config.get("mooring")
    if not isinstance(section, dict):
        raise InputError("no [mooring] section", file=path, column="mooring", expected="a [mooring] table")
    section = dict(section)
    if args.modes:
        section["modes"] = list(args.modes)
    if args.duration_scale is not None:
        section["duration_scale"] = args.duration_scale
    from shipid.workflow.output import claim_output

    with claim_output(args.output, args.overwrite):
        summary = run_mooring(section, path.parent, Path(args.output), progress=sys.stderr.isatty(), source=path)
    out = Path(args.output)
    for mode, v in summary["modes"].items():
        r = v["table3"]
        print(f"{mode:7s}: MDO {r['mdo_t']:.2f} t, ${r['cost_usd']:.0f}, CO2 {r['co2_t']:.2f} t, NOx {r['nox_kg']:.0f} kg, "
              f"max offset {r['max_offset_m']:.1f} m, thruster {r['thruster_active_s']:.0f} s, holds to "
              f"{r['holds_until_wind_mps']:g} m/s / Hs {r['holds_until_hs_m']:g} m")
    t = summary["timing"]
    print(f"{t['simulated_s']:.0f} s simulated in {t['wall_s']:.1f} s ({t['real_time_factor']:.0f}x real time); "
          f"written to {out} (report: {out / 'report.html'})")
    return 0
