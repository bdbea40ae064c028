"""Newman's slowly varying drift: the square form against the direct double sum, its mean, its sign."""
from __future__ import annotations

import numpy as np
import pytest

from shipid.environment.seastate import WaveComponents, newman_drift, sea_components


def _small_sea():
    rng = np.random.default_rng(42)
    return WaveComponents(np.array([0.45, 0.62, 0.70, 0.91, 1.13, 1.40]), rng.uniform(0.2, 1.5, 6),
                          rng.uniform(0, 2 * np.pi, 6))


def _double_sum(comp, t, T):
    """F(t) = Σ_j Σ_k A_j A_k T_jk cos((ω_j − ω_k)t + ε_j − ε_k), T_jk = ½ s_j s_k (σ_j + σ_k)."""
    s, sg = np.sqrt(np.abs(T)), np.sign(T)
    tjk = 0.5 * np.outer(s, s) * (sg[:, None] + sg[None, :])
    theta = np.multiply.outer(t, comp.omega) + comp.phase
    diff = theta[:, :, None] - theta[:, None, :]
    return np.einsum("j,k,jk,tjk->t", comp.amplitude, comp.amplitude, tjk, np.cos(diff))


@pytest.mark.parametrize("signs", ["positive", "negative", "mixed"])
def test_square_form_equals_the_double_sum(signs):
    comp = _small_sea()
    T = np.array([3.0e4, 5.0e4, 8.0e4, 1.2e5, 9.0e4, 6.0e4])
    if signs == "negative":
        T = -T
    elif signs == "mixed":
        T = T * np.array([1, -1, 1, 1, -1, 1])
    t = np.linspace(0.0, 900.0, 301)
    np.testing.assert_allclose(newman_drift(comp, t, T), _double_sum(comp, t, T), rtol=1e-10,
                               atol=1e-10 * np.abs(T).max())


def test_same_sign_transfer_uses_the_geometric_mean():
    comp = _small_sea()
    T = np.array([1.0, 4.0, 9.0, 2.0, 3.0, 5.0])
    t = np.array([0.0, 10.0, 123.4])
    theta = np.multiply.outer(t, comp.omega) + comp.phase
    direct = np.zeros_like(t)
    for j in range(comp.n):
        for k in range(comp.n):
            direct += comp.amplitude[j] * comp.amplitude[k] * np.sqrt(T[j] * T[k]) * np.cos(theta[:, j] - theta[:, k])
    np.testing.assert_allclose(newman_drift(comp, t, T), direct, rtol=1e-12)


def test_mean_is_sum_of_a_squared_times_t():
    comp = _small_sea()
    T = np.array([3.0e4, -5.0e4, 8.0e4, 1.2e5, 9.0e4, 6.0e4])
    t = np.arange(0.0, 40000.0, 0.5)
    expected = np.sum(comp.amplitude ** 2 * T)
    # every cross term averages to zero over a record ≫ 2π/min|ω_j − ω_k|
    assert newman_drift(comp, t, T).mean() == pytest.approx(expected, rel=0.01)


def test_regular_wave_gives_the_mean_drift_t_a_squared():
    comp = WaveComponents([0.8], [1.7], [0.3])
    np.testing.assert_allclose(newman_drift(comp, np.linspace(0, 100, 9), [2.0e5]), 2.0e5 * 1.7 ** 2, rtol=1e-14)


def test_constant_transfer_is_mean_drift_times_slow_drift_factor():
    comp = sea_components(5.0, 11.0, seed=4)
    t = np.arange(0.0, 2000.0, 0.25)
    T = 7.5e4
    mean_drift = np.sum(comp.amplitude ** 2) * T
    np.testing.assert_allclose(newman_drift(comp, t, np.full(comp.n, T)), mean_drift * comp.slow_drift_factor(t),
                               rtol=1e-12)


def test_columns_are_dofs_and_sign_is_kept():
    comp = sea_components(3.0, 9.0, n=40, seed=9)
    t = np.arange(0.0, 600.0, 0.5)
    T = np.column_stack([np.linspace(1e4, 3e4, 40), -np.linspace(2e4, 1e4, 40), np.linspace(-1e4, 1e4, 40)])
    F = newman_drift(comp, t, T)
    assert F.shape == (t.size, 3)
    for k in range(3):
        np.testing.assert_allclose(F[:, k], newman_drift(comp, t, T[:, k]), rtol=1e-12, atol=1e-9)
    assert np.all(F[:, 0] >= 0) and np.all(F[:, 1] <= 0)
    np.testing.assert_allclose(F[:, 1], -newman_drift(comp, t, -T[:, 1]), rtol=1e-12)


def test_chunked_equals_whole():
    comp = sea_components(3.0, 9.0, seed=2)
    T = np.column_stack([np.linspace(1e4, 3e4, comp.n), np.linspace(-1e4, 1e4, comp.n)])
    t = np.arange(0.0, 3600.0, 0.1)
    whole = newman_drift(comp, t, T)
    chunks = np.concatenate([newman_drift(comp, t[i:i + 6000], T) for i in range(0, t.size, 6000)])
    np.testing.assert_allclose(chunks, whole, rtol=0, atol=1e-12 * np.abs(whole).max())


def test_transfer_shape_is_checked():
    with pytest.raises(ValueError, match="transfer must have shape"):
        newman_drift(_small_sea(), [0.0], np.ones(5))
