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
    "report": 7, "cli": 8,
}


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
            # the capability pipeline's orchestration (pipeline.py, cli.py) writes its report section
            ui = name in ("capability", "dp", "mooring") and path.name in ("pipeline.py", "cli.py") and target == "report"
            if target_layer is not None and target_layer > layer and not ui:
                problems.append(f"{path.relative_to(ROOT)} imports {module}")
    assert not problems, problems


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
