"""Fixtures for the capability tests: layouts, hull data and a small fake vessel (the lead's Vessel API)."""
from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pytest

from shipid.environment.hull import resolve_hull
from shipid.thrusters import load_thrusters, parse_thrusters

ROOT = Path(__file__).resolve().parents[2]
CONTAINER_THRUSTERS = ROOT / "pipelines" / "container_thrusters.toml"


@dataclass(frozen=True)
class FakeParticulars:
    name: str = "fake"
    L: float = 175.0
    B: float = 25.4
    T: float = 8.5
    displacement: float = 21222.0
    rho: float = 1025.0
    g: float = 9.81
    hull: dict = field(default_factory=dict)


class FakeVessel:
    """Cross-flow drag hull: X = −½ρ·B·T·0.1·u|u|, Y = −½ρ·L·T·0.7·v|v|, N = 0.05·L·Y (N, N·m)."""

    model_kind = "lagrangian"
    dofs = ("X", "Y", "N")

    def __init__(self, valid=True):
        self.particulars = FakeParticulars()
        self.valid_at_low_speed = valid

    def forces(self, nu, phi=0.0, nudot=None, delta=None, thrust=None):
        nu = np.asarray(nu, float)
        p = self.particulars
        q = 0.5 * p.rho
        x = -q * p.B * p.T * 0.1 * nu[..., 0] * np.abs(nu[..., 0])
        y = -q * p.L * p.T * 0.7 * nu[..., 1] * np.abs(nu[..., 1])
        return np.stack([x, y, np.zeros_like(x), 0.05 * p.L * y], axis=-1)


@pytest.fixture
def container_layout():
    return load_thrusters(CONTAINER_THRUSTERS)


@pytest.fixture
def container_hull(container_layout):
    return resolve_hull(None, container_layout.hull, CONTAINER_THRUSTERS)


def symmetric_layout_dict():
    """Port–starboard symmetric layout: tunnels on the centreline, azimuths at ±y."""
    return {
        "settings": {"interaction": "dnv"},
        "thruster": [
            {"name": "BT1", "kind": "tunnel", "x": 60.0, "y": 0.0, "max_thrust": 2.0e5, "group": "A"},
            {"name": "BT2", "kind": "tunnel", "x": 55.0, "y": 0.0, "max_thrust": 2.0e5, "group": "B"},
            {"name": "AZP", "kind": "azimuth", "x": -60.0, "y": -5.0, "max_thrust": 4.0e5, "diameter": 3.0, "group": "A"},
            {"name": "AZS", "kind": "azimuth", "x": -60.0, "y": 5.0, "max_thrust": 4.0e5, "diameter": 3.0, "group": "B"},
        ],
        "hull": {"L": 140.0, "B": 22.0, "T": 7.0, "frontal_wind_area": 400.0, "lateral_wind_area": 1800.0,
                 "x_lateral_wind": 0.0, "lateral_underwater_area": 950.0, "x_lateral_underwater": 0.0,
                 "Los": 142.0, "x_Los": 0.0, "bow_angle_deg": 20.0, "aft_waterplane_area": 1300.0},
    }


@pytest.fixture
def symmetric_layout():
    return parse_thrusters(symmetric_layout_dict(), file="symmetric.toml")


@pytest.fixture
def symmetric_hull(symmetric_layout):
    return resolve_hull(None, symmetric_layout.hull)
