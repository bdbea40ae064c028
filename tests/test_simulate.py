"""Zigzag simulation with fitted models."""
from __future__ import annotations

import numpy as np
import pytest

from shipid.identify import fit_model
from shipid.models import model_for_campaign
from shipid.simulate import added_mass_matrix_of, zigzag


@pytest.fixture(scope="module")
def container_vessels(container_campaign):
    return {k: fit_model(container_campaign, model_for_campaign(k, container_campaign)).to_vessel() for k in ("lagrangian", "abkowitz")}


def test_zigzag_is_mirror_symmetric_and_models_agree(container_vessels):
    lag = container_vessels["lagrangian"]
    a = zigzag(lag, duration=600.0, dt=0.2)
    b = zigzag(lag, duration=600.0, dt=0.2, first=-1)
    assert np.allclose(a.signals["psi"], -b.signals["psi"], atol=1e-9)
    assert np.allclose(a.signals["phi"], -b.signals["phi"], atol=1e-9)
    over = a.overshoots_deg()
    assert len(over) >= 3 and all(0.5 < o < 20 for o in over)
    # the two models fitted to the same campaign steer alike (both fit the data to R² > 0.99)
    c = zigzag(container_vessels["abkowitz"], duration=600.0, dt=0.2)
    assert abs(c.overshoots_deg()[0] - over[0]) < 1.5
    frame = a.to_pandas()
    assert {"t", "psi_deg", "delta_deg", "phi_deg", "x", "y"} <= set(frame.columns)


def test_added_mass_matrix_of_lagrangian_is_symmetric(container_vessels):
    M = added_mass_matrix_of(container_vessels["lagrangian"], np.array([7.0, 0, 0, 0]))
    assert np.allclose(M, M.T, rtol=1e-9, atol=1e-9 * np.abs(M).max())
