"""Thruster layouts read from TOML (``pipelines/*.thrusters.toml``) and validated.

File format (SI, body frame x forward, y to starboard, z down; angles in ``*_deg``)::

    [settings]                      # optional
    interaction = "dnv"             # "dnv" (forbidden zones, dead-flushing losses), "lehn", or "none"

    [hull]                          # optional hull data for the load formulas (see shipid.environment.hull)
    frontal_wind_area = 650.0

    [[skeg]]                        # optional, one per skeg / gondola (DNV-ST-0111 3.11.5 flushing loss)
    x = -70.0                       # m, aft-most point of the skeg
    y = 0.0

    [[power]]                       # optional, one per power source / redundancy group (DNV-ST-0111 3.12)
    name = "A"                      # unique
    capacity_kw = 4000.0            # kW generated (generators; batteries between 80 % and 20 % SOC)
    usable_fraction = 0.9           # share for the thrusters (default 0.9: 3.12 reserves 10 % for hotel
                                    # load, electrical losses included)
    thrusters = ["BT1", "AZP"]      # the thrusters it feeds (each thruster on at most one source; each
                                    # needs power_kw, its P_B); part-load power P = P_B·(T/T_nom)^1.5

    [[thruster]]
    name = "BT1"                    # unique
    kind = "tunnel"                 # "azimuth" | "tunnel" | "propeller"
    x = 75.0                        # m, position of the thrust centre
    y = 0.0
    z = 5.5                         # m below the waterline (optional; DNV ventilation needs it)
    group = "A"                     # redundancy group (default: the thruster's own name; with no
                                    # group keys at all the vessel has no redundancy groups: L1 C, D = NA)
    max_thrust = 2.0e5              # N, forward (and reverse unless max_thrust_reverse is given)
    # ... or the data DNV Level 1 derives it from:
    diameter = 2.4                  # m
    power_kw = 1500.0               # brake power available in DP, kW
    ducted = false                  # nozzle
    actuator = "open"               # η1 of Table 3-1: "open" | "pod" | "shaft" (800), "cycloidal" (900),
                                    # "tunnel" (900), "contra_rotating" (950), "ducted" (1200); default
                                    # from kind and ducted ("tunnel" for tunnels, else "ducted"/"open")
    pitch = "fpp"                   # "fpp" | "cpp"   (reverse-thrust η2 of non-tunnels)
    inlet = "broken"                # tunnels: "broken" | "rounded" | "other"
    drive = "azimuth"               # η_M: "tunnel", "azimuth", "shaft", "pod", "cycloidal", "rim", ...
    forbidden_deg = [[80.0, 100.0]] # azimuths: sectors of thrust direction that are not allowed
    hull_loss = 0.97                # thruster–hull loss factor (e.g. Coanda), default 1
    hull_loss_deg = [[0.0, 0.90], [90.0, 0.97], [180.0, 0.95], [270.0, 0.97]]
                                    # azimuths: [thrust direction (deg), factor] pairs, linear in between
                                    # (time-domain DP only; capability uses hull_loss)
    rudder = { area = 33.0, profile = "naca" }   # propellers: a rudder behind (3.10)

Positions must lie within the hull's extent, |x| ≤ 0.6·L and |y| ≤ 0.6·B (the body frame's origin is
midship; the margin allows for overhanging units): :func:`check_extent`, called by the pipelines once L
and B are known, raises a :class:`ThrusterFileError` naming the thruster otherwise (``--force`` accepts it).

Thrust directions are the direction the thrust vector points, clockwise from the bow in the body frame
(atan2(Fy, Fx)): 0° pushes the ship ahead, 90° pushes it to starboard.
"""
from __future__ import annotations

import math
import tomllib
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from shipid.errors import ThrusterFileError
from shipid.thrusters import dnv

__all__ = ["Thruster", "ThrusterLayout", "PowerSource", "load_thrusters", "parse_thrusters", "check_extent",
           "ACTUATORS", "EXTENT"]

