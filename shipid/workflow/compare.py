"""The compare stage: fit several models, validate them on the same held-out runs, and analyse the result
(worst-predicted runs, the classic PMM harmonic analysis beside each model's, a 10/10 zigzag per model)
for the report, which renders it (:mod:`shipid.report.compare`).
"""
from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pandas as pd

__all__ = ["ComparisonAnalysis", "ZigzagComparison", "compare_stage", "compare_per_model", "analyse_comparison", "manoeuvre_divergence",
           "metrics_of", "write_comparison_report", "write_metrics_only", "MAX_OVERSHOOT_DEG", "MAX_R_PRIME"]

MAX_OVERSHOOT_DEG = 90.0
"""A 10/10 zigzag overshoot beyond this is no ship's: the simulated model has left its envelope."""
MAX_R_PRIME = 2.0
"""|r| L / U0 beyond this (a turn of diameter L) is no ship's heading rate."""


@dataclass
class ZigzagComparison:
    """The 10/10 zigzag of each model identified in yaw: results by model, one table row per model (angles in
    deg, times in s), the models left out (name -> why) and the notes (divergence, envelope)."""

    results: dict = field(default_factory=dict)
    rows: list = field(default_factory=list)
    not_in_yaw: dict = field(default_factory=dict)
    notes: list = field(default_factory=list)


@dataclass
class ComparisonAnalysis:
    """Everything the comparison report shows: the comparison, the worst-predicted held-out runs, the PMM
    harmonic derivatives (prime; None without a harmonic analysis) and the zigzags (None without a rudder)."""

    comparison: object
    worst_runs: pd.DataFrame
    harmonic: pd.DataFrame | None = None
    harmonic_table: pd.DataFrame | None = None
    zigzag: ZigzagComparison | None = None


def compare_stage(campaign, models: dict, **options):
    """The :class:`~shipid.identify.crossval.ModelComparison` of ``models`` (name -> model) on ``campaign``'s held-out
    runs; ``options`` as :func:`~shipid.identify.crossval.compare_models` takes them (folds, holdout, seed, ...)."""
    from shipid.identify.crossval import compare_models

    return compare_models(campaign, models, **options)


def compare_per_model(campaign, models: dict, fixed: dict, links: dict, **options):
    """:func:`compare_models` with each model's own fixed values and links (name -> value in its units).

    One comparison per model, merged: the splits depend only on the campaign, the hold-out and the seed,
    so every model is validated on the same runs."""
    from shipid.identify.crossval import compare_models

    parts = [compare_models(campaign, {kind: model}, fixed=fixed.get(kind) or None, links=links.get(kind) or None,
                            factories={kind: options["factories"][kind]},
                            **{k: v for k, v in options.items() if k != "factories"})
             for kind, model in models.items()]
    merged = parts[0]
    for part in parts[1:]:
        if [sorted(s) for s in part.splits] != [sorted(s) for s in merged.splits]:  # pragma: no cover - a split is deterministic
            raise RuntimeError("the models were validated on different splits")
        for key, value in vars(part).items():
            mine = getattr(merged, key, None)
            if isinstance(value, dict) and isinstance(mine, dict) and mine is not value:
                mine.update(value)       # per-model tables (fits, metrics, predictions, models)
    return merged


def manoeuvre_divergence(result, particulars) -> tuple:
    """(diverged, reason) of a simulated manoeuvre: the simulator stopped it (states out of bounds),
    a signal or metric is not finite, an overshoot beyond ``MAX_OVERSHOOT_DEG`` or a heading rate beyond
    ``MAX_R_PRIME`` (r′ = |r| L / U0)."""
    reasons = []
    if result.settings.get("diverged"):
        reasons.append("the simulation left its bounds and was stopped")
    signals = np.vstack([np.asarray(v, dtype=float) for v in result.signals.values()]) if result.signals else np.zeros((0, 0))
    if signals.size and not np.all(np.isfinite(signals)):
        reasons.append("non-finite states")
    overshoots = [o for o in result.metrics.get("overshoots_deg", []) if o is not None]
    if any(not np.isfinite(o) for o in overshoots):
        reasons.append("non-finite overshoot")
    elif overshoots and max(abs(o) for o in overshoots) > MAX_OVERSHOOT_DEG:
        reasons.append(f"overshoot {max(abs(o) for o in overshoots):.0f}° (beyond {MAX_OVERSHOOT_DEG:g}°)")
    r = np.asarray(result.signals.get("r", []), dtype=float)
    if r.size and np.all(np.isfinite(r)):
        r_prime = float(np.max(np.abs(r))) * particulars.L / particulars.U0
        if r_prime > MAX_R_PRIME:
            reasons.append(f"heading rate r′ = {r_prime:.3g} (beyond {MAX_R_PRIME:g}: a turn tighter than the ship's length)")
    return bool(reasons), "; ".join(reasons)


