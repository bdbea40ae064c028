"""HMPE mooring lines of the AHP-K study: the rope, the layout (``[mooring.layout]``), the line loads.

Rope (the paper's §3.5).  EA = E·π·D²/4 on the nominal diameter (E = 35 GPa: the paper's deliberately
low static modulus; 76 mm → EA = 158.8 MN).  Optional dynamic stiffness of the Syrope form
EA_d = MBL·(α + β·T_mean/MBL) (MoorPy's HMPE values α = 59, β = 54 give 241.5 MN at 500 kN mean).
MBL default: MoorPy 1.3's HMPE scaling MBL = 580e6·D² + 651e6·D³ (N, D in m) = 3.636 MN at 76 mm
(commercial 76 mm HMPE ropes quote 3.0–4.0 MN).  Mass 496·D² kg/m and fibre density 975 kg/m³ (same
library): 2.865 kg/m, wet weight −1.44 N/m, i.e. slightly buoyant.

Lines.  Taut, straight and elastic: the nearly neutrally buoyant rope hangs on a chord.  Against
MoorPy's elastic catenary with the wet weight −1.44 N/m at the default 500 kN pretension the mid-span
sag is |w|·cos ε·ℓ²/(8T) = 0.096 m on the 586.5 m line (MoorPy: 0.095 m) and the tension varies by
|w|·Δz = 0.54 kN (0.1 %) from fairlead to anchor.  Restoring forces agree within 0.3 % and stiffness
within 0.7 % at offsets up to 30 m in 8 directions (the stiffness at rest within 0.005 %; see
tests/mooring/test_mooring_moorpy.py);
the largest differences are where lines have gone slack (our 0 N, MoorPy's floating rope ≈ 1 kN).
With the stretched length d = |anchor − fairlead(η)| and the unstretched paid-out length L (the
winch state), the tension is eq. 8 solved for F:

    T = EA·(d − L)/L   for d > L,   0 when slack          (ΔL = d − L = 4FL/(πD²σ))

Fairleads follow the rig's surge, sway and yaw only (3-DOF study: no heave, roll or pitch); the
vertical drop anchor − fairlead is constant.  Frames: earth NED (x north, y east, z down), body x
forward, y starboard, z down, ψ clockwise from north; loads on the rig [X, Y, N] in the body frame.

Default layout (the paper's §3.1): anchors at (±355, ±355) m on the seabed in 393 m of water; fairleads
at the four column corners of a GM4000-class semi at (±35, ±35) m, 20 m below the waterline (estimate:
the Island Innovator's dimensions are not public; a 6th-generation semi of this class has pontoons
≈ 100 m long and ≈ 70–80 m overall breadth, an operating draft ≈ 20 m).  Line i runs to the anchor of
its own quadrant: 0 fore-starboard → (355, 355), 1 fore-port → (355, −355), 2 aft-port → (−355, −355),
3 aft-starboard → (−355, 355) (the order of the paper's Fig. 5: a rig west of its target hauls in on
0 and 3).  Chord 586.5 m, 39.5° below the horizontal (cos ε = 0.772).
Pretension 500 kN (14 % MBL, a third of the maximum pull): taut at rest with ≈ 970 kN of winch
headroom per line; surge/sway stiffness 326 kN/m.  Lee winches hold the pretension (``lee_tension``
default = pretension, so a rig at rest is in equilibrium under its own control); the DP mode brakes
all four at 294 kN (the paper's §3.6).

``[mooring.layout]`` keys (SI; all optional):
    diameter (m), youngs_modulus (Pa), mbl (N), dynamic_stiffness = [alpha, beta] (Syrope EA_d/MBL),
    mean_tension (N, for EA_d; default pretension), mass_per_length (kg/m), rope_density (kg/m³),
    water_depth (m), anchors = [[north, east], …] or [[north, east, down], …] (earth frame, m; on the
    seabed without ``down``), fairleads = [[x, y, z], …] (body frame, m),
    pretension, lee_tension, brake_tension (N), max_speed (m/s), max_acceleration (m/s²),
    max_pull (N), render_band (N).
"""
from __future__ import annotations

