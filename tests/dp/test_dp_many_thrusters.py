"""A layout of eight thrusters (six azimuths with DNV interaction sectors, two tunnels): the loop
builds, keeps station, survives an azimuth failure it learns of, and never pushes into a sector."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from shipid.dp import DPScenario, DPSimulator, Failure
from shipid.thrusters import load_thrusters
from shipid.vessel import load_vessel

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="module")
def eight():
    return DPSimulator(load_vessel(ROOT / "models" / "container_son_nomoto_lagrangian.vessel.json"),
                       load_thrusters(Path(__file__).parent / "data" / "eight_thrusters.toml"))


def test_eight_thrusters_keep_station_through_an_azimuth_failure(eight):
    sc = DPScenario(duration=1800.0, wind_speed=15.0, wind_dir_deg=40.0, hs=3.0, tp=9.0, wave_dir_deg=40.0,
                    current_speed=0.6, current_dir_deg=40.0, failures=(Failure("AZ2", 900.0),))
    run = eight.run(sc, keep=True)
    res, s = run.result, run.stats
    assert run.timing["loops"] == 2                     # intact allocation, then the one without AZ2
    assert not s["drift_off"] and s["max_R"] < 1.5 * eight.options.excursion and s["sigma_R"] < 3.0, s
    after = res.t >= 900.0
    assert np.all(res["T_AZ2"][after] == 0.0) and np.abs(res["T_AZ2"][~after]).max() > 1e3
    assert np.all(res["P_AZ2"][after] == 0.0)
    for t in eight.layout.thrusters:
        if t.kind != "azimuth":
            continue
        direction = np.mod(res[f"alpha_{t.name}"] + np.where(res[f"T_{t.name}"] < 0, np.pi, 0.0), 2 * np.pi)
        pushing = np.abs(res[f"T_{t.name}"]) > 1.0
        for a, b, *_ in eight.thrusters.sectors.get(t.name, []):
            inside = (np.mod(direction - a, 2 * np.pi) > 1e-6) & (np.mod(direction - a, 2 * np.pi) < (b - a) - 1e-6)
            # (sectors protecting the failed AZ2 are lifted after the failure: checked before it)
            assert not np.any(inside & pushing & ~after), (t.name, a, b)
