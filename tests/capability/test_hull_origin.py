"""No silent hull inputs: every quantity's origin is recorded, printed and written; a [hull] that
disagrees with the vessel file by more than 5 % is an error unless --force."""
import json
import shutil

import pytest

from shipid.cli.main import main
from shipid.environment.hull import HullConflictError, resolve_hull
from shipid.errors import ThrusterFileError

from conftest import CONTAINER_THRUSTERS, FakeParticulars, ROOT

CONTAINER = ROOT / "models" / "container_son_nomoto_lagrangian.vessel.json"
MARINER = ROOT / "models" / "mariner_lagrangian.vessel.json"


def test_origin_of_every_value():
    table = {"L": 175.0, "B": 25.4, "frontal_wind_area": 450.0, "Los": 178.0}
    hull = resolve_hull(FakeParticulars(hull={"frontal_wind_area": 440.0}), table, "t.toml", vessel_file="v.vessel.json")
    assert hull.origin["L"].startswith("vessel particulars (v.vessel.json)") and "[hull] agrees" in hull.origin["L"]
    assert hull.origin["frontal_wind_area"].startswith("vessel particulars.hull (v.vessel.json)")
    assert "agrees to 2.2 %" in hull.origin["frontal_wind_area"]
    assert hull.origin["Los"] == "[hull] in t.toml" and hull.origin["rho_air"].startswith("default")
    assert hull.values["frontal_wind_area"] == 440.0                 # the vessel file wins
    prov = hull.provenance()
    assert prov["Los"] == {"value": 178.0, "unit": "m", "origin": "[hull] in t.toml"}
    text = hull.origin_text()
    assert "frontal_wind_area" in text and "178 m" in text


@pytest.mark.parametrize("table, column", [({"L": 160.0}, "L"), ({"frontal_wind_area": 560.0}, "frontal_wind_area"),
                                           ({"x_lateral_wind": 9.0 + 0.06 * 175.0}, "x_lateral_wind"),
                                           ({"wind_blocks": [{"area": 1.0}]}, "wind_blocks")])
def test_disagreement_beyond_5_percent_is_an_error(table, column):
    vessel = FakeParticulars(hull={"frontal_wind_area": 450.0, "x_lateral_wind": 9.0, "wind_blocks": [{"area": 2.0}]})
    with pytest.raises(HullConflictError) as err:
        resolve_hull(vessel, table, "t.toml")
    assert err.value.column == column and "t.toml" in str(err.value) and "--force" in err.value.expected
    assert isinstance(err.value, ThrusterFileError)
    hull = resolve_hull(vessel, table, "t.toml", force=True)
    assert [c.key for c in hull.conflicts] == [column]
    assert "overruled with --force" in hull.origin[column]


def test_x_positions_compare_against_the_length():
    vessel = FakeParticulars(hull={"x_lateral_wind": -5.0})           # 0.5 m off is 0.3 % of L, not 10 %
    assert resolve_hull(vessel, {"x_lateral_wind": -5.5}, "t.toml").values["x_lateral_wind"] == -5.0


def _run(argv):
    return main(["capability", *argv])


def test_mariner_with_the_container_thrusters_is_refused(tmp_path, capsys):
    out = tmp_path / "out"
    assert _run([str(MARINER), "--thrusters", str(CONTAINER_THRUSTERS), "--method", "dnv-l1", "--step", "90",
                 "-o", str(out)]) == 2
    err = capsys.readouterr().err
    assert "column 'L'" in err and "160.93" in err and "175" in err and "--force" in err
    assert not out.exists()


def test_force_accepts_and_records(tmp_path, capsys):
    out = tmp_path / "out"
    assert _run([str(MARINER), "--thrusters", str(CONTAINER_THRUSTERS), "--method", "dnv-l1", "--step", "90", "--force",
                 "-o", str(out)]) == 0
    err = capsys.readouterr().err
    assert "hull quantities and where each came from" in err and "CONFLICT accepted with --force" in err
    summary = json.loads((out / "summary.json").read_text())
    assert summary["hull"]["L"]["value"] == pytest.approx(160.93) and "overruled" in summary["hull"]["L"]["origin"]
    assert any("L:" in w for w in summary["forced"])
    assert "Hull quantities and where each came from" in (out / "report.html").read_text()


def test_copied_vessel_file_with_new_dimensions_is_not_silent(tmp_path, capsys):
    """The issue's case: a copy of the container file with L, B, T edited keeps the container's areas
    from particulars.hull; against the container's [hull] the dimensions now disagree: an error."""
    data = json.loads(CONTAINER.read_text())
    data["particulars"].update(L=120.0, B=20.0, T=6.0)
    vessel = tmp_path / "copy.vessel.json"
    vessel.write_text(json.dumps(data))
    out = tmp_path / "out"
    assert _run([str(vessel), "--thrusters", str(CONTAINER_THRUSTERS), "--method", "dnv-l1", "-o", str(out)]) == 2
    assert "disagrees with the vessel file" in capsys.readouterr().err and not out.exists()


def test_pipeline_key_force_and_summary(tmp_path):
    from shipid.workflow.capability import run_capability

    shutil.copy(MARINER, tmp_path / "m.vessel.json")
    opts = {"vessel": "m.vessel.json", "thrusters": str(CONTAINER_THRUSTERS), "method": "dnv-l1", "step_deg": 90.0}
    with pytest.raises(HullConflictError):
        run_capability(dict(opts), tmp_path, tmp_path / "a", progress=False)
    assert not (tmp_path / "a").exists()
    summary = run_capability({**opts, "force": True}, tmp_path, tmp_path / "b", progress=False)
    assert summary["hull"]["B"]["origin"].startswith("vessel particulars")
