"""Environmental loads: DNV-ST-0111 Level 1 worked values, frame conversion and signs."""
import math

import numpy as np
import pytest

from shipid.environment import DnvCurrent, DnvWaveDrift, DnvWind, ModelCurrent, PaperWaveDrift, hs_from_wind
from shipid.environment.hull import resolve_hull
from shipid.errors import InputError

from conftest import FakeVessel

WORKED = resolve_hull(None, {"B": 18.0, "L": 80.0, "Los": 86.0, "x_Los": -1.0, "bow_angle_deg": math.degrees(0.4),
                             "aft_waterplane_area": 648.0})


@pytest.mark.parametrize("deg, fx, fy, mz", [
    (0, -18752.48, 0.0, 0.0), (90, -3424.59, 155807.13, -423795.39),
    (135, 13367.27, 110172.28, -631287.15), (180, 20434.60, 0.0, 0.0)])
def test_dnv_drift_worked_values(deg, fx, fy, mz):
    # reference values are in DNV's frame (y to port, yaw counter-clockwise): body Y = −Fy, N = −Mz
    x, y, n = DnvWaveDrift.from_hull(WORKED).load(np.radians(deg), 2.0, 3.5)
    assert x == pytest.approx(fx, abs=0.01)
    assert -y == pytest.approx(fy, abs=0.01)
    assert -n == pytest.approx(mz, abs=0.01)


def test_dnv_drift_worked_values_long_period():
    loads = DnvWaveDrift.from_hull(WORKED).load(np.radians([0.0, 90.0]), 4.0, 10.0)
    assert loads[0, 0] == pytest.approx(-27034.28, abs=0.01)
    assert -loads[1, 1] == pytest.approx(138411.52, abs=0.01)
    assert -loads[1, 2] == pytest.approx(-376479.34, abs=0.01)


def test_dnv_wind_and_current_formulas():
    hull = resolve_hull(None, {"L": 100.0, "B": 20.0, "T": 6.0, "frontal_wind_area": 300.0, "lateral_wind_area": 1200.0,
                               "x_lateral_wind": -4.0, "lateral_underwater_area": 580.0, "x_lateral_underwater": 1.0})
    wind, cur = DnvWind.from_hull(hull), DnvCurrent.from_hull(hull)
    q = 0.5 * 1.226 * 20.0 ** 2
    head, beam = wind.load(np.radians([0.0, 90.0]), np.array([20.0, 20.0]))
    assert head[0] == pytest.approx(-0.7 * q * 300.0)                      # pushed aft
    assert beam[1] == pytest.approx(-0.9 * q * 1200.0)                     # from starboard: pushed to port (−y)
    # lever x_L + 0.3(1 − 2·dir/π)·Lpp = −4 at the beam; N = x·Y in the body frame
    assert beam[2] == pytest.approx(-4.0 * beam[1])
    qc = 0.5 * 1026.0 * 1.5 ** 2
    c45 = cur.load(np.radians(45.0), 1.5)
    assert c45[0] == pytest.approx(-0.07 * qc * 20 * 6 * math.cos(math.pi / 4))
    assert c45[1] == pytest.approx(-0.6 * qc * 580 * math.sin(math.pi / 4))
    lever = 1.0 + min(max(0.4 * (1 - 2 * 0.25), -0.2), 0.25) * 100.0
    assert c45[2] == pytest.approx(lever * c45[1])


def test_port_and_starboard_mirror():
    hull = resolve_hull(None, {"L": 100.0, "B": 20.0, "T": 6.0, "frontal_wind_area": 300.0, "lateral_wind_area": 1200.0,
                               "x_lateral_wind": -4.0})
    w = DnvWind.from_hull(hull).unit(np.radians([60.0, 300.0]))
    assert w[0, 0] == pytest.approx(w[1, 0])
    assert w[0, 1] == pytest.approx(-w[1, 1])
    assert w[0, 2] == pytest.approx(-w[1, 2])


def test_model_current_sign_and_refusal():
    vessel = FakeVessel()
    cur = ModelCurrent(vessel)
    ahead, stbd = cur.load(np.radians([0.0, 90.0]), np.array([1.0, 1.0]))
    assert ahead[0] < 0 and abs(ahead[1]) < 1e-9        # current from ahead pushes the hull aft
    assert stbd[1] < 0                                   # current from starboard pushes it to port
    with pytest.raises(InputError, match="DNV-ST-0111"):
        ModelCurrent(FakeVessel(valid=False))


def test_paper_drift_and_wind_sea():
    hull = resolve_hull(None, {"L": 100.0, "B": 20.0})
    drift = PaperWaveDrift.from_hull(hull)
    x = drift.load(np.array([0.0]), np.array([3.0]))[0, 0]
    assert x == pytest.approx(-0.5 * 1025 * 9.81 * 20.0 * 9.0 / 8.0)    # eq. (6): ½ρgB·Hs²/8
    assert hs_from_wind(10.0) == pytest.approx(0.21 * 100 / 9.81)


def test_missing_hull_quantity_is_named():
    with pytest.raises(InputError, match="lateral_wind_area"):
        DnvWind.from_hull(resolve_hull(None, {"L": 100.0, "frontal_wind_area": 300.0}))
