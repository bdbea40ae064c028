"""Wind gust spectra: known values, variances by quadrature against closed forms, peaks, slopes."""
from __future__ import annotations

import numpy as np
import pytest
from scipy.integrate import quad
from scipy.special import gamma as G

from shipid.environment.spectra import mean_wind_at_height, wind_spectrum, wind_spectrum_omega


def _variance(kind, u0, z=10.0, lo=0.0, hi=np.inf, **kw):
    f = lambda x: float(wind_spectrum(kind, x, u0, z, **kw))  # noqa: E731
    points = [1e-4, 1e-3, 1e-2, 1e-1, 1.0]
    inside = [p for p in points if lo < p < hi]
    edges = [lo] + inside + [hi]
    return sum(quad(f, a, b, limit=400)[0] for a, b in zip(edges[:-1], edges[1:]))


def test_npd_known_values():
    u0, z = 20.0, 10.0
    s0 = 320.0 * (u0 / 10) ** 2
    assert wind_spectrum("npd", 0.0, u0) == pytest.approx(s0)
    f_knee = (u0 / 10) ** 0.75 / 172.0          # f̃ = 1
    assert wind_spectrum("npd", f_knee, u0) == pytest.approx(s0 / 2 ** (5 / (3 * 0.468)), rel=1e-12)
    assert wind_spectrum("npd", 0.0, u0, z=40.0) == pytest.approx(s0 * 4 ** 0.45)


@pytest.mark.parametrize("u0, z", [(10.0, 10.0), (20.0, 10.0), (30.0, 50.0)])
def test_npd_variance_matches_closed_form(u0, z):
    n = 0.468
    integral = G(1 + 1 / n) * G(2 / (3 * n)) / G(5 / (3 * n))      # ∫₀^∞ (1 + x^n)^(−5/(3n)) dx
    closed = 320 * (u0 / 10) ** 2 * (z / 10) ** 0.45 * integral / (172 * (z / 10) ** (2 / 3) * (u0 / 10) ** -0.75)
    assert _variance("npd", u0, z) == pytest.approx(closed, rel=1e-5)


def test_npd_inertial_subrange_slope():
    f = np.array([1e3, 1e4])                     # far above the knee the slope tends to −5/3
    s = wind_spectrum("npd", f, 20.0)
    assert np.log(s[1] / s[0]) / np.log(10.0) == pytest.approx(-5 / 3, abs=0.02)
    # and locally d ln S / d ln f = −(5/3)·x/(1 + x), x = f̃^n
    f0, h = 0.05, 1e-6
    x = (172 * f0 * 2 ** -0.75) ** 0.468
    s0, s1 = wind_spectrum("npd", np.array([f0, f0 * (1 + h)]), 20.0)
    assert np.log(s1 / s0) / np.log1p(h) == pytest.approx(-5 / 3 * x / (1 + x), rel=1e-5)


@pytest.mark.parametrize("z", [10.0, 20.0, 60.0])
def test_api_integrates_to_sigma_squared(z):
    u0 = 25.0
    uz = mean_wind_at_height(u0, z)
    intensity = 0.15 * (z / 20.0) ** (-0.125 if z <= 20 else -0.275)
    assert _variance("api", u0, z) == pytest.approx((intensity * uz) ** 2, rel=1e-5)
    fp = 0.025 * uz / z
    assert wind_spectrum("api", 0.0, u0, z) == pytest.approx((intensity * uz) ** 2 / fp)


def test_harris_variance_and_low_frequency_value():
    u0, kappa, length = 15.0, 0.0025, 1800.0
    closed = 4 * kappa * u0 ** 2 * 2 ** (-1 / 3) * np.sqrt(np.pi) * G(1 / 3) / (2 * G(5 / 6))
    assert _variance("harris", u0) == pytest.approx(closed, rel=1e-5)
    assert wind_spectrum("harris", 0.0, u0) == pytest.approx(4 * kappa * length * u0 / 2 ** (5 / 6))


def test_davenport_variance_and_peak_of_f_times_s():
    u0, kappa, length = 15.0, 0.0025, 1200.0
    assert _variance("davenport", u0) == pytest.approx(6 * kappa * u0 ** 2, rel=1e-5)
    f = np.geomspace(1e-4, 1.0, 400001)
    peak = f[np.argmax(f * wind_spectrum("davenport", f, u0))]
    assert peak == pytest.approx(np.sqrt(3) * u0 / length, rel=1e-3)   # x = √3


def test_harris_and_davenport_ignore_height():
    f = np.geomspace(1e-3, 1.0, 10)
    for kind in ("harris", "davenport"):
        np.testing.assert_array_equal(wind_spectrum(kind, f, 12.0, z=10.0), wind_spectrum(kind, f, 12.0, z=80.0))


@pytest.mark.parametrize("kind", ["npd", "api", "harris", "davenport"])
def test_omega_form_holds_the_same_variance(kind):
    u0 = 18.0
    in_f = _variance(kind, u0, lo=1e-4, hi=2.0)
    g = lambda w: float(wind_spectrum_omega(kind, w, u0))  # noqa: E731
    in_w = sum(quad(g, 2 * np.pi * a, 2 * np.pi * b, limit=400)[0]
               for a, b in ((1e-4, 1e-3), (1e-3, 1e-2), (1e-2, 1e-1), (1e-1, 2.0)))
    assert in_w == pytest.approx(in_f, rel=1e-6)


def test_mean_profile():
    assert mean_wind_at_height(20.0, 10.0) == 20.0
    c = 0.0573 * np.sqrt(1 + 0.148 * 20.0)
    assert mean_wind_at_height(20.0, 100.0) == pytest.approx(20.0 * (1 + c * np.log(10.0)))


def test_bad_arguments():
    with pytest.raises(ValueError, match="unknown wind spectrum"):
        wind_spectrum("kaimal", 0.1, 10.0)
    with pytest.raises(ValueError, match=">= 0 Hz"):
        wind_spectrum("npd", -0.1, 10.0)
    with pytest.raises(ValueError, match="parameter a"):
        wind_spectrum("api", 0.1, 10.0, a=0.5)
