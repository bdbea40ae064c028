"""An absent optional pipeline is left out; a broken import inside one is raised, not read as an unknown
stage kind (``shipid run``) or a missing command (``shipid``)."""
import importlib

import pytest

from shipid.cli.common import import_optional


def test_a_broken_import_inside_a_stage_is_raised_as_what_it_is(tmp_path, monkeypatch):
    """A stage kind is never "unknown" because its module failed to import: the ImportError comes through."""
    import builtins

    from shipid.workflow.stages import run_stage

    real = builtins.__import__

    def fake(name, *args, **kwargs):
        if name == "shipid.workflow.dp":
            raise ImportError("cannot import name 'x' from 'shipid.dp.loop'")
        return real(name, *args, **kwargs)

    monkeypatch.setattr(builtins, "__import__", fake)
    with pytest.raises(ImportError, match="shipid.dp.loop"):
        run_stage("dp", "dp", {}, tmp_path, tmp_path / "out", None)


def test_an_absent_optional_module_reads_as_absent(monkeypatch):
    real = importlib.import_module

    def fake(name, *args):
        if name == "shipid.cli.dp":
            raise ModuleNotFoundError("no", name="shipid.cli.dp")
        return real(name, *args)

    monkeypatch.setattr(importlib, "import_module", fake)
    assert import_optional("shipid.cli.dp") is None
    monkeypatch.setattr(importlib, "import_module", lambda name, *a: (_ for _ in ()).throw(
        ModuleNotFoundError("No module named 'dask'", name="dask")))
    with pytest.raises(ImportError):
        import_optional("shipid.cli.dp")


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
