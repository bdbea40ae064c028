"""loads.csv states its dynamic factor; no group keys means no redundancy groups (C, D = NA)."""
import json

import numpy as np
import pandas as pd

from shipid.capability.outputs import read_table
from shipid.workflow.capability import run_capability
from shipid.thrusters import parse_thrusters
from shipid.thrusters.cases import failure_cases

from conftest import CONTAINER_THRUSTERS, symmetric_layout_dict


def test_loads_table_states_the_dynamic_factor(tmp_path):
    out = tmp_path / "out"
    run_capability({"thrusters": str(CONTAINER_THRUSTERS), "current_model": "dnv", "step_deg": 90.0, "currents": [0.5],
                    "dynamic_factor": 1.3}, tmp_path, out, progress=False)
    loads = read_table(out / "loads.csv")
    assert (loads["dynamic_factor"] == 1.3).all()
    for ax in "XYN":
        parts = loads[f"{ax}_wind"] + loads[f"{ax}_wave"] + loads[f"{ax}_current"]
        np.testing.assert_allclose(loads[f"{ax}_sum"], parts, rtol=1e-5, atol=1e-3)
        np.testing.assert_allclose(loads[f"{ax}_total"], 1.3 * parts, rtol=1e-5, atol=1e-3)


def _no_groups(tmp_path):
    text = CONTAINER_THRUSTERS.read_text()
    lines = [ln for ln in text.splitlines() if not ln.strip().startswith("group")]
    path = tmp_path / "nogroups.toml"
    path.write_text("\n".join(lines) + "\n")
    return path


def test_no_group_keys_means_no_redundancy_groups(tmp_path):
    data = symmetric_layout_dict()
    for t in data["thruster"]:
        t.pop("group")
    cases = failure_cases(parse_thrusters(data))
    assert [c.kind for c in cases] == ["intact"] + ["single"] * 4
    out = tmp_path / "out"
    summary = run_capability({"thrusters": str(_no_groups(tmp_path)), "current_model": "dnv", "step_deg": 30.0,
                              "method": "dnv-l1", "failures": True}, tmp_path, out, progress=False)
    assert summary["notation_abcd"][2:] == [None, None] and summary["notation"].endswith("NA, NA)")
    note = json.loads((out / "summary.json").read_text())["notation_note"]
    assert "no redundancy groups" in note and "2.5.2" in note
