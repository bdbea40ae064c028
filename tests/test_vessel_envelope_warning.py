"""Vessel.forces warns outside the validity envelope of the fitting data (shipid.envelope)."""
from __future__ import annotations

import warnings
from pathlib import Path

import numpy as np
import pytest

from shipid.envelope import EnvelopeGuard
from shipid.vessel import EnvelopeWarning, NoModelError, load_vessel, particulars_vessel

MODELS = Path(__file__).resolve().parents[1] / "models"
CONTAINER_LAGRANGIAN = MODELS / "container_son_nomoto_lagrangian.vessel.json"   # 4 DOF, valid at low speed
CONTAINER_ABKOWITZ = MODELS / "container_son_nomoto_abkowitz.vessel.json"       # 4 DOF, not valid at low speed
KVLCC2_ABKOWITZ = MODELS / "kvlcc2_static_abkowitz.vessel.json"                 # 3 DOF, static table


def _inside(vessel, n=200, seed=0):
    """States well inside the envelope: U in the covered range, v', r' at half the covered magnitude."""
    env, L = vessel.envelope, vessel.particulars.L
    rng = np.random.default_rng(seed)
    U = rng.uniform(*env["U"], n)
    vp = rng.uniform(-0.5, 0.5, n) * max(map(abs, env["v_prime"]))
    rp = rng.uniform(-0.5, 0.5, n) * max(map(abs, env["r_prime"]))
    return np.column_stack([U * np.sqrt(1 - vp**2), U * vp, np.zeros(n), rp * U / L])


def _envelope_warnings(call):
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        call()
    return [w for w in caught if issubclass(w.category, EnvelopeWarning)]


@pytest.mark.parametrize("path", [CONTAINER_LAGRANGIAN, CONTAINER_ABKOWITZ, KVLCC2_ABKOWITZ])
def test_inside_the_envelope_no_warning(path):
    vessel = load_vessel(path)
    delta = 0.5 * max(map(abs, vessel.envelope["delta"]))
    assert _envelope_warnings(lambda: vessel.forces(_inside(vessel), phi=0.0, delta=delta)) == []
    assert not vessel._envelope.warned


def test_speed_above_the_range_names_the_quantity_range_and_worst_value():
    vessel = load_vessel(CONTAINER_LAGRANGIAN)
    nu = _inside(vessel, n=100)
    nu[:10, :] = [12.0, 0.0, 0.0, 0.0]       # 10 % of the samples at 12 m/s, the data reach 8.6 m/s
    found = _envelope_warnings(lambda: vessel.forces(nu))
    assert len(found) == 1
    text = str(found[0].message)
    assert "speed U" in text and "12" in text and "8.596" in text and "10 % of 100 samples" in text
    assert str(CONTAINER_LAGRANGIAN) in text                       # names the file
    (finding,) = found[0].message.findings
    assert finding.quantity == "U" and finding.side == "above" and finding.worst == pytest.approx(12.0, rel=1e-3)
    assert finding.fraction == pytest.approx(0.10)
    assert found[0].filename == __file__                           # points at the caller, not at shipid


def test_one_warning_per_call_lists_every_quantity_outside():
    vessel = load_vessel(CONTAINER_LAGRANGIAN)
    nu = _inside(vessel, n=50)
    U = np.hypot(nu[:, 0], nu[:, 1])
    nu[0, 3] = 2.0 * 0.6023 * U[0] / vessel.particulars.L        # r' twice the covered 0.602
    found = _envelope_warnings(lambda: vessel.forces(nu, phi=0.5, delta=np.deg2rad(35.0)))
    assert len(found) == 1
    quantities = {f.quantity for f in found[0].message.findings}
    assert quantities == {"r_prime", "phi", "delta"}
    text = str(found[0].message)
    assert "yaw rate |r'|" in text and "heel |φ|" in text and "rudder angle |δ|" in text and "35°" in text


def test_above_and_below_in_one_call_are_both_said():
    vessel = load_vessel(CONTAINER_ABKOWITZ)
    found = _envelope_warnings(lambda: vessel.forces(np.array([[0.5, 0.0, 0.0, 0.0], [12.0, 0.0, 0.0, 0.0]])))
    assert [f.quantity for f in found[0].message.findings] == ["U", "low_speed"]
    assert [f.fraction for f in found[0].message.findings] == [0.5, 0.5]


def test_within_the_tolerance_no_warning():
    """U 4 % of the range above U_max, |δ| 8 % beyond the covered angle: inside the tolerances."""
    vessel = load_vessel(CONTAINER_LAGRANGIAN)
    lo, hi = vessel.envelope["U"]
    nu = np.array([[hi + 0.04 * (hi - lo), 0.0, 0.0, 0.0]])
    assert _envelope_warnings(lambda: vessel.forces(nu, delta=1.08 * vessel.envelope["delta"][1])) == []


