"""--failures single|groups|power|all (and none, lists, true/false): which cases a study computes."""
import json

import pytest

from shipid.capability.failures import parse_failures, select_cases
from shipid.capability.outputs import read_table
from shipid.workflow.capability import run_pipeline
from shipid.cli.main import main
from shipid.errors import InputError, PipelineError
from shipid.thrusters import parse_thrusters

from conftest import CONTAINER_THRUSTERS, symmetric_layout_dict


@pytest.mark.parametrize("value, kinds", [(True, ("single", "groups", "power")), (False, ()), (None, ()),
                                          ("all", ("single", "groups", "power")), ("none", ()), ("groups", ("groups",)),
                                          ("power,single", ("single", "power")), (["groups", "power"], ("groups", "power")),
                                          ("Single", ("single",))])
def test_parse(value, kinds):
    assert parse_failures(value) == kinds


@pytest.mark.parametrize("value", ["no", "grups", 3, ["single", 1]])
def test_bad_values(value):
    with pytest.raises(InputError) as err:
        parse_failures(value)
    assert err.value.column == "failures" and "single" in err.value.expected


def _powered():
    data = symmetric_layout_dict()
    for t in data["thruster"]:
        t["power_kw"] = 1000.0
    data["power"] = [{"name": "P1", "capacity_kw": 1500.0, "thrusters": ["BT1", "AZP"]},
                     {"name": "P2", "capacity_kw": 1500.0, "thrusters": ["BT2"]}]
    return parse_thrusters(data)


def test_select_cases():
    layout = _powered()
    names = lambda kinds: [c.name for c in select_cases(layout, kinds)[0]]   # noqa: E731
    assert names(()) == ["intact"]
    assert names(("single",)) == ["intact", "fail BT1", "fail BT2", "fail AZP", "fail AZS"]
    assert names(("groups",)) == ["intact", "fail group A", "fail group B"]
    cases, notes = select_cases(layout, ("groups", "power"))
    assert [c.name for c in cases] == ["intact", "fail group A", "fail group B", "fail power P2"]
    assert cases[-1].kind == "power" and cases[-1].failed == frozenset({"BT2"})
    assert any("'P1'" in n and "fail group A" in n for n in notes)              # same thrusters: computed once
    _, notes = select_cases(parse_thrusters(symmetric_layout_dict()), ("power",))
    assert any("no [[power]]" in n for n in notes)


def test_cli_groups_only(tmp_path):
    out = tmp_path / "out"
    assert main(["capability", "--thrusters", str(CONTAINER_THRUSTERS), "--current-model", "dnv", "--current", "0.5",
                 "--step", "90", "--failures", "groups", "-o", str(out)]) == 0
    cap = read_table(out / "capability.csv")
    assert list(dict.fromkeys(cap["case"])) == ["intact", "fail group A", "fail group B"]
    assert json.loads((out / "summary.json").read_text())["failures"] == ["groups"]


def test_cli_flag_alone_is_all(tmp_path):
    out = tmp_path / "out"
    assert main(["capability", "--thrusters", str(CONTAINER_THRUSTERS), "--current-model", "dnv", "--current", "0.5",
                 "--step", "90", "--failures", "-o", str(out)]) == 0
    kinds = set(read_table(out / "capability.csv")["kind"])
    assert kinds == {"intact", "single", "group"}


def test_bad_cli_value_exits_2_without_output(tmp_path, capsys):
    out = tmp_path / "out"
    assert main(["capability", "--thrusters", str(CONTAINER_THRUSTERS), "--failures", "everything", "-o", str(out)]) == 2
    assert "unknown failure kind" in capsys.readouterr().err and not out.exists()


def test_pipeline_key(tmp_path):
    section = {"thrusters": str(CONTAINER_THRUSTERS), "current_model": "dnv", "step_deg": 90.0, "currents": [0.5],
               "method": "dnv-l1", "failures": ["single"]}
    summary = run_pipeline({"capability": section}, tmp_path, tmp_path / "out")
    assert [c["case"] for c in summary["cases"]][:2] == ["intact", "fail BT1"]
    assert summary["notation_abcd"][2:] == [None, None] and "C and D are NA" in summary["notation_note"]
    with pytest.raises(PipelineError):
        run_pipeline({"capability": {**section, "failures": "x"}}, tmp_path, tmp_path / "bad")
    assert not (tmp_path / "bad").exists()
