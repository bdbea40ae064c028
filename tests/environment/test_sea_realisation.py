"""Sea realisations: discretisation, reproducibility, Hs and peak of the realised elevation,
chunked evaluation, no repetition, and the slow-drift factor (mean 1, difference frequencies only)."""
from __future__ import annotations

import numpy as np
import pytest
from scipy import signal
from scipy.integrate import quad

from shipid.environment.seastate import WaveComponents, default_omega_range, sea_components
from shipid.environment.spectra import wave_spectrum

HS, TP = 4.0, 10.0
WP = 2 * np.pi / TP
T_3H = np.arange(0.0, 3 * 3600.0, 0.5)


@pytest.fixture(scope="module")
def sea():
    comp = sea_components(HS, TP, gamma=3.3, seed=1)
    return comp, comp.elevation(T_3H), comp.slow_drift_factor(T_3H)


def _band_power(x, dt, lo, hi):
    p = np.abs(np.fft.rfft(x - x.mean())) ** 2
    w = 2 * np.pi * np.fft.rfftfreq(x.size, dt)
    return p[(w >= lo) & (w <= hi)].sum(), p.sum()


def test_same_seed_same_sea_other_seed_other_sea():
    a, b, c = (sea_components(HS, TP, seed=s) for s in (7, 7, 8))
    for name in ("omega", "amplitude", "phase"):
        np.testing.assert_array_equal(getattr(a, name), getattr(b, name))
    assert not np.allclose(a.phase, c.phase) and not np.allclose(a.omega, c.omega)
    t = np.linspace(0, 100, 11)
    assert not np.allclose(a.elevation(t), c.elevation(t))


def test_one_random_frequency_per_band_and_amplitudes_from_the_spectrum():
    n = 80
    comp = sea_components(HS, TP, spectrum="pm", n=n, seed=3)
    lo, hi = default_omega_range(TP)
    dw = (hi - lo) / n
    band = np.floor((comp.omega - lo) / dw)
    np.testing.assert_array_equal(band, np.arange(n))
    position = (comp.omega - lo) / dw - band
    assert position.std() > 0.2                 # spread inside the bands, not on a regular grid
    np.testing.assert_allclose(comp.amplitude, np.sqrt(2 * wave_spectrum("pm", comp.omega, HS, TP) * dw), rtol=1e-14)
    assert np.all((comp.phase >= 0) & (comp.phase < 2 * np.pi))


@pytest.mark.parametrize("kind, gamma", [("pm", None), ("jonswap", 1.0), ("jonswap", 3.3), ("jonswap", 5.0)])
@pytest.mark.parametrize("tp", [6.0, 14.0])
def test_default_range_holds_99_percent_of_m0(kind, gamma, tp):
    lo, hi = default_omega_range(tp)
    s = lambda w: float(wave_spectrum(kind, w, 3.0, tp, gamma))  # noqa: E731
    wp = 2 * np.pi / tp
    inside = quad(s, lo, hi, points=[wp], limit=400)[0]
    total = inside + quad(s, 1e-3, lo, limit=400)[0] + quad(s, hi, 100 * wp, limit=400)[0]
    assert inside / total >= 0.99


def test_realised_hs_from_the_elevation_variance(sea):
    comp, zeta, _ = sea
    assert 4 * zeta.std() == pytest.approx(HS, rel=0.03)
    assert comp.hs == pytest.approx(HS, rel=0.03)
    assert zeta.mean() == pytest.approx(0.0, abs=0.02 * HS)


@pytest.mark.parametrize("seed", [0, 5])
def test_realised_hs_for_other_seeds_and_pm(seed):
    comp = sea_components(2.0, 7.0, spectrum="pm", seed=seed)
    assert 4 * comp.elevation(T_3H).std() == pytest.approx(2.0, rel=0.03)


def test_spectral_peak_of_the_elevation_is_near_omega_p(sea):
    _, zeta, _ = sea
    f, p = signal.welch(zeta, fs=2.0, nperseg=4096)
    assert 2 * np.pi * f[np.argmax(p)] == pytest.approx(WP, rel=0.06)


def test_chunked_evaluation_equals_whole(sea):
    comp, zeta, factor = sea
    for size in (6000, 777, 1):
        cuts = range(0, 2000 * size if size == 1 else T_3H.size, size)
        stop = min(T_3H.size, cuts[-1] + size)
        chunk_zeta = np.concatenate([comp.elevation(T_3H[i:i + size]) for i in cuts])
        chunk_factor = np.concatenate([comp.slow_drift_factor(T_3H[i:i + size]) for i in cuts])
        np.testing.assert_allclose(chunk_zeta, zeta[:stop], rtol=0, atol=1e-12)
        np.testing.assert_allclose(chunk_factor, factor[:stop], rtol=0, atol=1e-12)
    assert comp.elevation(T_3H[1234]) == pytest.approx(zeta[1234], abs=1e-12)   # a scalar time


