"""Checks after the exact limit search: the power limit (DNV-ST-0111 3.12) and, for dnv-l1, the
utilisation u at each Table 2-1 row tried.

The limit search (:mod:`shipid.capability.sweep`) bounds each thruster's thrust; a power source couples
the thrusters it feeds (Σ P_B,i·r_i^1.5 ≤ A_k), which is not a Minkowski sum, so the power is checked
here, after the search, on its results and independently of its internals:

1. Cost nil where power cannot bind: when every source can feed all its working thrusters at full thrust
   (Σ P_B ≤ A_k), nothing is solved.
2. At each heading's limit V_lim the least-utilisation allocation (LP, :class:`UtilisationLP`) is tried
   first: if its power fits every source, the limit stands.  Otherwise the least-power allocation
   (:class:`PowerProgram`, a power-cone program) over every piece combination decides.
3. Where no power-feasible allocation exists at V_lim, the largest wind speed with one is found on
   [0, V_lim] by a safeguarded regula falsi (Illinois) on ρ(V) − 1 (ρ the least power ratio), to the
   study's tolerance.  Per combination ρ(τ) is convex and, on a path affine in V², so is ρ(V²): the
   power-feasible speeds form one interval, so the first crossing is the limit.
4. The thrust utilisation allowed in the programs is max(1, u(V_lim)): the polygons here (256 segments)
   may differ from the search's sets by their discretisation, never by more than the search's own
   tolerance, and a limit the search found feasible stays feasible for the thrusters.

For dnv-l1 each heading's rows 1, 2, … are checked in order up to the first that fails (thrust: u > 1,
or power) — "start from the lowest environment and step up to the first limiting condition" (2.2.2) —
and u at each of them is reported; the DP number is the last row that holds, power included.
"""
from __future__ import annotations

import time

import numpy as np

from shipid.capability import dnv_l1
from shipid.thrusters.allocation import PowerProgram, UtilisationLP, combinations
from shipid.thrusters.cases import case_shapes

__all__ = ["check_case", "power_can_bind", "loads_row"]

N_SEG = 256          # polygon resolution of the checks (the search's default for the tables)
SLACK = 1e-9


def power_can_bind(layout, failed=frozenset()) -> bool:
    """Can any power source be short for its working thrusters at full thrust?"""
    by_name = {t.name: t for t in layout.thrusters}
    for p in getattr(layout, "power", ()):
        need = sum(by_name[n].power_kw for n in p.thrusters if n not in failed)
        if need > p.available_kw * (1 + 1e-12):
            return True
    return False


