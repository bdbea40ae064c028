"""A capability study: headings × current speeds × thruster cases, for the methods ``cppp`` and ``dnv-l1``.

Each thruster case is one task (:func:`run_case`) handed to :func:`shipid.execute.run_tasks`, so a sweep
runs in-process, on a local pool or on a Dask cluster with the same results, and resumes from the
study store (one HDF5 file per finished case; a failed case is listed, the others go on).  The result is a :class:`CapabilityResult` with the tables the issue names.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import pandas as pd

from shipid.capability import dnv_l1
from shipid.capability.exits import gauge, general_limits, limiting_dof, polynomial_limits
from shipid.execute import TaskError, TaskFailure, failures_of, run_tasks, single_threaded_blas, task_key
from shipid.thrusters.cases import Case, case_shapes, failure_cases

__all__ = ["CapabilityStudy", "CapabilityResult", "run_case", "run_study"]

_U_BOX = 1000.0          # the gauge search's top: utilisations below 1/1000 are reported as 0.001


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


def _rows_details(study, shapes, case, current, theta_deg, lim, rows, alloc, loads):
    """Tables at the limit for one current, as columns (arrays over headings): appends one dict of columns
    each to ``rows`` (capability), ``alloc`` and ``loads``."""
    env = study.environment
    v = np.asarray(lim.v, float)
    m = len(v)
    speed = np.maximum(v, 0.0)
    top = min(study.v_max, dnv_l1.TABLE_WIND_MAX) if study.method == "dnv-l1" else study.v_max
    th = np.radians(theta_deg)
    hs = _sea(study, speed)
    held = v >= 0
    current = np.asarray(current, float)
    name = np.full(m, case.name, dtype=object)
    max_wind = np.round(speed, 4)
    row = {"case": name, "kind": np.full(m, case.kind, dtype=object), "current": current,
           "direction_deg": np.asarray(theta_deg, float), "max_wind": max_wind,
           "max_wind_upper": np.round(np.maximum(lim.v_upper, 0.0), 4), "holds_without_wind": held,
           "hs": np.round(hs, 4)}
    if study.method == "dnv-l1":
        # the search stops at Table 2-1's last row: the limit is at or above that environment
        row["capped"] = v >= dnv_l1.TABLE_WIND_MAX - 1e-9
    elif env.waves == "wind-sea":
        # beyond Beaufort 11 the wind-sea relation Hs = 0.21 V²/g is extrapolated
        row["beyond_range"] = speed > dnv_l1.TABLE_WIND_MAX + 1e-9
    if study.details:
        util = np.stack([sh.utilisation(lim.forces[:, t]) for t, sh in enumerate(shapes)], axis=1) if shapes else \
            np.zeros((m, 0))
        dofs = limiting_dof(lim.normal, study.length).astype(object)
        dofs[v >= top - 1e-9] = "none"
        dofs[~held] = np.nan
        row["limiting_dof"] = dofs
        sat = util >= 0.995
        names = np.array([sh.name for sh in shapes], dtype=object)
        lt = np.array([" ".join(names[s]) for s in sat], dtype=object) if shapes else np.full(m, "", dtype=object)
        lt[~held] = np.nan
        row["limiting_thrusters"] = lt
        k = np.flatnonzero(held)
        nt = len(shapes)
        f = lim.forces[k]                                                   # (h, T, 2)
        alloc.append({"case": np.full(k.size * nt, case.name, dtype=object), "current": np.repeat(current[k], nt),
                      "direction_deg": np.repeat(row["direction_deg"][k], nt), "max_wind": np.repeat(max_wind[k], nt),
                      "thruster": np.tile(names, k.size), "fx": f[..., 0].ravel(), "fy": f[..., 1].ravel(),
                      "thrust": np.hypot(f[..., 0], f[..., 1]).ravel(),
                      "thrust_direction_deg": (np.degrees(np.arctan2(f[..., 1], f[..., 0])) % 360.0).ravel(),
                      "utilisation_pct": (100.0 * util[k]).ravel(), "saturated": sat[k].ravel()})
        # components and *_sum without, *_total with the dynamic factor (the load the thrusters must hold)
        comp = _components(study, th[k], current[k], speed[k])
        lrow = {"case": name[k], "current": current[k], "direction_deg": row["direction_deg"][k],
                "max_wind": max_wind[k], "hs": row["hs"][k], "dynamic_factor": np.full(k.size, float(_dynamic_factor(study)))}
        for cname, vec in comp.items():
            for axis, j in zip(("X", "Y", "N"), range(3)):
                lrow[f"{axis}_{cname}"] = np.asarray(vec)[:, j]
        loads.append(lrow)
    rows.append(row)


def _columns(parts) -> dict:
    """Concatenate dicts of column arrays into one dict of columns: numeric arrays as they are, others as
    plain lists (what the study store of :mod:`shipid.execute` keeps)."""
    if not parts:
        return {}
    keys = list(parts[0])
    for p in parts[1:]:
        keys += [k for k in p if k not in keys]
    out = {}
    for key in keys:
        cols = [np.asarray(p[key]) if key in p else np.full(len(next(iter(p.values()))), np.nan, dtype=object)
                for p in parts]
        col = np.concatenate([c.astype(object) if c.dtype == object else c for c in cols]) if len(cols) > 1 else cols[0]
        if col.dtype == object:
            out[key] = [None if (isinstance(x, float) and x != x) else x for x in col.tolist()]
        else:
            out[key] = col        # numeric: the resume cache stores the array as it is
    return out


def _dynamic_factor(study):
    return dnv_l1.DYNAMIC_FACTOR if study.method == "dnv-l1" else study.environment.dynamic_factor


def _sea(study, speed):
    """Hs (M,) at wind speeds ``speed`` (M,)."""
    if study.method == "dnv-l1":
        hs, _, _ = dnv_l1.table_environment(speed)
        return np.asarray(hs, float)
    hs, _ = study.environment.sea(np.asarray(speed, float))
    return np.asarray(hs, float)


def _components(study, theta, vc, speed):
    """Load components (M, 3) at the limit, their sum and the total with the dynamic factor."""
    env = study.environment
    if study.method == "dnv-l1":
        hs, tp, vct = dnv_l1.table_environment(speed)
        comp = {"wind": env.wind.load(theta, speed), "wave": env.drift.load(theta, hs, tp),
                "current": env.current_load(theta, vct)}
    else:
        comp = env.components(theta, vc, speed)
    total = sum(comp.values())
    return {**comp, "sum": total, "total": total * _dynamic_factor(study)}


def run_case(task: dict) -> dict:
    """Compute one thruster case over all headings (and currents): the unit of work of a sweep."""
    with single_threaded_blas():
        return _run_case(task)


def _split(lim, n):
    """CaseLimits over n stacked blocks of headings -> list of n CaseLimits."""
    from shipid.capability.exits import CaseLimits

    parts = [np.array_split(a, n) for a in (lim.v, lim.v_upper, lim.forces, lim.normal)]
    return [CaseLimits(*(p[i] for p in parts), lim.nodes, lim.levels) for i in range(n)]


def _run_case(task: dict) -> dict:
    study: CapabilityStudy = task["study"]
    case: Case = task["case"]
    theta_deg = study.directions()
    theta = np.radians(theta_deg)
    env = study.environment
    rows, alloc, loads = [], [], []
    m = len(theta)
    if study.method == "cppp":
        shapes = case_shapes(study.layout, case, "cppp", 128)
        currents = np.repeat(np.asarray(study.currents, float), m)
        th_all = np.tile(theta, len(study.currents))
        if env.polynomial:
            paths = [env.path(theta, vc) for vc in study.currents]
            c, w, d = (np.concatenate([p[i] for p in paths]) for i in range(3))
            tab, lim = polynomial_limits(shapes, c, w, d, study.v_max, study.length)
        else:
            rows_idx = np.arange(len(th_all))
            tab, lim = general_limits(shapes, _StackedDemand(env, th_all, currents), rows_idx, study.v_max, study.length)
        for i, part in enumerate(_split(lim, len(study.currents))):
            _rows_details(study, shapes, case, np.full(m, study.currents[i]), theta_deg, part, rows, alloc, loads)
    else:
        shapes = case_shapes(study.layout, case, "dnv-l1", 128)
        names = [sh.name for sh in shapes]

        def demand(v, th):
            hs, tp, vc = dnv_l1.table_environment(v)
            load = _table_load(env, th, v, hs, tp, vc)
            beta = dnv_l1.ventilation_beta(study.layout, names, study.length, hs, tp, th)
            return -dnv_l1.DYNAMIC_FACTOR * load, beta

        v_top = min(study.v_max, dnv_l1.TABLE_WIND_MAX)          # no extrapolation beyond Table 2-1
        tab, lim = general_limits(shapes, demand, theta, v_top, study.length)
        # DP numbers: the table rows themselves, each lower number balancing too
        table = dnv_l1.TABLE_2_1[1:]
        nb = len(table)
        th_b = np.tile(theta, nb)
        v_b, hs_b, tp_b, vc_b = (np.repeat(table[:, j], m) for j in (1, 2, 3, 4))
        tau_b = -dnv_l1.DYNAMIC_FACTOR * (env.wind.load(th_b, v_b) + env.drift.load(th_b, hs_b, tp_b)
                                          + env.current_load(th_b, vc_b))
        beta_b = dnv_l1.ventilation_beta(study.layout, names, study.length, hs_b, tp_b, th_b)
        # one gauge per row and heading: held when x ≥ 1, and u = 1/x is DNV's utilisation at that row.
        # Only the rows up to the first above the limiting wind are tried, as the standard steps up "to the
        # first limiting condition"; a heading that still holds there (the path is not convex) is stepped
        # further, so the numbers never rest on the limit alone.
        x_b = np.zeros((nb, m))
        winds = table[:, 1]
        last = np.minimum(np.searchsorted(winds, np.maximum(lim.v, 0.0), side="right"), nb - 1)
        done = np.zeros((nb, m), bool)
        want = np.arange(nb)[:, None] <= last[None, :]
        while want.any():
            idx = np.flatnonzero(want.ravel())
            x_b.ravel()[idx] = gauge(tab, tau_b[idx], beta_b[idx], box=_U_BOX)
            done |= want
            held_all = np.all((x_b >= 1.0 - 1e-7) | ~done, axis=0)
            top = done.sum(axis=0) - 1
            more = held_all & (top < nb - 1)
            want = np.zeros((nb, m), bool)
            want[np.minimum(top + 1, nb - 1)[more], np.flatnonzero(more)] = True
        ok = x_b >= 1.0 - 1e-7
        ok_all = np.cumprod(ok, axis=0).astype(bool)
        dp = np.where(ok_all, table[:, 0:1].astype(int), 0).max(axis=0)
        with np.errstate(divide="ignore"):
            u_b = np.where(done & (x_b > 0), np.round(1.0 / np.where(x_b > 0, x_b, 1.0), 5), np.nan)   # nan: not tried,
            # or not deliverable at any scale
        _, _, vcs = dnv_l1.table_environment(np.maximum(lim.v, 0.0))
        _rows_details(study, shapes, case, vcs, theta_deg, lim, rows, alloc, loads)
        rows[-1]["dp_number"] = dp.astype(np.int64)
        # u at the rows tried: 1, 2, … up to the first that fails (2.2.2)
        for j, bf in enumerate(table[:, 0].astype(int)):
            rows[-1][f"u_BF{bf}"] = np.where(bf <= dp + 1, u_b[j], np.nan)
    return {"case": case.name, "kind": case.kind, "failed": sorted(case.failed), "rows": _columns(rows),
            "allocation": _columns(alloc), "loads": _columns(loads), "n_nodes": int(lim.nodes), "n_levels": int(lim.levels)}


_TABLE_LOAD: list = []     # [(env, key, load)]: the last Table 2-1 path's load, shared by the cases of a study


def _table_load(env, th, v, hs, tp, vc):
    """Wind + drift + current (M, 3) N, N·m on Table 2-1's path: the same for every thruster case of a
    study (only the ventilation factors depend on the case), so computed once per process and reused."""
    from dataclasses import fields

    parts = tuple(getattr(env, f.name) for f in fields(env))      # a load model swapped in: a new key
    key = (np.asarray(th, float).tobytes(), np.asarray(v, float).tobytes())
    if _TABLE_LOAD:
        env0, parts0, key0, load = _TABLE_LOAD[0]
        if env0 is env and key0 == key and all(a is b for a, b in zip(parts0, parts)):
            return load
    load = env.wind.load(th, v) + env.drift.load(th, hs, tp) + env.current_load(th, vc)
    load.setflags(write=False)
    _TABLE_LOAD[:] = [(env, parts, key, load)]    # holding env keeps its id from being reused
    return load


class _StackedDemand:
    """demand(V, row index) for rows of (heading, current): the solver passes row numbers as 'theta'."""

    def __init__(self, env, theta, currents):
        self.env, self.theta, self.currents = env, np.asarray(theta), np.asarray(currents)

    def __call__(self, v, rows):
        rows = np.asarray(rows).astype(np.int64)
        return -self.env.loads_at(self.theta[rows], self.currents[rows], v), None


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
    """An exact text of every environment / load setting (floats to the bit, arrays by their bytes); a model
    built from a vessel file is keyed by that file's hash."""
    from dataclasses import fields

    out = {}
    for f in fields(env):
        value = getattr(env, f.name)
        out[f.name] = _exact(value)
    return out