def test_elevation_and_drift_factor_equal_the_separate_calls(sea):
    comp, zeta, factor = sea
    t = T_3H[:5000]
    both = comp.elevation_and_drift_factor(t)
    np.testing.assert_allclose(both[0], zeta[:5000], atol=1e-12)
    np.testing.assert_allclose(both[1], factor[:5000], atol=1e-12)
    two_d = comp.elevation(t.reshape(50, 100))
    assert two_d.shape == (50, 100)
    np.testing.assert_allclose(two_d.ravel(), zeta[:5000], atol=1e-12)


def test_randomised_frequencies_do_not_repeat_with_period_two_pi_over_d_omega():
    n = 60
    lo, hi = default_omega_range(TP)
    dw = (hi - lo) / n
    period = 2 * np.pi / dw
    t = np.arange(0.0, 1500.0, 0.5)
    jittered = sea_components(HS, TP, n=n, seed=2)
    regular = WaveComponents(lo + (np.arange(n) + 0.5) * dw, jittered.amplitude, jittered.phase)
    # on a regular grid the envelope repeats exactly after 2π/Δω ...
    np.testing.assert_allclose(regular.slow_drift_factor(t + period), regular.slow_drift_factor(t), atol=1e-8)
    # ... with one random frequency per band it does not
    a, b = jittered.slow_drift_factor(t), jittered.slow_drift_factor(t + period)
    assert abs(np.corrcoef(a, b)[0, 1]) < 0.5


def test_slow_drift_factor_has_mean_one(sea):
    _, _, factor = sea
    assert np.all(factor >= 0)
    assert factor.mean() == pytest.approx(1.0, abs=0.03)
    for seed in (11, 12):
        assert sea_components(2.0, 8.0, seed=seed).slow_drift_factor(T_3H).mean() == pytest.approx(1.0, abs=0.03)


def test_slow_drift_factor_is_the_difference_frequency_part_of_zeta_squared(sea):
    comp, zeta, factor = sea
    dt = 0.5
    z2 = zeta ** 2 / comp.m0
    # ζ²/m0 − factor is the sum-frequency part: nothing below ω_p/2 ...
    low_rest, _ = _band_power(z2 - factor, dt, 0.0, 0.5 * WP)
    low_z2, _ = _band_power(z2, dt, 0.0, 0.5 * WP)
    assert low_rest < 1e-4 * low_z2
    # ... and the factor keeps (almost) nothing of ζ²'s sum-frequency peak at 2ω_p
    near_2wp_factor, total_factor = _band_power(factor, dt, 1.7 * WP, 2.3 * WP)
    near_2wp_z2, total_z2 = _band_power(z2, dt, 1.7 * WP, 2.3 * WP)
    assert near_2wp_z2 > 0.2 * total_z2
    assert near_2wp_factor < 0.05 * near_2wp_z2
    assert near_2wp_factor < 0.03 * total_factor


def test_calm_sea():
    comp = sea_components(0.0, 8.0)
    t = np.linspace(0, 50, 7)
    np.testing.assert_array_equal(comp.elevation(t), 0.0)
    np.testing.assert_array_equal(comp.slow_drift_factor(t), 1.0)


def test_callable_spectrum_and_explicit_range():
    comp = sea_components(0.0, 9.0, spectrum=lambda w: np.where(np.abs(w - 0.7) < 0.05, 1.0, 0.0), n=200,
                          omega_range=(0.5, 0.9))
    assert comp.m0 == pytest.approx(0.1, rel=0.05)      # ∫S dω = 1.0 × 0.1 rad/s
    assert comp.omega.min() >= 0.5 and comp.omega.max() <= 0.9


def test_bad_arguments():
    with pytest.raises(ValueError, match="at least one"):
        sea_components(HS, TP, n=0)
    with pytest.raises(ValueError, match="omega_range"):
        sea_components(HS, TP, omega_range=(1.0, 0.5))
    with pytest.raises(ValueError, match="unknown wave spectrum"):
        sea_components(HS, TP, spectrum="ochi")
    with pytest.raises(ValueError, match="same length"):
        WaveComponents([1.0, 2.0], [1.0], [0.0, 0.0])
    with pytest.raises(ValueError, match="finite"):
        sea_components(HS, TP).elevation([0.0, np.nan])