from dataclasses import dataclass, field, replace
from types import SimpleNamespace

import numpy as np

from shipid.mooring.winches import WinchLimits
from shipid.validation import fail, number

__all__ = ["RopeType", "MooringLayout", "MooringLines", "default_layout", "layout_from_dict", "hmpe_mbl",
           "LAYOUT_KEYS"]

DEFAULT_ANCHORS = ((355.0, 355.0, 393.0), (355.0, -355.0, 393.0), (-355.0, -355.0, 393.0), (-355.0, 355.0, 393.0))
DEFAULT_FAIRLEADS = ((35.0, 35.0, 20.0), (35.0, -35.0, 20.0), (-35.0, -35.0, 20.0), (-35.0, 35.0, 20.0))
LAYOUT_KEYS = ("diameter", "youngs_modulus", "mbl", "dynamic_stiffness", "mean_tension", "mass_per_length",
               "rope_density", "water_depth", "anchors", "fairleads", "pretension", "lee_tension", "brake_tension",
               "max_speed", "max_acceleration", "max_pull", "render_band")
RHO_WATER = 1025.0
G = 9.81


def hmpe_mbl(diameter: float) -> float:
    """MoorPy 1.3's HMPE minimum breaking load (N) for a nominal diameter (m): 580e6·D² + 651e6·D³."""
    return 580e6 * diameter**2 + 651e6 * diameter**3


@dataclass(frozen=True)
class RopeType:
    """An HMPE rope.  diameter (m), youngs_modulus σ (Pa), mbl (N, default :func:`hmpe_mbl`),
    dynamic (α, β) of EA_d/MBL = α + β·T_mean/MBL or None, mass_per_length (kg/m, default 496·D²),
    density of the fibre (kg/m³)."""

    diameter: float = 0.076
    youngs_modulus: float = 35e9
    mbl: float | None = None
    dynamic: tuple | None = None
    mass_per_length: float | None = None
    density: float = 975.0

    def __post_init__(self):
        if self.mbl is None:
            object.__setattr__(self, "mbl", hmpe_mbl(self.diameter))
        if self.mass_per_length is None:
            object.__setattr__(self, "mass_per_length", 496.0 * self.diameter**2)
        if self.dynamic is not None:
            object.__setattr__(self, "dynamic", tuple(float(v) for v in self.dynamic))

    @property
    def area(self) -> float:
        """Nominal cross-section π·D²/4 (m²)."""
        return np.pi * self.diameter**2 / 4.0

    @property
    def EA(self) -> float:
        """Static axial stiffness E·π·D²/4 (N)."""
        return self.youngs_modulus * self.area

    def dynamic_EA(self, mean_tension: float) -> float:
        """EA_d = MBL·(α + β·T_mean/MBL) (N) at the mean tension ``mean_tension`` (N)."""
        if self.dynamic is None:
            raise ValueError("the rope has no dynamic stiffness (dynamic=None)")
        alpha, beta = self.dynamic
        return self.mbl * (alpha + beta * mean_tension / self.mbl)

    @property
    def wet_weight(self) -> float:
        """Weight in sea water per metre (N/m; negative: buoyant)."""
        return self.mass_per_length * G * (1.0 - RHO_WATER / self.density)

    def elongation(self, force, length):
        """The paper's eq. 8: ΔL = 4FL/(πD²σ) (m) of ``length`` (m) under ``force`` (N)."""
        return 4.0 * np.asarray(force) * np.asarray(length) / (np.pi * self.diameter**2 * self.youngs_modulus)


