"""A capability study: headings × current speeds × thruster cases, for the methods ``cppp`` and ``dnv-l1``.

Each thruster case is one task (:func:`run_case`) handed to :func:`shipid.execute.run_tasks`, so a sweep
runs in-process, on a local pool or on a Dask cluster with the same results, and resumes from the
per-case cache.  The result is a :class:`CapabilityResult` with the tables the issue names.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import pandas as pd

from shipid.capability import dnv_l1
from shipid.capability.limits import limiting_details, solve_polynomial, solve_scan
from shipid.execute import run_tasks, single_threaded_blas, task_key
from shipid.thrusters.attainable import AttainableSet
from shipid.thrusters.cases import Case, case_shapes, failure_cases

__all__ = ["CapabilityStudy", "CapabilityResult", "run_case", "run_study"]


@dataclass
class CapabilityStudy:
    """What to compute.  Directions in degrees (coming from, clockwise from the bow); speeds in m/s."""

    layout: object
    environment: object                 # shipid.capability.loads.Environment
    method: str = "cppp"                # 'cppp' | 'dnv-l1'
    currents: tuple = (0.0, 0.5, 1.0)   # cppp only; dnv-l1 takes the current from Table 2-1
    step_deg: float = 10.0
    failures: bool = False
    tol: float = 0.01
    v_max: float = 60.0
    length: float = 100.0               # Lpp, m (yaw normalisation, ventilation)
    details: bool = True                # allocation and load tables at the limit
    label: dict = field(default_factory=dict)
    input_files: dict = field(default_factory=dict)   # role -> path of a file the study reads (cache key)

    def directions(self) -> np.ndarray:
        return np.arange(0.0, 360.0 - 1e-9, self.step_deg)

    def cases(self) -> list[Case]:
        return failure_cases(self.layout) if self.failures else [Case("intact")]


@dataclass
class CapabilityResult:
    capability: pd.DataFrame
    allocation: pd.DataFrame
    loads: pd.DataFrame
    summary: dict


def _rows_details(study, shapes, aset, case, current, theta_deg, v, v_up, demand_at, combos, rows, alloc, loads):
    """Tables at the limit for one current: rows of capability, allocation and loads."""
    env = study.environment
    for k, th in enumerate(theta_deg):
        speed = max(float(v[k]), 0.0)
        row = {"case": case.name, "kind": case.kind, "current": float(current[k]), "direction_deg": float(th),
               "max_wind": round(speed, 4), "max_wind_upper": round(max(float(v_up[k]), 0.0), 4),
               "holds_without_wind": bool(v[k] >= 0)}
        hs, _ = _sea(study, speed)
        row["hs"] = round(float(hs), 4)
        if study.method == "dnv-l1":
            # the search stops at Table 2-1's last row: the limit is at or above that environment
            row["capped"] = bool(v[k] >= dnv_l1.TABLE_WIND_MAX - 1e-9)
        elif study.environment.waves == "wind-sea":
            # beyond Beaufort 11 the wind-sea relation Hs = 0.21 V²/g is extrapolated
            row["beyond_range"] = bool(speed > dnv_l1.TABLE_WIND_MAX + 1e-9)
        if study.details and v[k] >= 0:
            tau, beta = demand_at(np.array([np.radians(th)]), np.array([speed]), k)
            forces, util, dof, _ = limiting_details(shapes, aset, tau[0], beta[0] if beta is not None else None, study.length,
                                                    None if combos is None else int(combos[k]))
            if v[k] >= (min(study.v_max, dnv_l1.TABLE_WIND_MAX) if study.method == "dnv-l1" else study.v_max) - 1e-9:
                dof = "none"
            row["limiting_dof"] = dof
            if forces is not None:
                sat = [sh.name for sh, u in zip(shapes, util) if u >= 0.995]
                row["limiting_thrusters"] = " ".join(sat)
                for sh, f, u in zip(shapes, forces, util):
                    alloc.append({"case": case.name, "current": row["current"], "direction_deg": float(th),
                                  "max_wind": row["max_wind"], "thruster": sh.name, "fx": float(f[0]), "fy": float(f[1]),
                                  "thrust": float(np.hypot(*f)),
                                  "thrust_direction_deg": float(np.degrees(np.arctan2(f[1], f[0])) % 360.0),
                                  "utilisation_pct": float(100.0 * u), "saturated": bool(u >= 0.995)})
            comp = _components(study, np.radians(th), current[k], speed)
            # components and *_sum without, *_total with the dynamic factor (the load the thrusters must hold)
            lrow = {"case": case.name, "current": row["current"], "direction_deg": float(th), "max_wind": row["max_wind"],
                    "hs": row["hs"], "dynamic_factor": float(env.dynamic_factor)}
            for name, vec in comp.items():
                for axis, val in zip(("X", "Y", "N"), vec):
                    lrow[f"{axis}_{name}"] = float(val)
            loads.append(lrow)
        rows.append(row)


def _sea(study, speed):
    if study.method == "dnv-l1":
        hs, tp, _ = dnv_l1.table_environment(speed)
        return float(hs), float(tp)
    hs, tp = study.environment.sea(np.array([speed]))
    return float(hs[0]), float(tp[0])


def _components(study, theta, vc, speed):
    env = study.environment
    th = np.array([theta])
    if study.method == "dnv-l1":
        hs, tp, vc = dnv_l1.table_environment(np.array([speed]))
        comp = {"wind": env.wind.load(th, np.array([speed]))[0], "wave": env.drift.load(th, hs, tp)[0],
                "current": env.current_load(th, vc)[0]}
    else:
        comp = {k: v[0] for k, v in env.components(th, vc, np.array([speed])).items()}
    total = sum(comp.values())
    return {**comp, "sum": total, "total": total * env.dynamic_factor}


def run_case(task: dict) -> dict:
    """Compute one thruster case over all headings (and currents): the unit of work of a sweep."""
    with single_threaded_blas():
        return _run_case(task)


def _run_case(task: dict) -> dict:
    study: CapabilityStudy = task["study"]
    case: Case = task["case"]
    theta_deg = study.directions()
    theta = np.radians(theta_deg)
    env = study.environment
    rows, alloc, loads = [], [], []
    if study.method == "cppp":
        if env.polynomial:
            paths = [env.path(theta, vc) for vc in study.currents]
            shapes, aset, v_in, v_out, combos = solve_polynomial(study.layout, case, "cppp", paths, study.tol, study.v_max)
        else:
            shapes = case_shapes(study.layout, case, "cppp", 256)
            aset = AttainableSet(shapes)
            v_in, v_out = [], []
            for vc in study.currents:
                def demand(v, th, vc=vc):
                    return -env.loads_at(th, vc, v), None
                v_in.append(solve_scan(aset, demand, theta, study.tol, study.v_max))
                v_out.append(solve_scan(aset, demand, theta, study.tol, study.v_max, outer=True))
            v_in, v_out = np.array(v_in), np.array(v_out)
            combos = None
        for i, vc in enumerate(study.currents):
            def demand_at(th, v, k, vc=vc):
                return -env.loads_at(th, vc, v), None
            _rows_details(study, shapes, aset, case, np.full(len(theta), vc), theta_deg, v_in[i], v_out[i],
                          demand_at, None if combos is None else combos[i], rows, alloc, loads)
    else:
        shapes = case_shapes(study.layout, case, "dnv-l1", 256)
        aset = AttainableSet(shapes)
        names = [sh.name for sh in shapes]

        def demand(v, th=theta):
            hs, tp, vc = dnv_l1.table_environment(v)
            load = env.wind.load(th, v) + env.drift.load(th, hs, tp) + env.current_load(th, vc)
            beta = dnv_l1.ventilation_beta(study.layout, names, study.length, hs, tp, th)
            return -dnv_l1.DYNAMIC_FACTOR * load, beta

        v_top = min(study.v_max, dnv_l1.TABLE_WIND_MAX)          # no extrapolation beyond Table 2-1
        v_in = solve_scan(aset, demand, theta, study.tol, v_top)
        v_out = solve_scan(aset, demand, theta, study.tol, v_top, outer=True)
        # DP numbers: the table rows themselves, each lower number balancing too
        table = dnv_l1.TABLE_2_1
        ok_all = np.ones(len(theta), bool)
        dp = np.zeros(len(theta), int)
        for bf, v, hs, tp, vc in table[1:]:
            m = len(theta)
            load = env.wind.load(theta, np.full(m, v)) + env.drift.load(theta, np.full(m, hs), np.full(m, tp)) \
                + env.current_load(theta, np.full(m, vc))
            beta = dnv_l1.ventilation_beta(study.layout, names, study.length, np.full(m, hs), np.full(m, tp), theta)
            ok_all &= aset.contains(-dnv_l1.DYNAMIC_FACTOR * load, beta)
            dp = np.where(ok_all, int(bf), dp)

        def demand_at(th, v, k):
            return demand(v, th)
        _, _, vcs = dnv_l1.table_environment(np.maximum(v_in, 0.0))
        start = len(rows)
        _rows_details(study, shapes, aset, case, vcs, theta_deg, v_in, v_out, demand_at, None, rows, alloc, loads)
        for r, n in zip(rows[start:], dp):
            r["dp_number"] = int(n)
    return {"case": case.name, "kind": case.kind, "failed": sorted(case.failed), "rows": rows,
            "allocation": alloc, "loads": loads, "n_facets": aset.n_facets, "n_combinations": len(aset.combos)}


def _summary(study, cap: pd.DataFrame, cases) -> dict:
    out = {"method": study.method, "directions_deg": "coming from, clockwise from the bow (0 = head-on)",
           "units": {"max_wind": "m/s (10 m, mean)", "current": "m/s", "hs": "m"},
           "tolerance_m_s": study.tol, "cases": [], **study.label}
    for case in cases:
        sub = cap[cap["case"] == case.name]
        entry = {"case": case.name, "kind": case.kind, "failed": sorted(case.failed)}
        if study.method == "cppp":
            entry["min_max_wind"] = {str(vc): float(g["max_wind"].min()) for vc, g in sub.groupby("current")}
        else:
            entry["min_dp_number"] = int(sub["dp_number"].min())
        out["cases"].append(entry)
    if "capped" in cap:
        out["capped_note"] = (f"capped = true: the limit is at or above Table 2-1's last row ({dnv_l1.TABLE_WIND_MAX} m/s, "
                              "Beaufort 11); the table is not extrapolated")
    if "beyond_range" in cap and cap["beyond_range"].any():
        out["beyond_range_note"] = (f"beyond_range = true: the limit is above {dnv_l1.TABLE_WIND_MAX} m/s, where the wind-sea "
                                    "relation Hs = 0.21 V²/g is extrapolated (Hs beyond Beaufort 11)")
    groups = [c for c in cases if c.kind == "group"]
    if study.method == "cppp" and groups:
        sub = cap[cap["kind"] == "group"]
        worst = sub.groupby(["current", "direction_deg"])["max_wind"].min()
        out["wcsf_min_max_wind"] = {str(vc): float(g.min()) for vc, g in worst.groupby(level=0)}
    if study.method == "dnv-l1":
        intact = cap[cap["case"] == "intact"].sort_values("direction_deg")
        wcsf = None
        if groups:
            wcsf = cap[cap["kind"] == "group"].groupby("direction_deg")["dp_number"].min().sort_index().to_numpy()
        abcd = dnv_l1.notation(intact["dp_number"].to_numpy(), wcsf, intact["direction_deg"].to_numpy())
        out["notation"] = dnv_l1.format_notation(abcd)
        out["notation_abcd"] = list(abcd)
        if not study.failures:
            out["notation_note"] = "failure cases not computed (--failures): C and D are NA"
        elif not getattr(study.layout, "groups_given", True):
            out["notation_note"] = ("no redundancy groups in the thruster file (no 'group' keys): the vessel is "
                                    "treated as non-redundant, so C and D are NA (DNV-ST-0111 2.5.2)")
    return out


def _file_hash(path) -> str | None:
    import hashlib
    from pathlib import Path

    if path is None:
        return None
    try:
        return hashlib.sha256(Path(path).read_bytes()).hexdigest()
    except OSError:
        return None


def _env_settings(env) -> dict:
    """repr of every environment / load setting; a model built from a vessel file is keyed by that file's hash."""
    from dataclasses import fields, is_dataclass

    out = {}
    for f in fields(env):
        value = getattr(env, f.name)
        if value is None or isinstance(value, (str, int, float, bool)) or is_dataclass(value):
            out[f.name] = repr(value)
        else:                                  # e.g. ModelCurrent: holds a vessel object (its file is hashed)
            out[f.name] = type(value).__name__
    return out