def worst_runs(comparison, n: int = 6) -> pd.DataFrame:
    """The ``n`` held-out runs each model predicts worst: per DOF the run's RMSE over the campaign-wide range
    of that DOF (dimensionless), sorted by the worst DOF."""
    campaign = comparison.campaign
    run_col = campaign.samples["run"].to_numpy()
    held = comparison.heldout_mask
    rows = []
    for name in comparison.models:
        per_run = []
        for run_id in pd.unique(run_col[held]):
            mask = run_col == run_id
            row = {"model": name, "run": run_id, "test_type": campaign.runs.loc[run_id, "test_type"],
                   "U (m/s)": float(campaign.runs.loc[run_id, "U"])}
            for dof in campaign.dofs:
                measured = campaign.column(dof)
                err = measured[mask] - comparison.heldout_predictions[name][dof][mask]
                row[f"{dof} NRMSE"] = float(np.sqrt(np.mean(err**2)) / max(np.ptp(measured), 1e-300))
            row["worst"] = max(row[f"{d} NRMSE"] for d in campaign.dofs)
            per_run.append(row)
        per_run.sort(key=lambda r: -r["worst"])
        rows += per_run[:n]
    return pd.DataFrame(rows)


def harmonic_table(comparison, harmonic_summary: pd.DataFrame) -> pd.DataFrame:
    """The tank's first-harmonic linear derivatives (prime) beside the same analysis of each model's predicted
    forces (like for like) and each model's linearisation about straight running at that speed."""
    from shipid.identify.harmonic import harmonic_derivatives, summarise_harmonic

    campaign = comparison.campaign
    vessels = {name: fit.to_vessel() for name, fit in comparison.full_fits.items()}
    model_harmonics = {name: summarise_harmonic(harmonic_derivatives(campaign, fit.predict(campaign)))
                       .set_index(["test_type", "U", "derivative"])["mean"]
                       for name, fit in comparison.full_fits.items()}
    linear = {(name, U): vessel.linear_derivatives(U=U) for name, vessel in vessels.items()
              for U in harmonic_summary["U"].unique()}  # one linearisation per model and speed
    rows = []
    for _, r in harmonic_summary.iterrows():
        row = {"test": r["test_type"], "U (m/s)": r["U"], "derivative": r["derivative"], "PMM harmonic": r["mean"],
               "spread (std)": r["std"], "runs": r["runs"]}
        key = (r["test_type"], r["U"], r["derivative"])
        for name in vessels:
            row[f"{name} (harmonic)"] = model_harmonics[name].get(key, np.nan)
            row[f"{name} (linear)"] = linear[(name, r["U"])].get(r["derivative"], np.nan)
        rows.append(row)
    return pd.DataFrame(rows)


def _or_nan(value):
    return np.nan if value is None else float(value)


