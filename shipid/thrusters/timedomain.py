"""The time-domain thruster system of the DP simulator: allocation, actuator dynamics and delivered forces,
all as casadi SX expressions so that a whole closed-loop step compiles into one Function.

State (``state_size`` = 2n): [α_1..α_n, T_1..T_n] — the actual thrust direction of each unit (rad,
clockwise from the bow, body frame; fixed at 90° for a tunnel and 0° for a propeller, whose thrust sign
gives the direction) and its actual thrust setting T (N, the bollard thrust the shaft speed gives at zero
advance speed; signed: an azimuth running astern has T < 0 and pushes towards α + π).

- :meth:`ThrusterSystem.allocate` — Serraris (2009) eq. 13 with its forbidden-zone procedure, see
  :mod:`shipid.thrusters.allocation_td`; one allocation per set of failures it knows of.  Optional
  thrust biasing (``azimuth_bias`` κ > 0, default 0): each azimuth keeps κ·Tmax towards a bias direction
  (by default the azimuths' centroid, so that a symmetric pair's biases cancel), which damps the 180°
  swings the plain cost commands when a small demand changes sign.
- :meth:`ThrusterSystem.actuate` — rate limits: azimuth turning at ``azimuth_rate`` (default 12°/s, the
  paper's 360° in 30 s) the shortest way round unless that way crosses a forbidden sector in force and the
  other way does not; thrust ramping at ``thrust_rate``·Tmax per second (default 0.2/s: 0 to rated in 5 s,
  MarPowSim thrusterInit.m ``fRampTime = 5``).  With ``azimuth_reverse`` (default) an azimuth whose
  command lies behind it (by more than 90° + a 15° hysteresis) runs astern, within its reverse rating,
  rather than slew half a turn each time a small demand changes sign.  While an azimuth is inside a sector in force (turning
  through one when both ways cross), its thrust is ramped down and nothing is delivered.  A failed unit
  (``alive`` = 0) holds its angle and its thrust drops to zero at once.
- :meth:`ThrusterSystem.forces` — eqs. 14–16: the velocity of each unit through the water
  (u_r − r·y_i, v_r + r·x_i), the advance speed along its actual thrust direction, the shaft speed from
  T by the bollard relation T = K_T0·ρ·n²·D⁴ (K_T0r astern), β = atan2(Va, 0.7πnD) and the four-quadrant
  C_T(β), C_Q(β) (:mod:`shipid.thrusters.four_quadrant`); then the thruster–hull factor (flat or a table
  over direction) and the thruster–thruster factors (:mod:`shipid.thrusters.interaction`); shaft power
  P = 2π·n·Q (no regeneration credited: P ≥ 0), or the |T|^(3/2) fallback of :mod:`shipid.thrusters.power`.

Forbidden sectors in force (:mod:`shipid.thrusters.sectors`): the layout's own, and with
``interaction = "dnv"`` the DNV-ST-0111 3.11.3 sectors that protect a *working* neighbour — they switch off
with ``alive`` of the unit they protect, so an allocation aware of a failure may use them.
"""
from __future__ import annotations

import math

import casadi as ca
import numpy as np

from shipid.thrusters.allocation_td import TimeDomainAllocation
from shipid.thrusters.four_quadrant import SMOGELI, FourQuadrant
from shipid.thrusters.interaction import HullTable, jet_factor_sx, jet_pairs
from shipid.thrusters.layout import ThrusterLayout
from shipid.thrusters.power import bollard_power, rated_shaft_power
from shipid.thrusters.sectors import crosses_arc, inside_angle, owned_sectors, wrap_angle

__all__ = ["ThrusterSystem", "PAPER_HULL_LOSS"]

PAPER_HULL_LOSS = 0.96           # Serraris (2009): default thruster–hull reduction of 4 % of the open-water thrust
TWO_PI = 2.0 * math.pi
STEER_THRESHOLD = 0.03                    # of rated thrust: below it an azimuth holds its angle
REVERSE_HYSTERESIS = math.radians(15.0)   # rad: an azimuth keeps its running direction unless the other is this much nearer


def _as_four_quadrant(value) -> FourQuadrant | None:
    if value is None or value is True:
        return SMOGELI
    if value is False:
        return None
    if isinstance(value, FourQuadrant):
        return value
    if isinstance(value, dict):
        return FourQuadrant(tuple(value["A_T"]), tuple(value["B_T"]), tuple(value["A_Q"]), tuple(value["B_Q"]),
                            name=str(value.get("name", "user")))
    a_t, b_t, a_q, b_q = value
    return FourQuadrant(tuple(a_t), tuple(b_t), tuple(a_q), tuple(b_q))


