"""After the limit search: the checks of :mod:`shipid.capability.power_check` run per case (through
:func:`shipid.execute.run_tasks`, stored and resumable like the search; a case whose checks fail is dropped
from the tables and listed), merged into the result, then the output ranges (the wind-sea cap), the Table 2-1 wind of each DP number, and the summary refreshed.
"""
from __future__ import annotations

import numpy as np
import pandas as pd

from shipid.capability.failures import wcsf_summary
from shipid.capability.outputs import add_dp_wind, apply_ranges, order_columns

__all__ = ["verify_result", "needs_checks"]

_ROW_KEYS = ("current", "direction_deg", "max_wind", "holds_without_wind", "dp_number", "capped", "beyond_range",
             *(f"u_BF{k}" for k in range(1, 12)))


def needs_checks(study) -> bool:
    """When the layout has power sources (DNV 3.12); u at the Table rows comes from the sweep's gauges."""
    return bool(getattr(study.layout, "power", ()))


def _plain_rows(frame) -> list[dict]:
    out = []
    for rec in frame.to_dict("records"):
        row = {}
        for k in _ROW_KEYS:
            if k in rec and not (isinstance(rec[k], float) and np.isnan(rec[k])):
                v = rec[k]
                row[k] = bool(v) if isinstance(v, (bool, np.bool_)) else float(v) if k != "dp_number" else int(v)
        out.append(row)
    return out


def _run_checks(study, result, scheduler, cache_dir, progress, jobs=None, store=None):
    """The checks of every case the sweep computed, one task per case; returns the results in case order
    (a :class:`shipid.execute.TaskFailure` for a case whose checks failed)."""
    from shipid.capability.power_check import check_case
    from shipid.capability.sweep import study_key
    from shipid.execute import run_tasks, task_key

    cap = result.capability
    present = set(cap["case"])
    cases = [c for c in study.cases() if c.name in present]          # a case the sweep lost has nothing to check
    tasks = [{"study": study, "case": c, "rows": _plain_rows(cap[cap["case"] == c.name])} for c in cases]
    keys = None
    if cache_dir is not None or store is not None:
        base = study_key(study)
        keys = [task_key({"study": base, "check": "power+table-rows/1", "case": c.name, "failed": sorted(c.failed),
                          "rows": t["rows"]}) for c, t in zip(cases, tasks)]
    labels = [{"stage": "capability checks", "method": study.method, "case": c.name, "failed": sorted(c.failed)}
              for c in cases]
    return run_tasks(check_case, tasks, scheduler=scheduler, progress=progress, cache_dir=cache_dir, keys=keys,
                     desc="checks", jobs=jobs, store=store, labels=labels)


def _drop_failed(study, result, checks):
    """(result without the cases whose checks failed, the checks that succeeded, the failures as dicts)."""
    from dataclasses import replace

    from shipid.execute import TaskError, TaskFailure, failures_of

    lost = [r for r in checks if isinstance(r, TaskFailure)]
    if not lost:
        return result, checks, []
    names = {f.task["case"] for f in lost}
    if len(names) == result.capability["case"].nunique() or (study.method == "dnv-l1" and "intact" in names):
        raise TaskError(f"the checks failed for {', '.join(sorted(names))}; first: {lost[0].error}", lost)

    def keep(frame):
        return frame[~frame["case"].isin(names)].reset_index(drop=True) if len(frame) else frame

    summary = dict(result.summary)
    summary["cases"] = [e for e in summary.get("cases", []) if e["case"] not in names]
    summary["task_failures"] = list(summary.get("task_failures", [])) + failures_of(checks)
    summary["task_failures_note"] = (f"{len(summary['task_failures'])} thruster case(s) failed and are not in the "
                                     "tables (rerun the study to retry them: finished cases are not recomputed)")
    result = replace(result, capability=keep(result.capability), allocation=keep(result.allocation),
                     loads=keep(result.loads), summary=summary)
    return result, [r for r in checks if not isinstance(r, TaskFailure)], lost


def _merge(result, checks, study):
    cap = result.capability.copy()
    alloc, loads = result.allocation, result.loads
    dnv = study.method == "dnv-l1"
    for res in checks:
        idx = np.flatnonzero((cap["case"] == res["case"]).to_numpy())
        for i, up in zip(idx, res["updates"]):
            for key, value in up.items():
                if key.startswith("u_BF") and value is None:
                    value = np.inf                                     # tried, not deliverable at any scale
                if key not in cap:
                    cap[key] = pd.Series([np.nan] * len(cap), dtype=object if isinstance(value, (str, bool)) else float)
                cap.at[cap.index[i], key] = value
        for current, theta in res["replaced"]:
            def drop(frame):
                if not len(frame):
                    return frame
                hit = (frame["case"] == res["case"]) & (frame["direction_deg"] == theta)
                if not dnv:
                    hit &= frame["current"] == current
                return frame[~hit]
            alloc, loads = drop(alloc), drop(loads)
        if res["allocation"]:
            alloc = pd.concat([alloc, pd.DataFrame(res["allocation"])], ignore_index=True)
        if res["loads"]:
            loads = pd.concat([loads, pd.DataFrame(res["loads"])], ignore_index=True)
    for col in ("power_limited", "holds_without_wind", "capped"):
        if col in cap and cap[col].dtype == object and cap[col].notna().all():
            cap[col] = cap[col].astype(bool)
    if "dp_number" in cap:
        cap["dp_number"] = cap["dp_number"].astype(int)
    return cap, alloc, loads


