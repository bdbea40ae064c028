"""Wave spectra: Hs = 4√m0 by quadrature, known values, peak location, DNV's default γ."""
from __future__ import annotations

import warnings

import numpy as np
import pytest
from scipy.integrate import quad

from shipid.environment.spectra import dnv_default_gamma, jonswap, pierson_moskowitz, wave_spectrum


def _hs_by_quadrature(spectrum, tp, **kw):
    wp = 2 * np.pi / tp
    m0 = sum(quad(lambda w: float(spectrum(w, **kw)), lo, hi, limit=400)[0]
             for lo, hi in ((0.2 * wp, wp), (wp, 4 * wp), (4 * wp, 60 * wp)))
    return 4.0 * np.sqrt(m0)


@pytest.mark.parametrize("hs, tp", [(1.0, 5.0), (4.0, 10.0), (12.0, 16.0)])
def test_pm_holds_hs_exactly(hs, tp):
    assert _hs_by_quadrature(lambda w: pierson_moskowitz(w, hs, tp), tp) == pytest.approx(hs, rel=1e-6)


@pytest.mark.parametrize("gamma", [1.0, 2.0, 3.3, 5.0, None])
def test_jonswap_holds_hs_within_dnv_normalisation(gamma):
    hs, tp = 4.0, 9.0
    # A_γ = 1 − 0.287 ln γ is DNV's approximate normalisation: better than 0.5 % for 1 ≤ γ ≤ 5
    assert _hs_by_quadrature(lambda w: jonswap(w, hs, tp, gamma), tp) == pytest.approx(hs, rel=5e-3)


def test_pm_matches_the_487_1949_constants():
    hs, tp = 3.0, 8.0
    wp = 2 * np.pi / tp
    w = np.linspace(0.8 * wp, 4.0 * wp, 50)      # the rounded B = 1949 (1.25·(2π)⁴ = 1948.2) shows below
    mss = 487.0 * hs ** 2 / tp ** 4 * w ** -5 * np.exp(-1949.0 / tp ** 4 * w ** -4)
    np.testing.assert_allclose(pierson_moskowitz(w, hs, tp), mss, rtol=2e-3)


def test_known_values_at_the_peak():
    hs, tp = 4.0, 10.0
    wp = 2 * np.pi / tp
    s_pm = 5.0 / 16.0 * hs ** 2 / wp * np.exp(-1.25)
    assert pierson_moskowitz(wp, hs, tp) == pytest.approx(s_pm, rel=1e-12)
    assert s_pm == pytest.approx(2.2800, rel=1e-4)
    assert jonswap(wp, hs, tp, 3.3) == pytest.approx((1 - 0.287 * np.log(3.3)) * 3.3 * s_pm, rel=1e-12)


def test_jonswap_peak_width_sigma_is_007_below_and_009_above():
    hs, tp, gamma = 4.0, 10.0, 3.3
    wp = 2 * np.pi / tp
    a_gamma = 1 - 0.287 * np.log(gamma)
    for w in (wp * (1 - 0.07), wp * (1 + 0.09)):   # one σ from the peak on either side
        ratio = jonswap(w, hs, tp, gamma) / (a_gamma * pierson_moskowitz(w, hs, tp))
        assert ratio == pytest.approx(gamma ** np.exp(-0.5), rel=1e-12)


@pytest.mark.parametrize("kind, gamma", [("pm", None), ("jonswap", 1.0), ("jonswap", 3.3), ("jonswap", 7.0)])
def test_peak_is_at_omega_p(kind, gamma):
    tp = 11.0
    wp = 2 * np.pi / tp
    w = np.linspace(0.3 * wp, 3 * wp, 200001)
    peak = w[np.argmax(wave_spectrum(kind, w, 5.0, tp, gamma))]
    assert peak == pytest.approx(wp, abs=2 * (w[1] - w[0]))


def test_jonswap_with_gamma_one_is_pm():
    w = np.linspace(0.1, 4.0, 300)
    np.testing.assert_allclose(jonswap(w, 2.5, 7.0, 1.0), pierson_moskowitz(w, 2.5, 7.0), rtol=1e-14)


def test_dnv_default_gamma():
    assert dnv_default_gamma(9.0, 10.0) == 5.0                  # k = 3.33
    assert dnv_default_gamma(5.0, 10.0) == pytest.approx(np.exp(5.75 - 1.15 * 10 / np.sqrt(5)))
    assert dnv_default_gamma(1.0, 10.0) == 1.0                  # k = 10
    # continuous at both ends of the middle branch
    assert np.exp(5.75 - 1.15 * 3.6) == pytest.approx(5.0, rel=2e-3)
    assert dnv_default_gamma(4.0, 10.0) == pytest.approx(1.0)   # k = 5
    np.testing.assert_allclose(jonswap(0.7, 5.0, 10.0), jonswap(0.7, 5.0, 10.0, dnv_default_gamma(5.0, 10.0)))


def test_zero_and_negative_frequencies_give_zero_without_warnings():
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        s = wave_spectrum("jonswap", np.array([-1.0, 0.0, 1e-3, 0.05]), 4.0, 10.0)
    assert np.all(s == 0.0)


def test_bad_arguments():
    with pytest.raises(ValueError, match="unknown wave spectrum"):
        wave_spectrum("bretschneider2", 1.0, 1.0, 5.0)
    with pytest.raises(ValueError, match="Tp"):
        pierson_moskowitz(1.0, 1.0, 0.0)
    with pytest.raises(ValueError, match="gamma"):
        jonswap(1.0, 1.0, 5.0, 0.5)
