"""Weather cases in sequence: equal-power cross-fades keep the sea's energy; a linear fade loses half of
it mid-fade (the reason for the choice); slow drift and wind follow the cases."""
from __future__ import annotations

import numpy as np
import pytest

from shipid.environment.weather import WeatherCase, WeatherSequence, fade_weights


def _pair(fade, seed=0):
    cases = (WeatherCase(hs=3.0, wind=10.0, duration=20000.0), WeatherCase(hs=3.0, wind=15.0, duration=40000.0))
    return WeatherSequence(cases, transition=20000.0, n_components=200, seed=seed, fade=fade)


def test_equal_power_weights_sum_to_one_in_power():
    beta = np.linspace(0, 1, 101)
    ws, we = fade_weights(beta)
    assert np.allclose(ws**2 + we**2, 1.0)
    ls, le = fade_weights(beta, "linear")
    assert (ls**2 + le**2).min() == pytest.approx(0.5)


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_equal_power_cross_fade_keeps_the_energy_and_a_linear_one_loses_it(seed):
    """Two seas of the same Hs faded into each other over a long transition: in the middle of the fade
    the equal-power sequence keeps Hs, the linear one drops to Hs/√2."""
    t = np.arange(25000.0, 35000.0, 0.5)                   # the middle of the fade (β ≈ 0.25–0.75)
    m_ep = np.var(_pair("equal-power", seed).elevation(t))
    m_lin = np.var(_pair("linear", seed).elevation(t))
    m0 = (3.0 / 4.0) ** 2
    assert m_ep == pytest.approx(m0, rel=0.08)
    assert m_lin == pytest.approx(m0 * np.mean(fade_weights(np.linspace(0.25, 0.75, 50), "linear")[0] ** 2
                                              + fade_weights(np.linspace(0.25, 0.75, 50), "linear")[1] ** 2), rel=0.08)
    assert m_lin < 0.7 * m_ep


def test_cases_signals_and_windows():
    cases = (WeatherCase(hs=1.0, wind=5.0, duration=1000.0), WeatherCase(hs=4.0, wind=15.0, duration=1500.0, wave_dir_deg=30.0))
    seq = WeatherSequence(cases, transition=300.0, seed=3)
    assert seq.duration == 2500.0
    assert seq.wind(500.0) == 5.0 and seq.wind(1150.0) == pytest.approx(10.0) and seq.wind(2000.0) == 15.0
    assert bool(seq.in_transition(1100.0)) and not bool(seq.in_transition(1400.0))
    s, e = seq.drift_hs2(np.arange(1300.0, 2500.0, 0.1))
    assert np.all(s == 0.0) and np.mean(e) == pytest.approx(16.0, rel=0.35)   # Hs² = 16 on average, mean of a slow signal
    windows = seq.case_windows()
    assert windows[1][1] == 1300.0 and windows[1][2] == 2500.0
    _, d = seq.wave_directions(2000.0)
    assert d == pytest.approx(np.radians(30.0))
    # chunked evaluation is the whole one
    t = np.arange(0.0, 2500.0, 0.05)
    whole = seq.elevation(t)
    parts = np.concatenate([seq.elevation(c) for c in np.array_split(t, 7)])
    assert np.allclose(whole, parts, atol=1e-12)