@dataclass(frozen=True)
class MooringLayout:
    """Lines from fairleads (body frame x, y, z down, m) to anchors (earth frame north, east, down, m)."""

    fairleads: tuple = DEFAULT_FAIRLEADS
    anchors: tuple = DEFAULT_ANCHORS
    water_depth: float = 393.0
    rope: RopeType = field(default_factory=RopeType)
    pretension: float = 500e3
    winch: WinchLimits = field(default_factory=WinchLimits)
    lee_tension: float | None = None
    brake_tension: float = 294e3
    mean_tension: float | None = None

    def __post_init__(self):
        object.__setattr__(self, "fairleads", tuple(tuple(float(v) for v in p) for p in self.fairleads))
        object.__setattr__(self, "anchors", tuple(tuple(float(v) for v in p) for p in self.anchors))
        if self.lee_tension is None:
            object.__setattr__(self, "lee_tension", float(self.pretension))
        if self.mean_tension is None:
            object.__setattr__(self, "mean_tension", float(self.pretension))

    @property
    def n(self) -> int:
        return len(self.anchors)

    @property
    def EA(self) -> float:
        """The EA the line model uses (N): static, or the dynamic EA_d at ``mean_tension``."""
        return self.rope.EA if self.rope.dynamic is None else self.rope.dynamic_EA(self.mean_tension)

    def to_dict(self) -> dict:
        r = self.rope
        return {"diameter": r.diameter, "youngs_modulus": r.youngs_modulus, "mbl": r.mbl,
                "dynamic_stiffness": None if r.dynamic is None else list(r.dynamic), "mean_tension": self.mean_tension,
                "mass_per_length": r.mass_per_length, "rope_density": r.density, "water_depth": self.water_depth,
                "anchors": [list(a) for a in self.anchors], "fairleads": [list(f) for f in self.fairleads],
                "pretension": self.pretension, "lee_tension": self.lee_tension, "brake_tension": self.brake_tension,
                **self.winch.to_dict(), "EA": self.EA}


def default_layout(**changes) -> MooringLayout:
    """The study's layout (module notes), with any field replaced by ``changes``."""
    return replace(MooringLayout(), **changes) if changes else MooringLayout()


def _points(key, value, dims, expected, file):
    if not isinstance(value, (list, tuple)) or len(value) < 3:
        fail(key, f"'{key}' must be a list of at least 3 points, got {value!r}", expected, file)
    out = []
    for p in value:
        if not isinstance(p, (list, tuple)) or len(p) not in dims:
            fail(key, f"cannot read point {p!r} of '{key}'", expected, file)
        out.append(tuple(number(key, v, expected, file=file) for v in p))
    return out


