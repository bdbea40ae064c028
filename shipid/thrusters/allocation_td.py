"""Thrust allocation for the time-domain simulator, as one casadi SX expression of the demand τ.

Problem (Serraris 2009, eq. 13): minimise Σ (T_i/Tmax_i)² subject to B f = τ, every thruster within its
limit and no azimuth pointing into a forbidden sector.  Generalised thrust: an azimuth has (Fx, Fy), a
tunnel Fy (α = 90°, either sign), a propeller Fx (α = 0, either sign).  In scaled variables
u_i = f_i/Tmax_i the cost is ½Σ|u_i|², and the optimum is a function of three multipliers λ only:

    u_i(λ) = argmin_{u ∈ U_i} ½|u|² − v_i·u,   v_i = B̃_iᵀλ   (B̃_i = S B_i Tmax_i; S scales N·m to N)

— an unsaturated thruster takes v_i, a saturated one is held at its limit along v_i, a tunnel or propeller
is clipped to [−Trev/Tmax, 1], an azimuth on a forbidden-sector edge is a fixed-direction unit.  The
allocation is the root of g(λ) = Σ B̃_i u_i(λ) − τ̃, found by a fixed number of semi-smooth Newton passes
from the weighted pseudo-inverse λ₀ = J₀⁻¹τ̃ (which is the whole answer while no limit is active):

    λ ← λ + c·(J + εI)⁻¹ (τ̃ − Σ B̃_i u_i(λ)),    J = Σ_i B̃_i (∂u_i/∂v_i) B̃_iᵀ,

the step cut (c ≤ 1) to at most ``trust``·|λ| and so that no saturated azimuth's v moves by more than
``turn``·|v| (its linearisation holds only for a small turn; without the cut, units that produce a
couple by pushing opposite ways flip between 0° and 180° from pass to pass).  With ``tangent=False``
a saturated unit adds nothing to J and each pass is exactly the paper's redistribution: the saturated
units held at their limits along their directions, the rest re-solved for the remainder.  The default
``tangent=True`` lets a saturated azimuth still turn (its Jacobian along the circle, Newton's method
proper), which converges in far fewer passes near the limit.  ε = 1e-9·tr(J₀) keeps J invertible; a
DOF no working thruster acts on is projected out of the demand first (its share is dropped).

Forbidden zones follow the paper's procedure: the first ``free_passes`` passes solve without them; then
every azimuth whose direction lies in a sector is fixed to the nearer edge and the rest re-solved, and a
unit entering a sector in a later pass is fixed as it enters.  The commanded direction is therefore never
inside a sector.

Infeasible demands keep their direction: the demand is first scaled by the largest s ≤ 1 for which s·τ
lies in the attainable set: 1/s = max(1, min_c max_f m_f·τ̃) with m_f = n_f/h_f the facets of the
polytopes (one per combination c of convex pieces) of :mod:`shipid.thrusters.attainable` for this case,
precomputed here.  Each azimuth disc is an inscribed ``n_seg``-gon, shrunk by ``margin`` (3e-3), so s·τ
is truly deliverable and strictly inside the set, where the passes converge; s is conservative by at
most 1 − (1 − margin)·cos(π/n_seg) (a deliverable demand in that band is scaled too, continuously).
A sector-cut disc is split into convex wedges; when that makes more than ``max_combos`` combinations,
each such disc is replaced by its convex hull — there the hull can overstate the set, the scaled demand
may be out of reach, and the delivered force is the attainable
point the passes end at (its direction only approximately kept; ``info['residual']`` says by how much).
The facets cost ~9 instructions each; ``n_seg`` defaults to the finest of 32, 24, 16, 12, 8 sides whose
polytopes have at most ``max_facets`` facets in all.  ``scaling="none"`` skips them: an infeasible demand
then ends near the closest attainable point (in the scaled metric) instead.
"""
from __future__ import annotations

import math

import casadi as ca
import numpy as np

from shipid.thrusters.layout import ThrusterLayout
from shipid.thrusters.sectors import allocation_arcs, inside_arc, nearest_edge

__all__ = ["TimeDomainAllocation", "solve3_sym"]

_TINY = 1e-12


def solve3_sym(j, r):
    """J⁻¹ r for a symmetric 3×3 J given as (J00, J01, J02, J11, J12, J22), by explicit cofactors."""
    a, b, c, d, e, f = j
    c00, c01, c02 = d * f - e * e, c * e - b * f, b * e - c * d
    c11, c12, c22 = a * f - c * c, b * c - a * e, a * d - b * b
    inv = 1.0 / (a * c00 + b * c01 + c * c02)
    return [(c00 * r[0] + c01 * r[1] + c02 * r[2]) * inv, (c01 * r[0] + c11 * r[1] + c12 * r[2]) * inv,
            (c02 * r[0] + c12 * r[1] + c22 * r[2]) * inv]