KINDS = ("azimuth", "tunnel", "propeller")
THRUSTER_KEYS = {
    "name", "kind", "x", "y", "z", "group", "max_thrust", "max_thrust_reverse", "diameter", "power_kw",
    "ducted", "pitch", "inlet", "drive", "forbidden_deg", "hull_loss", "hull_loss_deg", "rudder", "note", "actuator",
}
ACTUATORS = ("open", "pod", "shaft", "cycloidal", "tunnel", "contra_rotating", "ducted")   # Table 3-1 rows
_ACTUATOR_DRIVE = {"pod": "pod", "cycloidal": "cycloidal", "shaft": "shaft"}                  # default η_M
POWER_KEYS = {"name", "capacity_kw", "usable_fraction", "thrusters", "note"}
EXTENT = (0.6, 0.6)          # thrusters within |x| ≤ 0.6·L and |y| ≤ 0.6·B
RUDDER_KEYS = {"area", "profile", "nozzle", "max_angle_deg"}
TOP_KEYS = {"thruster", "hull", "settings", "skeg", "power", "name", "description", "note", "source"}
SKEG_KEYS = {"name", "x", "y", "note"}
SETTINGS_KEYS = {"interaction"}
# plausibility bounds (value, unit): far above any real thruster, far below overflow of the facet algebra
UPPER = {"max_thrust": (1e8, "N"), "max_thrust_reverse": (1e8, "N"), "diameter": (50.0, "m"), "power_kw": (1e6, "kW")}


@dataclass(frozen=True)
class Thruster:
    """One actuator.  Forces in N, positions in m (body frame), sectors in rad (thrust direction)."""

    name: str
    kind: str
    x: float
    y: float
    z: float | None = None
    group: str = ""
    max_thrust: float | None = None
    max_thrust_reverse: float | None = None
    diameter: float | None = None
    power_kw: float | None = None
    ducted: bool = False
    pitch: str = "fpp"
    inlet: str = "other"
    drive: str | None = None
    actuator: str | None = None      # Table 3-1 row (η1); None: from kind and ducted
    forbidden: tuple = ()            # ((start, end), ...) rad, clockwise, start < end after unwrapping
    hull_loss: float = 1.0
    hull_loss_table: tuple | None = None   # ((direction rad, factor), ...) for the time domain
    rudder: dict | None = None

    @property
    def steerable(self) -> bool:
        return self.kind == "azimuth"

    @property
    def eta1_row(self) -> str:
        """The row of DNV-ST-0111 Table 3-1 that gives η1: ``actuator``, else from kind and ``ducted``."""
        if self.actuator is not None:
            return self.actuator
        return "tunnel" if self.kind == "tunnel" else "ducted" if self.ducted else "open"

    def dnv_nominal(self) -> tuple[float, float]:
        """(forward, reverse) T_nom of DNV-ST-0111 3.9 (N), before losses."""
        if self.diameter is None or self.power_kw is None:
            raise ThrusterFileError(f"thruster '{self.name}' has no diameter/power_kw for the DNV thrust formula",
                                    column="power_kw", expected="diameter and power_kw, or max_thrust")
        eta1 = dnv.ETA1[self.eta1_row]
        if self.kind == "tunnel":
            eta2f = dnv.ETA2_TUNNEL[self.inlet]
            eta2r, drive = eta2f, self.drive or "tunnel"
        else:
            eta2f, eta2r = 1.0, dnv.ETA2_REVERSE[(self.pitch, bool(self.ducted))]
            drive = self.drive or _ACTUATOR_DRIVE.get(self.actuator or "", "azimuth" if self.kind == "azimuth" else "shaft")
        eta_m = dnv.ETA_M[drive]
        fwd = dnv.nominal_thrust(self.diameter, self.power_kw, eta1, eta2f, eta_m)
        rev = dnv.nominal_thrust(self.diameter, self.power_kw, eta1, eta2r, eta_m)
        return fwd, rev

    def rated(self) -> tuple[float, float]:
        """(forward, reverse) thrust (N) the layout states, else DNV's nominal thrust; no losses."""
        if self.max_thrust is not None:
            return self.max_thrust, self.max_thrust_reverse if self.max_thrust_reverse is not None else self.max_thrust
        return self.dnv_nominal()


@dataclass(frozen=True)
class PowerSource:
    """A power source (switchboard, generator set, battery) feeding thrusters (DNV-ST-0111 3.12)."""

    name: str
    capacity_kw: float
    usable_fraction: float = 0.9
    thrusters: tuple = ()

    @property
    def available_kw(self) -> float:
        """kW the thrusters may draw: capacity × usable fraction."""
        return self.capacity_kw * self.usable_fraction


