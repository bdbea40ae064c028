"""``shipid vessel``: make and check vessel files without a model test (particulars only)."""
from __future__ import annotations

from shipid.cli.common import RAW

HELP = """Vessel files without a fitted model.

  new    write a particulars-only vessel file ("model": null): enough for DNV-ST-0111 Level 1
         (and for cppp with --current-model dnv), before any model test exists
  check  validate a vessel file (either form) and print what it holds

examples:
  shipid vessel new --name "PSV 80" --L 80 --B 18 --T 6 --displacement 6200 \\
      --hull frontal_wind_area=300 --hull lateral_wind_area=900 --hull x_lateral_wind=5 \\
      --hull lateral_underwater_area=460 --hull x_lateral_underwater=0 --hull Los=82 --hull x_Los=0 \\
      --hull bow_angle_deg=22 --hull aft_waterplane_area=600 -o psv.vessel.json
  shipid vessel check psv.vessel.json
  shipid capability psv.vessel.json --thrusters psv_thrusters.toml --method dnv-l1 --failures -o out/psv

Units SI: L, B, T in m, displacement in m³, rho in kg/m³, hull areas in m², positions in m (body frame,
origin midship), angles in degrees (*_deg).  The hull keys are those of the load formulas
(shipid.environment.hull); what Level 1 needs and does not find is named when it runs.
"""


def _hull_keys():
    from shipid.environment.hull import HULL_KEYS

    return sorted(HULL_KEYS - {"L", "B", "T", "rho", "rho_air", "note", "source", "wind_blocks", "wind_coefficients",
                               "current_coefficients"})


def register(sub):
    p = sub.add_parser("vessel", help="make or check a vessel file without a model (particulars only)",
                       description=HELP, formatter_class=RAW)
    actions = p.add_subparsers(dest="vessel_action", metavar="ACTION")
    new = actions.add_parser("new", help="write a particulars-only vessel file", description=HELP, formatter_class=RAW)
    new.add_argument("--name", required=True, help="vessel name")
    for key, text in (("L", "length between perpendiculars, m"), ("B", "breadth, m"), ("T", "draught, m"),
                      ("displacement", "displaced volume, m³")):
        new.add_argument(f"--{key}", required=True, help=text)
    new.add_argument("--rho", default="1025", help="water density, kg/m³ (default 1025)")
    new.add_argument("--g", default="9.81", help="gravity, m/s² (default 9.81)")
    new.add_argument("--U0", default=None, help="service speed, m/s (optional)")
    new.add_argument("--hull", action="append", metavar="KEY=VALUE",
                     help="hull data for the load formulas, e.g. frontal_wind_area=300 (repeat; keys: "
                          + ", ".join(_hull_keys()) + ")")
    new.add_argument("--source", default="", help="free text: where the particulars come from")
    new.add_argument("-o", "--output", required=True, help="NAME.vessel.json to write")
    new.add_argument("--force", action="store_true", help="overwrite an existing file")
    new.set_defaults(func=run_new)
    check = actions.add_parser("check", help="validate a vessel file and print what it holds", formatter_class=RAW)
    check.add_argument("file", help="a *.vessel.json file")
    check.add_argument("--json", action="store_true", help="print the summary as JSON")
    check.set_defaults(func=run_check)
    p.set_defaults(func=lambda args: (p.print_help(), 2)[1])


def _number(text, column):
    from shipid.errors import InputError

    try:
        value = float(text)
    except (TypeError, ValueError):
        raise InputError(f"not a number: {text!r}", column=column, expected="a number (SI units)") from None
    return value


def _hull_values(items) -> dict:
    from shipid.errors import InputError

    allowed = set(_hull_keys())
    out = {}
    for item in items or []:
        key, sep, value = item.partition("=")
        key = key.strip()
        if not sep or not key:
            raise InputError(f"cannot read {item!r}", column="--hull", expected="KEY=VALUE, e.g. frontal_wind_area=300")
        if key not in allowed:
            raise InputError(f"unknown hull key '{key}'", column="--hull", expected="one of " + ", ".join(sorted(allowed)))
        if key in out:
            raise InputError(f"hull key '{key}' given twice", column="--hull", expected="each key once")
        out[key] = _number(value, f"--hull {key}")
    return out


def run_new(args) -> int:
    from pathlib import Path

    from shipid.errors import InputError
    from shipid.vessel import particulars_vessel

    out = Path(args.output)
    if out.exists() and not args.force:
        raise InputError("the file exists", file=out, column="--output", expected="a new file name, or --force to overwrite it")
    if not out.name.endswith(".vessel.json"):
        raise InputError("a vessel file is named NAME.vessel.json", file=out, column="--output", expected="NAME.vessel.json")
    values = {k: _number(getattr(args, k), f"--{k}") for k in ("L", "B", "T", "displacement", "rho", "g")}
    u0 = None if args.U0 is None else _number(args.U0, "--U0")
    vessel = particulars_vessel(args.name, values["L"], values["B"], values["T"], values["displacement"], rho=values["rho"],
                                g=values["g"], hull=_hull_values(args.hull), source=args.source, U0=u0)
    vessel.save(out)
    print(f"wrote {out}: particulars only ({vessel.name}, L = {values['L']:g} m, B = {values['B']:g} m, "
          f"T = {values['T']:g} m, {len(vessel.particulars.hull)} hull value(s)); no model")
    return 0


def run_check(args) -> int:
    import json

    from shipid.vessel import load_vessel

    vessel = load_vessel(args.file)
    p = vessel.particulars
    info = {"file": str(args.file), "name": p.name, "has_model": vessel.has_model,
            "model": vessel.model_kind if vessel.has_model else None,
            "particulars": {k: getattr(p, k) for k in ("L", "B", "T", "displacement", "rho", "g", "mass", "U0")},
            "hull": sorted(p.hull)}
    if args.json:
        print(json.dumps(info, indent=1))
        return 0
    kind = f"model {info['model']}" if vessel.has_model else "particulars only (no model): DNV-ST-0111 Level 1, cppp with --current-model dnv"
    print(f"{args.file}: valid; {p.name}; {kind}")
    print("  " + ", ".join(f"{k} = {v:g}" for k, v in info["particulars"].items() if v is not None))
    if info["hull"]:
        print("  hull: " + ", ".join(info["hull"]))
    return 0