def layout_from_dict(table: dict | None, file=None) -> MooringLayout:
    """The :class:`MooringLayout` of a ``[mooring.layout]`` table (keys in the module notes); an unknown
    key or an impossible value raises :class:`~shipid.errors.PipelineError` naming the key."""
    table = {} if table is None else table
    if not isinstance(table, dict):
        fail("layout", "[mooring.layout] is not a table", "a table of rope, anchor and winch keys", file)
    unknown = sorted(set(table) - set(LAYOUT_KEYS))
    if unknown:
        fail(unknown[0], f"unknown [mooring.layout] key(s): {', '.join(unknown)}", ", ".join(LAYOUT_KEYS), file)
    t = table
    D = number("diameter", t.get("diameter", 0.076), "a rope diameter in (0, 0.5] m", low=0.0, low_open=True,
               high=0.5, file=file)
    E = number("youngs_modulus", t.get("youngs_modulus", 35e9), "a Young's modulus in [1e8, 3e11] Pa (HMPE 35e9–120e9)",
               low=1e8, high=3e11, file=file)
    mbl = None if t.get("mbl") is None else number("mbl", t["mbl"], "a breaking load > 0 in N", low=0.0, low_open=True,
                                                   file=file)
    dyn = t.get("dynamic_stiffness")
    if dyn is not None and dyn is not False:
        if not isinstance(dyn, (list, tuple)) or len(dyn) != 2:
            fail("dynamic_stiffness", f"cannot read dynamic_stiffness {dyn!r}",
                 "[alpha, beta] of EA_d/MBL = alpha + beta·T_mean/MBL, e.g. [59, 54] (HMPE)", file)
        dyn = (number("dynamic_stiffness", dyn[0], "alpha > 0 (EA_d/MBL at no mean load)", low=0.0, low_open=True, file=file),
               number("dynamic_stiffness", dyn[1], "beta ≥ 0", low=0.0, file=file))
    else:
        dyn = None
    m = None if t.get("mass_per_length") is None else number(
        "mass_per_length", t["mass_per_length"], "a mass per length > 0 in kg/m", low=0.0, low_open=True, file=file)
    rho = number("rope_density", t.get("rope_density", 975.0), "a fibre density in [500, 10000] kg/m³", low=500.0,
                 high=1e4, file=file)
    rope = RopeType(D, E, mbl, dyn, m, rho)
    depth = number("water_depth", t.get("water_depth", 393.0), "a water depth in (10, 5000] m", low=10.0, low_open=True,
                   high=5000.0, file=file)
    anchors = _points("anchors", t.get("anchors", [a[:2] for a in DEFAULT_ANCHORS]), (2, 3),
                      "[[north, east], …] or [[north, east, down], …] in m", file)
    anchors = [a if len(a) == 3 else (a[0], a[1], depth) for a in anchors]
    fairleads = _points("fairleads", t.get("fairleads", DEFAULT_FAIRLEADS), (3,), "[[x, y, z], …] body frame in m, z down",
                        file)
    if len(fairleads) != len(anchors):
        fail("fairleads", f"{len(fairleads)} fairleads for {len(anchors)} anchors", "one fairlead per anchor", file)
    for a in anchors:
        if not 0.0 < a[2] <= depth:
            fail("anchors", f"anchor {list(a)} is not between the surface and the {depth:g} m seabed",
                 f"a depth in (0, {depth:g}] m", file)
    for f, a in zip(fairleads, anchors):
        if not f[2] < a[2]:
            fail("fairleads", f"fairlead {list(f)} is not above its anchor {list(a)}", "z (down) above the anchor", file)
        if np.hypot(a[0] - f[0], a[1] - f[1]) < 1.0:
            fail("anchors", f"anchor {list(a)} lies under its fairlead {list(f)}", "a line with a horizontal span", file)
    winch = WinchLimits(
        number("max_speed", t.get("max_speed", 1.0), "a speed in (0, 10] m/s", low=0.0, low_open=True, high=10.0, file=file),
        number("max_acceleration", t.get("max_acceleration", 1.0), "an acceleration in (0, 10] m/s²", low=0.0,
               low_open=True, high=10.0, file=file),
        number("max_pull", t.get("max_pull", 1471e3), "a maximum pull > 0 in N", low=0.0, low_open=True, file=file),
        None if t.get("render_band") is None else number("render_band", t["render_band"], "a tension band > 0 in N",
                                                          low=0.0, low_open=True, file=file))
    below_pull = f"a tension in (0, max_pull = {winch.max_pull:g}] N"
    pre = number("pretension", t.get("pretension", 500e3), below_pull, low=0.0, low_open=True, high=winch.max_pull,
                 file=file)
    lee = number("lee_tension", t.get("lee_tension", pre), below_pull, low=0.0, low_open=True, high=winch.max_pull,
                 file=file)
    brake = number("brake_tension", t.get("brake_tension", 294e3), f"a tension in (0, MBL = {rope.mbl:g}) N", low=0.0,
                   low_open=True, high=rope.mbl, file=file)
    mean = number("mean_tension", t.get("mean_tension", pre), f"a tension in [0, MBL = {rope.mbl:g}] N", low=0.0,
                  high=rope.mbl, file=file)
    if pre >= rope.mbl:
        fail("pretension", f"pretension {pre:g} N is not below the rope's MBL {rope.mbl:g} N", "a tension below MBL", file)
    return MooringLayout(tuple(fairleads), tuple(anchors), depth, rope, pre, winch, lee, brake, mean)