class _Checker:
    """Everything one case needs: its shapes, the LPs and power programs per piece combination, the demand."""

    def __init__(self, study, case):
        self.study, self.case = study, case
        self.layout, self.env = study.layout, study.environment
        self.shapes = case_shapes(self.layout, case, study.method, N_SEG)
        self.names = [sh.name for sh in self.shapes]
        self.combos = combinations(self.shapes)
        self._lps, self._pps = {}, {}
        self.order = list(range(len(self.combos)))
        self.counts = {"lp": 0, "program": 0, "program_failures": 0}
        sources = list(getattr(self.layout, "power", ()))
        by_name = {t.name: t for t in self.layout.thrusters}
        index = {n: k for k, p in enumerate(sources) for n in p.thrusters}
        self.source = np.array([index.get(n, -1) for n in self.names])
        self.brake = np.array([by_name[n].power_kw or 0.0 for n in self.names], float)
        self.sources = sources
        self.available = np.array([p.available_kw for p in sources], float)
        self.power = bool(sources) and (self.source >= 0).any() and power_can_bind(self.layout, case.failed)

    # --- loads --------------------------------------------------------------------------------------
    def demand(self, theta_deg, current, speed):
        """(τ (3,), β (T,) or None): what the thrusters must deliver at wind ``speed`` (m/s)."""
        th = np.array([np.radians(theta_deg)])
        v = np.array([max(float(speed), 0.0)])
        if self.study.method == "cppp":
            return -self.env.loads_at(th, float(current), v)[0], None
        hs, tp, vc = dnv_l1.table_environment(v)
        return self._dnv(th, v, hs, tp, vc)

    def demand_row(self, theta_deg, row):
        """The same at a Table 2-1 row (bf, wind, Hs, Tp, current) itself."""
        _, v, hs, tp, vc = row
        return self._dnv(np.array([np.radians(theta_deg)]), np.array([v]), np.array([hs]), np.array([tp]), np.array([vc]))

    def _dnv(self, th, v, hs, tp, vc):
        env = self.env
        load = env.wind.load(th, v) + env.drift.load(th, hs, tp) + env.current_load(th, vc)
        beta = dnv_l1.ventilation_beta(self.layout, self.names, self.study.length, hs, tp, th)
        return -dnv_l1.DYNAMIC_FACTOR * load[0], beta[0]

    # --- solves -------------------------------------------------------------------------------------
    def _lp(self, j):
        if j not in self._lps:
            self._lps[j] = UtilisationLP(self.shapes, self.combos[j])
        return self._lps[j]

    def _pp(self, j):
        if j not in self._pps:
            self._pps[j] = PowerProgram(self.shapes, self.combos[j], self.brake, self.source, self.available)
        return self._pps[j]

    def utilisation(self, tau, beta):
        """(u, r, combo): the least peak utilisation over the piece combinations (inf: not deliverable)."""
        best = (np.inf, None, -1)
        for j in range(len(self.combos)):
            self.counts["lp"] += 1
            u, r = self._lp(j).solve(tau, beta)
            if u < best[0]:
                best = (u, r, j)
        return best

    def _ratio(self, r):
        draws = np.zeros(len(self.sources))
        on = self.source >= 0
        np.add.at(draws, self.source[on], self.brake[on] * np.maximum(r[on], 0.0) ** 1.5)
        return float(np.max(draws / self.available)), draws

    def power_ratio(self, tau, beta, r_cap, need_least=False):
        """(ratio, solution) at load ``tau``: the largest draw / available power of the allocation found,
        inf when no combination delivers ``tau`` with r ≤ r_cap.  The least-utilisation allocation (LP)
        of each combination is tried first and accepted when its power fits (unless ``need_least``);
        otherwise the least-power program of each combination that can deliver the thrust decides.
        solution: (forces or None, r, draws, combo)."""
        lp = []
        for j in list(self.order):
            self.counts["lp"] += 1
            u, r = self._lp(j).solve(tau, beta)
            if u <= r_cap * (1 + SLACK):
                q, draws = self._ratio(r)
                if q <= 1.0 + SLACK and not need_least:
                    self.order.remove(j)
                    self.order.insert(0, j)
                    return q, (None, r, draws, j)
                lp.append((q, j, r, draws))
        best = (np.inf, None)
        for q_lp, j, r_lp, draws_lp in lp:          # only the combinations that can deliver the thrust
            self.counts["program"] += 1
            sol = self._pp(j).solve(tau, beta, r_max=r_cap)
            if not np.isfinite(sol.ratio):            # a solver failure: the LP allocation is a feasible bound
                self.counts["program_failures"] += 1
                sol = None
            cand = (sol.ratio, (sol.forces, sol.utilisation, sol.draws_kw, j)) if sol is not None else \
                (q_lp, (None, r_lp, draws_lp, j))
            if cand[0] < best[0]:
                best = cand
        return best

    def power_limit(self, theta_deg, current, v_lim, r_cap, tol, g_lim=None):
        """Largest V in [0, v_lim] with a power-feasible allocation (−1: not even V = 0).

        The power grows about as V³ (thrust ∝ V², power ∝ thrust^1.5): a first guess
        V = v·ρ(v)^(−1/3) (a step or two) brackets the limit, then a safeguarded regula falsi (Illinois)
        closes the bracket to ``tol``."""
        def g(v):
            tau, beta = self.demand(theta_deg, current, v)
            return self.power_ratio(tau, beta, r_cap)[0] - 1.0

        hi, g_hi = float(v_lim), (g(v_lim) if g_lim is None else g_lim)
        if g_hi <= 0:
            return hi
        lo = g_lo = None
        x = hi
        for _ in range(3):
            x = x * (1.0 + min(g_hi, 1e6)) ** (-1.0 / 3.0) * (1.0 - 0.1 * tol / max(x, tol)) if np.isfinite(g_hi) else 0.5 * x
            gx = g(x)
            if gx <= 0:
                lo, g_lo = x, gx
                break
            hi, g_hi = x, gx
        if lo is None:
            g_lo = g(0.0)
            if g_lo > 0:
                return -1.0
            lo = 0.0
        side = 0
        for _ in range(60):
            width = hi - lo
            if width <= tol:
                break
            x = hi - g_hi * width / (g_hi - g_lo) if np.isfinite(g_hi) and g_hi != g_lo else 0.5 * (lo + hi)
            if not lo + 0.02 * width < x < hi - 0.02 * width:
                x = 0.5 * (lo + hi)
            gx = g(x)
            if gx <= 0:
                lo, g_lo = x, gx
                if side == -1:
                    g_hi *= 0.5
                side = -1
            else:
                hi, g_hi = x, gx
                if side == 1:
                    g_lo *= 0.5
                side = 1
        return lo


