"""An absent optional pipeline is left out; a broken import inside one is raised, not read as an unknown
section (``shipid run``) or a missing command (``shipid``)."""
import importlib

import pytest

from shipid.cli import run as run_cli
from shipid.cli.common import import_optional


def _fake(error):
    real = importlib.import_module

    def fake(name, *args):
        if name == "shipid.workflow.dp":
            raise error
        return real(name, *args)
    return fake


def test_absent_pipeline_is_left_out(monkeypatch):
    monkeypatch.setattr(importlib, "import_module", _fake(ModuleNotFoundError("no", name="shipid.workflow.dp")))
    assert import_optional("shipid.workflow.dp") is None
    runners = run_cli.study_runners()
    assert "dp" not in runners and "capability" in runners


@pytest.mark.parametrize("error", [ImportError("cannot import name 'x' from 'shipid.dp.loop'"),
                                   ModuleNotFoundError("No module named 'dask'", name="dask")])
def test_broken_import_is_raised(monkeypatch, error):
    monkeypatch.setattr(importlib, "import_module", _fake(error))
    with pytest.raises(ImportError):
        run_cli.study_runners()


def test_broken_command_module_is_raised(monkeypatch):
    from shipid.cli.main import build_parser

    real = importlib.import_module

    def fake(name, *args):
        if name == "shipid.cli.mooring":
            raise ImportError("cannot import name 'winch' from 'shipid.mooring.winches'")
        return real(name, *args)

    monkeypatch.setattr(importlib, "import_module", fake)
    with pytest.raises(ImportError, match="winch"):
        build_parser()