def _exact(value):
    """``value`` as JSON-able text that changes with any bit of it (``repr`` rounds floats in numpy arrays to 8
    digits and summarises long ones)."""
    import hashlib
    from dataclasses import fields, is_dataclass

    if value is None or isinstance(value, (str, bool, int)):
        return repr(value)
    if isinstance(value, float):
        return float(value).hex()
    if isinstance(value, np.generic):
        return f"{value.dtype.str}:{value.tobytes().hex()}"
    if isinstance(value, np.ndarray):
        data = np.ascontiguousarray(value)
        return f"{data.dtype.str}{data.shape}:{hashlib.sha256(data.tobytes()).hexdigest()}"
    if isinstance(value, (list, tuple)):
        return [_exact(v) for v in value]
    if isinstance(value, dict):
        return {str(k): _exact(v) for k, v in sorted(value.items(), key=lambda kv: str(kv[0]))}
    if is_dataclass(value):
        return {"type": type(value).__name__, **{f.name: _exact(getattr(value, f.name)) for f in fields(value)}}
    return type(value).__name__                # e.g. ModelCurrent: holds a vessel object (its file is hashed)


def _solver_code_hash() -> str:
    """Hash of the modules a case's numbers come from: a resumed sweep never mixes results of two versions
    of the solver, even between releases."""
    import hashlib
    from pathlib import Path

    import shipid

    base = Path(shipid.__file__).resolve().parent
    h = hashlib.sha256()
    for rel in ("capability/sweep.py", "capability/exits.py", "capability/dnv_l1.py", "thrusters/path_limit.py",
                "thrusters/path_kernel.py", "thrusters/path_pd.py", "thrusters/convex_pieces.py", "thrusters/regions.py", "thrusters/cases.py", "thrusters/dnv.py"):
        try:
            h.update((base / rel).read_bytes())
        except OSError:
            h.update(rel.encode())
    return h.hexdigest()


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
               "length": repr(study.length), "details": study.details, "version": shipid.__version__,
               "code": _solver_code_hash()}
    text = json.dumps(payload, sort_keys=True, default=repr)
    return hashlib.sha256(text.encode("utf-8")).hexdigest()


