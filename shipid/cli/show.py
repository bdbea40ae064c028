"""``shipid show VESSEL``: what a vessel file holds, for a person: coefficients with units, status and
intervals, the validity envelope and the provenance."""
from __future__ import annotations

from shipid.cli.common import RAW

HELP = """Show a vessel file: the model and its degrees of freedom, every coefficient with its unit, status
(fitted, estimated, fixed, linked, at bound, unidentified), standard error and 95 % interval, the source of
estimated values, the validity envelope (the ranges of the fitting data) and the provenance (campaign and its
hash, estimator, shipid version, date), and the fit's warnings.

examples:
  shipid show models/container_son_nomoto_lagrangian.vessel.json
  shipid show models/mariner_abkowitz.vessel.json --status fitted --group rudder
  shipid show models/container_son_nomoto_lagrangian.vessel.json --json
"""

_ENVELOPE = {"U": ("U", "m/s"), "v_prime": ("v′ = v/U", "-"), "r_prime": ("r′ = rL/U", "-"), "p": ("p", "rad/s"),
             "phi": ("φ", "rad"), "delta": ("δ", "rad")}


def register(sub):
    p = sub.add_parser("show", help="show a vessel file: coefficients, units, status, envelope, provenance",
                       description=HELP, formatter_class=RAW)
    p.add_argument("vessel", help="a *.vessel.json file")
    p.add_argument("--status", action="append", metavar="STATUS",
                   help="only coefficients of this status (repeatable; default: all)")
    p.add_argument("--group", action="append", metavar="GROUP",
                   help="only coefficients of this term group, e.g. 'added mass', rudder (repeatable; default: all)")
    p.add_argument("--json", action="store_true", help="print the summary as JSON (default: text)")
    p.set_defaults(func=run)


def _t_critical(fit: dict) -> float:
    """The two-sided 95 % Student t of the fit's residual degrees of freedom (1.96 when not recorded)."""
    stats = (fit or {}).get("statistics") or {}
    n, q = stats.get("n_obs"), stats.get("n_free")
    if not isinstance(n, (int, float)) or not isinstance(q, (int, float)) or n - q < 1:
        return 1.959964
    from scipy import stats as st

    return float(st.t.ppf(0.975, n - q))


def coefficient_rows(vessel, statuses=None, groups=None) -> list[dict]:
    """One dict per coefficient: name, value, unit, status, group, stderr, rel_stderr_pct, ci95, source, link."""
    import math

    tcrit = _t_critical(vessel.fit)
    rows = []
    for name, c in vessel.coefficients.items():
        if statuses and c.get("status") not in statuses:
            continue
        if groups and c.get("group") not in groups:
            continue
        value, se = float(c["value"]), c.get("stderr")
        finite = se is not None and math.isfinite(se)
        row = {"name": name, "value": value, "unit": c.get("unit", ""), "status": c.get("status", "fitted"),
               "group": c.get("group", ""), "stderr": se,
               "rel_stderr_pct": (100.0 * se / abs(value)) if finite and value != 0 else None,
               "ci95": [value - tcrit * se, value + tcrit * se] if finite and c.get("status") == "fitted" else None,
               "source": c.get("source"), "link": c.get("link")}
        rows.append(row)
    return rows


def vessel_summary(vessel, statuses=None, groups=None) -> dict:
    counts: dict = {}
    for c in vessel.coefficients.values():
        counts[c.get("status", "fitted")] = counts.get(c.get("status", "fitted"), 0) + 1
    p = vessel.particulars
    return {
        "file": vessel.source, "name": p.name,
        "model": vessel.model.kind if vessel.has_model else None,
        "dofs": list(vessel.model.dofs) if vessel.has_model else [],
        "particulars": {k: getattr(p, k) for k in ("L", "B", "T", "displacement", "mass", "U0")},
        "status_counts": counts, "coefficients": coefficient_rows(vessel, statuses, groups),
        "envelope": vessel.envelope, "provenance": vessel.provenance,
        "warnings": list((vessel.fit or {}).get("warnings", [])),
    }


def _number(x) -> str:
    return "" if x is None else f"{x:.4g}"


def run(args) -> int:
    import json

    from shipid.atomic import plain
    from shipid.vessel import load_vessel

    vessel = load_vessel(args.vessel)
    info = vessel_summary(vessel, set(args.status or ()), set(args.group or ()))
    if args.json:
        print(json.dumps(plain(info), indent=1, default=str))
        return 0
    p = info["particulars"]
    kind = f"{info['model']} model, {len(info['dofs'])} DOF ({', '.join(info['dofs'])})" if info["model"] else \
        "particulars only (no model)"
    print(f"{args.vessel}: {info['name']}; {kind}")
    print("  " + ", ".join(f"{k} = {v:g}" for k, v in p.items() if isinstance(v, (int, float))))
    if info["status_counts"]:
        print("  coefficients: " + ", ".join(f"{n} {s}" for s, n in sorted(info["status_counts"].items())))
    rows = info["coefficients"]
    if rows:
        print(f"\n  {'name':12s} {'value':>13s} {'unit':10s} {'status':12s} {'± std err':>11s} {'rel %':>8s}"
              f"  {'95 % interval':27s} group / source")
        for r in rows:
            ci = f"[{r['ci95'][0]:.4g}, {r['ci95'][1]:.4g}]" if r["ci95"] else ""
            rel = f"{r['rel_stderr_pct']:.3g}" if r["rel_stderr_pct"] is not None else ""
            extra = r["group"]
            if r["source"]:
                extra += f"; {r['source']}"
            if r["link"]:
                extra += f"; = {r['link'][1]:.4g} · {r['link'][0]}"
            print(f"  {r['name']:12s} {r['value']:13.5g} {r['unit']:10s} {r['status']:12s} {_number(r['stderr']):>11s} "
                  f"{rel:>8s}  {ci:27s} {extra}")
    env = info["envelope"] or {}
    if env:
        print("\n  validity envelope (ranges of the fitting data):")
        for key, (label, unit) in _ENVELOPE.items():
            if key in env and env[key] is not None:
                lo, hi = env[key]
                print(f"    {label:10s} {lo:10.4g} … {hi:<10.4g} {unit}")
        if "valid_at_low_speed" in env:
            print(f"    valid at low speed (U → 0): {'yes' if env['valid_at_low_speed'] else 'no'}")
        if env.get("test_types"):
            print("    test types: " + ", ".join(env["test_types"]))
    prov = info["provenance"] or {}
    if prov:
        print("\n  provenance:")
        camp = prov.get("campaign")
        if isinstance(camp, dict):
            print(f"    campaign {camp.get('source', '')} ({camp.get('runs', '?')} runs), "
                  f"sha256 {str(camp.get('content_hash', ''))[:16]}…")
        est = prov.get("estimator")
        if est:
            print(f"    estimator {est.get('estimator', est) if isinstance(est, dict) else est}; "
                  f"weighting {prov.get('weighting', '')}")
        print(f"    shipid {prov.get('shipid_version', '?')}, {prov.get('date', '?')}")
    for w in info["warnings"]:
        print(f"  warning: {w}")
    return 0
