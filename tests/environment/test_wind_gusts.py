"""Gust realisations: mean and variance against the spectrum, reproducibility, chunking."""
from __future__ import annotations

import numpy as np
import pytest
from scipy.integrate import quad

from shipid.environment.gusts import GustRealisation
from shipid.environment.spectra import mean_wind_at_height, wind_spectrum

T_LONG = np.arange(0.0, 2.0e5, 0.5)       # ≫ the longest gust period the default range holds (~3 h)


def _spectrum_variance(kind, u0, z, lo, hi):
    edges = np.geomspace(lo, hi, 9)
    return sum(quad(lambda f: float(wind_spectrum(kind, f, u0, z)), a, b, limit=200)[0]
               for a, b in zip(edges[:-1], edges[1:]))


@pytest.mark.parametrize("kind", ["npd", "api", "harris", "davenport"])
def test_mean_and_variance_match_the_spectrum(kind):
    gust = GustRealisation(20.0, spectrum=kind, seed=3)
    v = gust.speed(T_LONG)
    assert gust.mean == pytest.approx(20.0)
    assert v.mean() == pytest.approx(20.0, abs=0.05)
    assert v.var() == pytest.approx(gust.variance, rel=0.03)
    assert gust.variance == pytest.approx(_spectrum_variance(kind, 20.0, 10.0, *gust.f_range), rel=0.05)


def test_npd_at_height_has_the_profile_mean():
    gust = GustRealisation(15.0, spectrum="npd", z=40.0, seed=1)
    assert gust.mean == pytest.approx(mean_wind_at_height(15.0, 40.0))
    assert gust.speed(T_LONG).mean() == pytest.approx(gust.mean, abs=0.05)
    assert gust.variance == pytest.approx(_spectrum_variance("npd", 15.0, 40.0, *gust.f_range), rel=0.05)


def test_log_bands_with_random_frequencies():
    gust = GustRealisation(10.0, n=50, seed=0, f_range=(1e-3, 1.0))
    edges = np.geomspace(1e-3, 1.0, 51)
    band = np.searchsorted(edges, gust.frequency, side="right") - 1
    np.testing.assert_array_equal(band, np.arange(50))
    np.testing.assert_allclose(gust.amplitude,
                               np.sqrt(2 * wind_spectrum("npd", gust.frequency, 10.0) * np.diff(edges)), rtol=1e-14)


def test_seeds():
    t = np.linspace(0.0, 600.0, 601)
    a, b, c = (GustRealisation(12.0, seed=s).speed(t) for s in (5, 5, 6))
    np.testing.assert_array_equal(a, b)
    assert not np.allclose(a, c)


def test_chunked_equals_whole():
    gust = GustRealisation(25.0, seed=2)
    t = np.arange(0.0, 3 * 3600.0, 0.1)
    whole = gust.speed(t)
    chunks = np.concatenate([gust.speed(t[i:i + 6000]) for i in range(0, t.size, 6000)])
    np.testing.assert_allclose(chunks, whole, rtol=0, atol=1e-12)
    assert gust.speed(t[777]) == pytest.approx(whole[777], abs=1e-12)


def test_calm_wind_and_bad_arguments():
    calm = GustRealisation(0.0)
    np.testing.assert_array_equal(calm.speed([0.0, 10.0]), 0.0)
    with pytest.raises(ValueError, match="unknown wind spectrum"):
        GustRealisation(10.0, spectrum="kaimal")
    with pytest.raises(ValueError, match="f_range"):
        GustRealisation(10.0, f_range=(0.0, 1.0))
