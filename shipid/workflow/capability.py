"""The capability stage: ``[capability]`` options in, one checked study per method out, written to a folder.

The keys are those of :mod:`shipid.capability.pipeline` (documented there).  Computing (the sweep, the checks,
the surrogate) is the capability package's; this module runs it per method and hands each result to the
report (:mod:`shipid.report.capability`), so the domain package never imports the report.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

from shipid.atomic import atomic_directory
from shipid.capability.options import validate_options
from shipid.capability.pipeline import build_study, load_inputs, run_cleanly, say, train_surrogate_on
from shipid.errors import PipelineError

__all__ = ["CapabilityRun", "run_capability", "run_pipeline", "query_surrogate"]


@dataclass
class CapabilityRun:
    """One method's finished study: the verified result (speeds in m/s, angles in deg), where it was written,
    and the surrogate trained beside it (None unless asked, cppp only)."""

    method: str
    study: object
    result: object
    target: Path
    title: str
    surrogate: object = None
    surrogate_metrics: dict | None = None
    notes: list = field(default_factory=list)


def _method_run(opts, method, study, inputs, scheduler, target, out_dir, progress, case_notes) -> CapabilityRun:
    """Run one method's study and annotate its summary (hull origins, forced values, the surrogate)."""
    layout, vessel, hull, warnings = inputs
    result = run_cleanly(study, scheduler, target, progress, out_dir, case_notes)
    result.summary["hull"] = hull.provenance()
    result.summary["failures"] = list(study.failure_kinds)
    if hull.conflicts or warnings:
        result.summary["forced"] = warnings
    if vessel is not None and not vessel.has_model:
        result.summary["vessel_kind"] = "particulars only (no identified model)"
    model = metrics = None
    if opts.get("surrogate") and method == "cppp":
        model, metrics = train_surrogate_on(opts, layout, vessel, hull, scheduler)
        # metrics and the run's timing (train_seconds) go into summary.json, not into the saved model
        result.summary["surrogate"] = {k: v for k, v in metrics.items() if k != "parity"}
    title = opts.get("title") or f"{study.label.get('vessel') or 'vessel'} — {method}"
    return CapabilityRun(method, study, result, target, title, model, metrics)


def _write(run: CapabilityRun) -> None:
    """Tables (the capability package's), figures and report.html (the report's), atomically into the target."""
    from shipid.capability.outputs import write_tables
    from shipid.report.capability import add_section, parity_figure, write_figures
    from shipid.report.html import HtmlReport, save_figure

    with atomic_directory(run.target) as tmp:
        write_tables(run.result, tmp)
        figures = write_figures(run.result, tmp, run.title)
        report = HtmlReport(f"DP capability: {run.title}")
        add_section(report, run.result, surrogate=run.surrogate_metrics, figure_files=figures)
        report.write(tmp / "report.html")
        if run.surrogate is not None:
            run.surrogate.save(tmp / "surrogate.json")
            save_figure(parity_figure(*run.surrogate_metrics["parity"]), tmp / "surrogate_parity")


def run_capability(opts: dict, base_dir, out_dir, progress=True, source=None, given=None) -> dict:
    """Run the study described by ``opts`` (the ``[capability]`` keys) and write everything into ``out_dir``;
    returns the summary (one per method, keyed by method, when several are asked)."""
    from shipid.capability.failures import select_cases

    opts, notes = validate_options(opts, file=source, given=given)
    for note in notes:
        say(f"note: {note}")
    inputs = load_inputs(opts, base_dir)
    layout, vessel, hull, warnings = inputs
    say("hull quantities and where each came from:\n" + hull.origin_text())
    for w in warnings:
        say(f"warning: {w}")
    methods = opts.get("method", "cppp")
    methods = [methods] if isinstance(methods, str) else list(methods)
    out_dir = Path(out_dir)
    scheduler = opts.get("scheduler") or None
    summaries = {}
    studies = [(m, build_study(opts, m, layout, vessel, hull, base_dir=base_dir)) for m in methods]   # validate everything first
    case_notes = select_cases(layout, opts.get("failures") or ())[1]
    for note in case_notes:
        say(f"note: {note}")
    for method, study in studies:
        target = out_dir if len(methods) == 1 else out_dir / method
        run = _method_run(opts, method, study, inputs, scheduler, target, out_dir, progress, case_notes)
        _write(run)
        if run.surrogate is not None and opts.get("vessel"):
            vpath = Path(base_dir) / opts["vessel"]
            stem = vpath.name[: -len(".vessel.json")] if vpath.name.endswith(".vessel.json") else vpath.stem
            run.surrogate.save(vpath.with_name(f"{stem}.surrogate.json"))
            run.result.summary["surrogate_file"] = str(vpath.with_name(f"{stem}.surrogate.json"))
        summaries[method] = {**run.result.summary, "out_dir": str(target)}
    return summaries if len(methods) > 1 else summaries[methods[0]]


def run_pipeline(config: dict, base_dir: Path, out_dir: Path, source=None) -> dict:
    """Entry point for ``shipid run``: the ``[capability]`` section of a pipeline TOML."""
    section = config.get("capability")
    if not isinstance(section, dict):
        raise PipelineError("no [capability] section", column="capability", expected="a [capability] table")
    return run_capability(dict(section), base_dir, out_dir, progress=True, source=source)


def query_surrogate(path, hs: float, current: float, direction_deg: float) -> dict:
    """The trained surrogate's answer at Hs (m), current (m/s) and direction (deg), capped at its training range
    and flagged so in the answer; ``seconds`` is the query's wall time (s)."""
    import time

    from shipid.capability.surrogate import Surrogate

    model = Surrogate.load(path)
    t0 = time.perf_counter()
    answer = model.answer(hs, current, direction_deg)
    answer["seconds"] = time.perf_counter() - t0
    return answer
