"""The stage kinds of a pipeline file (:mod:`shipid.workflow.pipeline`): what keys each takes, how they are
checked before anything runs, and how each runs.

=============  =====================================================================================================
kind           keys (paths relative to the pipeline file; ``{ from = "STAGE" }`` = the vessel file STAGE wrote)
=============  =====================================================================================================
``fit``        ``campaign`` (folder or .h5), ``model`` (lagrangian | abkowitz), ``estimator`` (auto, ols, ridge,
               constrained, nonlinear), ``model_options`` (table: low_speed, propeller, rudder_inflow, crossflow,
               cubic, sway_cubic, heel, asymmetry), ``fix`` (table NAME = value in the model's units),
               ``export`` (the bundled copy of the vessel file, written only by ``shipid run --export``)
``compare``    ``campaign``, ``models`` (list of "lagrangian" | "abkowitz" | ``{ from = "FIT" }`` |
               ``{ kind = ..., name = ... }``), ``folds`` (5), ``holdout`` (a condition, as ``--holdout``),
               ``seed`` (0), ``report`` (true: report.html; false: metrics only)
``capability`` the ``[capability]`` keys (:mod:`shipid.capability.options`)
``dp``         the ``[dp]`` keys (:mod:`shipid.dp.options`): station keeping, decay tests, heading sweep
``manoeuvre``  ``vessel``, ``zigzag`` ("10/10") or ``turn`` (rudder, deg), ``speed`` (m/s), ``side``,
               ``rudder_rate`` (deg/s), ``duration`` (s)
``mooring``    the ``[mooring]`` keys (:mod:`shipid.mooring.scenario`) and its ``[[...weather]]`` rows
=============  =====================================================================================================
"""
from __future__ import annotations

import json
import os
import time
from dataclasses import dataclass, field
from pathlib import Path

from shipid.errors import PipelineError

__all__ = ["KINDS", "StageResult", "check_stage", "run_stage", "VESSEL_KEYS"]

KINDS = ("fit", "compare", "capability", "dp", "manoeuvre", "mooring")
VESSEL_KEYS = {"capability": "vessel", "dp": "vessel", "manoeuvre": "vessel", "mooring": "rig"}
"""The key through which each kind reads a vessel file (that an earlier fit stage may produce)."""

_FIT_KEYS = {"campaign", "model", "estimator", "model_options", "fix", "export", "title"}
_COMPARE_KEYS = {"campaign", "models", "folds", "holdout", "seed", "report", "title"}
_MANOEUVRE_KEYS = {"vessel", "zigzag", "turn", "speed", "side", "rudder_rate", "duration", "title"}
_MODEL_OPTIONS = {"low_speed", "propeller", "rudder_inflow", "crossflow", "cubic", "sway_cubic", "heel", "asymmetry"}
_MODEL_KINDS = ("lagrangian", "abkowitz")


@dataclass
class StageResult:
    """What one stage did: its folder, the files later stages may read (``products``: e.g. "vessel"), its
    summary (plain data, as its summary/stats/metrics JSON), the path of its report (None without one) and
    its wall time (s)."""

    name: str
    kind: str
    out_dir: Path
    summary: dict = field(default_factory=dict)
    products: dict = field(default_factory=dict)
    report: Path | None = None
    seconds: float = 0.0
    objects: dict = field(default_factory=dict)          # in-memory results later stages use (a fit's model)


def _fail(stage, key, message, expected, file):
    raise PipelineError(f"stage '{stage}': {message}", file=file, column=key, expected=expected)


def _unknown(stage, options, allowed, file):
    unknown = sorted(set(options) - allowed - {"name", "kind"})
    if unknown:
        _fail(stage, unknown[0], f"unknown key(s) for its kind: {', '.join(unknown)}", ", ".join(sorted(allowed)), file)