def test_low_speed_warns_only_for_a_model_not_valid_there():
    slow = np.array([[0.3, 0.05, 0.0, 0.001]])
    abkowitz = load_vessel(CONTAINER_ABKOWITZ)
    found = _envelope_warnings(lambda: abkowitz.forces(slow))
    assert len(found) == 1 and "not valid at low speed" in str(found[0].message)
    (finding,) = found[0].message.findings
    assert finding.quantity == "low_speed" and finding.side == "below" and finding.worst == pytest.approx(np.hypot(0.3, 0.05))
    # the Lagrangian model is valid at low speed; its prime ratios are not checked as U -> 0 either
    lagrangian = load_vessel(CONTAINER_LAGRANGIAN)
    assert _envelope_warnings(lambda: lagrangian.forces(slow)) == []


def test_said_once_per_vessel_and_quantity_and_can_be_skipped():
    vessel = load_vessel(CONTAINER_LAGRANGIAN)
    fast = np.array([[12.0, 0.0, 0.0, 0.0]])
    assert _envelope_warnings(lambda: vessel.forces(fast, check_envelope=False)) == []
    assert len(_envelope_warnings(lambda: vessel.forces(fast))) == 1
    assert _envelope_warnings(lambda: [vessel.forces(fast) for _ in range(100)]) == []   # a hot loop: no flood
    found = _envelope_warnings(lambda: vessel.forces(fast, phi=0.6))                  # a new quantity: said
    assert [f.quantity for f in found[0].message.findings] == ["phi"]
    assert len(_envelope_warnings(lambda: load_vessel(CONTAINER_LAGRANGIAN).forces(fast))) == 1   # another instance


def test_three_dof_model_ignores_roll_it_does_not_model():
    """kvlcc2 is 3 DOF: its envelope has p and φ at [0, 0]; the model does not depend on them, so no warning."""
    vessel = load_vessel(KVLCC2_ABKOWITZ)
    assert "K" not in vessel.dofs and vessel.envelope["phi"] == [0.0, 0.0]
    nu = _inside(vessel, n=20)
    nu[:, 2] = 0.2
    assert _envelope_warnings(lambda: vessel.forces(nu, phi=0.3)) == []
    # but drift beyond the static table's |v'| = 0.5 is
    beta = np.deg2rad(50.0)
    U = vessel.envelope["U"][1]
    found = _envelope_warnings(lambda: vessel.forces(np.array([U * np.cos(beta), U * np.sin(beta), 0.0, 0.0])))
    assert [f.quantity for f in found[0].message.findings] == ["v_prime"]
    assert found[0].message.findings[0].worst == pytest.approx(np.sin(beta))


def test_a_quantity_never_varied_warns_when_the_model_depends_on_it():
    vessel = load_vessel(CONTAINER_LAGRANGIAN)
    vessel.envelope = dict(vessel.envelope, delta=[0.0, 0.0])        # as if the campaign had no rudder tests
    found = _envelope_warnings(lambda: vessel.forces(_inside(vessel, n=5), delta=0.1))
    assert [f.quantity for f in found[0].message.findings] == ["delta"]
    assert "never varied" in str(found[0].message)


def test_particulars_only_vessel_has_no_forces_and_no_envelope_warning():
    vessel = particulars_vessel("PSV 80", 80.0, 18.0, 6.0, 6200.0)
    with warnings.catch_warnings():
        warnings.simplefilter("error", EnvelopeWarning)
        with pytest.raises(NoModelError):
            vessel.forces(np.array([30.0, 0.0, 0.0, 0.0]))
    assert EnvelopeGuard().findings(vessel, _kinematics(np.array([[30.0, 0.0, 0.0, 0.0]])), 0.0, None) == []


def test_a_vessel_without_envelope_ranges_is_not_checked():
    vessel = load_vessel(CONTAINER_LAGRANGIAN)
    vessel.envelope = {"valid_at_low_speed": True}                   # an old file without ranges
    assert _envelope_warnings(lambda: vessel.forces(np.array([50.0, 10.0, 1.0, 1.0]), phi=1.0, delta=1.0)) == []


def test_forces_of_campaign_checks_the_campaign(container_campaign):
    vessel = load_vessel(KVLCC2_ABKOWITZ)                             # container runs at 2.5 to 8.6 m/s
    found = _envelope_warnings(lambda: vessel.forces_of_campaign(container_campaign))
    assert "U" in {f.quantity for f in found[0].message.findings}


def _kinematics(nu):
    from shipid.models.base import Kinematics

    return Kinematics(u=nu[:, 0], v=nu[:, 1], p=nu[:, 2], r=nu[:, 3])
