"""Constant signals get exactly zero accelerations, and static runs typed as repeated rows count once."""
from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from shipid.data import read_campaign, write_campaign_csv
from shipid.data.derivatives import derive_accelerations

VESSEL = {"name": "constant test hull", "L": 7.0, "B": 1.0, "T": 0.4, "displacement": 1.5, "rho": 1000.0, "g": 9.81,
          "mass": 1500.0, "Ix": 60.0, "Iz": 4000.0, "xG": 0.0, "zG": -0.05, "GM": 0.05, "U0": 8.0}
U_DRIFT = float(np.hypot(7.97, 1.3))


def _series(noisy_forces=True):
    """A static drift run typed as 120 samples (u = 7.97 m/s, v = 1.3 m/s) and a pure sway run at u = 7.97 m/s."""
    t = np.arange(0.0, 12.0, 0.1)
    rng = np.random.default_rng(3)
    noise = rng.standard_normal(len(t)) if noisy_forces else 0.0
    drift = pd.DataFrame({"run": "D", "t": t, "u": 7.97, "v": 1.3, "r": 0.0,
                          "X": -150.0 + noise, "Y": 900.0 + 5 * noise, "N": -300.0 + 2 * noise})
    sway = pd.DataFrame({"run": "S", "t": t, "u": 7.97, "v": 0.4 * np.sin(1.5 * t), "r": 0.0,
                         "X": -150.0, "Y": 50 * np.sin(1.5 * t), "N": 20 * np.cos(1.5 * t)})
    runs = pd.DataFrame({"run": ["D", "S"], "test_type": ["static_drift", "pure_sway"], "U": [U_DRIFT, 7.97],
                         "beta_deg": [np.degrees(np.arctan2(-1.3, 7.97)), np.nan], "omega": [np.nan, 1.5]})
    return runs, pd.concat([drift, sway], ignore_index=True)


def test_the_filter_alone_leaves_round_off_on_a_constant():
    """Why the rule exists: the Savitzky-Golay derivative of u = 7.97 m/s is not 0 in floating point."""
    from scipy.signal import savgol_filter

    assert np.abs(savgol_filter(np.full(120, 7.97), 11, 3, deriv=1, delta=0.1)).max() > 0


def test_constant_velocities_get_exactly_zero_accelerations(tmp_path):
    runs, samples = _series(noisy_forces=True)          # noisy forces: not copies of one row, so not collapsed
    c = read_campaign(write_campaign_csv(tmp_path / "c", VESSEL, runs, samples))
    drift = c.samples[c.samples.run == "D"]
    assert len(drift) == 120 and not c.is_static("D")
    assert (drift[["udot", "vdot", "pdot", "rdot"]].to_numpy() == 0.0).all()
    assert c.acceleration_source["D"] == "constant"
    sway = c.samples[c.samples.run == "S"]
    assert (sway["udot"].to_numpy() == 0.0).all()       # u constant in a harmonic run: exactly 0 too
    t = sway["t"].to_numpy()
    assert np.allclose(sway["vdot"], 0.6 * np.cos(1.5 * t), atol=1e-8)  # the moving signal is still derived
    assert c.acceleration_source["S"] == "harmonic"


def test_constancy_is_relative_to_the_signal_scale():
    """Jitter of 1e-12 relative on u = 7.97 m/s is constant; a 1e-6 relative ramp on a 1e-4 m/s signal is not."""
    t = np.arange(0.0, 5.0, 0.1)
    samples = pd.DataFrame({"run": "A", "t": t, "u": 7.97 * (1 + 1e-12 * np.sin(7 * t)), "v": 1e-4 * (1 + 1e-3 * t),
                            "r": 0.0})
    runs = pd.DataFrame({"test_type": ["static_drift"], "U": [7.97]}, index=pd.Index(["A"], name="run"))
    out, sources = derive_accelerations(samples.copy(), runs)
    assert (out["udot"].to_numpy() == 0.0).all()
    # v varies by 5e-7 m/s against its scale U = 7.97 m/s: 6e-8 relative, far above round-off: derived
    assert np.allclose(out["vdot"].to_numpy(), 1e-7, rtol=1e-3) and sources["A"] == "savgol"
    small = samples.assign(u=1e-9 * (1 + 1e-3 * t), v=0.0)
    out, sources = derive_accelerations(small, runs.assign(U=1e-9))
    assert np.allclose(out["udot"].to_numpy(), 1e-12, rtol=1e-3)  # a tiny scale is still a scale


@pytest.mark.parametrize("write", ["csv", "hdf5"])
def test_repeated_rows_collapse_to_one_sample_with_a_note(tmp_path, write):
    from shipid.data import write_campaign_hdf5

    runs, samples = _series(noisy_forces=False)
    path = (write_campaign_csv(tmp_path / "c", VESSEL, runs, samples) if write == "csv"
            else write_campaign_hdf5(tmp_path / "c.h5", VESSEL, runs, samples))
    c = read_campaign(path)
    counts = c.samples.groupby("run").size()
    assert counts["D"] == 1 and counts["S"] == 120             # n_obs of D now counts the run, not 120 copies
    assert c.is_static("D") and not c.is_static("S") and c.static_runs == ["D"]
    assert c.acceleration_source["D"] == "static"
    assert c.samples.loc[c.samples.run == "D", "u"].item() == 7.97
    assert len(c.notes) == 1 and "collapsed" in c.notes[0] and "D" in c.notes[0]
    assert "collapsed" in c.describe()


def test_runs_that_differ_in_one_value_are_not_collapsed(tmp_path):
    runs, samples = _series(noisy_forces=False)
    samples.loc[5, "N"] = -300.0001
    c = read_campaign(write_campaign_csv(tmp_path / "c", VESSEL, runs, samples))
    assert c.samples.groupby("run").size()["D"] == 120 and not c.notes and not c.is_static("D")
