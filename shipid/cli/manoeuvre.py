"""``shipid manoeuvre``: IMO zigzag or turning circle of a vessel file, or the replay of free-running trials."""
from __future__ import annotations

import argparse
import math
from pathlib import Path

from shipid.cli.common import RAW, add_output_options
from shipid.errors import InputError

__all__ = ["register", "run", "parse_zigzag"]

HELP = """Simulate a standard manoeuvre with a vessel file, or replay free-running trials with it.

  --zigzag D/P   zigzag with rudder D deg, switching at heading P deg (IMO: 10/10 and 20/20)
  --turn D       turning circle with rudder D deg (IMO: 35), run to 720 deg of heading change
  --replay C     re-simulate each free-running run of campaign C (test_type other with a moving rudder)
                 from its initial state with its measured rudder (and rate n), report the track errors

The approach is straight running at --speed (default the vessel's U0).  With a propeller model in the
vessel file the propeller holds its approach rate (thrust from K_T(J_s)); without one the approach
thrust is held; manoeuvre.json says which.  The IMO MSC.137(76) criteria that the manoeuvre and the
particulars allow are checked (ships under 100 m: computed, marked not applicable).

Outputs in OUT: manoeuvre.json (metrics, IMO checks, settings, propulsion, shipid version),
timeseries.csv (a '# units:' line first), trajectory.png/.svg (plus heading.png/.svg for a zigzag) and
report.html.  Fixed-step RK4, 0.1 s.

examples:
  shipid manoeuvre models/container_son_nomoto_lagrangian.vessel.json --zigzag 10/10 -o out/zz1010
  shipid manoeuvre models/container_son_nomoto_lagrangian.vessel.json --zigzag 20/20 --side port -o out/zz2020
  shipid manoeuvre models/container_son_nomoto_lagrangian.vessel.json --turn 35 --speed 6 --rudder-rate 2.32 -o out/turn
  shipid manoeuvre models/container_son_nomoto_lagrangian.vessel.json --replay datasets/container_free_running -o out/replay
"""

MAX_RUDDER_DEG = 45.0


def register(sub):
    p = sub.add_parser("manoeuvre", help="IMO zigzag / turning circle of a vessel file, replay of free-running trials",
                       description=HELP, formatter_class=RAW)
    p.add_argument("vessel", help="vessel file (*.vessel.json)")
    what = p.add_mutually_exclusive_group(required=True)
    what.add_argument("--zigzag", metavar="D/P", help="zigzag: rudder angle / switching heading in deg, e.g. 10/10 or 20/20")
    what.add_argument("--turn", metavar="DEG", help="turning circle with this rudder angle in deg, e.g. 35")
    what.add_argument("--replay", metavar="CAMPAIGN", help="campaign with free-running runs to re-simulate")
    p.add_argument("--speed", metavar="U", help="approach speed in m/s (default: the vessel's U0)")
    p.add_argument("--rudder-rate", metavar="DEG_PER_S", help="rudder rate in deg/s (default 2.5)")
    p.add_argument("--side", metavar="port|starboard", help="side of the (first) rudder order (default starboard)")
    p.add_argument("--duration", metavar="S", help="simulated time in s (default: zigzag to the 5th execute, "
                                                   "turning circle to 720 deg of heading change)")
    add_output_options(p, required=True)
    p.set_defaults(func=run)


def _number(text, option, low=None, high=None, expected="a number") -> float:
    try:
        value = float(text)
    except (TypeError, ValueError):
        raise InputError(f"cannot read {text!r}", column=option, expected=expected) from None
    if not math.isfinite(value) or (low is not None and value <= low) or (high is not None and value > high):
        raise InputError(f"{text!r} is out of range", column=option, expected=expected)
    return value


def parse_zigzag(text: str) -> tuple[float, float]:
    """'10/10' -> (10.0, 10.0): rudder angle and switching heading in deg; InputError naming --zigzag."""
    expected = f"RUDDER/HEADING in deg, both positive, rudder at most {MAX_RUDDER_DEG:g} (e.g. 10/10 or 20/20)"
    parts = str(text).split("/")
    if len(parts) != 2:
        raise InputError(f"cannot read {text!r}", column="--zigzag", expected=expected)
    delta = _number(parts[0].strip(), "--zigzag", 0.0, MAX_RUDDER_DEG, expected)
    psi = _number(parts[1].strip(), "--zigzag", 0.0, 180.0, expected)
    return delta, psi


def _side(text):
    from shipid.simulate.manoeuvres import side_sign

    try:
        return "starboard" if side_sign(text) > 0 else "port"
    except InputError:
        raise InputError(f"unknown side {text!r}", column="--side", expected="port or starboard") from None


