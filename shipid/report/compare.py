"""The comparison report: report.html (figures embedded) plus metrics.json and CSV/PNG/SVG beside it."""
from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pandas as pd

from shipid.atomic import atomic_directory
from shipid.report.figures import parity_figure, timeseries_figure, zigzag_figure
from shipid.report.html import HtmlReport, save_figure

__all__ = ["write_comparison_report", "manoeuvre_divergence", "identifiability_table", "MAX_OVERSHOOT_DEG", "MAX_R_PRIME"]

_PREFERRED = ("pure_yaw", "pure_sway", "pure_roll", "yaw_drift", "static_drift")
MAX_OVERSHOOT_DEG = 90.0
"""A 10/10 zigzag overshoot beyond this is no ship's: the simulated model has left its envelope."""
MAX_R_PRIME = 2.0
"""|r| L / U0 beyond this (a turn of diameter L) is no ship's heading rate."""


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


def _worst_runs(comparison, n: int = 6) -> pd.DataFrame:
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


def _or_nan(value):
    return np.nan if value is None else float(value)


def write_comparison_report(comparison, out_dir, harmonic=None, harmonic_summary=None) -> Path:
    """Write the report folder atomically; returns the path of report.html."""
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
        rep.table(summary, float_format="{:.4f}")
        info = pd.DataFrame([{"model": name, "coefficients (free)": fit.statistics["n_free"], "AIC": fit.statistics["aic"],
                              "BIC": fit.statistics["bic"], "condition number": fit.diagnostics["condition_number"],
                              "valid at low speed": fit.envelope["valid_at_low_speed"]}
                             for name, fit in comparison.full_fits.items()])
        rep.table(info, float_format="{:.5g}")
        summary.to_csv(tmp / "summary.csv", index=False)
        # --- the held-out runs each model predicts worst
        rep.heading("Held-out runs predicted worst", level=3)
        rep.text("Per run: RMSE over the run divided by the campaign-wide spread of that DOF. A model that extrapolates "
                 "(a speed or test type seen by no training run of its fold) shows up here.")
        worst = _worst_runs(comparison)
        rep.table(worst, float_format="{:.3g}")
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
            rep.figure(fig, title)
        # --- parity
        rep.heading("Parity on held-out samples")
        held = comparison.heldout_mask
        measured = {d: campaign.column(d)[held] for d in dofs}
        predicted = {name: {d: comparison.heldout_predictions[name][d][held] for d in dofs} for name in comparison.models}
        fig = parity_figure(measured, predicted, dofs, "held-out samples")
        save_figure(fig, tmp / "parity")
        rep.figure(fig, "predicted vs measured, held-out samples")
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
            rep.table(table, float_format="{:.4g}")
            rep.heading("Fitted equations", level=3)
            rep.preformatted(fit.equations(precision=4))
            rep.heading("Validity envelope", level=3)
            env = fit.envelope
            rep.table(pd.DataFrame([{"quantity": k, "min": v[0], "max": v[1]} for k, v in env.items() if isinstance(v, list) and len(v) == 2
                                    and all(isinstance(x, float) for x in v)]), float_format="{:.4g}")
            rep.text(f"Valid at low speed (U → 0): {'yes' if env['valid_at_low_speed'] else 'no'}. Test types: {', '.join(env['test_types'])}.")
        # --- classic PMM analysis
        if harmonic is not None and not harmonic.empty:
            rep.heading("Classic PMM analysis: first-harmonic linear derivatives (prime)")
            rep.text("In-phase and quadrature components of each harmonic run (pure sway, pure yaw, forced roll, no drift). "
                     "Beside the tank values: the same analysis applied to each model's predicted forces for the same runs "
                     "(like for like), and the model's linear derivatives about straight running at that speed (its Jacobian). "
                     "The two model columns differ where nonlinear terms feed the first harmonic (large amplitudes) or, for "
                     "forced roll, where hydrodynamic heel moments are in phase with ṗ.")
            from shipid.identify.harmonic import harmonic_derivatives, summarise_harmonic

            rows = []
            vessels = {name: fit.to_vessel() for name, fit in comparison.full_fits.items()}
            model_harmonics = {name: summarise_harmonic(harmonic_derivatives(campaign, fit.predict(campaign)))
                               .set_index(["test_type", "U", "derivative"])["mean"]
                               for name, fit in comparison.full_fits.items()}
            linear = {(name, U): vessel.linear_derivatives(U=U) for name, vessel in vessels.items()
                      for U in harmonic_summary["U"].unique()}  # one linearisation per model and speed
            for _, r in harmonic_summary.iterrows():
                row = {"test": r["test_type"], "U (m/s)": r["U"], "derivative": r["derivative"], "PMM harmonic": r["mean"],
                       "spread (std)": r["std"], "runs": r["runs"]}
                key = (r["test_type"], r["U"], r["derivative"])
                for name in vessels:
                    row[f"{name} (harmonic)"] = model_harmonics[name].get(key, np.nan)
                    row[f"{name} (linear)"] = linear[(name, r["U"])].get(r["derivative"], np.nan)
                rows.append(row)
            table = pd.DataFrame(rows)
            rep.table(table, float_format="{:.5g}")
            table.to_csv(tmp / "harmonic_derivatives.csv", index=False, float_format="%.8g")
            harmonic.to_csv(tmp / "harmonic_runs.csv", index=False, float_format="%.8g")
        # --- zigzag with the fitted models
        zigzag_rows = []
        if campaign.has_rudder:
            from shipid.simulate import imo_criteria, zigzag
            from shipid.simulate.manoeuvres import envelope_warnings

            rep.heading("Zigzag 10/10 with the fitted models")
            # a model never tested in yaw would turn by extrapolation alone: simulate only those identified in yaw
            in_yaw = {name: fit.identified_in_yaw() for name, fit in comparison.full_fits.items()}
            for name, (ok, reason) in in_yaw.items():
                if not ok:
                    rep.note(f"{name}: no zigzag simulated: the model is not identified in yaw ({reason}); a manoeuvre would "
                             "extrapolate it into motions the campaign never tested. Pure yaw PMM or rotating-arm runs would "
                             "identify its yaw terms.")
            fitted = {name: fit.to_vessel() for name, fit in comparison.full_fits.items() if in_yaw[name][0]}
            results = {name: zigzag(vessel, dt=0.2) for name, vessel in fitted.items()}
            if results:
                fig = zigzag_figure(results, f"10/10 zigzag at U0 = {campaign.particulars.U0:.3g} m/s")
                save_figure(fig, tmp / "zigzag")
                rep.figure(fig, "simulated 10/10 zigzag (rudder rate 2.5 deg/s)")
            rows, notes = [], []
            for name, res in results.items():
                m = res.metrics
                diverged, why = manoeuvre_divergence(res, campaign.particulars)
                checks = {c["criterion"]: c for c in imo_criteria(campaign.particulars, res)}
                first = checks.get("10°/10° zigzag: first overshoot", {})
                second = checks.get("10°/10° zigzag: second overshoot", {})
                if diverged:
                    notes.append(f"{name}: the simulated zigzag DIVERGED ({why}): its overshoots and IMO checks mean nothing.")
                    first = dict(first, status="not evaluated (diverged)")
                    second = dict(second, status="not evaluated (diverged)")
                rows.append({"model": name, "propulsion": res.settings["propulsion_mode"], "diverged": diverged,
                             "1st overshoot (deg)": _or_nan(m.get("overshoot_1_deg")),
                             "IMO limit 1st (deg)": _or_nan(first.get("limit")), "1st": first.get("status", ""),
                             "2nd overshoot (deg)": _or_nan(m.get("overshoot_2_deg")),
                             "IMO limit 2nd (deg)": _or_nan(second.get("limit")), "2nd": second.get("status", ""),
                             "time to 2nd execute (s)": _or_nan(m.get("time_to_second_execute_s")),
                             "max roll (deg)": float(np.rad2deg(np.abs(res.signals["phi"]).max())) if len(res.t) else np.nan,
                             "diverged because": why})
                res.to_pandas().to_csv(tmp / f"zigzag_{name}.csv", index=False, float_format="%.6g")
                notes += [f"{name}: {w}" for w in envelope_warnings(fitted[name], res)]
            zigzag_rows = rows
            if rows:
                rep.table(pd.DataFrame(rows), float_format="{:.3g}")
            rep.text("IMO MSC.137(76) 5.3.3 for the 10/10 zigzag (L/V in s): first overshoot ≤ 10° if L/V < 10, "
                     "5 + 0.5 L/V if 10 ≤ L/V < 30, 20° if L/V ≥ 30; second overshoot ≤ 25°, 17.5 + 0.75 L/V, 40° "
                     "respectively. The propeller holds its rate when the model has a propeller section, else the "
                     "approach thrust is held (column 'propulsion').")
            for note in notes:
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
