"""The layout check tests the positive cone (each of ±X, ±Y, ±N can be pushed), not only the linear span."""
import pytest

from shipid.errors import ThrusterFileError
from shipid.thrusters import parse_thrusters


def _layout(az_extra=None, tunnels=1):
    az = {"name": "AZ", "kind": "azimuth", "x": -70.0, "y": 0.0, "max_thrust": 4e5, **(az_extra or {})}
    ts = [az] + [{"name": f"BT{k}", "kind": "tunnel", "x": 60.0 - 8 * k, "y": 0.0, "max_thrust": 2e5} for k in range(tunnels)]
    return {"settings": {"interaction": "none"}, "thruster": ts}


def test_full_azimuth_and_tunnel_pass():
    parse_thrusters(_layout())


def test_azimuth_that_cannot_push_astern_is_refused():
    with pytest.raises(ThrusterFileError, match="astern") as err:
        parse_thrusters(_layout({"forbidden_deg": [[0.0, 200.0]]}), file="lay.toml")
    assert err.value.file == "lay.toml" and err.value.column == "thruster"


def test_missing_starboard_push_is_named():
    # allowed thrust directions only between 180° and 360° (astern and to port) and no tunnel
    data = _layout({"forbidden_deg": [[0.0, 180.0]]}, tunnels=0)
    data["thruster"].append({"name": "AZ2", "kind": "azimuth", "x": 60.0, "y": 0.0, "max_thrust": 4e5,
                             "forbidden_deg": [[0.0, 180.0]]})
    with pytest.raises(ThrusterFileError, match="starboard"):
        parse_thrusters(data)


def test_almost_full_forbidden_sector_is_refused():
    with pytest.raises(ThrusterFileError, match="forbidden") as err:
        parse_thrusters(_layout({"forbidden_deg": [[0.0, 359.99]]}))
    assert err.value.column == "forbidden_deg"
