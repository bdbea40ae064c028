"""Wave-frequency motion: the simple RAO model's limits, signs and symmetry; applying RAOs to a sea."""
from __future__ import annotations

import numpy as np
import pytest

from shipid.environment.rao import RAOTable, SimpleRAO, wave_frequency_motion
from shipid.environment.seastate import WaveComponents, sea_components

G = 9.81
HULL = SimpleRAO(L=100.0, B=20.0, T=6.0)


def _regular(omega=0.5, amplitude=1.3):
    return WaveComponents([omega], [amplitude], [0.0])


def test_long_wave_limits():
    w = np.array([1e-3])
    k = w[0] ** 2 / G
    for beta in np.radians([0, 30, 60, 90, 135, 180, 250]):
        H = HULL.transfer(w, beta)[0]
        assert abs(H[0]) == pytest.approx(abs(np.cos(beta)), abs=1e-6)
        assert abs(H[1]) == pytest.approx(abs(np.sin(beta)), abs=1e-6)
        assert H[2].real == pytest.approx(-k * np.sin(beta) * np.cos(beta), rel=1e-5, abs=1e-15)


def test_head_seas_move_the_hull_along_minus_x_at_the_crest():
    omega, a = 0.5, 1.3
    t = np.linspace(0.0, 30.0, 301)
    motion = wave_frequency_motion(_regular(omega, a), HULL, 0.0, t)
    gain = abs(HULL.transfer([omega], 0.0)[0, 0])
    np.testing.assert_allclose(motion[:, 0], -a * gain * np.sin(omega * t), atol=1e-12)
    np.testing.assert_allclose(motion[:, 1:], 0.0, atol=1e-12)
    velocity_at_crest = (motion[1, 0] - motion[0, 0]) / (t[1] - t[0])
    assert velocity_at_crest < 0


def test_waves_from_starboard_move_the_hull_to_port_at_the_crest():
    omega, a = 0.4, 2.0
    t = np.linspace(0.0, 30.0, 301)
    motion = wave_frequency_motion(_regular(omega, a), HULL, np.pi / 2, t)
    gain = abs(HULL.transfer([omega], np.pi / 2)[0, 1])
    np.testing.assert_allclose(motion[:, 1], -a * gain * np.sin(omega * t), atol=1e-12)
    np.testing.assert_allclose(motion[:, [0, 2]], 0.0, atol=1e-12)   # no surge, no yaw in beam seas


@pytest.mark.parametrize("beta_deg", [20.0, 45.0, 120.0, 160.0])
def test_mirror_symmetry(beta_deg):
    comp = sea_components(3.0, 9.0, n=50, seed=5)
    t = np.arange(0.0, 300.0, 0.5)
    plus = wave_frequency_motion(comp, HULL, np.radians(beta_deg), t)
    minus = wave_frequency_motion(comp, HULL, -np.radians(beta_deg), t)
    np.testing.assert_allclose(minus[:, 0], plus[:, 0], atol=1e-12)
    np.testing.assert_allclose(minus[:, 1:], -plus[:, 1:], atol=1e-12)
    assert np.abs(plus[:, 2]).max() > 1e-4     # quartering seas do yaw the hull


def test_yaw_is_the_lengthwise_slope_of_the_sway_displacement():
    beta, L, B, T = np.radians(40.0), 100.0, 20.0, 6.0
    x = np.linspace(-L / 2, L / 2, 20001)
    for omega in (0.3, 0.6, 0.9):
        k = omega ** 2 / G
        sway_field = 1j * np.sin(beta) * np.exp(1j * k * x * np.cos(beta))       # per unit amplitude
        slope = np.trapezoid(x * sway_field, x) / np.trapezoid(x ** 2, x)       # least-squares rotation
        beam = np.sinc(k * B * np.sin(beta) / 2 / np.pi)
        depth = (1 - np.exp(-k * T)) / (k * T)
        H = SimpleRAO(L, B, T).transfer([omega], beta)[0]
        assert H[2] == pytest.approx(slope * beam * depth, rel=1e-6)


def test_short_waves_are_averaged_out():
    omega = np.sqrt(G * 40.0 / 100.0)          # kL = 40
    H = HULL.transfer([omega], np.radians(30.0))[0]
    assert np.all(np.abs(H[:2]) < 0.1) and abs(H[2]) < 0.01


