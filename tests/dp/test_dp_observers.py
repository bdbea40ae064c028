"""The DP observers: the EKF and the passive observer find a known bias and filter the wave motion."""
from __future__ import annotations

import numpy as np
import pytest

from shipid.dp import DPOptions, DPScenario


@pytest.mark.parametrize("observer", ["ekf", "passive"])
def test_observer_converges_on_a_known_bias(dp_sim, observer):
    """A steady current is a bias force the observer must find: in calm air and sea, with no feed-forward,
    the estimated bias (earth frame) settles on the current load the hull model gives at the set-point."""
    sim = dp_sim.with_options(observer=observer, wind_feed_forward=False, warm_start=False)
    sc = DPScenario(current_speed=0.8, current_dir_deg=40.0, heading_deg=30.0, duration=2400.0)
    res = sim.run(sc, keep=True, stop_on_drift_off=False).result
    late = res.t > 1800.0
    # the side current heels the 4-DOF hull (about 1°) and the heel changes its yaw moment by ~10 %: the bias
    # is the current load on the hull as it floats, at the heel the run settles at (zero speed over ground)
    th = np.deg2rad(sc.current_dir_deg)
    nu_r = np.array([sc.current_speed * np.cos(th), sc.current_speed * np.sin(th), 0.0, 0.0])
    heel = float(np.mean(res["phi"][late]))
    true_body = sim.vessel.forces(nu_r, phi=heel)[[0, 1, 3]]
    assert np.allclose(sim.mean_load(sc), sim.vessel.forces(nu_r)[[0, 1, 3]])      # upright: the set-point load
    c, s = np.cos(sc.heading), np.sin(sc.heading)
    true_earth = np.array([c * true_body[0] - s * true_body[1], s * true_body[0] + c * true_body[1], true_body[2]])
    est = np.array([res["bias_x"][late].mean(), res["bias_y"][late].mean(), res["bias_n"][late].mean()])
    scale = np.abs(true_earth[:2]).max()
    assert np.abs(est[:2] - true_earth[:2]).max() < 0.05 * scale, (est, true_earth)
    assert abs(est[2] - true_earth[2]) < 0.05 * abs(true_earth[2]) + 0.01 * scale * 50


@pytest.mark.parametrize("observer", ["passive", "ekf"])
def test_observers_filter_the_wave_frequency_motion(dp_sim, observer):
    """Beam seas: the position reference carries the hull's wave-frequency sway; the estimate that reaches
    the controller keeps < 5 % of its power in the wave band, and (with a constant mean drift, the bias
    the model knows how to follow) tracks the true low-frequency position to a fraction of the WF motion."""
    from scipy.signal import welch

    sim = dp_sim.with_options(observer=observer)
    sc = DPScenario(hs=2.0, tp=12.0, wave_dir_deg=90.0, duration=1800.0, position_noise=0.05, slow_drift=False)
    res = sim.run(sc, keep=True).result
    k = res.t > 600
    wf = res["y_meas"][k] - res["y"][k]                 # what the sensor adds: wave motion and noise
    err = res["y_hat"][k] - res["y"][k]                 # what reaches the controller
    assert np.std(wf) > 0.2, np.std(wf)                 # there is real wave-frequency motion to filter
    assert np.std(err) < 0.25 * np.std(wf), (np.std(err), np.std(wf))
    f, p_meas = welch(res["y_meas"][k], fs=10.0, nperseg=4096)
    _, p_hat = welch(res["y_hat"][k], fs=10.0, nperseg=4096)
    w0 = 2 * np.pi / sc.tp
    band = (2 * np.pi * f > 0.7 * w0) & (2 * np.pi * f < 1.5 * w0)
    assert p_hat[band].sum() < 0.05 * p_meas[band].sum()