def _sym6(m):
    return [m[0, 0], m[0, 1], m[0, 2], m[1, 1], m[1, 2], m[2, 2]]


class _Unit:
    """One working thruster in scaled form: columns ``cols`` (3×2 azimuth, 3×1 otherwise), reverse ratio."""

    def __init__(self, index, thruster, f_ref, l_ref, arcs):
        fwd, rev = thruster.rated()
        self.index = index
        self.kind = thruster.kind
        self.tmax = fwd
        self.rev = rev / fwd
        s = fwd / f_ref
        xs, ys = thruster.x / l_ref, thruster.y / l_ref
        if self.kind == "azimuth":
            self.cols = s * np.array([[1.0, 0.0], [0.0, 1.0], [-ys, xs]])
        elif self.kind == "tunnel":
            self.cols = s * np.array([[0.0], [1.0], [xs]])
        else:
            self.cols = s * np.array([[1.0], [0.0], [-ys]])
        self.arcs = [(float(a), float(b)) for a, b in arcs]
        self.g6 = _sym6(self.cols @ self.cols.T)


class TimeDomainAllocation:
    """The allocation of one failure case; ``known_failed``: the names the allocation knows are lost.

    ``passes``: Newton passes (default 12), of which the first ``free_passes`` (default a third) ignore
    the forbidden sectors; ``tangent``: Newton (True) or the paper's redistribution (False); ``trust``:
    the longest step relative to |λ|; ``turn``: the largest change of a saturated azimuth's v relative to
    |v| per pass; ``scaling``: "polytope" (default) or "none"; ``n_seg``/``max_facets``: the polygon
    resolution of the scaling polytope; ``margin``: its shrink factor; ``max_combos``: up to how many
    combinations of convex pieces the sector-cut union is kept exactly (see the module notes).
    """

    def __init__(self, layout: ThrusterLayout, known_failed=frozenset(), passes: int = 12,
                 free_passes: int | None = None, tangent: bool = True, trust: float = 1.0,
                 scaling: str = "polytope", n_seg: int | None = None, max_facets: int = 1200,
                 margin: float = 3e-3, turn: float = 0.5, max_combos: int = 4):
        if scaling not in ("polytope", "none"):
            raise ValueError("scaling must be 'polytope' or 'none'")
        unknown = set(known_failed) - set(layout.names)
        if unknown:
            raise ValueError(f"known_failed names no thruster of the layout: {sorted(unknown)}")
        self.layout = layout
        self.known_failed = frozenset(known_failed)
        self.n = len(layout.thrusters)
        self.passes = int(passes)
        self.free_passes = self.passes // 3 if free_passes is None else min(int(free_passes), self.passes)
        self.tangent = bool(tangent)
        self.trust = float(trust)
        self.scaling = scaling
        self.margin = float(margin)
        self.turn = float(turn)
        self.max_combos = int(max_combos)
        ts = layout.thrusters
        self.f_ref = max(t.rated()[0] for t in ts)
        self.l_ref = max([1.0] + [abs(t.x) for t in ts] + [abs(t.y) for t in ts])
        arcs = allocation_arcs(layout, self.known_failed)
        self.units = [_Unit(k, t, self.f_ref, self.l_ref, arcs.get(t.name, []))
                      for k, t in enumerate(ts) if t.name not in self.known_failed]
        j0 = np.zeros((3, 3))
        for u in self.units:
            j0 += u.cols @ u.cols.T
        w, v = np.linalg.eigh(j0)
        keep = w > 1e-9 * max(w.max(initial=0.0), _TINY)
        self.rank = int(keep.sum())
        self.proj = v[:, keep] @ v[:, keep].T                     # onto the DOFs this case can act on
        self.j0_pinv = (v[:, keep] / w[keep]) @ v[:, keep].T
        self.eps = 1e-9 * max(float(np.trace(j0)), _TINY)
        self.scale_vec = np.array([1.0 / self.f_ref, 1.0 / self.f_ref, 1.0 / (self.f_ref * self.l_ref)])
        self.n_seg, self.facets = None, None
        if scaling == "polytope" and self.units:
            for ns in ((n_seg,) if n_seg else (32, 24, 16, 12, 8)):
                self.n_seg, self.facets = ns, self._facets(ns)
                if sum(len(f) for f in self.facets) <= max_facets:
                    break

    # ------------------------------------------------------------------ numpy set-up
    def _facets(self, n_seg: int) -> list[np.ndarray]:
        """Per convex combination: m_f = n_f/h_f (F, 3) in scaled coordinates, so that
        1/s = min over combinations of max_f m_f·τ̃ for the inner polygonal set."""
        import itertools

        from scipy.spatial import ConvexHull

        from shipid.thrusters.attainable import PolytopeSet
        from shipid.thrusters.regions import azimuth_shape, propeller_shape, tunnel_shape

        per_unit = []
        for u in self.units:
            t = self.layout.thrusters[u.index]
            fwd, rev = t.rated()
            if u.kind == "azimuth":
                pieces = azimuth_shape(t.name, t.x, t.y, fwd, u.arcs, (), n_seg).pieces
            elif u.kind == "tunnel":
                pieces = tunnel_shape(t.name, t.x, t.y, fwd, rev).pieces
            else:
                pieces = propeller_shape(t.name, t.x, t.y, fwd, rev).pieces
            bmat = np.array([[1.0, 0.0], [0.0, 1.0], [-t.y, t.x]])
            per_unit.append([(p @ bmat.T) * self.scale_vec for p in pieces])
        n_combos = math.prod(len(p) for p in per_unit)
        if n_combos > self.max_combos:
            # too many pieces to take the union exactly: the convex hull of each sector-cut disc
            hulls = []
            for pieces in per_unit:
                verts = np.unique(np.vstack(pieces), axis=0)
                if len(pieces) > 1:                       # an azimuth: (X, Y) is a linear image of (Fx, Fy)
                    verts = verts[ConvexHull(verts[:, :2]).vertices]
                hulls.append([verts])
            per_unit = hulls
        out = []
        for choice in itertools.product(*[range(len(p)) for p in per_unit]):
            pieces = [per_unit[k][i] for k, i in enumerate(choice)]
            poly = PolytopeSet(pieces, list(range(len(per_unit))), len(per_unit))
            h = poly.offsets(np.ones(len(per_unit)))
            # a facet through the origin (a direction that cannot be pushed at all) gets a huge 1/s; the
            # margin keeps a scaled demand strictly inside the true set, where the Newton passes converge
            out.append(poly.normals / ((1.0 - self.margin) * h[:, None] + 1e-9))
        return out

    # ------------------------------------------------------------------ SX building
    def _respond(self, unit, lam, state, mode, bias=None, heading=None):
        """u(λ), the Jacobian J_i (6 entries of a symmetric 3×3) and the new sector state.

        ``mode``: "free" (sectors ignored), "sticky" (a unit inside a sector is fixed to the nearer
        edge, and one fixed earlier stays on its edge); ``bias``: (bx, by) added to an azimuth's v."""
        cols = unit.cols
        if unit.kind != "azimuth":
            c = cols[:, 0]
            v = c[0] * lam[0] + c[1] * lam[1] + c[2] * lam[2]
            u = ca.fmin(ca.fmax(v, -unit.rev), 1.0)
            inside = ca.logic_and(v > -unit.rev, v < 1.0)
            return (u,), [inside * g for g in unit.g6], state, None
        s = cols[0, 0]
        ys, xs = -cols[2, 0] / s, cols[2, 1] / s
        vx = s * (lam[0] - ys * lam[2])
        vy = s * (lam[1] + xs * lam[2])
        if bias is not None:
            vx, vy = vx + bias[0], vy + bias[1]
        nv = ca.sqrt(vx * vx + vy * vy)
        inv = 1.0 / ca.fmax(nv, _TINY)
        sat = nv > 1.0
        g = ca.fmin(1.0, inv)
        ux, uy = vx * g, vy * g
        c1 = ca.logic_not(sat)
        if self.tangent:
            # a saturated azimuth may still turn: its Jacobian along the circle, (B̃t)(B̃t)ᵀ/|v|³, t ⟂ v
            q = inv * ca.sqrt(inv)
            qx, qy, c2 = -vy * q, vx * q, sat
        else:
            qx, qy, c2 = 0.0, 0.0, 0.0
        fixed, ex, ey = state
        if unit.arcs and mode == "sticky":
            inside, nx, ny = 0, 0.0, 0.0
            for a, b in unit.arcs:
                ins = inside_arc(vx, vy, a, b)
                # the edge nearer to where the unit points now (when known): a demand wandering about the
                # middle of a sector must not send the unit from one edge to the other, round the long way
                ax, ay = nearest_edge(vx, vy, a, b) if heading is None else nearest_edge(heading[0], heading[1], a, b)
                nx, ny = ca.if_else(ins, ax, nx), ca.if_else(ins, ay, ny)
                inside = ca.logic_or(inside, ins)
            ex, ey = ca.if_else(fixed, ex, nx), ca.if_else(fixed, ey, ny)
            fixed = ca.logic_or(fixed, inside)
            p = vx * ex + vy * ey
            pu = ca.fmin(ca.fmax(p, 0.0), 1.0)
            ux, uy = ca.if_else(fixed, ex * pu, ux), ca.if_else(fixed, ey * pu, uy)
            qx, qy = ca.if_else(fixed, ex, qx), ca.if_else(fixed, ey, qy)
            c1 = ca.logic_and(ca.logic_not(fixed), c1)
            c2 = ca.if_else(fixed, ca.logic_and(p > 0.0, p < 1.0), c2)
        jac = [c1 * gg for gg in unit.g6]
        if self.tangent or (unit.arcs and mode == "sticky"):
            w = [s * qx, s * qy, s * (-ys * qx + xs * qy)]
            ww = [w[0] * w[0], w[0] * w[1], w[0] * w[2], w[1] * w[1], w[1] * w[2], w[2] * w[2]]
            jac = [a + c2 * b for a, b in zip(jac, ww)]
        return (ux, uy), jac, (fixed, ex, ey), (nv, sat)

    @staticmethod
    def _delivered(unit, u):
        c = unit.cols
        if unit.kind == "azimuth":
            return [c[0, 0] * u[0], c[1, 1] * u[1], c[2, 0] * u[0] + c[2, 1] * u[1]]
        return [c[0, 0] * u[0], c[1, 0] * u[0], c[2, 0] * u[0]]

    def _sweep(self, lam, states, mode, biases, headings=None):
        """Responses of all units at λ: (u's, J (6), delivered x (3), sector states, (|v|, saturated)'s)."""
        us, new_states, mags, jac, x = [], [], [], [0.0] * 6, [0.0, 0.0, 0.0]
        headings = headings or [None] * len(self.units)
        for unit, st, b, hd in zip(self.units, states, biases, headings):
            u, jj, st, mag = self._respond(unit, lam, st, mode, b, hd)
            us.append(u)
            new_states.append(st)
            mags.append(mag)
            x = [a + b for a, b in zip(x, self._delivered(unit, u))]
            jac = [a + b for a, b in zip(jac, jj)]
        return us, jac, x, new_states, mags

    def _newton(self, lam, states, target, mode, biases, headings=None):
        _, jac, x, states, mags = self._sweep(lam, states, mode, biases, headings)
        eps = self.eps
        je = [jac[0] + eps, jac[1], jac[2], jac[3] + eps, jac[4], jac[5] + eps]
        step = solve3_sym(je, [target[i] - x[i] for i in range(3)])
        if self.trust:
            # at most |λ| ← (1 + trust)|λ| per pass: a saturated unit's linearisation is good only nearby,
            # and a direction that only ε regularises (every unit saturated) must not be jumped along
            ns = ca.sqrt(step[0] ** 2 + step[1] ** 2 + step[2] ** 2)
            nl = ca.sqrt(lam[0] ** 2 + lam[1] ** 2 + lam[2] ** 2)
            cut = ca.fmin(1.0, self.trust * nl / ca.fmax(ns, _TINY))
            if self.turn:
                # a saturated azimuth's tangent model holds for a small turn only: |Δv| ≤ turn·|v|
                for unit, mag in zip(self.units, mags):
                    if mag is None:
                        continue
                    c = unit.cols
                    dvx = c[0, 0] * step[0] + c[2, 0] * step[2]
                    dvy = c[1, 1] * step[1] + c[2, 1] * step[2]
                    dn = ca.sqrt(dvx * dvx + dvy * dvy)
                    cut = ca.if_else(mag[1], ca.fmin(cut, self.turn * mag[0] / ca.fmax(dn, _TINY)), cut)
            step = [cut * v for v in step]
        return [lam[i] + step[i] for i in range(3)], states

    def scale_of(self, tt):
        """SX: the largest s ≤ 1 with s·τ̃ in the (inner polygonal) attainable set; 1 without facets."""
        if self.facets is None:
            return ca.SX(1.0)
        inv_s = None
        for m in self.facets:
            c = ca.mmax(ca.vertcat(*[m[f, 0] * tt[0] + m[f, 1] * tt[1] + m[f, 2] * tt[2] for f in range(len(m))]))
            inv_s = c if inv_s is None else ca.fmin(inv_s, c)
        return 1.0 / ca.fmax(inv_s, 1.0)

    def __call__(self, tau, bias=None, current=None):
        """Build the allocation of the demand ``tau`` (SX 3: X N, Y N, N N·m).

        ``bias``: {unit index: (bx, by)} — thrust biasing: the cost of azimuth i becomes ½|u_i − b_i|²
        (u_i, b_i in units of its rated thrust), so the optimum keeps b_i·Tmax_i of thrust in a chosen
        direction and meets small or sign-changing demands by changing thrust rather than by turning the
        units round.  The demand is still delivered exactly.  None (default): the paper's cost.

        Returns (alpha_cmd SX(n) rad, thrust_cmd SX(n) N, info) with info: 'scale' (1 when the demand was
        deliverable, < 1 the factor it was scaled by), 'saturated' (number of units at their limit),
        'utilisation' SX(n) (thrust over its limit in that direction), 'delivered' SX(3) (N, N, N·m: what
        the commands give when executed exactly), 'residual' (relative miss of the scaled demand, ~0 when
        the passes converged), 'fixed_edge' SX(n) (1: held on a forbidden-sector edge).
        ``current``: {layout index: SX thrust direction (rad) the unit delivers along now}: a demand inside
        a sector is fixed to the edge nearer to it (the paper's "nearest boundary", taken from the unit's
        present direction so that the choice does not flip with the demand's noise).
        """
        tau = ca.vec(tau)
        tt = [tau[k] * self.scale_vec[k] for k in range(3)]
        if self.rank < 3:
            tt = [sum(self.proj[i, k] * tt[k] for k in range(3)) for i in range(3)]
        scale = self.scale_of(tt)
        target = [scale * v for v in tt]
        biases = [None] * len(self.units)
        rhs = list(target)
        for k, unit in enumerate(self.units):
            b = (bias or {}).get(unit.index)
            if b is not None and unit.kind == "azimuth":
                biases[k] = (float(b[0]), float(b[1]))
                # unsaturated u = B̃ᵀλ + b: the pseudo-inverse start solves J₀λ = τ̃ − Σ B̃ b
                for i, d in enumerate(self._delivered(unit, biases[k])):
                    rhs[i] = rhs[i] - d
        jp = self.j0_pinv
        lam = [jp[i, 0] * rhs[0] + jp[i, 1] * rhs[1] + jp[i, 2] * rhs[2] for i in range(3)]
        states = [(0, 0.0, 0.0) for _ in self.units]
        headings = None
        if current:
            headings = [(ca.cos(current[u.index]), ca.sin(current[u.index])) if u.index in current and u.arcs else None
                        for u in self.units]
        for k in range(self.passes):
            lam, states = self._newton(lam, states, target, "free" if k < self.free_passes else "sticky", biases,
                                       headings)
        us, _, x, states, _ = self._sweep(lam, states, "sticky", biases, headings)
        return self._commands(us, states, x, target, scale)

    def _commands(self, us, states, deliv, target, scale):
        alpha = [ca.SX(0.0)] * self.n
        thrust = [ca.SX(0.0)] * self.n
        util = [ca.SX(0.0)] * self.n
        edge = [ca.SX(0.0)] * self.n
        nsat = 0
        for unit, u, st in zip(self.units, us, states):
            k = unit.index
            if unit.kind == "azimuth":
                mag = ca.sqrt(u[0] * u[0] + u[1] * u[1])
                alpha[k] = ca.atan2(u[1], u[0])
                thrust[k] = unit.tmax * mag
                util[k] = mag
                if unit.arcs:
                    edge[k] = st[0] * 1.0
            else:
                alpha[k] = ca.SX(math.pi / 2 if unit.kind == "tunnel" else 0.0)
                thrust[k] = unit.tmax * u[0]
                util[k] = ca.if_else(u[0] >= 0, u[0], -u[0] / max(unit.rev, _TINY))
            nsat = nsat + (util[k] >= 1.0 - 1e-9)
        miss = ca.sqrt(sum((target[i] - deliv[i]) ** 2 for i in range(3)))
        size = ca.sqrt(sum(target[i] ** 2 for i in range(3)))
        info = {
            "scale": scale * ca.SX(1.0),
            "saturated": nsat * ca.SX(1.0),
            "utilisation": ca.vertcat(*util),
            "delivered": ca.vertcat(*[deliv[i] / self.scale_vec[i] for i in range(3)]),
            "residual": miss / ca.fmax(size, 1e-9),
            "fixed_edge": ca.vertcat(*edge),
        }
        return ca.vertcat(*alpha), ca.vertcat(*thrust), info