def test_unit_rao_reproduces_the_elevation_and_a_phase_lead_shifts_it():
    comp = sea_components(2.0, 8.0, n=40, seed=1)
    t = np.arange(0.0, 200.0, 0.5)
    omega = np.array([0.1, 5.0])
    direction = np.radians([0.0, 90.0, 180.0])
    shape = (2, 3, 3)
    amp = np.ones(shape)
    phase = np.zeros(shape)
    phase[..., 1] = np.pi / 2                  # sway leads the crest by 90°
    amp[..., 2] = 0.5
    table = RAOTable(omega, direction, amp, phase, mirror=False)
    motion = wave_frequency_motion(comp, table, np.radians(45.0), t)
    np.testing.assert_allclose(motion[:, 0], comp.elevation(t), atol=1e-12)
    lead = -np.sum(comp.amplitude * np.sin(np.multiply.outer(t, comp.omega) + comp.phase), axis=1)
    np.testing.assert_allclose(motion[:, 1], lead, atol=1e-12)
    np.testing.assert_allclose(motion[:, 2], 0.5 * comp.elevation(t), atol=1e-12)


def test_roll_column_when_the_table_has_roll():
    omega = np.array([0.2, 0.6, 1.2])
    direction = np.radians([0.0, 90.0, 180.0])
    amp = np.random.default_rng(0).uniform(0, 1, (3, 3, 4))
    table = RAOTable(omega, direction, amp, np.zeros_like(amp), dofs=("surge", "sway", "yaw", "roll"))
    motion = wave_frequency_motion(sea_components(2.0, 8.0, n=20), table, 1.0, np.arange(10.0))
    assert motion.shape == (10, 4)


def test_table_interpolation_and_port_mirror():
    omega = np.array([0.3, 0.6])
    direction = np.radians([0.0, 90.0, 180.0])
    amp = np.zeros((2, 3, 3))
    amp[:, 1, 1] = [0.9, 0.5]                  # sway in beam seas
    amp[:, 0, 0] = [1.0, 0.4]                  # surge in head seas
    table = RAOTable(omega, direction, amp, np.zeros_like(amp))
    H = table.transfer([0.3, 0.45, 0.6, 0.1, 2.0], np.pi / 2)
    np.testing.assert_allclose(H[:, 1].real, [0.9, 0.7, 0.5, 0.9, 0.5])     # linear in ω, ends held
    np.testing.assert_allclose(table.transfer([0.3], -np.pi / 2)[0, 1], -0.9)   # mirrored to port
    np.testing.assert_allclose(table.transfer([0.3], np.pi / 4)[0, :2], [0.5, 0.45])   # halfway 0°–90°
    np.testing.assert_allclose(table.transfer([0.3], np.radians(-45.0))[0, :2], [0.5, -0.45])


def test_periodic_interpolation_across_north():
    omega = np.array([0.3, 0.6])
    direction = np.radians(np.arange(0.0, 360.0, 30.0))
    amp = np.zeros((2, 12, 3))
    amp[:, 0, 0] = 1.0                         # 0°
    amp[:, -1, 0] = 0.4                        # 330°
    table = RAOTable(omega, direction, amp, np.zeros_like(amp))
    assert table.transfer([0.4], np.radians(345.0))[0, 0].real == pytest.approx(0.7)
    assert table.transfer([0.4], np.radians(-15.0))[0, 0].real == pytest.approx(0.7)


def test_chunked_equals_whole():
    comp = sea_components(3.0, 9.0, seed=8)
    t = np.arange(0.0, 3600.0, 0.1)
    whole = wave_frequency_motion(comp, HULL, 0.7, t)
    chunks = np.concatenate([wave_frequency_motion(comp, HULL, 0.7, t[i:i + 6000]) for i in range(0, t.size, 6000)])
    np.testing.assert_allclose(chunks, whole, rtol=0, atol=1e-12)


def test_simple_rao_rejects_bad_dimensions():
    with pytest.raises(ValueError, match="B must be > 0"):
        SimpleRAO(100.0, 0.0, 5.0)
