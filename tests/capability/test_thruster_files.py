"""Bad thruster files give typed errors that name what is wrong."""
import copy

import pytest

from shipid.errors import InputError, ThrusterFileError
from shipid.thrusters import load_thrusters, parse_thrusters
from shipid.thrusters.cases import failure_cases

from conftest import symmetric_layout_dict


def _bad(mutate):
    data = copy.deepcopy(symmetric_layout_dict())
    mutate(data)
    return data


@pytest.mark.parametrize("mutate, column", [
    (lambda d: d["thruster"][0].update(colour="red"), "colour"),
    (lambda d: d["thruster"][0].pop("max_thrust"), "max_thrust"),
    (lambda d: d["thruster"][1].update(name="BT1"), "name"),
    (lambda d: d["thruster"][0].update(kind="jet"), "kind"),
    (lambda d: d["thruster"][2].update(forbidden_deg=[[10, 50], [40, 80]]), "forbidden_deg"),
    (lambda d: d["thruster"][0].update(forbidden_deg=[[10, 50]]), "forbidden_deg"),
    (lambda d: d["thruster"][0].update(rudder={"area": 10.0}), "rudder"),
    (lambda d: d["thruster"][0].update(x="forward"), "x"),
    (lambda d: d["thruster"][0].update(max_thrust=-5.0), "max_thrust"),
    (lambda d: d.update(extra={}), "extra"),
    (lambda d: d["settings"].update(interaction="magic"), "interaction"),
    (lambda d: d["thruster"][1].update(x=60.0, y=0.2), "x"),
])
def test_typed_errors(mutate, column):
    with pytest.raises(ThrusterFileError) as err:
        parse_thrusters(_bad(mutate), file="t.toml")
    assert err.value.column == column
    assert "t.toml" in str(err.value)


def test_no_yaw_moment_is_impossible():
    data = {"thruster": [{"name": "AZ", "kind": "azimuth", "x": 0.0, "y": 0.0, "max_thrust": 1e5}]}
    with pytest.raises(ThrusterFileError, match="yaw moment"):
        parse_thrusters(data)
    data = {"thruster": [{"name": "T1", "kind": "tunnel", "x": 10.0, "y": 0.0, "max_thrust": 1e5},
                         {"name": "P1", "kind": "propeller", "x": -10.0, "y": 0.0, "max_thrust": 1e5}]}
    with pytest.raises(ThrusterFileError, match="no combination"):
        parse_thrusters(data)


def test_file_level_errors(tmp_path):
    with pytest.raises(ThrusterFileError, match="not found"):
        load_thrusters(tmp_path / "missing.toml")
    bad = tmp_path / "bad.toml"
    bad.write_text("[[thruster]\nname = 1")
    with pytest.raises(ThrusterFileError, match="TOML"):
        load_thrusters(bad)
    assert issubclass(ThrusterFileError, InputError)


def test_failure_cases_cover_singles_and_groups(container_layout):
    names = [c.name for c in failure_cases(container_layout)]
    assert names[0] == "intact"
    assert {"fail BT1", "fail AZS", "fail group A", "fail group B"} <= set(names)
    group_a = next(c for c in failure_cases(container_layout) if c.name == "fail group A")
    assert group_a.failed == frozenset({"BT1", "AZP"})
