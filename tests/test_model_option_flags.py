"""The Lagrangian model's term options on the command line: --propeller, --rudder-inflow, --crossflow, --cubic,
--sway-cubic reach the model (and the vessel file); a combination the campaign cannot take exits 2."""
from __future__ import annotations

import json
from pathlib import Path

from shipid.cli.main import main

ROOT = Path(__file__).resolve().parents[1]
TANKER = ROOT / "datasets" / "kvlcc2_static"


def _options(path):
    return json.loads(Path(path).read_text())["model"]["options"]


def test_term_options_reach_the_vessel_file(tmp_path):
    default, chosen = tmp_path / "d.vessel.json", tmp_path / "c.vessel.json"
    assert main(["fit", str(TANKER), "--model", "lagrangian", "-o", str(default)]) == 0
    assert main(["fit", str(TANKER), "--model", "lagrangian", "--crossflow", "norrbin", "--cubic", "plain",
                 "--sway-cubic", "-o", str(chosen)]) == 0
    d, c = _options(default), _options(chosen)
    assert (d["crossflow"], d["cubic"], d["sway_cubic"]) == ("strip", "over_U", False)
    assert (c["crossflow"], c["cubic"], c["sway_cubic"]) == ("norrbin", "plain", True)
    names = set(json.loads(chosen.read_text())["coefficients"])
    assert {"Yavv", "Narr"} <= names and "Yvvv" in names


def test_an_impossible_combination_is_a_typed_error(tmp_path, capsys):
    out = tmp_path / "m.vessel.json"
    # the Mariner campaign has neither thrust nor rate: no slipstream to compute
    assert main(["fit", str(ROOT / "datasets" / "mariner"), "--model", "lagrangian", "--rudder-inflow", "slipstream",
                 "-o", str(out)]) == 2
    err = capsys.readouterr().err
    assert "--rudder-inflow slipstream" in err and "thrust" in err and not out.exists()
