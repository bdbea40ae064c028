"""The shared harmonic-sum kernel: both evaluations agree, match extended precision, and chunk."""
from __future__ import annotations

import numpy as np
import pytest

from shipid.environment import harmonics
from shipid.environment.harmonics import harmonic_sums

RNG = np.random.default_rng(0)
OMEGA = np.sort(RNG.uniform(0.3, 2.2, 100))
PHASE = RNG.uniform(0, 2 * np.pi, 100)
W = RNG.normal(size=(100, 3))


def _reference(t):
    L = np.longdouble
    theta = np.multiply.outer(np.asarray(t, L), OMEGA.astype(L)) + PHASE.astype(L)
    return (np.cos(theta) @ W.astype(L)).astype(float), (np.sin(theta) @ W.astype(L)).astype(float)


@pytest.mark.parametrize("t", [np.arange(6000) * 0.1 + 1e4,                       # regular: grid evaluation
                               np.sort(RNG.uniform(0.0, 1e4, 3000)),               # irregular: per sample
                               np.arange(-2000, 2000) * 0.05])
def test_matches_extended_precision(t):
    c, s = harmonic_sums(t, OMEGA, PHASE, W)
    rc, rs = _reference(t)
    # float64 time carries ~ω·t·1e-16 rad of rounding; with Σ|W| ≈ 80 that is ≲ 1e-10 here
    np.testing.assert_allclose(c, rc, rtol=0, atol=1e-10)
    np.testing.assert_allclose(s, rs, rtol=0, atol=1e-10)


def test_grid_and_per_sample_evaluations_agree_to_rounding(monkeypatch):
    t = np.arange(16000) * 0.1 + 5000.0
    grid = harmonic_sums(t, OMEGA, PHASE, W)
    original = harmonics._block_sums

    def per_sample(t, omega, phase, w, q):
        tau = np.floor(t / harmonics.ANCHOR_SPACING) * harmonics.ANCHOR_SPACING
        anchors, a_idx = np.unique(tau, return_inverse=True)
        a = np.multiply.outer(anchors, omega) + phase
        return harmonics._sample_sums(np.cos(a), np.sin(a), a_idx, t - tau, omega, w)

    monkeypatch.setattr(harmonics, "_block_sums", per_sample)
    sample = harmonic_sums(t, OMEGA, PHASE, W)
    monkeypatch.setattr(harmonics, "_block_sums", original)
    for a, b in zip(grid, sample):
        np.testing.assert_allclose(a, b, rtol=0, atol=1e-13)


def test_irregular_times_chunk_like_the_whole():
    t = np.sort(RNG.uniform(0.0, 1e4, 5000))
    whole = harmonic_sums(t, OMEGA, PHASE, W)[0]
    for size in (7, 1000):
        parts = np.concatenate([harmonic_sums(t[i:i + size], OMEGA, PHASE, W)[0] for i in range(0, t.size, size)])
        np.testing.assert_allclose(parts, whole, rtol=0, atol=1e-12)


def test_shapes_and_empty_inputs():
    t = np.arange(12.0).reshape(3, 4)
    c, s = harmonic_sums(t, OMEGA, PHASE, W[:, 0])
    assert c.shape == s.shape == (3, 4)
    c, s = harmonic_sums(t, OMEGA, PHASE, W, sines=False)
    assert c.shape == (3, 4, 3) and s is None
    c, _ = harmonic_sums(np.array([]), OMEGA, PHASE, W)
    assert c.shape == (0, 3)
    c, _ = harmonic_sums(1.5, np.array([]), np.array([]), np.zeros((0, 2)))
    np.testing.assert_array_equal(c, [0.0, 0.0])