def study_key(study: CapabilityStudy) -> str:
    """SHA-256 of everything a study's results depend on: input files' bytes, settings, version."""
    import hashlib
    import json

    import shipid

    files = dict(study.input_files)
    if study.layout.source and "thrusters" not in files:
        files["thrusters"] = study.layout.source
    payload = {"files": {k: _file_hash(v) for k, v in sorted(files.items())}, "layout": repr(study.layout),
               "env": _env_settings(study.environment), "method": study.method,
               "currents": [repr(float(c)) for c in study.currents], "headings": [repr(float(x)) for x in study.directions()],
               "failures": study.failures, "tol": repr(study.tol), "v_max": repr(study.v_max),
               "length": repr(study.length), "details": study.details, "version": shipid.__version__}
    text = json.dumps(payload, sort_keys=True, default=repr)
    return hashlib.sha256(text.encode("utf-8")).hexdigest()


def run_study(study: CapabilityStudy, scheduler=None, cache_dir=None, progress=True) -> CapabilityResult:
    cases = study.cases()
    tasks = [{"study": study, "case": c} for c in cases]
    keys = None
    if cache_dir is not None:
        base = study_key(study)
        keys = [task_key({"study": base, "case": c.name, "failed": sorted(c.failed)}) for c in cases]
    results = run_tasks(run_case, tasks, scheduler=scheduler, progress=progress, cache_dir=cache_dir, keys=keys)
    cap = pd.DataFrame([r for res in results for r in res["rows"]])
    alloc = pd.DataFrame([r for res in results for r in res["allocation"]])
    loads = pd.DataFrame([r for res in results for r in res["loads"]])
    summary = _summary(study, cap, cases)
    summary["solver"] = {res["case"]: {"facets": res["n_facets"], "combinations": res["n_combinations"]} for res in results}
    return CapabilityResult(cap, alloc, loads, summary)
