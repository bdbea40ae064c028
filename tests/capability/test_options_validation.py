"""One typed validation pass over the [capability] pipeline keys and the CLI flags."""
import pytest

from shipid.capability.options import validate_options
from shipid.workflow.capability import run_pipeline
from shipid.errors import InputError, PipelineError

from conftest import CONTAINER_THRUSTERS


def _section(**kw):
    return {"capability": {"thrusters": str(CONTAINER_THRUSTERS), "current_model": "dnv", "step_deg": 90.0, **kw}}


@pytest.mark.parametrize("key, value", [
    ("currents", "abc"), ("currents", []), ("currents", [0.5, "x"]), ("currents", [-1.0]), ("dynamic_factor", "a"),
    ("dynamic_factor", -1.0), ("tol", "a"), ("tol", 0.0), ("wave_offset_deg", "x"), ("tp", "x"), ("tp", 0.0),
    ("waves", [1, 2]), ("waves", True), ("waves", "rough"), ("method", []), ("method", 3), ("method", ["cppp", "cppp"]),
    ("scheduler", 5), ("title", 5), ("failures", "no"), ("surrogate", "yes"), ("v_max", -5.0), ("step_deg", "ten"),
    ("step_deg", 7.0), ("wind", 3), ("drift", "none"), ("surrogate_hs", "1"), ("colour", "red"),
])
def test_bad_pipeline_values_are_typed_errors(tmp_path, key, value):
    out = tmp_path / "out"
    with pytest.raises(PipelineError) as err:
        run_pipeline(_section(**{key: value}), tmp_path, out)
    assert err.value.column == key and err.value.expected
    assert not out.exists()


def test_scalar_current_is_one_value():
    opts, _ = validate_options({"thrusters": "t.toml", "currents": 0.5})
    assert opts["currents"] == (0.5,)


def test_notes_for_ineffective_options():
    _, notes = validate_options({"thrusters": "t.toml", "method": "dnv-l1", "currents": [0.5], "waves": 2.0})
    assert notes and "currents" in notes[0] and "waves" in notes[0]
    _, notes = validate_options({"thrusters": "t.toml", "tp": 9.0})
    assert notes and "tp" in notes[0]
    _, notes = validate_options({"thrusters": "t.toml", "tp": 9.0, "waves": 3.0})
    assert not notes


def _cli(argv):
    from shipid.cli.main import build_parser

    args = build_parser().parse_args(["capability", *argv])
    return args.func(args)


@pytest.mark.parametrize("flags", [["--current", ""], ["--current", ","], ["--tol", "0"], ["--tol", "-1"],
                                   ["--tp", "0"], ["--tp", "-5"]])
def test_cli_bad_values_are_typed_errors(tmp_path, flags):
    out = tmp_path / "out"
    with pytest.raises(InputError):
        _cli(["--thrusters", str(CONTAINER_THRUSTERS), "--step", "90", *flags, "-o", str(out)])
    assert not out.exists()


def test_cli_notes_ignored_options_on_stderr(tmp_path, capsys):
    out = tmp_path / "out"
    from shipid.cli.main import main

    assert main(["capability", "--thrusters", str(CONTAINER_THRUSTERS), "--step", "90", "--method", "dnv-l1",
                 "--current", "0.5", "-o", str(out)]) == 0
    assert "shipid capability: note: currents: ignored" in capsys.readouterr().err


def test_the_library_logs_its_notes_instead_of_printing(tmp_path, capsys, caplog):
    import logging

    out = tmp_path / "out"
    with caplog.at_level(logging.INFO, logger="shipid"):
        assert _cli(["--thrusters", str(CONTAINER_THRUSTERS), "--step", "90", "--method", "dnv-l1", "--current", "0.5",
                     "-o", str(out)]) == 0
    assert "ignored" not in capsys.readouterr().err
    notes = [r for r in caplog.records if r.name == "shipid.capability"]
    assert any("currents: ignored" in r.getMessage() and r.levelno == logging.WARNING for r in notes)
    assert any("hull quantities and where each came from" in r.getMessage() for r in notes)