_CASADI = None


def _backend(symbolic: bool):
    global _CASADI
    if not symbolic:
        return SimpleNamespace(cos=np.cos, sin=np.sin, sqrt=np.sqrt, fmax=np.maximum, atan2=np.arctan2)
    if _CASADI is None:
        import casadi as ca

        _CASADI = SimpleNamespace(cos=ca.cos, sin=ca.sin, sqrt=ca.sqrt, fmax=ca.fmax, atan2=ca.atan2)
    return _CASADI


class MooringLines:
    """The straight elastic lines of a :class:`MooringLayout` as loads on the rig.

    The same arithmetic builds casadi expressions (:meth:`line_loads`, :meth:`bearings` on SX) and
    evaluates numpy arrays (:meth:`loads`, statics vectorised over many positions).
    """

    def __init__(self, layout: MooringLayout | None = None):
        self.layout = layout or default_layout()
        self.n = self.layout.n
        self.EA = float(self.layout.EA)
        self.fairleads = np.array(self.layout.fairleads, float)
        self.anchors = np.array(self.layout.anchors, float)
        self._stiffness_fn = None

    def _geometry(self, eta, lengths, B):
        """Per-line (dx, dy, d, T, F_n, F_e, X, Y, N): horizontal chord components fairlead → anchor (m),
        stretched length (m), tension (N), earth-frame force (N), body-frame force (N) and yaw moment (N·m)."""
        c, s = B.cos(eta[2]), B.sin(eta[2])
        out = []
        for i in range(self.n):
            xb, yb, zb = self.fairleads[i]
            ax, ay, az = self.anchors[i]
            dx = ax - (eta[0] + c * xb - s * yb)
            dy = ay - (eta[1] + s * xb + c * yb)
            d = B.sqrt(dx * dx + dy * dy + (az - zb) ** 2)
            T = self.EA * B.fmax(d - lengths[i], 0.0) / lengths[i]
            Fn, Fe = T * dx / d, T * dy / d
            X, Y = c * Fn + s * Fe, -s * Fn + c * Fe
            out.append((dx, dy, d, T, Fn, Fe, X, Y, xb * Y - yb * X))
        return out

    # --- casadi builders -------------------------------------------------------------------------
    def line_loads(self, eta, lengths):
        """(τ SX(3) = [X, Y, N] on the rig, body frame (N, N, N·m); tensions SX(n) (N)) at the rig
        position ``eta`` SX(3) = [x_n, y_n, ψ] (m, m, rad) with unstretched lengths ``lengths`` SX(n) (m)."""
        import casadi as ca

        g = self._geometry(eta, lengths, _backend(True))
        tau = ca.vertcat(sum(r[6] for r in g), sum(r[7] for r in g), sum(r[8] for r in g))
        return tau, ca.vertcat(*[r[3] for r in g])

    def bearings(self, eta):
        """Earth-frame bearing of each line, fairlead → anchor (rad, clockwise from north), SX or numpy."""
        import casadi as ca

        symbolic = isinstance(eta, (ca.SX, ca.MX))
        B = _backend(symbolic)
        g = self._geometry(eta, np.ones(self.n), B)
        angles = [B.atan2(r[1], r[0]) for r in g]
        return ca.vertcat(*angles) if symbolic else np.array(angles)

    # --- numpy twins -----------------------------------------------------------------------------
    def loads(self, eta, lengths):
        """numpy twin of :meth:`line_loads`: (τ (3,), tensions (n,)) body frame."""
        g = self._geometry(np.asarray(eta, float), np.asarray(lengths, float), _backend(False))
        tau = np.array([sum(r[6] for r in g), sum(r[7] for r in g), sum(r[8] for r in g)])
        return tau, np.array([r[3] for r in g])

    def earth_loads(self, eta, lengths):
        """(F (…, 3) = [F_n, F_e, N] earth-frame force (N) and yaw moment (N·m), tensions (…, n)) for
        positions ``eta`` (…, 3): vectorised over leading axes."""
        eta = np.asarray(eta, float)
        g = self._geometry(np.moveaxis(eta, -1, 0), np.asarray(lengths, float), _backend(False))
        F = np.stack([sum(r[4] for r in g), sum(r[5] for r in g), sum(r[8] for r in g)], axis=-1)
        return F, np.stack([r[3] for r in g], axis=-1)

    def stretched_lengths(self, eta=(0.0, 0.0, 0.0)) -> np.ndarray:
        """d_i = |anchor − fairlead(η)| (m)."""
        g = self._geometry(np.asarray(eta, float), np.ones(self.n), _backend(False))
        return np.array([r[2] for r in g])

    def initial_lengths(self, eta0=(0.0, 0.0, 0.0), pretension=None) -> np.ndarray:
        """Unstretched lengths L = d/(1 + T/EA) (m) giving ``pretension`` (N; scalar or per line; default
        the layout's) with the rig at rest at ``eta0``."""
        T = np.broadcast_to(np.asarray(self.layout.pretension if pretension is None else pretension, float), (self.n,))
        if np.any(T < 0):
            raise ValueError("a pretension must be ≥ 0")
        return self.stretched_lengths(eta0) / (1.0 + T / self.EA)

    def static_restoring(self, offsets, psi: float = 0.0, lengths=None) -> np.ndarray:
        """Restoring loads (m, 3) = [F_n, F_e, N] (earth frame, N, N, N·m) at horizontal ``offsets`` (m, 2)
        [north, east] of the rig at heading ``psi`` (rad), winches locked at ``lengths`` (default: the
        pretension at rest at heading 0)."""
        offsets = np.atleast_2d(np.asarray(offsets, float))
        L = self.initial_lengths() if lengths is None else np.asarray(lengths, float)
        eta = np.column_stack([offsets[:, 0], offsets[:, 1], np.full(len(offsets), float(psi))])
        return self.earth_loads(eta, L)[0]

    def stiffness(self, eta=(0.0, 0.0, 0.0), lengths=None) -> np.ndarray:
        """K = −∂[F_n, F_e, N]/∂[x_n, y_n, ψ] (3×3: N/m, N/rad, N·m/m, N·m/rad), analytic (casadi
        derivative of the line loads), winches locked at ``lengths`` (default: pretension at rest)."""
        import casadi as ca

        if self._stiffness_fn is None:
            eta_s = ca.SX.sym("eta", 3)
            L_s = ca.SX.sym("L", self.n)
            g = self._geometry(eta_s, L_s, _backend(True))
            F = ca.vertcat(sum(r[4] for r in g), sum(r[5] for r in g), sum(r[8] for r in g))
            self._stiffness_fn = ca.Function("mooring_stiffness", [eta_s, L_s], [-ca.jacobian(F, eta_s)])
        L = self.initial_lengths() if lengths is None else np.asarray(lengths, float)
        return np.asarray(self._stiffness_fn(np.asarray(eta, float), L))

    def mid_span_sag(self, tension=None) -> np.ndarray:
        """Catenary sag at mid-span, square to the chord, neglected by the straight-line model:
        |w|·cos ε·ℓ²/(8·T) (m) per line at ``tension`` (N, default the pretension), ℓ the chord at rest and
        ε its angle below the horizontal (only the weight's component across the chord bends the line)."""
        T = self.layout.pretension if tension is None else tension
        chord = self.stretched_lengths()
        cos_eps = np.hypot(self.anchors[:, 0] - self.fairleads[:, 0], self.anchors[:, 1] - self.fairleads[:, 1]) / chord
        return abs(self.layout.rope.wet_weight) * cos_eps * chord**2 / (8.0 * T)
