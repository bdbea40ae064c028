"""The closing stage of a pipeline: one report with a table of contents, a section per stage (its key
numbers, its main figures, links to its full report and data), rendered by :mod:`shipid.report.demo`."""
from __future__ import annotations

from pathlib import Path

from shipid.report.columns import quantity

__all__ = ["write_pipeline_report", "stage_section", "write_index"]

_FIGURES = {"fit": (), "compare": ("parity", "zigzag"), "capability": ("polar", "dp_numbers"),
            "dp": ("offset_heading", "sweep_polar"), "manoeuvre": ("trajectory", "heading"),
            "mooring": ("ahpk", "cost_energy")}
"""Figure stems shown per stage kind (PNG files of the stage's folder, in this order; the rest stays in its report)."""


def _r2(metrics: dict) -> str:
    return ", ".join(f"{dof} {m['r2']:.3f}" for dof, m in metrics.items() if isinstance(m, dict) and "r2" in m)


def _numbers(res) -> list:
    """(label, value, unit) rows of a stage's key numbers."""
    s, rows = res.summary, []
    if res.kind == "fit":
        rows.append(("Model, estimator", f"{s.get('model')}, {s.get('estimator')}", ""))
        rows.append(("In-sample R² per DOF", _r2(s.get("metrics", {})), "–"))
        rows.append(("Warnings", str(len(s.get("warnings") or [])), ""))
    elif res.kind == "compare":
        rows.append(("Validation", str(s.get("scheme")), ""))
        for model, metrics in (s.get("heldout") or {}).items():
            rows.append((f"Held-out R², {model}", _r2(metrics), "–"))
    elif res.kind == "capability":
        per_method = s if "notation" not in s and all(isinstance(v, dict) for v in s.values()) else {"": s}
        for method, m in per_method.items():
            if m.get("notation"):
                rows.append((f"DNV-ST-0111 Level 1 {method}".strip(), str(m["notation"]), ""))
            limits = m.get("min_max_wind") or m.get("limits")
            if isinstance(limits, (int, float)):
                rows.append((f"Lowest limiting wind {method}".strip(), f"{limits:.1f}", "m/s"))
    elif res.kind == "dp":
        for key, label, unit in (("mean_R", "Mean offset", "m"), ("max_R", "Largest offset", "m"),
                                 ("sigma_psi_deg", "Heading σ", "deg"), ("fuel_kg", "Fuel", "kg")):
            if isinstance(s.get(key), (int, float)):
                rows.append((label, f"{s[key]:.3g}", unit))
        sweep = s.get("sweep") or {}
        if sweep:
            off = sweep.get("drift_off_heading_deg")
            rows.append(("Heading sweep: first drift-off heading", "none" if off is None else f"{off:g}", "deg"))
    elif res.kind == "manoeuvre":
        rows.append(("Manoeuvre", str(s.get("label")), ""))
        for key, value in (s.get("metrics") or {}).items():
            if isinstance(value, (int, float)) and not isinstance(value, bool) and len(rows) < 7:
                label, unit = quantity(key)
                rows.append((label, f"{value:.4g}", unit))
    elif res.kind == "mooring":
        modes = {mode: m.get("table3") or {} for mode, m in (s.get("modes") or {}).items()}
        keys = [k for k in next(iter(modes.values()), {}) if all(isinstance(t.get(k), (int, float)) for t in modes.values())]
        for key in keys:
            label, unit = quantity(key)
            rows.append((f"{label} ({' / '.join(modes)})", " / ".join(f"{t[key]:.4g}" for t in modes.values()), unit))
    rows.append(("Wall time", f"{res.seconds:.1f}", "s"))
    return rows


def stage_section(res, out_dir: Path) -> dict:
    """The report section of one stage result: title, text, numbers, figures and links (paths relative to
    ``out_dir``, the pipeline's output folder)."""
    folder = Path(res.out_dir)
    figures = []
    for stem in _FIGURES.get(res.kind, ()):
        figures += sorted(folder.rglob(f"{stem}.png"))
    links = []
    if res.report is not None and Path(res.report).exists():
        links.append(("Full report", Path(res.report)))
    for key, value in res.products.items():
        for path in value if isinstance(value, list) else [value]:
            if Path(path).exists() and Path(path) != res.report:
                links.append((f"{key}: {Path(path).name}", Path(path)))
    rel = lambda p: Path(p).resolve().relative_to(Path(out_dir).resolve()).as_posix()   # noqa: E731
    return {"title": f"{res.name} ({res.kind})", "text": _TEXT.get(res.kind, ""), "numbers": _numbers(res),
            "figures": [rel(p) for p in figures[:3]], "links": [(label, rel(p)) for label, p in links],
            "warnings": [str(w) for w in (res.summary.get("warnings") or [])] if res.kind == "fit" else []}


_TEXT = {
    "fit": "A model fitted to the campaign and exported as a vessel file (coefficients with their status: fitted, "
           "estimated, fixed, linked, unidentified).",
    "compare": "The models refitted on training runs and judged on held-out runs.",
    "capability": "DP capability: the largest wind each heading holds, intact and with the failure cases.",
    "dp": "Time-domain DP simulation: station keeping, decay tests and the heading sweep.",
    "manoeuvre": "An IMO manoeuvre simulated with the identified model, checked against MSC.137(76).",
    "mooring": "The AHP-K study: active winches, DP and both, over the same weather.",
}


def write_pipeline_report(result) -> Path:
    """OUT/report.html of a staged pipeline: a table of contents and one section per stage."""
    from shipid.report.demo import write_demo_report

    out = Path(result.out_dir)
    sections = [stage_section(res, out) for res in result.stages]
    intro = result.pipeline.description or f"The stages of {result.pipeline.path.name}, in the order they ran."
    return write_demo_report(out, sections, title=result.pipeline.title, intro=intro)


def write_index(out: Path, reports: list) -> Path:
    """out/index.html: one page linking every report under ``out`` (``reports``: paths of report.html files)."""
    from shipid.report.html import HtmlReport

    page = HtmlReport("shipid — reports")
    items = "".join(f'<li><a href="{p.relative_to(out).as_posix()}">{p.parent.relative_to(out).as_posix()}</a></li>' for p in reports)
    page.raw(f"<ul>{items}</ul>")
    return page.write(out / "index.html")