def _frame(parts) -> pd.DataFrame:
    frames = [pd.DataFrame(p) for p in parts if p]
    frames = [f for f in frames if len(f)]
    out = pd.concat(frames, ignore_index=True) if frames else pd.DataFrame()
    for c in out.columns:
        if c.startswith("u_BF"):                        # all-empty columns come back as objects from JSON
            out[c] = pd.to_numeric(out[c], errors="coerce")
    return out


def run_study(study: CapabilityStudy, scheduler=None, cache_dir=None, progress=True, *, jobs=None,
              store=None) -> CapabilityResult:
    """Every thruster case of ``study`` as one task (:func:`shipid.execute.run_tasks`: in-process, ``jobs``
    local processes or the Dask ``scheduler``).  With a ``store`` (:class:`shipid.execute.StudyStore`, or a
    ``cache_dir`` of case files) finished cases are written as they finish and loaded on a rerun.  A case
    that fails is left out of the tables and listed in ``summary["task_failures"]``; when every case fails
    :class:`shipid.execute.TaskError` is raised (nothing is left to report)."""
    cases = study.cases()
    tasks = [{"study": study, "case": c} for c in cases]
    keys = None
    if cache_dir is not None or store is not None:
        base = study_key(study)
        keys = [task_key({"study": base, "case": c.name, "failed": sorted(c.failed)}) for c in cases]
    labels = [{"stage": "capability sweep", "method": study.method, "case": c.name, "failed": sorted(c.failed)}
              for c in cases]
    results = run_tasks(run_case, tasks, scheduler=scheduler, progress=progress, cache_dir=cache_dir, keys=keys,
                        jobs=jobs, store=store, labels=labels)
    failed = failures_of(results)
    done = [(c, res) for c, res in zip(cases, results) if not isinstance(res, TaskFailure)]
    lost = [r for r in results if isinstance(r, TaskFailure)]
    if not done:
        raise TaskError(f"every one of the {len(cases)} thruster cases failed; first: {lost[0].error}", lost)
    if study.method == "dnv-l1" and "intact" not in {c.name for c, _ in done}:
        # the DNV notation is read off the intact case: without it there is nothing to report
        raise TaskError(f"the intact case failed ({next(f.error for f in lost if f.task['case'] == 'intact')}); "
                        "dnv-l1 has no notation without it", lost)
    cap, alloc, loads = (_frame([res[key] for _, res in done]) for key in ("rows", "allocation", "loads"))
    summary = _summary(study, cap, [c for c, _ in done])
    summary["solver"] = {res["case"]: {"barrier_problems": res["n_nodes"], "branch_levels": res["n_levels"]}
                         for _, res in done}
    if failed:
        summary["task_failures"] = failed
        summary["task_failures_note"] = (f"{len(failed)} of {len(cases)} thruster cases failed and are not in the "
                                         "tables (rerun the study to retry them: finished cases are not recomputed)")
    return CapabilityResult(cap, alloc, loads, summary)
