"""Shared fixtures of the DP simulator tests: the bundled container vessel and its thruster layout."""
from __future__ import annotations

from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
VESSEL = ROOT / "models" / "container_son_nomoto_lagrangian.vessel.json"
THRUSTERS = ROOT / "pipelines" / "container_thrusters.toml"


@pytest.fixture(scope="session")
def dp_sim():
    from shipid.dp import DPSimulator

    return DPSimulator.from_files(VESSEL, THRUSTERS)


@pytest.fixture(scope="session")
def dp_sim_ideal_thrusters():
    """Thrusters as capability sees them: no current, hull or thruster–thruster interaction losses."""
    from shipid.dp import DPOptions, DPSimulator

    return DPSimulator.from_files(VESSEL, THRUSTERS, DPOptions(thruster_effects=False))