def check_stage(name: str, kind: str, options: dict, base: Path, file) -> None:
    """Check one stage's keys and values without reading its inputs' contents (paths and earlier stages are
    checked by the pipeline); raises PipelineError naming the stage and the key."""
    placeholder = {k: ("<from>" if isinstance(v, dict) and "from" in v else v) for k, v in options.items()
                   if k not in ("name", "kind")}
    if kind == "fit":
        _unknown(name, options, _FIT_KEYS, file)
        if options.get("model", "lagrangian") not in _MODEL_KINDS:
            _fail(name, "model", f"unknown model {options.get('model')!r}", " or ".join(_MODEL_KINDS), file)
        from shipid.identify.estimators import ESTIMATOR_NAMES

        est = options.get("estimator", "auto")
        if est not in ESTIMATOR_NAMES:
            _fail(name, "estimator", f"unknown estimator {est!r}", ", ".join(ESTIMATOR_NAMES), file)
        if est == "nonlinear" and options.get("model", "lagrangian") != "lagrangian":
            _fail(name, "estimator", "the nonlinear estimator fits the lagrangian model's low-speed decay",
                  "auto, ols, ridge or constrained for abkowitz", file)
        mo = options.get("model_options", {})
        if not isinstance(mo, dict) or set(mo) - _MODEL_OPTIONS:
            _fail(name, "model_options", f"cannot read model options {mo!r}", "a table of " + ", ".join(sorted(_MODEL_OPTIONS)), file)
        fix = options.get("fix", {})
        if not isinstance(fix, dict) or not all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in fix.values()):
            _fail(name, "fix", f"cannot read {fix!r}", "a table NAME = number (the model's own units)", file)
        if "export" in options and not (isinstance(options["export"], str) and options["export"].endswith(".vessel.json")):
            _fail(name, "export", f"cannot read {options['export']!r}", "a path ending in .vessel.json", file)
    elif kind == "compare":
        _unknown(name, options, _COMPARE_KEYS, file)
        models = options.get("models", list(_MODEL_KINDS))
        if not isinstance(models, list) or not models:
            _fail(name, "models", f"cannot read {models!r}", "a non-empty list of model kinds or { from = 'FIT_STAGE' }", file)
        for m in models:
            ok = m in _MODEL_KINDS or (isinstance(m, dict) and (("from" in m and set(m) <= {"from", "name"})
                                                                 or (m.get("kind") in _MODEL_KINDS and set(m) <= {"kind", "name"})))
            if not ok:
                _fail(name, "models", f"cannot read model {m!r}", "'lagrangian', 'abkowitz', { from = 'FIT' } or "
                      "{ kind = 'lagrangian', name = 'NAME' }", file)
        for key, low in (("folds", 2), ("seed", 0)):
            if key in options and (not isinstance(options[key], int) or isinstance(options[key], bool) or options[key] < low):
                _fail(name, key, f"cannot read {options[key]!r}", f"a whole number ≥ {low}", file)
        if "holdout" in options:
            from shipid.identify.holdout import parse_holdout

            try:
                parse_holdout(options["holdout"])
            except ValueError as exc:
                _fail(name, "holdout", str(exc), "a condition as for --holdout, e.g. \"abs(beta_deg) >= 20\"", file)
    elif kind == "capability":
        from shipid.capability.options import validate_options

        validate_options(placeholder, file=file)
    elif kind == "dp":
        from shipid.dp.options import validate_dp_options

        validate_dp_options(placeholder, file=file)
    elif kind == "mooring":
        from shipid.mooring.scenario import validate_scenario

        validate_scenario(placeholder, file=file)
    elif kind == "manoeuvre":
        _unknown(name, options, _MANOEUVRE_KEYS, file)
        if ("zigzag" in options) == ("turn" in options):
            _fail(name, "zigzag", "a manoeuvre stage takes one of 'zigzag' and 'turn'", "zigzag = '10/10' or turn = 35", file)
        if "zigzag" in options:
            _zigzag(name, options["zigzag"], file)
        if "side" in options and options["side"] not in ("port", "starboard"):
            _fail(name, "side", f"unknown side {options['side']!r}", "port or starboard", file)
        for key in ("turn", "speed", "rudder_rate", "duration"):
            v = options.get(key)
            if v is not None and (isinstance(v, bool) or not isinstance(v, (int, float)) or v <= 0):
                _fail(name, key, f"cannot read {v!r}", "a positive number", file)
    else:
        _fail(name, "kind", f"unknown stage kind {kind!r}", ", ".join(KINDS), file)


def _zigzag(name, value, file) -> tuple:
    parts = value.split("/") if isinstance(value, str) else list(value) if isinstance(value, list) else []
    try:
        delta, psi = (float(p) for p in parts)
        if not (0 < delta <= 45 and 0 < psi <= 180):
            raise ValueError
    except (ValueError, TypeError):
        _fail(name, "zigzag", f"cannot read {value!r}", "RUDDER/HEADING in deg, e.g. '10/10' or '20/20'", file)
    return delta, psi