@dataclass(frozen=True)
class ThrusterLayout:
    thrusters: tuple
    hull: dict = field(default_factory=dict)
    interaction: str = "dnv"
    source: str | None = None
    skegs: tuple = ()                # ((x, y), ...) m: aft-most points of skegs / gondolas (DNV 3.11.5)
    groups_given: bool = True        # False when no thruster has a 'group' key: no redundancy groups
    power: tuple = ()                # PowerSource, ... ([[power]]); empty: no power limit
    draught: float | None = None     # the vessel's T (m) when known (base line of the skeg rule), else [hull] T

    def source_of(self, name: str) -> "PowerSource | None":
        """The power source feeding thruster ``name`` (None: not power-limited)."""
        return next((p for p in self.power if name in p.thrusters), None)

    @property
    def names(self) -> list[str]:
        return [t.name for t in self.thrusters]

    @property
    def groups(self) -> dict[str, list[str]]:
        out: dict[str, list[str]] = {}
        for t in self.thrusters:
            out.setdefault(t.group, []).append(t.name)
        return out

    def scaled(self, factor: float) -> "ThrusterLayout":
        """The same layout with every thrust multiplied by ``factor`` (tests, sensitivity studies)."""
        from dataclasses import replace

        new = []
        for t in self.thrusters:
            fwd, rev = t.rated()
            new.append(replace(t, max_thrust=fwd * factor, max_thrust_reverse=rev * factor))
        return replace(self, thrusters=tuple(new))


def load_thrusters(path) -> ThrusterLayout:
    """Read and validate a thruster TOML file; raises :class:`ThrusterFileError` naming what is wrong.

    The checks that need the attainable force sets (every direction reachable) are in
    :func:`shipid.thrusters.checks.load_thrusters`, the one the package exports; this reader knows no
    attainable sets, so that cases and sets can be built on layouts without an import cycle."""
    path = Path(path)
    try:
        data = tomllib.loads(path.read_text(encoding="utf-8"))
    except FileNotFoundError as exc:
        raise ThrusterFileError("thruster file not found", file=path) from exc
    except tomllib.TOMLDecodeError as exc:
        raise ThrusterFileError(f"not valid TOML: {exc}", file=path) from exc
    return parse_thrusters(data, file=path)


def _number(value, file, row, column, positive=False, allow_zero=True):
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise ThrusterFileError(f"'{column}' must be a number", file=file, row=row, column=column, expected="a finite number")
    if positive and (value < 0 or (value == 0 and not allow_zero)):
        raise ThrusterFileError(f"'{column}' must be positive", file=file, row=row, column=column, expected="> 0")
    return float(value)


def _sectors(raw, file, row):
    if not isinstance(raw, list) or any(not isinstance(s, list) or len(s) != 2 for s in raw):
        raise ThrusterFileError("forbidden_deg must be a list of [start, end] pairs", file=file, row=row,
                                column="forbidden_deg", expected="[[start_deg, end_deg], ...]")
    out = []
    total = 0.0
    for s in raw:
        a, b = (_number(v, file, row, "forbidden_deg") for v in s)
        width = (b - a) % 360.0
        if width == 0.0 or width >= 360.0:
            raise ThrusterFileError("a forbidden sector must have a width between 0 and 360 degrees", file=file,
                                    row=row, column="forbidden_deg", expected="start and end clockwise, e.g. [80, 100]")
        start = math.radians(a % 360.0)
        out.append((start, start + math.radians(width)))
        total += width
    if total > 359.0:
        raise ThrusterFileError(f"forbidden sectors cover {total:g}° of 360°", file=file, row=row, column="forbidden_deg",
                                expected="at least 1° of allowed thrust directions")
    # overlapping sectors are almost always a typo in the file: refuse them
    for i in range(len(out)):
        for j in range(i + 1, len(out)):
            if _arcs_overlap(out[i], out[j]):
                raise ThrusterFileError("forbidden sectors overlap", file=file, row=row, column="forbidden_deg",
                                        expected="disjoint sectors (merge them into one)")
    return tuple(out)


def _arcs_overlap(a, b) -> bool:
    for shift in (-2 * math.pi, 0.0, 2 * math.pi):
        if a[0] < b[1] + shift and b[0] + shift < a[1]:
            return True
    return False