def _alloc_rows(checker, forces, r, case_name, current, theta, speed):
    rows = []
    by_source = {k: p.name for k, p in enumerate(checker.sources)}
    for k, (sh, f) in enumerate(zip(checker.shapes, forces)):
        u = float(r[k]) if r is not None else float(sh.utilisation(f))
        rows.append({"case": case_name, "current": float(current), "direction_deg": float(theta), "max_wind": round(speed, 4),
                     "thruster": sh.name, "fx": float(f[0]), "fy": float(f[1]), "thrust": float(np.hypot(*f)),
                     "thrust_direction_deg": float(np.degrees(np.arctan2(f[1], f[0])) % 360.0),
                     "utilisation_pct": 100.0 * u, "saturated": bool(u >= 0.995),
                     "power_source": by_source.get(int(checker.source[k]), ""),
                     "power_kw": float(checker.brake[k] * max(u, 0.0) ** 1.5) if checker.source[k] >= 0 else 0.0})
    return rows


def loads_row(study, case_name, theta_deg, current, speed) -> dict:
    """The loads.csv row at wind ``speed``: components, their sum and the total with the dynamic factor."""
    env = study.environment
    th, v = np.array([np.radians(theta_deg)]), np.array([max(speed, 0.0)])
    if study.method == "dnv-l1":
        hs, tp, vc = dnv_l1.table_environment(v)
        comp = {"wind": env.wind.load(th, v)[0], "wave": env.drift.load(th, hs, tp)[0], "current": env.current_load(th, vc)[0]}
        sea_hs = float(hs[0])
    else:
        comp = {k: val[0] for k, val in env.components(th, current, v).items()}
        sea_hs = float(env.sea(v)[0][0])
    total = sum(comp.values())
    comp.update({"sum": total, "total": total * (dnv_l1.DYNAMIC_FACTOR if study.method == "dnv-l1" else env.dynamic_factor)})
    row = {"case": case_name, "current": float(current), "direction_deg": float(theta_deg), "max_wind": round(speed, 4),
           "hs": round(sea_hs, 4), "dynamic_factor": float(dnv_l1.DYNAMIC_FACTOR if study.method == "dnv-l1" else env.dynamic_factor)}
    for name, vec in comp.items():
        for axis, val in zip(("X", "Y", "N"), vec):
            row[f"{axis}_{name}"] = float(val)
    return row


def check_case(task: dict) -> dict:
    """One case: ``task`` = {study, case, rows}; rows: dicts with current, direction_deg, max_wind,
    holds_without_wind (and dp_number for dnv-l1).  Returns the updates per row, replacement allocation
    and loads rows for the headings the power limits, and the cost (seconds, solves)."""
    from shipid.execute import single_threaded_blas

    with single_threaded_blas():
        return _check_case(task)


