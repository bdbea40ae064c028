"""DNV-ST-0111 Table 3-1: η1 by actuator (thruster key ``actuator``), validated against kind and ducted."""
import copy

import pytest

from shipid.errors import ThrusterFileError
from shipid.thrusters import dnv, parse_thrusters

from conftest import symmetric_layout_dict


def _layout(**az):
    data = copy.deepcopy(symmetric_layout_dict())
    for t in data["thruster"]:
        t.pop("max_thrust")
        t.update(diameter=3.0, power_kw=2000.0)
        if t["kind"] == "azimuth":
            t.update(az)
    return parse_thrusters(data, file="a.toml")


@pytest.mark.parametrize("actuator, eta1", [("open", 800.0), ("pod", 800.0), ("shaft", 800.0), ("cycloidal", 900.0),
                                            ("contra_rotating", 950.0), ("ducted", 1200.0)])
def test_eta1_of_each_row(actuator, eta1):
    az = next(t for t in _layout(actuator=actuator).thrusters if t.name == "AZP")
    drive = {"pod": "pod", "cycloidal": "cycloidal", "shaft": "shaft"}.get(actuator, "azimuth")
    assert az.eta1_row == actuator
    assert az.dnv_nominal()[0] == pytest.approx(dnv.nominal_thrust(3.0, 2000.0, eta1, 1.0, dnv.ETA_M[drive]))


def test_defaults_are_unchanged():
    layout = _layout()
    az = next(t for t in layout.thrusters if t.name == "AZP")
    bt = next(t for t in layout.thrusters if t.name == "BT1")
    assert az.eta1_row == "open" and bt.eta1_row == "tunnel"
    assert next(t for t in _layout(ducted=True).thrusters if t.name == "AZP").eta1_row == "ducted"
    assert next(t for t in _layout(actuator="ducted").thrusters if t.name == "AZP").ducted is True
    assert next(t for t in _layout(actuator="pod", drive="azimuth").thrusters if t.name == "AZP").drive == "azimuth"


@pytest.mark.parametrize("kw, text", [({"actuator": "waterjet"}, "unknown actuator"), ({"actuator": "tunnel"}, "does not fit"),
                                      ({"actuator": "ducted", "ducted": False}, "ducted = false"),
                                      ({"actuator": "pod", "ducted": True}, "ducted = true")])
def test_inconsistent_actuators_are_refused(kw, text):
    with pytest.raises(ThrusterFileError, match=text) as err:
        _layout(**kw)
    assert err.value.column == "actuator" and "a.toml" in str(err.value)


def test_tunnel_must_be_tunnel():
    data = copy.deepcopy(symmetric_layout_dict())
    data["thruster"][0]["actuator"] = "open"
    with pytest.raises(ThrusterFileError, match="does not fit kind 'tunnel'"):
        parse_thrusters(data)