def parse_thrusters(data: dict, file=None) -> ThrusterLayout:
    unknown = set(data) - TOP_KEYS
    if unknown:
        raise ThrusterFileError(f"unknown top-level key(s): {', '.join(sorted(unknown))}", file=file,
                                column=sorted(unknown)[0], expected="[[thruster]], [hull], [settings]")
    settings = data.get("settings", {})
    bad = set(settings) - SETTINGS_KEYS
    if bad:
        raise ThrusterFileError(f"unknown key(s) in [settings]: {', '.join(sorted(bad))}", file=file,
                                column=sorted(bad)[0], expected=", ".join(sorted(SETTINGS_KEYS)))
    interaction = settings.get("interaction", "dnv")
    if interaction not in ("dnv", "lehn", "none"):
        raise ThrusterFileError(f"unknown interaction '{interaction}'", file=file, column="interaction",
                                expected="'dnv', 'lehn' or 'none'")
    raw = data.get("thruster")
    if not isinstance(raw, list) or not raw:
        raise ThrusterFileError("no [[thruster]] entries", file=file, column="thruster", expected="at least one [[thruster]]")
    thrusters, names = [], set()
    for row, entry in enumerate(raw, start=1):
        thrusters.append(_parse_one(entry, file, row, names))
    layout = ThrusterLayout(tuple(thrusters), dict(data.get("hull", {})), interaction, str(file) if file else None,
                            _parse_skegs(data.get("skeg", []), file),
                            groups_given=any(isinstance(e, dict) and "group" in e for e in raw),
                            power=_parse_power(data.get("power", []), thrusters, file))
    _check_geometry(layout, file)
    return layout


def _parse_power(raw, thrusters, file) -> tuple:
    """``[[power]]`` entries: name, capacity_kw, usable_fraction (default 0.9), thrusters (names)."""
    if not isinstance(raw, list) or any(not isinstance(e, dict) for e in raw):
        raise ThrusterFileError("power must be a list of [[power]] tables", file=file, column="power",
                                expected="[[power]] with name, capacity_kw, thrusters")
    by_name = {t.name: t for t in thrusters}
    out, fed = [], {}
    for row, entry in enumerate(raw, start=1):
        bad = set(entry) - POWER_KEYS
        if bad:
            raise ThrusterFileError(f"unknown key(s) in [[power]]: {', '.join(sorted(bad))}", file=file, row=row,
                                    column=sorted(bad)[0], expected=", ".join(sorted(POWER_KEYS)))
        for key in ("name", "capacity_kw", "thrusters"):
            if key not in entry:
                raise ThrusterFileError(f"[[power]] is missing '{key}'", file=file, row=row, column=key,
                                        expected="name, capacity_kw (kW) and thrusters (the names it feeds)")
        name = str(entry["name"])
        if any(p.name == name for p in out):
            raise ThrusterFileError(f"duplicate power source name '{name}'", file=file, row=row, column="name",
                                    expected="unique names")
        cap = _number(entry["capacity_kw"], file, row, "capacity_kw", positive=True, allow_zero=False)
        if cap > 1e6:
            raise ThrusterFileError(f"'capacity_kw' = {cap:g} is beyond any real power plant", file=file, row=row,
                                    column="capacity_kw", expected="≤ 1e6 kW")
        frac = _number(entry.get("usable_fraction", 0.9), file, row, "usable_fraction")
        if not 0.0 < frac <= 1.0:
            raise ThrusterFileError(f"usable_fraction = {frac:g} out of range", file=file, row=row, column="usable_fraction",
                                    expected="0 < fraction ≤ 1 (DNV-ST-0111 3.12 reserves 10 %: 0.9)")
        names = entry["thrusters"]
        if not isinstance(names, list) or not names or any(not isinstance(n, str) for n in names):
            raise ThrusterFileError("thrusters must be a non-empty list of thruster names", file=file, row=row,
                                    column="thrusters", expected='e.g. thrusters = ["BT1", "AZP"]')
        for n in names:
            if n not in by_name:
                raise ThrusterFileError(f"power source '{name}' feeds an unknown thruster '{n}'", file=file, row=row,
                                        column="thrusters", expected="names of [[thruster]] entries: " + ", ".join(by_name))
            if n in fed:
                raise ThrusterFileError(f"thruster '{n}' is fed by two power sources ('{fed[n]}' and '{name}')", file=file,
                                        row=row, column="thrusters", expected="each thruster on at most one [[power]] source")
            if by_name[n].power_kw is None:
                raise ThrusterFileError(f"thruster '{n}' is fed by power source '{name}' but has no power_kw", file=file,
                                        row=row, column="thrusters",
                                        expected=f"power_kw (its brake power P_B, kW) on thruster '{n}' for the "
                                                 "part-load law P = P_B·(T/T_nom)^1.5")
            fed[n] = name
        out.append(PowerSource(name, cap, frac, tuple(names)))
    return tuple(out)


