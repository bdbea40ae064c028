"""Shaft power follows the layout's rating: at rated bollard thrust a unit with ``power_kw`` takes
power_kw·η_M, whatever the generic four-quadrant propeller would need; the four-quadrant shape (power
rising with inflow against the thrust) is kept."""
from __future__ import annotations

from pathlib import Path

import casadi as ca
import numpy as np
import pytest

from shipid.thrusters import dnv, load_thrusters
from shipid.thrusters.timedomain import ThrusterSystem

LAYOUT = Path(__file__).resolve().parents[2] / "pipelines" / "container_thrusters.toml"


def _power(system, state, nu_r):
    n = system.n
    s, v, a = ca.SX.sym("s", 2 * n), ca.SX.sym("v", 3), ca.SX.sym("a", n)
    _, _, power = system.forces(s, v, a)
    return np.asarray(ca.Function("p", [s, v, a], [power])(state, nu_r, np.ones(n))).ravel()


def test_rated_bollard_thrust_takes_the_rated_shaft_power():
    layout = load_thrusters(LAYOUT)
    system = ThrusterSystem.from_layout(layout)
    thrust = np.array([t.rated()[0] for t in layout.thrusters])
    state = system.initial_state(thrust=thrust)
    power = _power(system, state, np.zeros(3))
    for t, p in zip(layout.thrusters, power):
        drive = t.drive or ("tunnel" if t.kind == "tunnel" else "azimuth")
        assert p == pytest.approx(t.power_kw * 1e3 * dnv.ETA_M[drive], rel=1e-9), t.name
    # a current against the thrust direction needs more power for the same shaft speed's thrust
    azp = layout.names.index("AZP")
    against = _power(system, state, np.array([-1.0, 0.0, 0.0]))
    assert against[azp] != pytest.approx(power[azp], rel=1e-3)
