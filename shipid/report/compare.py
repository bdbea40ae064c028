"""The comparison report: report.html (figures embedded) plus metrics.json and CSV/PNG/SVG beside it."""
from __future__ import annotations

import json
from pathlib import Path

import pandas as pd

from shipid.atomic import atomic_directory
from shipid.report.columns import quantity
from shipid.report.figures import parity_figure, timeseries_figure, zigzag_figure
from shipid.report.html import HtmlReport, save_figure

__all__ = ["render_comparison_report", "identifiability_table"]

_PREFERRED = ("pure_yaw", "pure_sway", "pure_roll", "yaw_drift", "static_drift")


def identifiability_table(fit) -> pd.DataFrame:
    """One row per coefficient the campaign does not identify or the user set: status, value, unit,
    and the source of an estimate or the test that would identify it."""
    rows = []
    for c in fit.coefficients.values():
        if c.status in ("fitted", "at bound"):
            continue
        rows.append({"coefficient": c.name, "status": c.status, "value": c.value, "unit": c.unit,
                     "source": c.source or "",
                     "test that would identify it": c.advice or (f"linked: {c.link[1]:.4g} x {c.link[0]}" if c.link else "")})
    return pd.DataFrame(rows, columns=["coefficient", "status", "value", "unit", "source", "test that would identify it"])


def _words(frame: pd.DataFrame, *columns) -> pd.DataFrame:
    """A copy with the test types of ``columns`` written as words (``pure_yaw`` -> ``pure yaw``) for the HTML."""
    shown = frame.copy()
    for col in columns:
        if col in shown.columns:
            shown[col] = shown[col].map(lambda v: v.replace("_", " ") if isinstance(v, str) else v)
    return shown


def _envelope_table(env: dict) -> pd.DataFrame:
    """Quantity / min / max / unit of the validity envelope (the ranges covered by the fitting data)."""
    rows = []
    for key, value in env.items():
        if isinstance(value, list) and len(value) == 2 and all(isinstance(x, float) for x in value):
            label, unit = quantity(key)
            rows.append({"Quantity": label, "Min": value[0], "Max": value[1], "Unit": unit or "–"})
    return pd.DataFrame(rows, columns=["Quantity", "Min", "Max", "Unit"])


def _example_runs(campaign, heldout_runs, n=3):
    chosen = []
    types = campaign.runs.loc[heldout_runs, "test_type"]
    for kind in _PREFERRED:
        for run_id in types.index[types == kind]:
            chosen.append(run_id)
            break
        if len(chosen) >= n:
            break
    for run_id in heldout_runs:
        if len(chosen) >= n:
            break
        if run_id not in chosen:
            chosen.append(run_id)
    return chosen