def check_extent(layout: ThrusterLayout, length, breadth, force: bool = False, file=None) -> list[str]:
    """Thrusters and skegs must lie within |x| ≤ 0.6·L, |y| ≤ 0.6·B (L, B in m; None: not checked).
    Raises :class:`ThrusterFileError` naming the first one outside; with ``force`` returns the messages."""
    file = file if file is not None else layout.source
    kx, ky = EXTENT
    out = []
    items = [(f"thruster '{t.name}'", k, t.x, t.y) for k, t in enumerate(layout.thrusters, start=1)]
    items += [(f"skeg {k}", k, x, y) for k, (x, y) in enumerate(layout.skegs, start=1)]
    for what, row, x, y in items:
        bad = []
        if length is not None and abs(x) > kx * float(length):
            bad.append(f"x = {x:g} m beyond ±{kx:g}·L = ±{kx * float(length):g} m")
        if breadth is not None and abs(y) > ky * float(breadth):
            bad.append(f"y = {y:g} m beyond ±{ky:g}·B = ±{ky * float(breadth):g} m")
        if bad:
            message = f"{what} lies outside the hull (L = {float(length or 0):g} m, B = {float(breadth or 0):g} m): " + "; ".join(bad)
            if not force:
                raise ThrusterFileError(message, file=file, row=row, column="x" if "x =" in bad[0] else "y",
                                        expected="positions in the body frame (origin midship): |x| ≤ 0.6·L, |y| ≤ 0.6·B; "
                                                 "or --force (pipeline key force = true)")
            out.append(message)
    return out


def _parse_skegs(raw, file) -> tuple:
    """``[[skeg]]`` entries: ``x``, ``y`` (m, body frame) of the aft-most point of a skeg or gondola."""
    if not isinstance(raw, list):
        raise ThrusterFileError("skeg must be a list of [[skeg]] tables", file=file, column="skeg",
                                expected="[[skeg]] with x and y of the skeg's aft-most point")
    out = []
    for row, entry in enumerate(raw, start=1):
        if not isinstance(entry, dict):
            raise ThrusterFileError("a [[skeg]] entry must be a table", file=file, row=row, column="skeg")
        bad = set(entry) - SKEG_KEYS
        if bad:
            raise ThrusterFileError(f"unknown key(s) in [[skeg]]: {', '.join(sorted(bad))}", file=file, row=row,
                                    column=sorted(bad)[0], expected=", ".join(sorted(SKEG_KEYS)))
        for key in ("x", "y"):
            if key not in entry:
                raise ThrusterFileError(f"[[skeg]] is missing '{key}'", file=file, row=row, column=key,
                                        expected="x and y (m) of the aft-most point of the skeg")
        out.append((_number(entry["x"], file, row, "x"), _number(entry["y"], file, row, "y")))
    return tuple(out)