def _power_columns(alloc, layout):
    """power_source and power_kw (P_B·r^1.5) on every allocation row of a layout with power sources."""
    if not len(alloc) or not getattr(layout, "power", ()):
        return alloc
    alloc = alloc.copy()
    src = {n: p.name for p in layout.power for n in p.thrusters}
    brake = {t.name: t.power_kw or 0.0 for t in layout.thrusters}
    missing = alloc["power_source"].isna() if "power_source" in alloc else pd.Series(True, index=alloc.index)
    names = alloc.loc[missing, "thruster"]
    alloc.loc[missing, "power_source"] = names.map(lambda n: src.get(n, ""))
    util = alloc.loc[missing, "utilisation_pct"].to_numpy(float) / 100.0
    kw = np.array([brake[n] if n in src else 0.0 for n in names]) * np.maximum(util, 0.0) ** 1.5
    alloc.loc[missing, "power_kw"] = kw
    return alloc


def refresh_summary(summary, cap, method) -> None:
    """Per-case minima after the checks and caps (in place)."""
    for entry in summary.get("cases", []):
        sub = cap[cap["case"] == entry["case"]]
        if method == "cppp":
            entry["min_max_wind"] = {str(vc): float(g["max_wind"].min()) for vc, g in sub.groupby("current")}
        else:
            entry["min_dp_number"] = int(sub["dp_number"].min())
            entry["min_dp_wind"] = float(sub["dp_wind"].min())
    wcsf_summary(summary, cap, method)


def verify_result(study, result, scheduler=None, cache_dir=None, progress=False, notes=(), *, jobs=None, store=None):
    """The result after the checks (a new CapabilityResult; ``result`` is not changed).  The checks run like
    the sweep (``scheduler`` / ``jobs``, resumable through ``store`` or ``cache_dir``); a case whose checks
    fail is dropped from the tables and listed in ``summary["task_failures"]``."""
    from dataclasses import replace

    cap, alloc, loads = result.capability, result.allocation, result.loads
    summary = dict(result.summary)
    if needs_checks(study):
        checks = _run_checks(study, result, scheduler, cache_dir, progress, jobs, store)
        result, checks, _ = _drop_failed(study, result, checks)
        summary = dict(result.summary)
        cap, alloc, loads = _merge(result, checks, study)
        costs = {res["case"]: res["cost"] for res in checks}
        summary["checks"] = {
            "what": ("u at the Table 2-1 rows tried" if study.method == "dnv-l1" else "") +
                    (" and " if study.method == "dnv-l1" and study.layout.power else "") +
                    ("the power limit (DNV-ST-0111 3.12)" if study.layout.power else ""),
            "seconds": round(sum(c["seconds"] for c in costs.values()), 4),
            "lp_solves": int(sum(c["lp_solves"] for c in costs.values())),
            "program_solves": int(sum(c["program_solves"] for c in costs.values())),
            "power_limited_rows": int(sum(c["power_limited_rows"] for c in costs.values())), "per_case": costs}
    if study.layout.power:
        alloc = _power_columns(alloc, study.layout)
        summary["power_sources"] = [{"name": p.name, "capacity_kw": p.capacity_kw, "usable_fraction": p.usable_fraction,
                                     "available_kw": p.available_kw, "thrusters": list(p.thrusters)} for p in study.layout.power]
        summary["power_note"] = ("part-load power P = P_B·(T/T_nom)^1.5 per thruster (T/T_nom its utilisation), summed per "
                                 "source against capacity × usable_fraction; power_limited = true where the power, not the "
                                 "thrust, sets the limit (max_wind_thrust: the thrust's own limit); power_ratio blank where "
                                 "no source can be short")
    cap, range_note = apply_ranges(cap, study.method, getattr(study.environment, "waves", None))
    summary.pop("beyond_range_note", None)
    if range_note:
        summary["capped_note"] = range_note
    if study.method == "dnv-l1":
        cap = add_dp_wind(cap)
        summary["table_rows_note"] = ("u_BFn: the least peak utilisation of the thrusters at Table 2-1 row n (1.25 × loads, "
                                      "ventilation losses), for the rows tried: 1, 2, … up to the first that fails (u > 1, "
                                      "or the power); dp_wind: the Table 2-1 wind of dp_number")
    cap = order_columns(cap)
    refresh_summary(summary, cap, study.method)
    if notes:
        summary["failure_notes"] = list(notes)
    summary["units"] = {**summary.get("units", {}), "dp_wind": "m/s (Table 2-1)", "u_BFn": "- (utilisation)",
                        "csv_headers": "numeric columns carry their unit: 'name [unit]'"}
    return replace(result, capability=cap, allocation=alloc, loads=loads, summary=summary)
