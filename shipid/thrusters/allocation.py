"""Thrust allocation for a deliverable load: least peak utilisation (LP), least power (power cone).

Used for the tables at the limit and for the checks after the limit search (utilisation at DNV's Table
2-1 rows, the power limit of DNV-ST-0111 3.12), never inside the exact limit search.  For one choice of
convex piece per thruster (``choice``), each thruster's force is a non-negative combination of its
piece's vertices, f_i = Σ_v w_iv·v_iv (N); with the piece containing the origin, r_i = Σ_v w_iv / β_i is
the thruster's utilisation (the gauge of f_i in β_i·P_i: 1 on the boundary of what it can deliver).

- :func:`allocate` / :class:`UtilisationLP`: minimise u with r_i ≤ u (the first pass of the two-pass
  LP of DNV-style tools; :func:`allocate` adds the second pass, least total thrust at that u).
  :class:`UtilisationLP` keeps one HiGHS model per combination and changes only the load and the β_i
  between solves (warm-started dual simplex, ~0.3 ms a solve against ~3 ms for a fresh linprog).
- :class:`PowerProgram`: the part-load power P_i = P_B,i·r_i^1.5 (the 2/3-power thrust law of 3.9
  inverted) summed per power source must stay within the source's available power A_k; minimise
  ρ = max_k Σ_{i∈k} P_i / A_k with r_i ≤ r_max.  A convex program with one power cone per powered thruster
  ((t_i, 1, r_i) ∈ K_pow(2/3) ⇔ t_i ≥ r_i^1.5), solved with Clarabel.  ρ ≤ 1: a power-feasible
  allocation exists.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.optimize import linprog

__all__ = ["allocate", "UtilisationLP", "PowerProgram", "PowerSolution", "combinations", "circular_piece"]


_BANNER = [False]


def _new_highs():
    """A silent HiGHS instance.  HiGHS prints its banner to the C-level stdout at the first instance of a
    process, before any option can be set: that one is made with fd 1 pointed at /dev/null, so that
    machine-readable output on stdout stays clean."""
    import os
    import sys

    import highspy

    if _BANNER[0]:
        h = highspy.Highs()
    else:
        sys.stdout.flush()
        saved, null = os.dup(1), os.open(os.devnull, os.O_WRONLY)
        try:
            os.dup2(null, 1)
            h = highspy.Highs()
        finally:
            os.dup2(saved, 1)
            os.close(saved)
            os.close(null)
        _BANNER[0] = True
    h.setOptionValue("output_flag", False)
    return h


def combinations(shapes) -> list[tuple]:
    """Every choice of one convex piece per thruster (the union of their sums is the attainable set)."""
    import itertools

    return list(itertools.product(*[range(len(sh.pieces)) for sh in shapes]))


def _scales(shapes):
    """Row scales [F, F, F·arm] that balance N against N·m, and F (N)."""
    force = max(max(float(np.abs(p).max()) for p in sh.pieces) for sh in shapes) or 1.0
    arm = max(1.0, max(abs(sh.x) for sh in shapes))
    return np.array([force, force, force * arm]), force


def _columns(shapes, choice):
    """Vertices per thruster and the generalised-force columns (3, n) of all vertex weights."""
    verts = [np.asarray(sh.pieces[i], float) for sh, i in zip(shapes, choice)]
    cols = np.hstack([(v @ sh.generalised().T).T for sh, v in zip(shapes, verts)])
    owner = np.concatenate([np.full(len(v), k) for k, v in enumerate(verts)])
    return verts, cols, owner


def allocate(shapes, choice, tau, beta=None):
    """Forces (T, 2) in N for the thrusters ``shapes`` using pieces ``choice`` so that Σ B_i f_i = tau.

    Returns (forces, u) with u the largest utilisation of the polygonal sets (≈ 1 at a limit), or
    (None, inf) if the load is not deliverable by that combination.
    """
    tau = np.asarray(tau, float)
    beta = np.ones(len(shapes)) if beta is None else np.asarray(beta, float)
    verts = [sh.pieces[i] for sh, i in zip(shapes, choice)]
    gens = [v @ sh.generalised().T for sh, v in zip(shapes, verts)]
    nv = [len(v) for v in verts]
    n = sum(nv)
    scale = np.array([1.0, 1.0, max(1.0, max(abs(sh.x) for sh in shapes))])   # balance N·m against N
    a_eq = np.hstack([g.T for g in gens]) / scale[:, None]
    a_eq = np.hstack([a_eq, np.zeros((3, 1))])
    a_ub = np.zeros((len(verts), n + 1))
    off = 0
    for k, m in enumerate(nv):
        a_ub[k, off:off + m] = 1.0
        a_ub[k, -1] = -beta[k]
        off += m
    cost = np.zeros(n + 1)
    cost[-1] = 1.0
    fscale = max(float(np.abs(a_eq).max()), 1.0)
    res = linprog(cost, A_ub=a_ub, b_ub=np.zeros(len(verts)), A_eq=a_eq / fscale, b_eq=tau / scale / fscale,
                  bounds=[(0, None)] * (n + 1), method="highs")
    if res.status != 0:
        return None, np.inf
    u = float(res.x[-1])
    # second pass: same peak utilisation, least total thrust
    mags = np.concatenate([np.linalg.norm(v, axis=1) for v in verts])
    cost2 = np.concatenate([mags / max(mags.max(), 1.0), [0.0]])
    bounds = [(0, None)] * n + [(0, u * (1 + 1e-7) + 1e-12)]
    res2 = linprog(cost2, A_ub=a_ub, b_ub=np.zeros(len(verts)), A_eq=a_eq / fscale, b_eq=tau / scale / fscale,
                   bounds=bounds, method="highs")
    x = res2.x if res2.status == 0 else res.x
    forces, off = [], 0
    for v, m in zip(verts, nv):
        forces.append(x[off:off + m] @ v)
        off += m
    return np.array(forces), u


class UtilisationLP:
    """min u s.t. Σ B_i f_i = τ, r_i ≤ u, for one piece combination: a HiGHS model kept between solves.

    ``solve(tau, beta)`` returns (u, r) with r (T,) the thrusters' utilisations of the optimum, or
    (inf, None) when the combination cannot deliver τ at any scale (τ outside its cone).
    """

    def __init__(self, shapes, choice):
        import highspy
        import scipy.sparse as sp

        self.shapes, self.choice = list(shapes), tuple(choice)
        self.verts, cols, self.owner = _columns(self.shapes, self.choice)
        self.rows, _ = _scales(self.shapes)
        n, m = cols.shape[1], len(self.shapes)
        self.n, self.m = n, m
        a = np.zeros((3 + m, n + 1))
        a[:3, :n] = cols / self.rows[:, None]
        for k in range(m):
            a[3 + k, :n][self.owner == k] = 1.0
            a[3 + k, n] = -1.0
        a = sp.csc_matrix(a)
        inf = highspy.kHighsInf
        h = _new_highs()
        lp = highspy.HighsLp()
        lp.num_col_, lp.num_row_ = n + 1, 3 + m
        lp.col_cost_ = np.r_[np.zeros(n), 1.0]
        lp.col_lower_ = np.zeros(n + 1)
        lp.col_upper_ = np.full(n + 1, inf)
        lp.row_lower_ = np.r_[np.zeros(3), np.full(m, -inf)]
        lp.row_upper_ = np.zeros(3 + m)
        lp.a_matrix_.format_ = highspy.MatrixFormat.kColwise
        lp.a_matrix_.start_ = a.indptr
        lp.a_matrix_.index_ = a.indices
        lp.a_matrix_.value_ = a.data
        h.passModel(lp)
        self._h, self._optimal = h, highspy.HighsModelStatus.kOptimal
        self._beta = np.ones(m)
        self._rows3 = np.arange(3, dtype=np.int32)

    def solve(self, tau, beta=None):
        h = self._h
        t = np.asarray(tau, float) / self.rows
        h.changeRowsBounds(3, self._rows3, t, t)
        beta = np.ones(self.m) if beta is None else np.maximum(np.asarray(beta, float), 1e-12)
        for k in np.flatnonzero(beta != self._beta):
            h.changeCoeff(3 + int(k), self.n, -float(beta[k]))
        self._beta = beta.copy()
        h.run()
        if h.getModelStatus() != self._optimal:
            return np.inf, None
        x = np.asarray(h.getSolution().col_value)
        r = np.bincount(self.owner, weights=x[:self.n], minlength=self.m) / beta
        return float(x[-1]), r

    def forces(self, x_weights) -> np.ndarray:
        """Forces (T, 2) from vertex weights (n,)."""
        return np.array([x_weights[self.owner == k] @ v for k, v in enumerate(self.verts)])


@dataclass
class PowerSolution:
    """The least-power allocation of one combination: ``ratio`` = max over sources of draw / available
    (inf: the load cannot be delivered with r ≤ r_max); ``draws_kw`` per source; forces (T, 2) N;
    ``utilisation`` (T,) the r_i."""

    ratio: float
    draws_kw: np.ndarray | None = None
    forces: np.ndarray | None = None
    utilisation: np.ndarray | None = None
    status: str = ""


def circular_piece(verts, rel=1e-9):
    """(R, a, b) when a piece is a circular sector (disc: a = b = None) sampled on its arc, else None.

    A piece whose vertices other than the origin all lie at one radius R is the polygon inscribed in a
    disc (no origin vertex) or in the sector between the directions a and b (rad, counter-clockwise
    from a to b, ≤ π): the exact set is then a second-order cone, not a polygon."""
    v = np.asarray(verts, float)
    rad = np.hypot(v[:, 0], v[:, 1])
    scale = float(rad.max()) if len(rad) else 0.0
    if scale <= 0:
        return None
    arc = v[rad > rel * scale]
    if len(arc) < 3 or np.ptp(rad[rad > rel * scale]) > 1e-9 * scale:
        return None
    if len(arc) == len(v):
        return scale, None, None
    cross = arc[:-1, 0] * arc[1:, 1] - arc[:-1, 1] * arc[1:, 0]
    first, last = (arc[0], arc[-1]) if cross.sum() >= 0 else (arc[-1], arc[0])
    return scale, float(np.arctan2(first[1], first[0])), float(np.arctan2(last[1], last[0]))


class PowerProgram:
    """min ρ s.t. Σ B_i f_i = τ, r_i ≤ r_max, Σ_{i∈k} P_B,i·r_i^1.5 ≤ ρ·A_k (one combination, Clarabel).

    ``brake_kw`` (T,): P_B of each thruster (kW; ignored where ``source`` is −1); ``source`` (T,): index of
    the feeding power source or −1; ``available_kw`` (K,): A_k = capacity × usable fraction.
    A circular piece (a full disc or a sector, see :func:`circular_piece`) is represented exactly,
    ‖f_i‖ ≤ β_i·R_i·r_i (a second-order cone, two variables); any other piece by its vertex weights,
    Σ_v w_iv = β_i·r_i.  Variables x = [piece variables, r (T), t (powered), ρ]; constraints in Clarabel's
    form s = b − A x ∈ K.  A fresh solver is set up for every solve (~the cost of a solve; data updates
    of an equilibrated problem failed to converge near the limit).
    """

    def __init__(self, shapes, choice, brake_kw, source, available_kw):
        import scipy.sparse as sp

        self.shapes, self.choice = list(shapes), tuple(choice)
        self.rows, _ = _scales(self.shapes)
        self.source = np.asarray(source, int)
        self.brake = np.asarray(brake_kw, float)
        self.available = np.asarray(available_kw, float)
        m, nk = len(self.shapes), len(self.available)
        self.pieces = []                                   # per thruster: ("cone", R, a, b, col) | ("verts", V, cols)
        ncol = 0
        for sh, i in zip(self.shapes, self.choice):
            v = np.asarray(sh.pieces[i], float)
            circ = circular_piece(v)
            if circ is not None:
                self.pieces.append(("cone", circ, ncol))
                ncol += 2
            else:
                self.pieces.append(("verts", v, ncol))
                ncol += len(v)
        powered = np.flatnonzero(self.source >= 0)
        p = len(powered)
        self.m, self.powered, self.ncol = m, powered, ncol
        nx = ncol + m + p + 1
        ir, it, irho = ncol, ncol + m, ncol + m + p
        self._ir = ir
        zero, nonneg, socs, pows = [], [], [], []          # (rows of A, b) per cone type
        eq = np.zeros((3, nx))
        link = []                                           # Σ w − β r = 0 for vertex pieces
        self._beta_at = []                                  # (block, row, col, factor): A entry = −β·factor
        for k, (sh, piece) in enumerate(zip(self.shapes, self.pieces)):
            B = sh.generalised()
            if piece[0] == "cone":
                (R, a, b), col = piece[1], piece[2]
                eq[:, col:col + 2] = B * R / self.rows[:, None]
                cone = np.zeros((3, nx))
                cone[0, ir + k] = -1.0                      # s = (β R r / R, f̃x, f̃y): ‖f̃‖ ≤ β r
                cone[1, col], cone[2, col + 1] = -1.0, -1.0
                self._beta_at.append(("soc", len(socs), 0, ir + k, 1.0))
                socs.append(cone)
                if a is not None:                           # sector: on the left of a, on the right of b
                    for d, sign in ((a, 1.0), (b, -1.0)):
                        row = np.zeros(nx)                  # s = sign·(cos d·f̃y − sin d·f̃x) ≥ 0
                        row[col], row[col + 1] = sign * np.sin(d), -sign * np.cos(d)
                        nonneg.append(row)
            else:
                v, col = piece[1], piece[2]
                eq[:, col:col + len(v)] = (v @ B.T).T / self.rows[:, None]
                row = np.zeros(nx)
                row[col:col + len(v)] = 1.0
                self._beta_at.append(("link", len(link), 0, ir + k, 1.0))
                link.append(row)
                w = np.zeros((len(v), nx))
                w[np.arange(len(v)), col + np.arange(len(v))] = -1.0
                nonneg.extend(w)
        self._n_link = len(link)
        rmax = np.zeros((m, nx))
        rmax[np.arange(m), ir + np.arange(m)] = 1.0         # s = r_max − r ≥ 0
        src = np.zeros((nk, nx))
        for j, i in enumerate(powered):
            src[self.source[i], it + j] = self.brake[i] / self.available[self.source[i]]
        src[:, irho] = -1.0                                 # s = ρ − Σ (P_B/A) t ≥ 0
        for j, i in enumerate(powered):
            cone = np.zeros((3, nx))
            cone[0, it + j] = -1.0                          # (t, 1, r) ∈ K_pow(2/3): t ≥ r^1.5
            cone[2, ir + i] = -1.0
            pows.append(cone)
        blocks = [eq] + ([np.array(link)] if link else []) + ([np.array(nonneg)] if nonneg else []) + [rmax, src] + socs + pows
        A = np.vstack(blocks)
        n_eq, n_nonneg = 3 + len(link), len(nonneg) + m + nk
        self._rows_rmax = n_eq + len(nonneg) + np.arange(m)
        b = np.zeros(len(A))
        soc0 = n_eq + n_nonneg
        pow0 = soc0 + 3 * len(socs)
        b[pow0 + 1::3] = 1.0
        # rows / columns of the β entries
        self._beta_rows, self._beta_cols = [], []
        for kind, idx, _, col, _ in self._beta_at:
            self._beta_rows.append(3 + idx if kind == "link" else soc0 + 3 * idx)
            self._beta_cols.append(col)
        self._beta_rows, self._beta_cols = np.array(self._beta_rows), np.array(self._beta_cols)
        A[self._beta_rows, self._beta_cols] = -1.0
        self._A, self._b, self._nx = sp.csc_matrix(A), b, nx
        self._beta_idx = np.array([self._entry(r, c) for r, c in zip(self._beta_rows, self._beta_cols)])
        self._n_eq, self._n_nonneg, self._n_soc, self._n_pow = n_eq, n_nonneg, len(socs), len(pows)
        self._q = np.zeros(nx)
        self._q[irho] = 1.0

    def _entry(self, row, col):
        lo, hi = self._A.indptr[col], self._A.indptr[col + 1]
        return lo + int(np.flatnonzero(self._A.indices[lo:hi] == row)[0])

    def _cones(self):
        import clarabel

        return ([clarabel.ZeroConeT(self._n_eq), clarabel.NonnegativeConeT(self._n_nonneg)]
                + [clarabel.SecondOrderConeT(3) for _ in range(self._n_soc)]
                + [clarabel.PowerConeT(2.0 / 3.0) for _ in range(self._n_pow)])

    def solve(self, tau, beta=None, r_max=1.0) -> PowerSolution:
        """The least-power allocation for load ``tau`` (3,) with thrust factors ``beta`` (T,) and
        utilisations r ≤ ``r_max``; ratio inf when the solver finds no solution (thrust short)."""
        import clarabel
        import scipy.sparse as sp

        beta = np.ones(self.m) if beta is None else np.maximum(np.asarray(beta, float), 1e-12)
        b = self._b.copy()
        b[:3] = np.asarray(tau, float) / self.rows
        b[self._rows_rmax] = r_max
        A = self._A.copy()
        A.data[self._beta_idx] = -beta[self._beta_cols - self._ir]
        settings = clarabel.DefaultSettings()
        settings.verbose = False
        sol = clarabel.DefaultSolver(sp.csc_matrix((self._nx, self._nx)), self._q, A, b, self._cones(), settings).solve()
        if not str(sol.status).endswith("Solved"):          # Solved / AlmostSolved; else no allocation found
            return PowerSolution(np.inf, status=str(sol.status))
        x = np.asarray(sol.x)
        r = np.maximum(x[self.ncol:self.ncol + self.m], 0.0)
        forces = []
        for k, piece in enumerate(self.pieces):
            col = piece[2]
            if piece[0] == "cone":
                forces.append(piece[1][0] * x[col:col + 2])
            else:
                v = piece[1]
                forces.append(np.maximum(x[col:col + len(v)], 0.0) @ v)
        draws = np.zeros(len(self.available))
        for i in self.powered:
            draws[self.source[i]] += self.brake[i] * r[i] ** 1.5
        ratio = float(np.max(draws / self.available)) if len(draws) else 0.0
        return PowerSolution(ratio, draws, np.array(forces), r, str(sol.status))