def _parse_one(entry, file, row, names) -> Thruster:
    if not isinstance(entry, dict):
        raise ThrusterFileError("a [[thruster]] entry must be a table", file=file, row=row)
    unknown = set(entry) - THRUSTER_KEYS
    if unknown:
        raise ThrusterFileError(f"unknown key(s): {', '.join(sorted(unknown))}", file=file, row=row,
                                column=sorted(unknown)[0], expected="one of " + ", ".join(sorted(THRUSTER_KEYS)))
    for key in ("name", "kind", "x", "y"):
        if key not in entry:
            raise ThrusterFileError(f"missing '{key}'", file=file, row=row, column=key)
    name = str(entry["name"])
    if name in names:
        raise ThrusterFileError(f"duplicate thruster name '{name}'", file=file, row=row, column="name", expected="unique names")
    names.add(name)
    kind = entry["kind"]
    if kind not in KINDS:
        raise ThrusterFileError(f"unknown kind '{kind}'", file=file, row=row, column="kind", expected=" | ".join(KINDS))
    kw = {"name": name, "kind": kind,
          "x": _number(entry["x"], file, row, "x"), "y": _number(entry["y"], file, row, "y"),
          "group": str(entry.get("group", name))}
    if "z" in entry:
        kw["z"] = _number(entry["z"], file, row, "z")
    for key in ("max_thrust", "max_thrust_reverse", "diameter", "power_kw"):
        if key in entry:
            kw[key] = _number(entry[key], file, row, key, positive=True, allow_zero=(key == "max_thrust_reverse"))
            if kw[key] > UPPER[key][0]:
                raise ThrusterFileError(f"'{key}' = {kw[key]:g} is beyond any real thruster", file=file, row=row,
                                        column=key, expected=f"≤ {UPPER[key][0]:g} {UPPER[key][1]}")
    if "max_thrust" not in kw and not ("diameter" in kw and "power_kw" in kw):
        raise ThrusterFileError("no thrust: give max_thrust, or diameter and power_kw", file=file, row=row,
                                column="max_thrust", expected="max_thrust (N) or diameter (m) + power_kw (kW)")
    if kw.get("max_thrust") == 0.0:
        raise ThrusterFileError("max_thrust must be positive", file=file, row=row, column="max_thrust", expected="> 0")
    if "ducted" in entry:
        if not isinstance(entry["ducted"], bool):
            raise ThrusterFileError("'ducted' must be true or false", file=file, row=row, column="ducted")
        kw["ducted"] = entry["ducted"]
    if "actuator" in entry:
        _actuator(entry, kind, kw, file, row)
    for key, allowed in (("pitch", ("fpp", "cpp")), ("inlet", tuple(dnv.ETA2_TUNNEL)), ("drive", tuple(dnv.ETA_M))):
        if key in entry:
            if entry[key] not in allowed:
                raise ThrusterFileError(f"unknown {key} '{entry[key]}'", file=file, row=row, column=key,
                                        expected=" | ".join(allowed))
            kw[key] = entry[key]
    if "hull_loss" in entry:
        loss = _number(entry["hull_loss"], file, row, "hull_loss")
        if not 0.0 < loss <= 1.0:
            raise ThrusterFileError("hull_loss must be in (0, 1]", file=file, row=row, column="hull_loss", expected="0 < factor ≤ 1")
        kw["hull_loss"] = loss
    if "hull_loss_deg" in entry:
        table = entry["hull_loss_deg"]
        if kind != "azimuth":
            raise ThrusterFileError("hull_loss_deg applies to azimuth thrusters only", file=file, row=row,
                                    column="hull_loss_deg", expected="hull_loss (a single factor) for a fixed thruster")
        if not isinstance(table, list) or len(table) < 2 or any(not isinstance(p, list) or len(p) != 2 for p in table):
            raise ThrusterFileError("hull_loss_deg must be a list of [direction_deg, factor] pairs", file=file, row=row,
                                    column="hull_loss_deg", expected="[[0.0, 0.9], [90.0, 0.97], ...] (at least two)")
        pairs = []
        for a, f in table:
            a, f = _number(a, file, row, "hull_loss_deg"), _number(f, file, row, "hull_loss_deg")
            if not 0.0 < f <= 1.0:
                raise ThrusterFileError(f"hull-loss factor {f:g} out of range", file=file, row=row, column="hull_loss_deg",
                                        expected="factors in (0, 1]")
            pairs.append((math.radians(a % 360.0), f))
        if len({a for a, _ in pairs}) != len(pairs):
            raise ThrusterFileError("hull_loss_deg repeats a direction", file=file, row=row, column="hull_loss_deg",
                                    expected="distinct directions (modulo 360°)")
        kw["hull_loss_table"] = tuple(pairs)
    if "forbidden_deg" in entry:
        if kind != "azimuth":
            raise ThrusterFileError("forbidden_deg applies to azimuth thrusters only", file=file, row=row,
                                    column="forbidden_deg", expected="no forbidden sectors on a fixed thruster")
        kw["forbidden"] = _sectors(entry["forbidden_deg"], file, row)
    if "rudder" in entry:
        rudder = entry["rudder"]
        if kind != "propeller":
            raise ThrusterFileError("only a propeller can have a rudder", file=file, row=row, column="rudder")
        if not isinstance(rudder, dict) or "area" not in rudder:
            raise ThrusterFileError("rudder must be a table with at least 'area' (m²)", file=file, row=row, column="rudder")
        bad = set(rudder) - RUDDER_KEYS
        if bad:
            raise ThrusterFileError(f"unknown rudder key(s): {', '.join(sorted(bad))}", file=file, row=row, column="rudder",
                                    expected=", ".join(sorted(RUDDER_KEYS)))
        if rudder.get("profile", "naca") not in dnv.RUDDER_K1:
            raise ThrusterFileError(f"unknown rudder profile '{rudder.get('profile')}'", file=file, row=row,
                                    column="rudder", expected=" | ".join(dnv.RUDDER_K1))
        if "diameter" not in kw:
            raise ThrusterFileError("a propeller with a rudder needs its diameter (3.10)", file=file, row=row, column="diameter")
        kw["rudder"] = {"area": _number(rudder["area"], file, row, "rudder", positive=True, allow_zero=False),
                        "profile": rudder.get("profile", "naca"), "nozzle": bool(rudder.get("nozzle", False)),
                        "max_angle_deg": min(float(rudder.get("max_angle_deg", 30.0)), 30.0)}
    return Thruster(**kw)


