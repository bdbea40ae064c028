"""The AHP-K cost model against a hand calculation (the paper's eqs. 1–5, Table 1)."""
from __future__ import annotations

import numpy as np
import pytest

from shipid.mooring.costs import CostModel


def test_one_hour_at_bollard_pull_by_hand():
    model = CostModel()
    # one 4 MW unit at its bollard pull for an hour, logged at 1 Hz
    t = np.arange(0.0, 3600.0, 0.05)
    power = model.power(np.full_like(t, 696.61e3))
    assert power[0] == pytest.approx(4.0e6)
    energy = model.energy(t, power)
    assert energy == pytest.approx(4.0e6 * 3600.0)
    out = model.account(energy)
    mdo_t = 4.0e6 * 3600.0 / (42.7e6 * 0.3) / 1000.0          # eq. 2: 1.124 t
    assert out["mdo_t"] == pytest.approx(mdo_t)
    assert out["cost_usd"] == pytest.approx(mdo_t * 520.0)     # eq. 5
    assert out["co2_t"] == pytest.approx(mdo_t * 3.17)         # eq. 3
    assert out["nox_kg"] == pytest.approx(mdo_t * 50.0)        # eq. 4


def test_power_laws_and_the_log_mask():
    lin, mom = CostModel(), CostModel(power_law="momentum")
    half = 0.5 * 696.61e3
    assert lin.power(half) == pytest.approx(2.0e6)
    assert mom.power(half) == pytest.approx(4.0e6 * 0.5**1.5)   # less power at part thrust than the linear law
    t = np.arange(0.0, 10.0, 0.05)
    assert lin.energy(t, np.ones_like(t), mask=t >= 5.0) == pytest.approx(5.0)
    with pytest.raises(ValueError):
        CostModel(power_law="cubic")
