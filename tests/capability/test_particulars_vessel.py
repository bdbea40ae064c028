"""Level 1 before any model exists: the particulars-only vessel file ("model": null), `shipid vessel new`,
DNV L1 from it, and a typed refusal where a model is needed."""
import json

import numpy as np
import pytest

from shipid.capability.outputs import read_table
from shipid.cli.main import main
from shipid.errors import VesselFileError
from shipid.vessel import NoModelError, load_vessel, particulars_vessel, vessel_from_dict

from conftest import CONTAINER_THRUSTERS, ROOT

CONTAINER = ROOT / "models" / "container_son_nomoto_lagrangian.vessel.json"
HULL = {"frontal_wind_area": 450.0, "lateral_wind_area": 2500.0, "lateral_underwater_area": 1460.0}


def test_round_trip_and_refusals(tmp_path):
    v = particulars_vessel("PSV", 80.0, 18.0, 6.0, 6200.0, hull={"frontal_wind_area": 300.0})
    path = v.save(tmp_path / "psv.vessel.json")
    data = json.loads(path.read_text())
    assert data["schema"] == "shipid.vessel/1" and data["model"] is None and data["coefficients"] == {}
    assert data["provenance"]["created_by"] == "shipid vessel new"
    back = load_vessel(path)
    assert not back.has_model and back.particulars.L == 80.0 and back.particulars.mass == pytest.approx(1025.0 * 6200.0)
    assert back.particulars.hull == {"frontal_wind_area": 300.0} and back.valid_at_low_speed is False
    for call in (lambda: back.forces(np.zeros(4)), lambda: back.to_casadi(), lambda: back.model_kind,
                 lambda: back.linear_derivatives()):
        with pytest.raises(NoModelError) as err:
            call()
        assert err.value.file == str(path) and "particulars only" in str(err.value)
    assert load_vessel(CONTAINER).has_model                        # fitted files load as before


@pytest.mark.parametrize("mutate, column", [
    (lambda d: d["particulars"].pop("T"), "particulars.T"),
    (lambda d: d["particulars"].update(B=-1.0), "particulars.B"),
    (lambda d: d["particulars"].update(L="long"), "particulars.L"),
    (lambda d: d["particulars"].update(name=""), "particulars.name"),
    (lambda d: d["particulars"].update(colour="red"), "particulars.colour"),
    (lambda d: d["particulars"].update(hull=[1]), "particulars.hull"),
    (lambda d: d.update(coefficients={"Yv": {"value": 1.0}}), "coefficients"),
    (lambda d: d.update(covariance={}), "covariance"),
])
def test_schema_is_checked(mutate, column):
    data = {"schema": "shipid.vessel/1", "model": None, "coefficients": {},
            "particulars": {"name": "x", "L": 80.0, "B": 18.0, "T": 6.0, "displacement": 6200.0}}
    mutate(data)
    with pytest.raises(VesselFileError) as err:
        vessel_from_dict(data, source="x.vessel.json")
    assert err.value.column == column


def _new(tmp_path, *extra):
    path = tmp_path / "c.vessel.json"
    argv = ["vessel", "new", "--name", "container particulars", "--L", "175", "--B", "25.4", "--T", "8.5",
            "--displacement", "21222", *extra, "-o", str(path)]
    for key, value in HULL.items():
        argv[-2:-2] = ["--hull", f"{key}={value}"]
    return main(argv), path


def test_vessel_new_and_check(tmp_path, capsys):
    rc, path = _new(tmp_path)
    assert rc == 0 and path.exists()
    assert load_vessel(path).particulars.hull == HULL
    assert "particulars only" in capsys.readouterr().out
    assert main(["vessel", "check", str(path), "--json"]) == 0
    info = json.loads(capsys.readouterr().out)
    assert info["has_model"] is False and info["particulars"]["L"] == 175.0
    assert _new(tmp_path)[0] == 2                                   # exists: refused without --force
    assert _new(tmp_path, "--force")[0] == 0


@pytest.mark.parametrize("extra", [["--hull", "frontal_area=3"], ["--hull", "Los"], ["--hull", "Los=long"], ["--rho", "x"]])
def test_vessel_new_bad_input_exits_2_without_output(tmp_path, extra):
    rc, path = _new(tmp_path, *extra)
    assert rc == 2 and not path.exists()
    assert main(["vessel", "new", "--name", "x", "--L", "-5", "--B", "1", "--T", "1", "--displacement", "1",
                 "-o", str(tmp_path / "n.vessel.json")]) == 2
    assert not (tmp_path / "n.vessel.json").exists()


def test_level1_from_particulars_equals_level1_from_the_fitted_file(tmp_path):
    """Level 1 uses the particulars only: the particulars-only file gives the fitted file's notation."""
    _, path = _new(tmp_path)
    args = ["--thrusters", str(CONTAINER_THRUSTERS), "--method", "dnv-l1", "--step", "30", "--failures", "groups"]
    assert main(["capability", str(path), *args, "-o", str(tmp_path / "a")]) == 0
    assert main(["capability", str(CONTAINER), *args, "-o", str(tmp_path / "b")]) == 0
    a, b = (json.loads((tmp_path / x / "summary.json").read_text()) for x in "ab")
    assert a["notation"] == b["notation"] and a["vessel_kind"].startswith("particulars only")
    np.testing.assert_array_equal(read_table(tmp_path / "a" / "capability.csv")["dp_number"],
                                  read_table(tmp_path / "b" / "capability.csv")["dp_number"])


def test_cppp_with_model_current_is_refused(tmp_path, capsys):
    _, path = _new(tmp_path)
    out = tmp_path / "out"
    assert main(["capability", str(path), "--thrusters", str(CONTAINER_THRUSTERS), "--method", "cppp", "-o", str(out)]) == 2
    err = capsys.readouterr().err
    assert "particulars only" in err and "current_model = 'model'" in err and not out.exists()
    from shipid.workflow.capability import run_capability

    with pytest.raises(NoModelError):
        run_capability({"vessel": str(path), "thrusters": str(CONTAINER_THRUSTERS), "current_model": "model"},
                       tmp_path, out, progress=False)
    assert main(["capability", str(path), "--thrusters", str(CONTAINER_THRUSTERS), "--method", "cppp", "--current-model",
                 "dnv", "--step", "90", "--current", "0.5", "-o", str(out)]) == 0


def test_other_commands_refuse_it_with_exit_2(tmp_path, capsys):
    _, path = _new(tmp_path)
    assert main(["manoeuvre", str(path), "--zigzag", "10/10", "-o", str(tmp_path / "m")]) == 2
    assert "particulars only" in capsys.readouterr().err and not (tmp_path / "m").exists()


def test_predict_refuses_it(tmp_path, capsys):
    _, path = _new(tmp_path)
    out = tmp_path / "p.csv"
    assert main(["predict", str(path), str(ROOT / "datasets" / "mariner"), "-o", str(out)]) == 2
    assert "shipid predict" in capsys.readouterr().err and not out.exists()