def zigzag_comparison(comparison) -> ZigzagComparison:
    """The 10/10 zigzag (dt 0.2 s) of each fitted model identified in yaw, with its IMO MSC.137(76) checks."""
    from shipid.simulate import imo_criteria, zigzag
    from shipid.simulate.manoeuvres import envelope_warnings

    particulars = comparison.campaign.particulars
    out = ZigzagComparison()
    # a model never tested in yaw would turn by extrapolation alone: simulate only those identified in yaw
    in_yaw = {name: fit.identified_in_yaw() for name, fit in comparison.full_fits.items()}
    out.not_in_yaw = {name: reason for name, (ok, reason) in in_yaw.items() if not ok}
    fitted = {name: fit.to_vessel() for name, fit in comparison.full_fits.items() if in_yaw[name][0]}
    out.results = {name: zigzag(vessel, dt=0.2) for name, vessel in fitted.items()}
    for name, res in out.results.items():
        m = res.metrics
        diverged, why = manoeuvre_divergence(res, particulars)
        checks = {c["criterion"]: c for c in imo_criteria(particulars, res)}
        first = checks.get("10°/10° zigzag: first overshoot", {})
        second = checks.get("10°/10° zigzag: second overshoot", {})
        if diverged:
            out.notes.append(f"{name}: the simulated zigzag DIVERGED ({why}): its overshoots and IMO checks mean nothing.")
            first = dict(first, status="not evaluated (diverged)")
            second = dict(second, status="not evaluated (diverged)")
        out.rows.append({"model": name, "propulsion": res.settings["propulsion_mode"], "diverged": diverged,
                         "1st overshoot (deg)": _or_nan(m.get("overshoot_1_deg")),
                         "IMO limit 1st (deg)": _or_nan(first.get("limit")), "1st": first.get("status", ""),
                         "2nd overshoot (deg)": _or_nan(m.get("overshoot_2_deg")),
                         "IMO limit 2nd (deg)": _or_nan(second.get("limit")), "2nd": second.get("status", ""),
                         "time to 2nd execute (s)": _or_nan(m.get("time_to_second_execute_s")),
                         "max roll (deg)": float(np.rad2deg(np.abs(res.signals["phi"]).max())) if len(res.t) else np.nan,
                         "diverged because": why})
        out.notes += [f"{name}: {w}" for w in envelope_warnings(fitted[name], res)]
    return out


def analyse_comparison(comparison, harmonic=None, harmonic_summary=None) -> ComparisonAnalysis:
    """What the report shows of ``comparison``; the harmonic table only with a non-empty ``harmonic``
    (per-run first-harmonic analysis) and its ``harmonic_summary``, the zigzags only with a rudder."""
    analysis = ComparisonAnalysis(comparison, worst_runs(comparison))
    if harmonic is not None and not harmonic.empty:
        analysis.harmonic = harmonic
        analysis.harmonic_table = harmonic_table(comparison, harmonic_summary)
    if comparison.campaign.has_rudder:
        analysis.zigzag = zigzag_comparison(comparison)
    return analysis


def write_comparison_report(comparison, out_dir, harmonic=None, harmonic_summary=None) -> Path:
    """Analyse ``comparison`` and write its report folder atomically; returns the path of report.html."""
    from shipid.report.compare import render_comparison_report

    return render_comparison_report(analyse_comparison(comparison, harmonic, harmonic_summary), out_dir)


def metrics_of(comparison, fixed: dict) -> dict:
    """The content of metrics.json (as the HTML report writes it) plus the --fix values per model."""
    from shipid import __version__

    campaign = comparison.campaign
    metrics = comparison.to_json()
    metrics["campaign"] = {"name": campaign.particulars.name, "source": campaign.source, "content_hash": campaign.content_hash}
    metrics["shipid_version"] = __version__
    metrics["estimators"] = {name: fit.settings["estimator"] for name, fit in comparison.full_fits.items()}
    metrics["fixed"] = {kind: {n: {"value": v, "unit": comparison.models[kind].units()[n]} for n, v in values.items()}
                        for kind, values in fixed.items() if values}
    return metrics


def write_metrics_only(comparison, out_dir, fixed: dict) -> Path:
    """metrics.json, summary.csv and coefficients_MODEL.csv into ``out_dir`` (atomically); returns metrics.json."""
    from shipid.atomic import atomic_directory, plain

    out_dir = Path(out_dir)
    with atomic_directory(out_dir) as tmp:
        pd.DataFrame(comparison.summary_rows()).to_csv(tmp / "summary.csv", index=False, float_format="%.8g")
        for name, fit in comparison.full_fits.items():
            fit.coefficient_table().to_csv(tmp / f"coefficients_{name}.csv", index=False, float_format="%.10g")
        (tmp / "metrics.json").write_text(json.dumps(plain(metrics_of(comparison, fixed)), indent=1, default=float) + "\n")
    return out_dir / "metrics.json"