def render_comparison_report(analysis, out_dir) -> Path:
    """Write the report folder of a :class:`shipid.workflow.compare.ComparisonAnalysis` atomically; returns
    the path of report.html."""
    comparison = analysis.comparison
    campaign = comparison.campaign
    dofs = campaign.dofs
    out_dir = Path(out_dir)
    with atomic_directory(out_dir) as tmp:
        rep = HtmlReport(f"Model comparison — {campaign.particulars.name}")
        rep.text(campaign.describe().replace("\n", "; "))
        rep.text(f"Validation scheme: {comparison.scheme}. Runs are never split between fitting and validation.")
        # --- summary
        rep.heading("Summary")
        summary = pd.DataFrame(comparison.summary_rows())
        rep.table(summary, float_format="{:.4f}", caption="Goodness of fit per model and DOF (R² and NRMSE dimensionless; "
                                                           "RMSE in N for X, Y and N·m for K, N)")
        info = pd.DataFrame([{"model": name, "coefficients (free)": fit.statistics["n_free"], "AIC": fit.statistics["aic"],
                              "BIC": fit.statistics["bic"], "condition number": fit.diagnostics["condition_number"],
                              "valid at low speed": fit.envelope["valid_at_low_speed"]}
                             for name, fit in comparison.full_fits.items()])
        rep.table(info, float_format="{:.5g}", caption="Size and conditioning of each model's full fit")
        summary.to_csv(tmp / "summary.csv", index=False)
        # --- the held-out runs each model predicts worst
        rep.heading("Held-out runs predicted worst", level=3)
        rep.text("Per run: RMSE over the run divided by the campaign-wide spread of that DOF. A model that extrapolates "
                 "(a speed or test type seen by no training run of its fold) shows up here.")
        worst = analysis.worst_runs
        rep.table(_words(worst, "test_type"), float_format="{:.3g}")
        worst.to_csv(tmp / "worst_heldout_runs.csv", index=False)
        # --- time series of held-out runs
        rep.heading("Held-out runs: measured and predicted forces")
        run_col = campaign.samples["run"].to_numpy()
        heldout_runs = [r for r in campaign.run_ids if r in {x for s in comparison.splits for x in s}]
        for run_id in _example_runs(campaign, heldout_runs):
            mask = run_col == run_id
            info_row = campaign.runs.loc[run_id]
            measured = {d: campaign.column(d)[mask] for d in dofs}
            predicted = {name: {d: comparison.heldout_predictions[name][d][mask] for d in dofs} for name in comparison.models}
            title = f"run {run_id}: {info_row['test_type'].replace('_', ' ')} at U = {info_row['U']:.3g} m/s (held out)"
            fig = timeseries_figure(campaign.samples["t"].to_numpy()[mask], measured, predicted, dofs, title)
            save_figure(fig, tmp / f"timeseries_{run_id}")
            rep.figure(fig, "Measured forces and moments (grey) against each model's prediction over the held-out run, "
                            "one panel per DOF; the models never saw this run.", alt=title)
        # --- parity
        rep.heading("Parity on held-out samples")
        held = comparison.heldout_mask
        measured = {d: campaign.column(d)[held] for d in dofs}
        predicted = {name: {d: comparison.heldout_predictions[name][d][held] for d in dofs} for name in comparison.models}
        fig = parity_figure(measured, predicted, dofs, "held-out samples")
        save_figure(fig, tmp / "parity")
        rep.figure(fig, "Each held-out sample's predicted force against the measured one, one panel per DOF and one colour "
                        "per model; points on the black diagonal are predicted exactly.", alt="parity on held-out samples")
        frame = pd.DataFrame({"run": run_col[held], "t": campaign.samples["t"].to_numpy()[held]})
        for d in dofs:
            frame[f"{d}_measured"] = measured[d]
            for name in comparison.models:
                frame[f"{d}_{name}"] = predicted[name][d]
        frame.to_csv(tmp / "heldout_predictions.csv", index=False, float_format="%.8g")
        # --- coefficients, equations, diagnostics per model
        for name, fit in comparison.full_fits.items():
            rep.heading(f"{name} model", level=2)
            rep.text(f"Fitted on {'the training runs' if len(comparison.splits) == 1 else 'all runs'}; "
                     f"estimator {fit.settings['estimator'].get('estimator')}; weighting {fit.settings['weighting']}.")
            for note in fit.diagnostics.get("notes", []):
                rep.note(note, kind="ok")
            for warning in fit.diagnostics["warnings"]:
                rep.note(warning)
            groups = fit.identifiability()
            rep.heading("Identifiability", level=3)
            rep.text("; ".join(f"{k}: {len(v)}" for k, v in groups.items() if v)
                     + ". Identified: fitted to this campaign (or at a physical sign bound); estimated: added mass from a "
                       "documented empirical formula (the campaign cannot identify it); fixed: set by the user or the "
                       "model; linked: tied to another coefficient; unidentified: not determined by this campaign.")
            ident = identifiability_table(fit)
            if not ident.empty:
                rep.table(ident, float_format="{:.4g}")
                ident.to_csv(tmp / f"identifiability_{name}.csv", index=False, float_format="%.10g")
            table = fit.coefficient_table()
            table.to_csv(tmp / f"coefficients_{name}.csv", index=False, float_format="%.10g")
            rep.heading("Coefficients (95 % intervals)", level=3)
            rep.table(table, float_format="{:.4g}", headers={"name": "Coefficient"})
            rep.heading("Fitted equations", level=3)
            rep.equations(fit.equations(precision=4))
            rep.heading("Validity envelope", level=3)
            env = fit.envelope
            rep.table(_envelope_table(env), float_format="{:.4g}", caption="Ranges covered by the fitting data")
            rep.text(f"Valid at low speed (U → 0): {'yes' if env['valid_at_low_speed'] else 'no'}. Test types: {', '.join(env['test_types'])}.")
        # --- classic PMM analysis
        if analysis.harmonic_table is not None:
            rep.heading("Classic PMM analysis: first-harmonic linear derivatives (prime)")
            rep.text("In-phase and quadrature components of each harmonic run (pure sway, pure yaw, forced roll, no drift). "
                     "Beside the tank values: the same analysis applied to each model's predicted forces for the same runs "
                     "(like for like), and the model's linear derivatives about straight running at that speed (its Jacobian). "
                     "The two model columns differ where nonlinear terms feed the first harmonic (large amplitudes) or, for "
                     "forced roll, where hydrodynamic heel moments are in phase with ṗ.")
            table = analysis.harmonic_table
            rep.table(_words(table, "test"), float_format="{:.5g}", caption="Linear derivatives, prime system (dimensionless)")
            table.to_csv(tmp / "harmonic_derivatives.csv", index=False, float_format="%.8g")
            analysis.harmonic.to_csv(tmp / "harmonic_runs.csv", index=False, float_format="%.8g")
        # --- zigzag with the fitted models
        zz = analysis.zigzag
        zigzag_rows = zz.rows if zz is not None else []
        if zz is not None:
            rep.heading("Zigzag 10/10 with the fitted models")
            for name, reason in zz.not_in_yaw.items():
                rep.note(f"{name}: no zigzag simulated: the model is not identified in yaw ({reason}); a manoeuvre would "
                         "extrapolate it into motions the campaign never tested. Pure yaw PMM or rotating-arm runs would "
                         "identify its yaw terms.")
            if zz.results:
                fig = zigzag_figure(zz.results, f"10/10 zigzag at U0 = {campaign.particulars.U0:.3g} m/s")
                save_figure(fig, tmp / "zigzag")
                rep.figure(fig, "Heading ψ and rudder angle δ (top) and roll φ (bottom) of each fitted model in a simulated "
                                "10°/10° zigzag, rudder rate 2.5 deg/s.", alt="zigzag with the fitted models")
            for name, res in zz.results.items():
                res.to_pandas().to_csv(tmp / f"zigzag_{name}.csv", index=False, float_format="%.6g")
            if zz.rows:
                rep.table(pd.DataFrame(zz.rows), float_format="{:.3g}")
            rep.text("IMO MSC.137(76) 5.3.3 for the 10/10 zigzag (L/V in s): first overshoot ≤ 10° if L/V < 10, "
                     "5 + 0.5 L/V if 10 ≤ L/V < 30, 20° if L/V ≥ 30; second overshoot ≤ 25°, 17.5 + 0.75 L/V, 40° "
                     "respectively. The propeller holds its rate when the model has a propeller section, else the "
                     "approach thrust is held (column Propulsion).")
            for note in zz.notes:
                rep.note(note)
        # --- data notes
        rep.heading("Data")
        sources = {}
        for value in campaign.acceleration_source.values():
            sources[value] = sources.get(value, 0) + 1
        rep.text("Accelerations: " + ", ".join(f"{k} ({v} runs)" for k, v in sources.items())
                 + ". 'harmonic' = analytic derivative of a 3-harmonic fit at the run's ω; 'savgol' = Savitzky-Golay derivative.")
        rep.text(f"Campaign: {campaign.source} (SHA-256 {campaign.content_hash[:16]}…).")
        metrics = comparison.to_json()
        metrics["campaign"] = {"name": campaign.particulars.name, "source": campaign.source, "content_hash": campaign.content_hash}
        from shipid import __version__

        metrics["shipid_version"] = __version__
        metrics["estimators"] = {name: fit.settings["estimator"] for name, fit in comparison.full_fits.items()}
        metrics["identifiability"] = {name: {**fit.identifiability(), "identified_in_yaw": fit.identified_in_yaw()[0]}
                                      for name, fit in comparison.full_fits.items()}
        if zigzag_rows:
            metrics["zigzag"] = zigzag_rows
        (tmp / "metrics.json").write_text(json.dumps(metrics, indent=1, default=float) + "\n")
        rep.write(tmp / "report.html")
    return out_dir / "report.html"