def _actuator(entry, kind, kw, file, row) -> None:
    """``actuator``: the Table 3-1 row of η1, consistent with the kind and ``ducted``."""
    act = entry["actuator"]
    if act not in ACTUATORS:
        raise ThrusterFileError(f"unknown actuator '{act}'", file=file, row=row, column="actuator",
                                expected=" | ".join(ACTUATORS) + " (DNV-ST-0111 Table 3-1)")
    if (kind == "tunnel") != (act == "tunnel"):
        raise ThrusterFileError(f"actuator '{act}' does not fit kind '{kind}'", file=file, row=row, column="actuator",
                                expected="'tunnel' for a tunnel thruster and only for it")
    if act == "ducted":
        if entry.get("ducted") is False:
            raise ThrusterFileError("actuator 'ducted' with ducted = false", file=file, row=row, column="actuator",
                                    expected="ducted = true (or leave it out) with actuator 'ducted'")
        kw["ducted"] = True
    elif entry.get("ducted") is True and act in ("open", "pod", "shaft", "cycloidal"):
        raise ThrusterFileError(f"ducted = true with actuator '{act}' (η1 = {dnv.ETA1[act]:g})", file=file, row=row,
                                column="actuator", expected="actuator 'ducted' (η1 = 1200) for a ducted unit, or ducted = false")
    kw["actuator"] = act


def generator_directions(layout: ThrusterLayout) -> np.ndarray:
    """Generalised-force directions [X, Y, N] each thruster can push along (k, 3)."""
    dirs = []
    for t in layout.thrusters:
        local = [(1.0, 0.0), (0.0, 1.0)] if t.kind == "azimuth" else [(0.0, 1.0)] if t.kind == "tunnel" else [(1.0, 0.0)]
        if t.rudder:
            local.append((0.0, 1.0))
        for fx, fy in local:
            dirs.append((fx, fy, t.x * fy - t.y * fx))
    return np.asarray(dirs)


def _check_geometry(layout: ThrusterLayout, file) -> None:
    ts = layout.thrusters
    for i in range(len(ts)):
        for j in range(i + 1, len(ts)):
            s = math.hypot(ts[i].x - ts[j].x, ts[i].y - ts[j].y)
            if s < 0.5:
                raise ThrusterFileError(f"thrusters '{ts[i].name}' and '{ts[j].name}' overlap ({s:.2f} m apart)",
                                        file=file, row=j + 1, column="x", expected="distinct positions")
    gens = generator_directions(layout)
    # which DOFs can the layout act on at all?  Project out the span of the generators.
    _, sv, vt = np.linalg.svd(gens / np.maximum(np.linalg.norm(gens, axis=1, keepdims=True), 1e-12))
    rank = int(np.sum(sv > 1e-9 * max(sv.max(), 1.0)))
    if rank < 3:
        null = vt[rank:]
        for k, dof in enumerate(("surge force", "sway force", "yaw moment")):
            e = np.zeros(3)
            e[k] = 1.0
            if np.linalg.norm(null @ e) > 1e-6:
                raise ThrusterFileError(f"impossible layout: no combination of thrusters can give a {dof}", file=file,
                                        column="thruster", expected="thrusters able to act in surge, sway and yaw")