class ThrusterSystem:
    """Allocation, actuator dynamics and delivered forces of a thruster layout (see the module notes)."""

    def __init__(self, layout: ThrusterLayout, rho: float = 1025.0, azimuth_rate_deg_s: float = 12.0,
                 thrust_rate: float = 0.2, hull_loss=None, current_interaction: bool = True,
                 thruster_interaction: bool = True, four_quadrant=None, jet_range: float = 20.0,
                 azimuth_bias: float = 0.0, bias_directions_deg=None, azimuth_reverse: bool = True,
                 **allocation_options):
        if rho <= 0 or azimuth_rate_deg_s <= 0 or thrust_rate <= 0:
            raise ValueError("rho, azimuth_rate_deg_s and thrust_rate must be positive")
        self.layout = layout
        self.thrusters = tuple(layout.thrusters)
        self.rho = float(rho)
        self.azimuth_rate = math.radians(azimuth_rate_deg_s)
        self.thrust_rate = float(thrust_rate)
        if not 0.0 <= azimuth_bias < 1.0:
            raise ValueError("azimuth_bias must be in [0, 1)")
        self.azimuth_bias = float(azimuth_bias)
        self.azimuth_reverse = bool(azimuth_reverse)
        self.steer_threshold = STEER_THRESHOLD
        self.current_interaction = bool(current_interaction)
        self.thruster_interaction = bool(thruster_interaction)
        self.four_quadrant = _as_four_quadrant(four_quadrant)
        import inspect

        known = set(inspect.signature(TimeDomainAllocation.__init__).parameters) - {"self", "layout", "known_failed"}
        unknown = set(allocation_options) - known
        if unknown:
            raise TypeError(f"unknown allocation option(s): {', '.join(sorted(unknown))}; "
                            f"known: {', '.join(sorted(known))}")
        self.allocation_options = dict(allocation_options)
        self._allocations: dict[frozenset, TimeDomainAllocation] = {}
        self.notes: list[str] = []
        self.rated = [t.rated() for t in self.thrusters]
        self.hull = [self._hull_factor(t, hull_loss) for t in self.thrusters]
        owned = owned_sectors(layout)
        # per unit index: [(start, end, owner)], owner −1 (always in force) or the unit a DNV sector protects
        self._sectors = [owned.get(t.name, []) if t.kind == "azimuth" else [] for t in self.thrusters]
        #: name -> [(start, end)] rad: the forbidden sectors in force while every unit works
        self.sectors = {t.name: [(a, b) for a, b, _ in owned[t.name]] for t in self.thrusters if t.name in owned}
        self.pairs = jet_pairs(self.thrusters, jet_range) if self.thruster_interaction else []
        self.p_rated = []
        # the four-quadrant torque gives the shape of the power (its rise with inflow, reverse running);
        # a unit rated in the layout (power_kw) has it scaled so that bollard rated thrust takes the
        # rated shaft power: fuel then follows the layout's machinery, not the generic propeller's
        self.power_scale = []
        for t, (fwd, _) in zip(self.thrusters, self.rated):
            p, how = rated_shaft_power(t)
            self.p_rated.append(p)
            self.power_scale.append(1.0)
            if not t.diameter:
                self.notes.append(f"{t.name}: no diameter — no thruster–current or thruster–thruster interaction; "
                                  f"power P ∝ |T|^1.5 from {how}")
            elif self.four_quadrant is None:
                self.notes.append(f"{t.name}: no four-quadrant set — no thruster–current interaction; "
                                  f"power ∝ |T|^1.5 from {how}")
            else:
                fq = self.four_quadrant
                n = math.sqrt(fwd / (fq.kt0 * self.rho * t.diameter ** 4))
                p4 = TWO_PI * n * fq.kq0 * self.rho * n * n * t.diameter ** 5
                if t.power_kw is not None:
                    self.power_scale[-1] = p / p4
                    if abs(p4 / p - 1.0) > 0.25:
                        self.notes.append(f"{t.name}: the four-quadrant set needs {p4 / 1e3:.0f} kW at rated bollard "
                                          f"thrust against {p / 1e3:.0f} kW of {how}; its torque is scaled by "
                                          f"{p / p4:.3f} so that power follows the layout's rating")
        if self.four_quadrant is not None and any(t.kind == "tunnel" and t.diameter for t in self.thrusters):
            self.notes.append("tunnels use the four-quadrant set along their axis (Va = sway speed at the tunnel); "
                              "their cross-flow (surge-speed) loss is not modelled")
        if any(t.rudder for t in self.thrusters):
            self.notes.append("rudders behind propellers are not modelled in the time domain "
                              "(the propeller pushes along x only)")
        if self.pairs:
            self.notes.append(f"thruster–thruster (Lehn) losses on {len(self.pairs)} unit pairs within {jet_range:g} D")
        self.bias_directions = self._bias_directions(bias_directions_deg) if self.azimuth_bias else {}
        self._bias = {self.names.index(name): (self.azimuth_bias * math.cos(a), self.azimuth_bias * math.sin(a))
                      for name, a in self.bias_directions.items()}

    @classmethod
    def from_layout(cls, layout: ThrusterLayout, rho: float = 1025.0, azimuth_rate_deg_s: float = 12.0,
                    thrust_rate: float = 0.2, hull_loss=None, current_interaction: bool = True,
                    thruster_interaction: bool = True, four_quadrant=None, jet_range: float = 20.0,
                    azimuth_bias: float = 0.0, bias_directions_deg=None, azimuth_reverse: bool = True,
                    **allocation_options) -> "ThrusterSystem":
        """The system of ``layout``.

        rho (kg/m³); azimuth_rate_deg_s (°/s); thrust_rate (fraction of rated thrust per s);
        hull_loss: None (each unit's ``hull_loss_deg`` table, else its ``hull_loss`` when < 1, else the paper's
        0.96), a float for all, or
        {name: float | HullTable | (angles_deg, factors)}; four_quadrant: None (Smogeli), False (none), a
        FourQuadrant, (A_T, B_T, A_Q, B_Q) or {"A_T": .., "B_T": .., "A_Q": .., "B_Q": ..};
        jet_range: reach of the Lehn rule in upstream diameters; azimuth_bias: thrust biasing, the
        fraction κ of rated thrust each azimuth keeps along its bias direction (default 0: the paper's
        cost) — the directions ``bias_directions_deg`` {name: deg}, by default towards the azimuths'
        centroid; azimuth_reverse: an azimuth whose command lies behind it runs astern instead of
        slewing half a turn (default True; astern thrust from the layout's reverse rating);
        allocation_options: passed to
        :class:`~shipid.thrusters.allocation_td.TimeDomainAllocation` (passes, free_passes, tangent,
        trust, scaling, n_seg, max_facets, margin, turn, max_combos).
        """
        return cls(layout, rho, azimuth_rate_deg_s, thrust_rate, hull_loss, current_interaction,
                   thruster_interaction, four_quadrant, jet_range, azimuth_bias, bias_directions_deg,
                   azimuth_reverse, **allocation_options)

    def _bias_directions(self, given) -> dict[str, float]:
        """name -> bias direction (rad): ``given`` (degrees by name) or, by default, towards the centroid
        of the azimuths (a symmetric group's biases then cancel in force and moment); a direction in a
        forbidden sector moves to the sector's nearer edge."""
        az = [t for t in self.thrusters if t.kind == "azimuth"]
        if given is not None:
            unknown = set(given) - {t.name for t in az}
            if unknown:
                raise ValueError(f"bias_directions_deg names no azimuth: {sorted(unknown)}")
            out = {name: math.radians(v) for name, v in given.items()}
        else:
            cx = sum(t.x for t in az) / max(len(az), 1)
            cy = sum(t.y for t in az) / max(len(az), 1)
            out = {t.name: math.atan2(cy - t.y, cx - t.x) for t in az if math.hypot(cx - t.x, cy - t.y) > 1e-6}
        for name, a in list(out.items()):
            for start, end, _ in self._sectors[self.names.index(name)]:
                off = (a - start) % TWO_PI
                if 0.0 < off < end - start:
                    out[name] = start if off < 0.5 * (end - start) else end
        return out

    @staticmethod
    def _hull_factor(t, hull_loss):
        default = t.hull_loss if t.hull_loss < 1.0 else PAPER_HULL_LOSS
        if getattr(t, "hull_loss_table", None):
            default = HullTable([math.degrees(a) for a, _ in t.hull_loss_table], [f for _, f in t.hull_loss_table])
        if isinstance(hull_loss, dict):
            value = hull_loss.get(t.name, default)
        else:
            value = default if hull_loss is None else hull_loss
        if isinstance(value, HullTable):
            return value
        if isinstance(value, (tuple, list)):
            return HullTable(*value)
        value = float(value)
        if not 0.0 < value <= 1.0:
            raise ValueError(f"hull_loss for {t.name} must be in (0, 1]")
        return value

    # ------------------------------------------------------------------ basics
    @property
    def n(self) -> int:
        return len(self.thrusters)

    @property
    def names(self) -> list[str]:
        return [t.name for t in self.thrusters]

    @property
    def state_size(self) -> int:
        return 2 * self.n

    def fixed_alpha(self, k: int) -> float | None:
        kind = self.thrusters[k].kind
        return None if kind == "azimuth" else (math.pi / 2 if kind == "tunnel" else 0.0)

    def initial_state(self, alpha=None, thrust=None) -> np.ndarray:
        """[α (rad), T (N)]: azimuths at ``alpha`` (default 0, ahead), tunnels at 90°, propellers at 0,
        thrust ``thrust`` (default 0)."""
        a = np.zeros(self.n) if alpha is None else np.array(alpha, float).reshape(self.n)
        for k in range(self.n):
            fa = self.fixed_alpha(k)
            if fa is not None:
                a[k] = fa
        t = np.zeros(self.n) if thrust is None else np.array(thrust, float).reshape(self.n)
        return np.concatenate([a, t])

    def allocation(self, known_failed=frozenset()) -> TimeDomainAllocation:
        """The (cached) allocation built for the failures ``known_failed`` (names)."""
        key = frozenset(known_failed)
        if key not in self._allocations:
            self._allocations[key] = TimeDomainAllocation(self.layout, key, **self.allocation_options)
        return self._allocations[key]

    def allocate(self, tau_req, known_failed=frozenset(), state=None):
        """(alpha_cmd SX(n) rad, thrust_cmd SX(n) N, info dict of SX) for the demand ``tau_req`` SX(3)
        [X N, Y N, N N·m]; see :meth:`TimeDomainAllocation.__call__` for ``info``.  With
        ``azimuth_bias`` > 0 the azimuths are biased (see :attr:`bias_directions`).  ``state``: the
        actual thruster state SX(2n); when given, a demand inside a forbidden sector goes to the edge
        nearer to where the unit pushes now (astern running counted)."""
        current = None
        if state is not None:
            n = self.n
            current = {k: state[k] + ca.if_else(state[n + k] < 0.0, math.pi, 0.0)
                       for k in range(n) if self.fixed_alpha(k) is None}
        return self.allocation(known_failed)(tau_req, self._bias or None, current)

    # ------------------------------------------------------------------ sectors in force
    def _active(self, owner, alive):
        return 1.0 if owner < 0 else alive[owner]

    def _inside_any(self, k, alpha, alive):
        out = 0.0
        for a, b, owner in self._sectors[k]:
            out = ca.fmax(out, inside_angle(alpha, a, b) * self._active(owner, alive))
        return out

    def _crosses_any(self, k, alpha, delta, alive):
        out = 0.0
        for a, b, owner in self._sectors[k]:
            out = ca.fmax(out, crosses_arc(alpha, delta, a, b) * self._active(owner, alive))
        return out

    # ------------------------------------------------------------------ dynamics
    def actuate(self, state, alpha_cmd, thrust_cmd, alive, dt: float):
        """New state SX(2n) after ``dt`` s of rate-limited tracking of the commands (rad, N); ``alive``
        SX(n) 0/1."""
        state, alpha_cmd, thrust_cmd, alive = (ca.vec(ca.SX(v)) if not isinstance(v, ca.SX) else ca.vec(v)
                                               for v in (state, alpha_cmd, thrust_cmd, alive))
        n = self.n
        alphas, thrusts = [], []
        turn = self.azimuth_rate * dt
        for k, t in enumerate(self.thrusters):
            fwd, rev = self.rated[k]
            alpha, thrust, live = state[k], state[n + k], alive[k]
            fa = self.fixed_alpha(k)
            if fa is None:
                cmd = ca.fmin(ca.fmax(thrust_cmd[k], 0.0), fwd)
                delta = wrap_angle(alpha_cmd[k] - alpha)
                flip = 0.0                       # π while the unit runs astern: its thrust points at α + π
                if self.azimuth_reverse and rev > 0.0:
                    # a command behind the unit is met by running astern instead of slewing round half a turn
                    # (a hysteresis keeps it from hunting between the two near ±90°); only when astern
                    # thrust suffices
                    astern = thrust < 0.0
                    d_rev = wrap_angle(alpha_cmd[k] + math.pi - alpha)
                    prefer = (ca.fabs(d_rev) + ca.if_else(astern, 0.0, REVERSE_HYSTERESIS)
                              < ca.fabs(delta) + ca.if_else(astern, REVERSE_HYSTERESIS, 0.0))
                    use_rev = ca.logic_and(prefer, cmd <= rev)
                    delta = ca.if_else(use_rev, d_rev, delta)
                    flip = ca.if_else(use_rev, math.pi, 0.0)
                    cmd = ca.if_else(use_rev, -cmd, cmd)
                if self._sectors[k]:
                    other = delta - ca.if_else(delta > 0.0, TWO_PI, -TWO_PI)
                    use_other = ca.logic_and(self._crosses_any(k, alpha + flip, delta, alive) > 0.5,
                                             self._crosses_any(k, alpha + flip, other, alive) < 0.5)
                    delta = ca.if_else(use_other, other, delta)
                # a dead unit, or a command too small to steer by: hold the angle and push along it what
                # the command projects on it — the direction of a demand near zero is noise, and following
                # it would slew the unit round continually
                small = ca.fabs(cmd) <= self.steer_threshold * fwd
                along = ca.fmin(ca.fmax(thrust_cmd[k] * ca.cos(alpha_cmd[k] - alpha), -rev if self.azimuth_reverse else 0.0), fwd)
                cmd = ca.if_else(small, along, cmd)
                delta = ca.if_else(ca.logic_and(ca.logic_not(small), live > 0.5), delta, 0.0)
                flip = ca.if_else(small, ca.if_else(along < 0.0, math.pi, 0.0), flip)
                new_alpha = wrap_angle(alpha + ca.fmin(ca.fmax(delta, -turn), turn))
                if self._sectors[k]:
                    # no thrust while the unit's thrust points into a sector: the target running direction,
                    # or the present one while the thrust still passes through zero to reverse
                    now = ca.if_else(thrust < 0.0, math.pi, 0.0)
                    blocked = ca.fmax(self._inside_any(k, new_alpha + flip, alive), self._inside_any(k, new_alpha + now, alive))
                    cmd = cmd * (1.0 - blocked)
            else:
                cmd = ca.fmin(ca.fmax(thrust_cmd[k], -rev), fwd)
                new_alpha = ca.SX(fa)
            ramp = self.thrust_rate * fwd * dt
            new_thrust = thrust + ca.fmin(ca.fmax(cmd * live - thrust, -ramp), ramp)
            alphas.append(new_alpha)
            thrusts.append(new_thrust * live)
        return ca.vertcat(*alphas, *thrusts)

    def details(self, state, nu_r, alive) -> dict:
        """Per-unit SX(n) quantities behind :meth:`forces`: 'rps' (1/s), 'torque' (N·m), 'va' (m/s),
        'thrust_open' (N, open water), 'hull', 'jet' (factors), 'allowed' (0 inside a sector in force),
        'thrust_eff' (N), 'power' (W), and 'tau' SX(3)."""
        state, nu_r, alive = (ca.vec(ca.SX(v)) if not isinstance(v, ca.SX) else ca.vec(v) for v in (state, nu_r, alive))
        n, rho, fq = self.n, self.rho, self.four_quadrant
        ur, vr, r = nu_r[0], nu_r[1], nu_r[2]
        cos_a, sin_a, alphas = [], [], []
        for k in range(n):
            fa = self.fixed_alpha(k)
            alpha = state[k] if fa is None else ca.SX(fa)
            alphas.append(alpha)
            cos_a.append(ca.cos(alpha) if fa is None else ca.SX(math.cos(fa)))
            sin_a.append(ca.sin(alpha) if fa is None else ca.SX(math.sin(fa)))
        thrust = [state[n + k] for k in range(n)]
        jets = jet_factor_sx(self.pairs, n, cos_a, sin_a, thrust) if self.pairs else [1.0] * n
        keys = ("rps", "torque", "va", "thrust_open", "hull", "jet", "allowed", "thrust_eff", "power")
        out = {key: [] for key in keys}
        tau = [0.0, 0.0, 0.0]
        for k, t in enumerate(self.thrusters):
            T = thrust[k]
            ut, vt = ur - r * t.y, vr + r * t.x
            va = ut * cos_a[k] + vt * sin_a[k]
            if t.diameter and fq is not None:
                d = t.diameter
                rps = fq.rps_for_bollard(T, rho, d)
                area = math.pi * d * d / 4.0
                if self.current_interaction:
                    w = 0.7 * math.pi * d * rps
                    v2 = va * va + w * w
                    vv = ca.sqrt(v2)
                    ok = vv > 1e-9
                    cb = ca.if_else(ok, w / ca.if_else(ok, vv, 1.0), 1.0)
                    sb = ca.if_else(ok, va / ca.if_else(ok, vv, 1.0), 0.0)
                    ct, cq = fq.coefficients(cb, sb)
                    dyn = 0.5 * rho * v2 * area
                    t_open, torque = ct * dyn, cq * dyn * d
                else:
                    t_open = T
                    kq = ca.if_else(T >= 0, fq.kq0, -fq.kq0_reverse)
                    torque = kq * rho * rps * rps * d ** 5
                power = self.power_scale[k] * ca.fmax(TWO_PI * rps * torque, 0.0)
            else:
                rps, torque, t_open = ca.SX(0.0), ca.SX(0.0), T
                power = bollard_power(T, self.rated[k][0], self.p_rated[k])
            hull = self.hull[k](alphas[k]) if isinstance(self.hull[k], HullTable) else self.hull[k]
            # the direction the force points: α ahead, α + π astern — and astern too when a strong inflow
            # turns a small ahead setting's open-water thrust negative (four-quadrant)
            pointing = alphas[k] + ca.if_else(t_open < 0.0, math.pi, 0.0) if self.fixed_alpha(k) is None else alphas[k]
            allowed = 1.0 - self._inside_any(k, pointing, alive) if self._sectors[k] else 1.0
            eff = t_open * hull * jets[k] * alive[k] * allowed
            fx, fy = eff * cos_a[k], eff * sin_a[k]
            tau = [tau[0] + fx, tau[1] + fy, tau[2] + t.x * fy - t.y * fx]
            for key, val in (("rps", rps), ("torque", torque), ("va", va), ("thrust_open", t_open), ("hull", hull),
                             ("jet", jets[k]), ("allowed", allowed), ("thrust_eff", eff), ("power", power * alive[k])):
                out[key].append(val * ca.SX(1.0))
        res = {key: ca.vertcat(*vals) for key, vals in out.items()}
        res["tau"] = ca.vertcat(*tau)
        return res

    def forces(self, state, nu_r, alive):
        """(tau SX(3) [X N, Y N, N N·m] delivered, T_eff SX(n) effective thrust per unit (N), power SX(n)
        shaft power (W)) at ``nu_r`` SX(3) = [u_r, v_r, r] (m/s, m/s, rad/s) relative to the water."""
        d = self.details(state, nu_r, alive)
        return d["tau"], d["thrust_eff"], d["power"]

    # ------------------------------------------------------------------ convenience
    def step_function(self, dt: float, known_failed=frozenset(), name: str = "thrusters") -> ca.Function:
        """ca.Function (tau_req[3], state[2n], nu_r[3], alive[n]) -> (state_next[2n], tau[3], T_eff[n],
        power[n], scale): allocate, actuate for ``dt`` s, then the forces of the new state."""
        tau_req = ca.SX.sym("tau_req", 3)
        state = ca.SX.sym("state", self.state_size)
        nu_r = ca.SX.sym("nu_r", 3)
        alive = ca.SX.sym("alive", self.n)
        alpha_cmd, thrust_cmd, info = self.allocate(tau_req, known_failed)
        nxt = self.actuate(state, alpha_cmd, thrust_cmd, alive, dt)
        tau, t_eff, power = self.forces(nxt, nu_r, alive)
        return ca.Function(name, [tau_req, state, nu_r, alive], [nxt, tau, t_eff, power, info["scale"]],
                           ["tau_req", "state", "nu_r", "alive"], ["state_next", "tau", "thrust_eff", "power", "scale"])
