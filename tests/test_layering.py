"""The dependency direction of the package, as written in shipid/__init__.py: the numerical core
imports no plotting and no command line; lower layers never import higher ones."""
from __future__ import annotations

import ast
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1] / "shipid"

# layer of each subpackage / module (lower number = lower layer)
LAYERS = {
    "errors": 0, "atomic": 0, "units": 0, "kinetics": 0, "validation": 0,
    "data": 1, "models": 2, "vessel": 3, "identify": 4, "synthetic": 4, "simulate": 5,
    "environment": 5, "thrusters": 5, "execute": 5, "control": 5,
    "capability": 6, "dp": 6, "mooring": 6,
    "report": 7, "workflow": 8, "cli": 9,
}
# The workflow layer (shipid.workflow) runs the stages: it sits above the domain packages (identify, simulate,
# capability, dp, mooring) and the report, which only renders the results it is handed, and below the command
# line, which parses and calls it.  No domain package imports the report or the workflow.


def _imports(path: Path):
    tree = ast.parse(path.read_text())
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom) and node.module:
            yield node.module
        elif isinstance(node, ast.Import):
            for alias in node.names:
                yield alias.name


def _layer_of(path: Path):
    rel = path.relative_to(ROOT).parts
    name = rel[0].removesuffix(".py")
    return name, LAYERS.get(name)


def test_lower_layers_do_not_import_higher_ones():
    problems = []
    for path in ROOT.rglob("*.py"):
        name, layer = _layer_of(path)
        if layer is None:
            continue
        for module in _imports(path):
            if not module.startswith("shipid."):
                continue
            target = module.split(".")[1]
            target_layer = LAYERS.get(target)
            if target_layer is not None and target_layer > layer:
                problems.append(f"{path.relative_to(ROOT)} imports {module}")
    assert not problems, problems


def test_domain_packages_never_reach_the_report_or_the_workflow():
    """The stages write their reports from shipid.workflow: a domain package that imports shipid.report (or the
    workflow, or the command line) has taken over the workflow's job."""
    domain = ("data", "models", "vessel", "identify", "synthetic", "simulate", "environment", "thrusters", "control",
              "execute", "capability", "dp", "mooring")
    offenders = []
    for path in ROOT.rglob("*.py"):
        name, _ = _layer_of(path)
        if name in domain:
            offenders += [f"{path.relative_to(ROOT)} imports {m}" for m in _imports(path)
                          if m.split(".")[:2] in (["shipid", "report"], ["shipid", "workflow"], ["shipid", "cli"])]
    assert not offenders, offenders


def test_the_report_renders_and_computes_nothing():
    """The report turns results into pages and figures: no fitting, no simulation, no study of its own."""
    computing = ("shipid.identify", "shipid.simulate", "shipid.capability", "shipid.dp", "shipid.mooring",
                 "shipid.workflow", "shipid.cli")
    offenders = [f"{p.relative_to(ROOT)} imports {m}" for p in (ROOT / "report").rglob("*.py") for m in _imports(p)
                 if m.startswith(computing)]
    assert not offenders, offenders


def test_numerical_core_does_not_plot():
    core = ("data", "models", "identify", "vessel", "simulate", "environment", "thrusters", "control")
    offenders = []
    for path in ROOT.rglob("*.py"):
        name, _ = _layer_of(path)
        if name in core:
            for module in _imports(path):
                if module.startswith("matplotlib") or module.startswith("shipid.cli") or module.startswith("shipid.report"):
                    offenders.append(f"{path.relative_to(ROOT)} imports {module}")
    assert not offenders, offenders


def test_modules_stay_small():
    big = [f"{p.relative_to(ROOT)} ({n} lines)" for p in ROOT.rglob("*.py") if (n := len(p.read_text().splitlines())) > 600]
    assert not big, big


def test_dp_and_the_manoeuvres_never_import_each_other():
    """The DP simulator and the manoeuvres are two users of the time-domain core, side by side."""
    manoeuvre_modules = {"shipid.simulate.manoeuvres", "shipid.simulate.manoeuvre_metrics", "shipid.simulate.propulsion",
                         "shipid.simulate.imo", "shipid.simulate.replay"}
    problems = []
    for path in (ROOT / "dp").rglob("*.py"):
        problems += [f"{path.name} imports {m}" for m in _imports(path) if m in manoeuvre_modules]
    for name in manoeuvre_modules:
        path = ROOT / "simulate" / f"{name.rsplit('.', 1)[1]}.py"
        problems += [f"{path.name} imports {m}" for m in _imports(path) if m.startswith("shipid.dp")]
    assert not problems, problems
