"""Thrusters outside the hull's extent are an error; the skeg rule's base line is the vessel's draught."""
import json

import pytest

from shipid.cli.main import main
from shipid.errors import ThrusterFileError
from shipid.thrusters import load_thrusters, parse_thrusters
from shipid.thrusters.cases import skeg_tables
from shipid.thrusters.layout import check_extent

from conftest import CONTAINER_THRUSTERS, ROOT, symmetric_layout_dict

CONTAINER = ROOT / "models" / "container_son_nomoto_lagrangian.vessel.json"


def _far_aft(tmp_path):
    text = CONTAINER_THRUSTERS.read_text().replace("x = -78.0\ny = -6.0", "x = -760.0\ny = -6.0")
    path = tmp_path / "far.toml"
    path.write_text(text)
    return path


def test_check_extent_names_the_thruster(tmp_path):
    layout = load_thrusters(_far_aft(tmp_path))
    with pytest.raises(ThrusterFileError) as err:
        check_extent(layout, 175.0, 25.4)
    assert "'AZP'" in str(err.value) and "-760" in str(err.value) and err.value.column == "x"
    assert err.value.file.endswith("far.toml") and err.value.row == 4
    warnings = check_extent(layout, 175.0, 25.4, force=True)
    assert len(warnings) == 1 and "AZP" in warnings[0]
    assert check_extent(load_thrusters(CONTAINER_THRUSTERS), 175.0, 25.4) == []
    layout = parse_thrusters(symmetric_layout_dict())                           # azimuths at y = ±5 m
    assert check_extent(layout, 140.0, 10.0) == []                              # 0.6·B = 6 m
    with pytest.raises(ThrusterFileError, match="'AZP'.*y = -5") as err:
        check_extent(layout, 140.0, 8.0)                                        # 0.6·B = 4.8 m
    assert err.value.column == "y"


def test_cli_refuses_a_thruster_outside_the_hull(tmp_path, capsys):
    out = tmp_path / "out"
    assert main(["capability", str(CONTAINER), "--thrusters", str(_far_aft(tmp_path)), "--method", "dnv-l1",
                 "-o", str(out)]) == 2
    assert "'AZP' lies outside the hull" in capsys.readouterr().err and not out.exists()


def _skeg_layout(z):
    data = symmetric_layout_dict()
    for t in data["thruster"]:
        if t["kind"] == "azimuth":
            t.update(ducted=True, z=z)
    data["skeg"] = [{"x": -55.0, "y": 0.0}]
    return parse_thrusters(data)


def test_skeg_rule_uses_the_vessels_draught():
    from dataclasses import replace

    layout = _skeg_layout(z=7.5)                         # [hull] T = 7: below the base line, no skeg loss
    az = next(t for t in layout.thrusters if t.name == "AZP")
    assert skeg_tables(layout, az) == []
    deeper = replace(layout, draught=9.0)                # the vessel's draught: 9 m, so the unit is above it
    assert skeg_tables(deeper, az)


def test_pipeline_sets_the_draught_from_the_vessel(tmp_path):
    from shipid.capability.options import validate_options
    from shipid.capability.pipeline import load_inputs as _load_inputs

    data = json.loads(CONTAINER.read_text())
    vessel = tmp_path / "v.vessel.json"
    vessel.write_text(json.dumps(data))
    opts, _ = validate_options({"vessel": str(vessel), "thrusters": str(CONTAINER_THRUSTERS), "method": "dnv-l1"})
    layout, _, hull, _ = _load_inputs(opts, tmp_path)
    assert layout.draught == 8.5 and hull.origin["T"].startswith("vessel particulars")