def run(args) -> int:
    from shipid.vessel import load_vessel

    if args.replay is not None:
        for option in ("speed", "rudder_rate", "side", "duration"):
            if getattr(args, option) is not None:
                raise InputError("does not apply to --replay (each run is replayed as it was measured)",
                                 column="--" + option.replace("_", "-"), expected="no such option with --replay")
    zigzag = parse_zigzag(args.zigzag) if args.zigzag is not None else None
    turn = _number(args.turn, "--turn", 0.0, MAX_RUDDER_DEG, f"a rudder angle in deg, 0 < D <= {MAX_RUDDER_DEG:g}") \
        if args.turn is not None else None
    speed = None if args.speed is None else _number(args.speed, "--speed", 0.0, 50.0, "a positive speed in m/s")
    rate = 2.5 if args.rudder_rate is None else _number(args.rudder_rate, "--rudder-rate", 0.0, 90.0,
                                                        "a positive rudder rate in deg/s")
    side = "starboard" if args.side is None else _side(args.side)
    duration = None if args.duration is None else _number(args.duration, "--duration", 0.0, 1e6, "a positive time in s")
    out = Path(args.output)
    from shipid.workflow.output import check_output, claim_output

    check_output(out, args.overwrite)
    vessel = load_vessel(args.vessel)
    vessel.require_model("shipid manoeuvre (a simulation with the identified model)")
    with claim_output(out, args.overwrite):
        return _replay(args, vessel, out) if args.replay is not None else _simulate(args, vessel, out, speed, zigzag, turn,
                                                                                    side, duration, rate)


def _simulate(args, vessel, out, speed, zigzag, turn, side, duration, rate) -> int:
    from shipid.workflow.manoeuvre import simulate_manoeuvre, write_manoeuvre

    run = simulate_manoeuvre(vessel, speed, zigzag, turn, side, duration, rate)
    result, checks, warnings = run.result, run.checks, run.warnings
    document = _document(args, vessel, run.label, result.kind)
    document.update(settings=result.settings, propulsion=result.settings["propulsion"], metrics=result.metrics, imo=checks,
                    warnings=warnings)
    report = write_manoeuvre(out, run, vessel.particulars, _jsonable(document))
    _print_summary(run.label, result, checks, warnings, report)
    return 0


def _replay(args, vessel, out: Path) -> int:
    from shipid.data import read_campaign
    from shipid.workflow.manoeuvre import replay_stage, write_replay

    campaign = read_campaign(args.replay)
    result = replay_stage(vessel, campaign)
    document = _document(args, vessel, "replay of free-running trials", "replay")
    document.update(campaign={"source": campaign.source, "content_hash": campaign.content_hash},
                    settings=result.settings, summary=result.summary, runs=result.errors)
    report = write_replay(out, result, vessel.particulars, _jsonable(document))
    s = result.summary
    print(f"replayed {s['runs']} free-running run(s) of {args.replay}: mean RMS position error "
          f"{s['mean_rms_position_error_m']:.3g} m (max {s['max_position_error_m']:.3g} m), mean RMS heading error "
          f"{s['mean_rms_heading_error_deg']:.3g}° (max {s['max_heading_error_deg']:.3g}°); worst run {s['worst_run']}")
    for run_id, e in result.errors.items():
        print(f"  {run_id}: RMS position {e['rms_position_error_m']:8.3g} m  max {e['max_position_error_m']:8.3g} m  "
              f"heading RMS {e['rms_heading_error_deg']:6.3g}°  ({e['propulsion']})")
    print(f"report: {report}")
    return 0


def _document(args, vessel, label, kind) -> dict:
    from shipid import __version__

    return {"manoeuvre": kind, "label": label, "shipid_version": __version__,
            "vessel": {"file": str(args.vessel), "name": vessel.name, "model": vessel.model_kind,
                       "campaign_hash": (vessel.provenance.get("campaign") or {}).get("content_hash"),
                       "has_propeller_model": vessel.propeller is not None}}


def _jsonable(obj):
    import numpy as np

    if isinstance(obj, dict):
        return {str(k): _jsonable(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_jsonable(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return _jsonable(obj.tolist())
    if isinstance(obj, (np.floating, np.integer, np.bool_)):
        obj = obj.item()
    if isinstance(obj, float) and not math.isfinite(obj):
        return None
    return obj


def _print_summary(label, result, checks, warnings, report):
    m = result.metrics
    print(f"{label}: {result.settings['propulsion']['description']}")
    keys = ("overshoot_1_deg", "overshoot_2_deg", "time_to_second_execute_s", "initial_turning_m") if result.kind == "zigzag" \
        else ("advance_m", "transfer_m", "tactical_diameter_m", "steady_turning_diameter_m", "steady_speed_ratio")
    for key in keys:
        if key in m:
            value = m[key]
            print(f"  {key:28s} {'not reached' if value is None else f'{value:.4g}'}")
    for c in checks:
        value = "—" if c["value"] is None else f"{c['value']:.4g}"
        limit = "—" if c["limit"] is None else f"{c['limit']:.4g}"
        print(f"  IMO {c['criterion']:38s} {value:>8s} (limit {limit} {c['unit']}): {c['status']}"
              + (f" — {c['reason']}" if c.get("reason") else ""))
    for w in warnings:
        print(f"  warning: {w}")
    print(f"report: {report}")
