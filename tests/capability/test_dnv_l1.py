"""DNV-ST-0111 Level 1: notation logic, thrust formula, flushing rules, and the full method."""
import math

import numpy as np
import pytest

from shipid.capability import dnv_l1
from shipid.capability.loads import build_environment
from shipid.capability.sweep import CapabilityStudy, run_study
from shipid.thrusters import dnv

DIRS = np.arange(0.0, 360.0, 10.0)


def test_notation_matches_the_standards_example_logic():
    # App. A of the standard reports L1(9, 7, 5, 2): build per-heading numbers with those minima
    intact = np.full(DIRS.size, 10)
    intact[(DIRS <= 30) | (DIRS >= 330)] = 11
    intact[DIRS == 30] = 9              # the ±30° edges count as "bow"
    intact[DIRS == 90] = 7
    wcsf = np.full(DIRS.size, 8)
    wcsf[DIRS == 330] = 5
    wcsf[DIRS == 200] = 2
    wcsf[DIRS == 40] = 1 + 2            # outside the bow sector: only in D
    abcd = dnv_l1.notation(intact, wcsf, DIRS)
    assert abcd == (9, 7, 5, 2)
    assert dnv_l1.format_notation(abcd) == "DP capability-L1(9, 7, 5, 2)"


def test_notation_bow_sector_and_na():
    intact = np.full(DIRS.size, 8)
    intact[DIRS == 40] = 3              # just outside ±30°: not A
    assert dnv_l1.notation(intact, None, DIRS) == (8, 3, None, None)
    assert dnv_l1.format_notation((8, 3, None, None)) == "DP capability-L1(8, 3, NA, NA)"


def test_thrust_formula_and_tables():
    # T = η1·η2·(D·P·η_M)^(2/3): tunnel, broken inlet, D = 2.4 m, 1500 kW
    assert dnv.nominal_thrust(2.4, 1500.0, 900.0, 1.0, 0.93) == pytest.approx(900.0 * (2.4 * 1500 * 0.93) ** (2 / 3))
    assert dnv.ETA2_REVERSE[("cpp", True)] == 0.5
    assert math.degrees(dnv.working_flush_half_angle(3.0, 11.0)) == pytest.approx(20.44, abs=0.01)
    assert dnv.working_flush_half_angle(3.0, 46.0) is None
    for r, beta in ((1, 0.320), (2, 0.438), (3, 0.531), (4, 0.603), (6, 0.708)):
        assert dnv.dead_flush(1.0, r, ducted=False)[1] == pytest.approx(beta, abs=5e-4)
    # Lehn / ABS t = 1 − 0.75^((x/D)^(2/3)): 0.569 at x/D = 5 and 0.737 at 10 (the research note's
    # "0.47 / 0.70" examples do not follow from its own formula), rising towards 1 with the spacing
    assert dnv.lehn_inline(5.0, 1.0) == pytest.approx(0.569, abs=0.001)
    assert dnv.lehn_inline(10.0, 1.0) == pytest.approx(0.737, abs=0.001)
    assert 0.96 < dnv.lehn_inline(40.0, 1.0) < dnv.lehn_inline(80.0, 1.0) < 1.0
    assert float(dnv.lehn_steered(0.5, 0.0)) == 0.5 and float(dnv.lehn_steered(0.5, 60.0)) > 0.95
    assert 0.0 < float(dnv.ventilation_factor(4e5, 3.0, 6.0, -70.0, 170.0, 4.0, 7.0, 0.0)) <= 1.0


def test_dnv_l1_study_numbers_are_consistent(container_layout, container_hull):
    env = build_environment(container_hull, current="dnv", wind="dnv", drift="dnv", dynamic_factor=1.25)
    st = CapabilityStudy(container_layout, env, "dnv-l1", (), 30.0, True, 0.01, 60.0, 175.0, False)
    res = run_study(st, progress=False)
    cap = res.capability
    # the DP number is the Beaufort row below the limiting wind speed (both use the same balance)
    winds = dnv_l1.TABLE_2_1[:, 1]
    for _, r in cap.iterrows():
        n = int(r["dp_number"])
        assert winds[n] <= r["max_wind"] + 0.011
        if n < 11:
            assert r["max_wind"] < winds[n + 1] + 0.011
    a, b, c, d = res.summary["notation_abcd"]
    assert a >= b and c >= d and a >= c and b >= d
    assert res.summary["notation"].startswith("DP capability-L1(")