def _check_case(task):
    study, case, rows = task["study"], task["case"], task["rows"]
    t0 = time.perf_counter()
    ck = _Checker(study, case)
    tol = float(study.tol)
    updates, alloc, loads, replaced = [], [], [], []
    n_limited = 0
    dnv = study.method == "dnv-l1"
    for row in rows:
        theta, current, v = float(row["direction_deg"]), float(row["current"]), float(row["max_wind"])
        up = {}
        if not row.get("holds_without_wind", True):
            v = -1.0
        dp = None
        if dnv and ck.power:
            # the sweep gives u at the rows (gauges); only power sources need the row-by-row programs
            known = {k: row[f"u_BF{k}"] for k in range(1, 12) if row.get(f"u_BF{k}") is not None}
            dp, u_rows, limited_row = _table_rows(ck, theta, int(row["dp_number"]), known)
            up.update({f"u_BF{k}": u for k, u in u_rows.items()})
            if limited_row is not None:
                up["dp_number"] = dp
        if ck.sources:
            up.update({"power_limited": False, "max_wind_thrust": round(max(v, 0.0), 4)})
        if ck.power and v >= 0:
            tau, beta = ck.demand(theta, current, v)
            u_lim = ck.utilisation(tau, beta)[0]
            r_cap = max(1.0, u_lim) if np.isfinite(u_lim) else 1.0
            q, sol = ck.power_ratio(tau, beta, r_cap)
            if q > 1.0 + SLACK:
                v_new = ck.power_limit(theta, current, v, r_cap, tol, g_lim=q - 1.0)
                n_limited += 1
                speed = max(v_new, 0.0)
                tau, beta = ck.demand(theta, current, speed)
                q, sol = ck.power_ratio(tau, beta, r_cap, need_least=True)
                up.update({"power_limited": True, "max_wind": round(speed, 4), "holds_without_wind": bool(v_new >= 0),
                           "limiting_dof": "power", "limiting_thrusters": ""})
                replaced.append((current, theta))
                if dnv:
                    up["capped"] = False
                if dnv:
                    hs = float(dnv_l1.table_environment(speed)[0])
                    up["current"] = float(dnv_l1.table_environment(speed)[2])
                else:
                    hs = float(study.environment.sea(np.array([speed]))[0][0])
                up["hs"] = round(hs, 4)
                if "beyond_range" in row:
                    up["beyond_range"] = bool(speed > dnv_l1.TABLE_WIND_MAX + 1e-9)
                if sol is not None and np.isfinite(q):
                    forces, r, draws, _ = sol
                    k = int(np.argmax(draws / ck.available))
                    up["limiting_thrusters"] = " ".join(n for n, s in zip(ck.names, ck.source) if s == k)
                    if forces is not None:
                        alloc += _alloc_rows(ck, forces, r, case.name, up.get("current", current), theta, speed)
                    loads.append(loads_row(study, case.name, theta, up.get("current", current), speed))
            if sol is not None and np.isfinite(q):
                k = int(np.argmax(sol[2] / ck.available))
                up.update({"power_ratio": round(float(q), 5), "power_source": ck.sources[k].name})
        updates.append(up)
    cost = {"seconds": round(time.perf_counter() - t0, 4), "rows": len(rows), "power_limited_rows": n_limited,
            "lp_solves": ck.counts["lp"], "program_solves": ck.counts["program"],
            "program_failures": ck.counts["program_failures"], "power_checked": bool(ck.power),
            "combinations": len(ck.combos)}
    return {"case": case.name, "updates": updates, "allocation": alloc, "loads": loads, "replaced": replaced, "cost": cost}


def _table_rows(ck, theta, dp_search, known=None):
    """(DP number, {row: u}, first row the power fails or None) for one dnv-l1 heading: rows 1, 2, … in
    order up to the first that fails (thrust or power).  ``known``: u per row from the sweep's gauges
    (then no utilisation LPs are solved for those rows)."""
    u_rows, dp, limited = {}, 0, None
    known = known or {}
    for row in dnv_l1.TABLE_2_1[1:]:
        bf = int(row[0])
        tau, beta = ck.demand_row(theta, row)
        u = known.get(bf)
        if u is None:
            u = ck.utilisation(tau, beta)[0]
        u_rows[bf] = round(float(u), 5) if np.isfinite(u) else None      # None: not deliverable at any scale
        if bf > dp_search:          # the search's DP number (thrust) stops here; u > 1 up to rounding
            break
        if ck.power:
            q = ck.power_ratio(tau, beta, max(1.0, u))[0]
            if q > 1.0 + SLACK:
                limited = bf
                break
        dp = bf
    return dp, u_rows, limited