def _progress_note(text):
    import logging

    logging.getLogger("shipid.workflow").info(text)


def run_stage(name: str, kind: str, options: dict, base: Path, out: Path, file, jobs=None, scheduler=None,
              progress: bool = True, export: bool = False, earlier: dict | None = None) -> StageResult:
    """Run one stage (options with ``{from}`` references already resolved to paths, other paths relative to
    ``base``) into the folder ``out``."""
    t0 = time.perf_counter()
    runner = {"fit": _run_fit, "compare": _run_compare, "capability": _run_capability, "dp": _run_dp,
              "manoeuvre": _run_manoeuvre, "mooring": _run_mooring}[kind]
    result = runner(name, options, base, Path(out), file, jobs=jobs, scheduler=scheduler, progress=progress,
                    export=export, earlier=earlier or {})
    result.seconds = time.perf_counter() - t0
    return result


def _path(base: Path, value) -> Path:
    """``value`` relative to the pipeline's folder, ``..`` collapsed (``pipelines/../datasets/x`` is recorded
    in a vessel file's provenance as ``datasets/x``, the path a user would type)."""
    p = Path(value)
    return p if p.is_absolute() else Path(os.path.normpath(base / p))


def _run_fit(name, options, base, out, file, export=False, **_):
    from shipid.atomic import atomic_directory, atomic_write_text
    from shipid.data import read_campaign
    from shipid.identify.estimators import make_estimator
    from shipid.models import model_for_campaign
    from shipid.workflow.fit import export_stage, fit_stage

    campaign = read_campaign(_path(base, options["campaign"]))
    kind = options.get("model", "lagrangian")
    model_opts = dict(options.get("model_options", {}))
    estimator_name = options.get("estimator", "auto")
    if estimator_name == "nonlinear":
        model_opts.setdefault("low_speed", "fit")
    try:
        model = model_for_campaign(kind, campaign, **model_opts)
    except (ValueError, TypeError) as exc:
        raise PipelineError(f"stage '{name}': the {kind} model cannot be built with these options: {exc}", file=file,
                            column="model_options", expected="options the campaign supports") from None
    fit = fit_stage(campaign, model, make_estimator(estimator_name), fixed=dict(options.get("fix", {})) or None)
    vessel_path = out / f"{name}.vessel.json"
    with atomic_directory(out) as tmp:
        export_stage(fit, tmp / vessel_path.name)
        atomic_write_text(tmp / "fit_report.txt", fit.report() + "\n")
        summary = {"campaign": str(options["campaign"]), "model": kind, "estimator": estimator_name,
                   "metrics": fit.metrics, "aic": fit.statistics.get("aic"), "bic": fit.statistics.get("bic"),
                   "warnings": fit.diagnostics.get("warnings", [])}
        (tmp / "fit.json").write_text(json.dumps(_plain(summary), indent=1, allow_nan=False) + "\n", encoding="utf-8")
    if export and options.get("export"):
        target = _path(base, options["export"])
        wrote = export_stage(fit, target, keep_unchanged=True)[1]
        summary["exported"] = {"file": str(target), "written": bool(wrote)}
    return StageResult(name, kind="fit", out_dir=out, summary=summary, products={"vessel": vessel_path},
                       objects={"fit": fit, "campaign": campaign})


def _plain(obj):
    from shipid.atomic import plain

    return plain(obj)


