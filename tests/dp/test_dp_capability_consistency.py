"""The DP simulator and the capability pipeline agree: a mean environment at 90 % of the capability limit
(the limiting wind speed, with its wind sea and the current) is held; at 130 % the vessel drifts off or
saturates persistently.  Like for like: the same load models (DNV wind, the paper's mean drift on a
wind sea Hs = 0.21 V²/g, current from the identified model), thrust without the time-domain losses
that capability does not model, no gusts, no slowly varying drift, no wave-frequency motion."""
from __future__ import annotations

import numpy as np
import pytest

from shipid.capability.limits import solve_polynomial
from shipid.dp import DPScenario
from shipid.environment import hs_from_wind, tp_from_hs_pm
from shipid.environment.assemble import build_environment
from shipid.thrusters.cases import Case

HEADINGS = (0.0, 60.0, 120.0)
CURRENT = 0.5


@pytest.fixture(scope="module")
def limits(dp_sim_ideal_thrusters):
    sim = dp_sim_ideal_thrusters
    env = build_environment(sim.hull, vessel=sim.vessel, wind="dnv", current="model", drift="paper", waves="wind-sea")
    theta = np.deg2rad(np.array(HEADINGS))
    _, _, v_in, _, _ = solve_polynomial(sim.layout, Case("intact"), "cppp", [env.path(theta, CURRENT)])
    return dict(zip(HEADINGS, v_in[0]))


def _mean_environment(direction, wind):
    hs = float(hs_from_wind(wind))
    return DPScenario(wind_speed=wind, wind_dir_deg=direction, gusts=None, current_speed=CURRENT,
                      current_dir_deg=direction, hs=hs, tp=float(tp_from_hs_pm(hs)), wave_dir_deg=direction,
                      slow_drift=False, wave_motion=False, duration=1500.0)


@pytest.mark.parametrize("direction", HEADINGS)
def test_ninety_percent_of_the_limit_is_held(dp_sim_ideal_thrusters, limits, direction):
    v_lim = limits[direction]
    assert 5.0 < v_lim < 60.0
    run = dp_sim_ideal_thrusters.run(_mean_environment(direction, 0.9 * v_lim))
    s = run.stats
    assert not s["drift_off"] and not s["persistent_saturation"], s
    assert s["mean_R"] < 0.5 * dp_sim_ideal_thrusters.options.excursion and s["max_abs_psi_deg"] < 2.0, s


@pytest.mark.parametrize("direction", HEADINGS)
def test_one_hundred_thirty_percent_of_the_limit_is_lost(dp_sim_ideal_thrusters, limits, direction):
    run = dp_sim_ideal_thrusters.run(_mean_environment(direction, 1.3 * limits[direction]))
    s = run.stats
    assert s["drift_off"] or s["persistent_saturation"], s
