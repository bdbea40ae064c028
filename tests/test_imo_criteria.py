"""IMO MSC.137(76) 5.3 limits: the L/V-dependent overshoot limits at their boundaries, scope and statuses."""
from __future__ import annotations

import dataclasses
from types import SimpleNamespace

import pytest

from shipid.data.campaign import Particulars
from shipid.simulate.imo import first_overshoot_limit_deg, imo_criteria, second_overshoot_limit_deg


def _ship(L=175.0):
    return Particulars(name="test", L=L, B=25.0, T=8.5, displacement=21000.0, rho=1025.0, g=9.81, mass=2.1e7,
                       Ix=1e9, Iz=4e10, xG=0.0, zG=0.0, GM=1.0, U0=7.0)


def _zigzag(U, o1, o2, d=10.0):
    return SimpleNamespace(kind="zigzag", settings={"U": U, "delta_deg": d, "psi_switch_deg": d},
                           metrics={"overshoot_1_deg": o1, "overshoot_2_deg": o2, "initial_turning_m": 300.0})


def _turn(U, advance, tactical, rudder=35.0):
    return SimpleNamespace(kind="turning circle", settings={"U": U, "delta_deg": rudder},
                           metrics={"advance_m": advance, "tactical_diameter_m": tactical})


@pytest.mark.parametrize("LV, first, second", [
    (5.0, 10.0, 25.0), (9.999, 10.0, 25.0), (10.0, 10.0, 25.0), (20.0, 15.0, 32.5),
    (29.999, 5.0 + 0.5 * 29.999, 17.5 + 0.75 * 29.999), (30.0, 20.0, 40.0), (80.0, 20.0, 40.0),
])
def test_overshoot_limits_depend_on_L_over_V(LV, first, second):
    assert first_overshoot_limit_deg(LV) == pytest.approx(first)
    assert second_overshoot_limit_deg(LV) == pytest.approx(second)


def test_limits_are_continuous_at_the_boundaries():
    for LV in (10.0, 30.0):
        for f in (first_overshoot_limit_deg, second_overshoot_limit_deg):
            assert f(LV - 1e-9) == pytest.approx(f(LV), abs=1e-6)


def test_zigzag_checks_pass_and_fail_against_the_L_over_V_limit():
    ship = _ship(175.0)            # at 7 m/s: L/V = 25 s -> 17.5° and 36.25°
    checks = {c["criterion"]: c for c in imo_criteria(ship, _zigzag(7.0, 17.4, 36.3))}
    first, second = checks["10°/10° zigzag: first overshoot"], checks["10°/10° zigzag: second overshoot"]
    assert first["limit"] == pytest.approx(17.5) and first["status"] == "pass"
    assert second["limit"] == pytest.approx(36.25) and second["status"] == "fail"
    assert checks["initial turning ability"]["limit"] == pytest.approx(2.5 * 175.0)
    fast = {c["criterion"]: c for c in imo_criteria(ship, _zigzag(17.5, 10.5, 20.0))}   # L/V = 10 s
    assert fast["10°/10° zigzag: first overshoot"]["limit"] == pytest.approx(10.0)
    assert fast["10°/10° zigzag: first overshoot"]["status"] == "fail"


def test_twenty_twenty_and_turning_ability():
    ship = _ship(175.0)
    zz = imo_criteria(ship, _zigzag(7.0, 24.9, None, d=20.0))
    assert [c["criterion"] for c in zz] == ["20°/20° zigzag: first overshoot"] and zz[0]["status"] == "pass"
    assert zz[0]["limit"] == 25.0
    turn = {c["criterion"]: c for c in imo_criteria(ship, _turn(7.0, 4.5 * 175.0, 5.01 * 175.0))}
    assert turn["turning ability: advance"]["status"] == "pass"            # ≤ 4.5 L, the boundary included
    assert turn["turning ability: tactical diameter"]["status"] == "fail"
    small_rudder = imo_criteria(ship, _turn(7.0, 500.0, 600.0, rudder=20.0))
    assert all(c["status"] == "not evaluated" and "35°" in c["reason"] for c in small_rudder)


def test_short_ships_are_outside_the_scope_but_still_computed():
    ship = _ship(80.0)
    checks = imo_criteria(ship, _zigzag(5.0, 5.0, 30.0))
    assert checks and all(c["status"] == "not applicable" and "100 m" in c["reason"] for c in checks)
    first = next(c for c in checks if "first" in c["criterion"])
    assert first["limit"] == pytest.approx(5 + 0.5 * 16.0) and first["would_pass"] is True
    assert imo_criteria(dataclasses.replace(ship, L=100.0), _zigzag(5.0, 5.0, 30.0))[0]["status"] == "pass"


def test_not_reached_is_not_evaluated():
    checks = imo_criteria(_ship(), _zigzag(7.0, 4.0, None))
    second = next(c for c in checks if "second" in c["criterion"])
    assert second["status"] == "not evaluated" and "not reached" in second["reason"]
