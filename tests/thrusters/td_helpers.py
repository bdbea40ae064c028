"""Helpers for the time-domain thruster tests: layouts, reference sets and numeric wrappers of the SX builders."""
from __future__ import annotations

import dataclasses
import math
import tomllib
from pathlib import Path

import casadi as ca
import numpy as np

from shipid.thrusters import load_thrusters, parse_thrusters
from shipid.thrusters.attainable import AttainableSet
from shipid.thrusters.regions import azimuth_shape, propeller_shape, tunnel_shape
from shipid.thrusters.sectors import allocation_arcs

ROOT = Path(__file__).resolve().parents[2]
CONTAINER = ROOT / "pipelines" / "container_thrusters.toml"

# A deep-water drillship (L ≈ 230 m): three azimuths forward, three aft, two bow tunnels.  With
# interaction = "dnv" the azimuths in each group get DNV-ST-0111 3.11.3 forbidden sectors towards each
# other (the middle ones two each).
DRILLSHIP_TOML = """
[settings]
interaction = "dnv"

[[thruster]]
name = "AZ1"
kind = "azimuth"
x = 95.0
y = -9.0
max_thrust = 8.0e5
diameter = 4.0
group = "B"

[[thruster]]
name = "AZ2"
kind = "azimuth"
x = 100.0
y = 0.0
max_thrust = 8.0e5
diameter = 4.0
group = "A"

[[thruster]]
name = "AZ3"
kind = "azimuth"
x = 95.0
y = 9.0
max_thrust = 8.0e5
diameter = 4.0
group = "B"

[[thruster]]
name = "AZ4"
kind = "azimuth"
x = -95.0
y = -9.0
max_thrust = 8.0e5
diameter = 4.0
group = "A"

[[thruster]]
name = "AZ5"
kind = "azimuth"
x = -100.0
y = 0.0
max_thrust = 8.0e5
diameter = 4.0
group = "B"

[[thruster]]
name = "AZ6"
kind = "azimuth"
x = -95.0
y = 9.0
max_thrust = 8.0e5
diameter = 4.0
group = "A"

[[thruster]]
name = "BT1"
kind = "tunnel"
x = 110.0
y = 0.0
max_thrust = 3.0e5
max_thrust_reverse = 2.5e5
diameter = 2.8
group = "A"

[[thruster]]
name = "BT2"
kind = "tunnel"
x = 105.0
y = 0.0
max_thrust = 3.0e5
max_thrust_reverse = 2.5e5
diameter = 2.8
group = "B"
"""




def container_layout(free: bool = False):
    lay = load_thrusters(CONTAINER)
    return dataclasses.replace(lay, interaction="none") if free else lay


def drillship_layout(free: bool = False):
    lay = parse_thrusters(tomllib.loads(DRILLSHIP_TOML))
    return dataclasses.replace(lay, interaction="none") if free else lay


def reference_set(layout, failed=frozenset(), n_seg=256) -> AttainableSet:
    """The attainable set the allocation works on (rated thrust, its forbidden arcs, no losses), finely."""
    arcs = allocation_arcs(layout, failed)
    shapes = []
    for t in layout.thrusters:
        if t.name in failed:
            continue
        fwd, rev = t.rated()
        if t.kind == "azimuth":
            shapes.append(azimuth_shape(t.name, t.x, t.y, fwd, arcs[t.name], (), n_seg))
        elif t.kind == "tunnel":
            shapes.append(tunnel_shape(t.name, t.x, t.y, fwd, rev))
        else:
            shapes.append(propeller_shape(t.name, t.x, t.y, fwd, rev))
    return AttainableSet(shapes)


def allocation_function(system_or_alloc, known_failed=frozenset()) -> ca.Function:
    """ca.Function tau[3] -> (alpha_cmd, thrust_cmd, delivered, scale, residual, utilisation, fixed_edge)."""
    tau = ca.SX.sym("tau", 3)
    if hasattr(system_or_alloc, "allocate"):
        a, t, info = system_or_alloc.allocate(tau, known_failed)
    else:
        a, t, info = system_or_alloc(tau)
    return ca.Function("alloc", [tau], [a, t, info["delivered"], info["scale"], info["residual"],
                                        info["utilisation"], info["fixed_edge"]])


def evaluate(fun: ca.Function, taus: np.ndarray) -> list[np.ndarray]:
    """Evaluate ``fun`` on many demands (M, 3) at once; outputs as arrays (M, ...)."""
    out = fun.map(len(taus))(np.asarray(taus, float).T)
    return [np.array(o).T for o in out]


def random_directions(layout, m: int, seed: int) -> np.ndarray:
    """Demand directions (M, 3) spread over force and moment, |τ| ~ 1e5 in N and N·m/L."""
    rng = np.random.default_rng(seed)
    length = max(abs(t.x) for t in layout.thrusters)
    d = rng.normal(size=(m, 3))
    d[:, 2] *= 0.3 * length
    d /= np.linalg.norm(d * [1.0, 1.0, 1.0 / length], axis=1)[:, None]
    return 1e5 * d


def generalised(layout, alpha, thrust) -> np.ndarray:
    """[X, Y, N] (N, N, N·m) of thrusts ``thrust`` along directions ``alpha`` (rad), numpy."""
    out = np.zeros(3)
    for t, a, f in zip(layout.thrusters, alpha, thrust):
        fx, fy = f * math.cos(a), f * math.sin(a)
        out += [fx, fy, t.x * fy - t.y * fx]
    return out


def scaled_norm(layout, v) -> np.ndarray:
    length = max(abs(t.x) for t in layout.thrusters)
    return np.linalg.norm(np.asarray(v) * [1.0, 1.0, 1.0 / length], axis=-1)