def _run_compare(name, options, base, out, file, earlier=None, **_):
    from shipid.data import read_campaign
    from shipid.identify.holdout import parse_holdout
    from shipid.models import model_for_campaign
    from shipid.workflow.compare import compare_stage, metrics_of, write_comparison_report, write_metrics_only
    from shipid.workflow.fit import harmonic_analysis

    campaign = read_campaign(_path(base, options["campaign"]))
    models = {}
    for entry in options.get("models", list(_MODEL_KINDS)):
        if isinstance(entry, str):
            models[entry] = model_for_campaign(entry, campaign)
        elif "from" in entry:
            fit = earlier[entry["from"]].objects["fit"]
            models[entry.get("name", fit.model.kind)] = fit.model
        else:
            models[entry.get("name", entry["kind"])] = model_for_campaign(entry["kind"], campaign)
    if len(models) != len(options.get("models", _MODEL_KINDS)):
        raise PipelineError(f"stage '{name}': two compared models have the same name", file=file, column="models",
                            expected="a distinct name = '...' for each")
    holdout = parse_holdout(options["holdout"]) if options.get("holdout") else None
    comparison = compare_stage(campaign, models, folds=options.get("folds", 5), seed=options.get("seed", 0), holdout=holdout)
    if options.get("report", True):
        report = write_comparison_report(comparison, out, *harmonic_analysis(campaign))
    else:
        write_metrics_only(comparison, out, {})
        report = None
    summary = {"scheme": comparison.scheme, "heldout": comparison.heldout_metrics}
    return StageResult(name, kind="compare", out_dir=out, summary=_plain(summary), report=report,
                       products={"metrics": out / "metrics.json"})


def _scheduler(jobs, scheduler):
    if scheduler:
        return scheduler
    return f"processes:{int(jobs)}" if jobs and int(jobs) > 1 else None


def _run_capability(name, options, base, out, file, jobs=None, scheduler=None, progress=True, **_):
    from shipid.workflow.capability import run_capability

    opts = dict(options)
    opts.pop("name", None), opts.pop("kind", None)
    if _scheduler(jobs, scheduler):
        opts["scheduler"] = _scheduler(jobs, scheduler)
    summary = run_capability(opts, base, out, progress=progress, source=file)
    methods = opts.get("method", "cppp")
    multi = not isinstance(methods, str) and len(methods) > 1
    reports = [out / m / "report.html" for m in methods] if multi else [out / "report.html"]
    return StageResult(name, kind="capability", out_dir=out, summary=_plain(summary), report=reports[0],
                       products={"reports": reports})


def _run_dp(name, options, base, out, file, jobs=None, scheduler=None, progress=True, **_):
    import inspect

    from shipid.workflow.dp import run_dp

    opts = {k: v for k, v in options.items() if k not in ("name", "kind")}
    extra = {}
    params = inspect.signature(run_dp).parameters
    if "jobs" in params:
        extra["jobs"] = jobs
    if "scheduler" in params:
        extra["scheduler"] = scheduler
    summary = run_dp(opts, base, out, progress=progress, source=file, **extra)
    return StageResult(name, kind="dp", out_dir=out, summary=_plain(summary), report=out / "report.html",
                       products={"stats": out / "stats.json"})


def _run_mooring(name, options, base, out, file, progress=True, **_):
    from shipid.workflow.mooring import run_mooring

    opts = {k: v for k, v in options.items() if k not in ("name", "kind")}
    summary = run_mooring(opts, base, out, progress=progress, source=file)
    return StageResult(name, kind="mooring", out_dir=out, summary=_plain(summary), report=out / "report.html",
                       products={"summary": out / "summary.json"})


def _run_manoeuvre(name, options, base, out, file, **_):
    from shipid import __version__
    from shipid.vessel import load_vessel
    from shipid.workflow.manoeuvre import simulate_manoeuvre, write_manoeuvre

    vessel_file = _path(base, options["vessel"])
    vessel = load_vessel(vessel_file)
    vessel.require_model(f"the manoeuvre stage '{name}'")
    zigzag = _zigzag(name, options["zigzag"], file) if "zigzag" in options else None
    run = simulate_manoeuvre(vessel, options.get("speed"), zigzag, options.get("turn"), options.get("side", "starboard"),
                             options.get("duration"), options.get("rudder_rate", 2.5))
    result = run.result
    document = {"manoeuvre": result.kind, "label": run.label, "shipid_version": __version__,
                "vessel": {"file": str(vessel_file), "name": vessel.name, "model": vessel.model_kind,
                           "campaign_hash": (vessel.provenance.get("campaign") or {}).get("content_hash"),
                           "has_propeller_model": vessel.propeller is not None},
                "settings": result.settings, "propulsion": result.settings.get("propulsion"), "metrics": result.metrics,
                "imo": run.checks, "warnings": run.warnings}
    report = write_manoeuvre(out, run, vessel.particulars, _plain(document))
    return StageResult(name, kind="manoeuvre", out_dir=out, summary=_plain({"label": run.label, "metrics": result.metrics,
                                                                            "imo": run.checks, "warnings": run.warnings}),
                       report=Path(report))
