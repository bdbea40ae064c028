"""Figures, tables and the HTML report of a DP simulation study (called by :mod:`shipid.dp.pipeline`)."""
from __future__ import annotations

import numpy as np
import pandas as pd

from shipid.report.columns import quantity
from shipid.report.figures import new_figure, subplots
from shipid.report.html import HtmlReport, save_figure

__all__ = ["offset_heading_figure", "thrust_figure", "decay_figure", "sweep_polar_figure", "write_dp_outputs"]

_UNITS = {"t": "s", "x": "m", "y": "m", "psi": "rad", "R": "m", "psi_error": "rad", "X_thr": "N", "Y_thr": "N",
          "N_thr": "N m", "X_req": "N", "Y_req": "N", "N_req": "N m", "power": "W", "alloc_scale": "-", "bias_x": "N",
          "bias_y": "N", "bias_n": "N m", "x_hat": "m", "y_hat": "m", "psi_hat": "rad", "x_meas": "m", "y_meas": "m",
          "psi_meas": "rad"}


def offset_heading_figure(traces, stats, title):
    """Horizontal offset R and heading against time with mean and mean ± σ (Serraris 2009, Fig. 10)."""
    t = traces["t"]
    fig, axes = subplots(2, 1, figsize=(9, 5.2), sharex=True)
    R, psi = traces["R"], np.rad2deg(traces["psi"])
    axes[0].plot(t, R, color="tab:red", lw=0.7, label="time trace")
    axes[1].plot(t, psi, color="tab:blue", lw=0.7, label="time trace")
    if stats.get("mean_R") is not None:
        m, s = stats["mean_R"], stats["sigma_R"]
        axes[0].axhline(m, color="k", lw=1.0, label=f"mean = {m:.2f} m")
        axes[0].axhline(m + s, color="k", lw=0.8, ls="--", label=f"mean ± std, std = {s:.2f} m")
        axes[0].axhline(max(m - s, 0.0), color="k", lw=0.8, ls="--")
        mp, sp = stats["mean_psi_deg"], stats["sigma_psi_deg"]
        hp = np.rad2deg(np.median(traces["psi"] - traces["psi_error"]))
        axes[1].axhline(hp + mp, color="k", lw=1.0, label=f"mean = {hp + mp:.2f}°")
        axes[1].axhline(hp + mp + sp, color="k", lw=0.8, ls="--", label=f"mean ± std, std = {sp:.2f}°")
        axes[1].axhline(hp + mp - sp, color="k", lw=0.8, ls="--")
    tr = stats.get("transient_s") or 0.0
    for ax in axes:
        if tr > 0:
            ax.axvspan(0, tr, color="0.9", label="start-up (not analysed)")
        ax.legend(fontsize=7, loc="upper right")
        ax.grid(alpha=0.3)
    axes[0].set_ylabel("horizontal offset R (m)")
    axes[1].set_ylabel("heading (deg)")
    axes[1].set_xlabel("time (s)")
    axes[0].set_title(title, fontsize=10)
    fig.tight_layout()
    return fig


def thrust_figure(traces, stats, thrusters, title):
    """Required and delivered force and moment against time, and each thruster's utilisation."""
    t = traces["t"]
    fig, axes = subplots(4, 1, figsize=(9, 8), sharex=False)
    for ax, (req, thr, label, unit) in zip(axes[:3], (("X_req", "X_thr", "surge force", "kN"), ("Y_req", "Y_thr", "sway force", "kN"),
                                                   ("N_req", "N_thr", "yaw moment", "MN·m"))):
        k = 1e-3 if unit == "kN" else 1e-6
        ax.plot(t, k * traces[req], color="0.5", lw=0.6, label="required")
        ax.plot(t, k * traces[thr], color="tab:green", lw=0.7, label="delivered")
        ax.set_ylabel(f"{label} ({unit})", fontsize=8)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7, loc="upper right")
    util = stats.get("utilisation") or {}
    names = [n for n in thrusters if n in util]
    if names:
        x = np.arange(len(names))
        axes[3].bar(x - 0.2, [util[n]["mean"] for n in names], width=0.4, label="mean")
        axes[3].bar(x + 0.2, [util[n]["max"] for n in names], width=0.4, label="max")
        axes[3].set_xticks(x, names)
        axes[3].set_ylabel("|T| / T_max")
        axes[3].axhline(1.0, color="k", lw=0.8)
        axes[3].legend(fontsize=7)
    axes[2].set_xlabel("time (s)")
    axes[0].set_title(title, fontsize=10)
    fig.tight_layout()
    return fig


def decay_figure(decays):
    """Decay tests non-dimensionalised by the natural period (Serraris 2009, Fig. 2): motion and thrust."""
    fig, axes = subplots(len(decays), 2, figsize=(9, 2.4 * len(decays) + 0.5), squeeze=False)
    for row, d in zip(axes, decays):
        T = d.predicted["natural_period_s"]
        tau = d.t / T
        row[0].plot(tau, d.response / d.amplitude, color="tab:red", lw=1.2, label="simulation")
        z, wn = d.predicted["damping_ratio"], 2 * np.pi / T
        if z < 1:
            wd = wn * np.sqrt(1 - z * z)
            lin = np.exp(-z * wn * d.t) * (np.cos(wd * d.t) + z * wn / wd * np.sin(wd * d.t))
            row[0].plot(tau, lin, color="k", lw=0.9, ls="--", label=f"linearised (ζ = {z:.2f})")
        row[0].set_ylabel(f"{d.dof}: q/q0")
        row[0].legend(fontsize=7)
        row[1].plot(tau, d.thrust / d.force_max, color="tab:green", lw=1.0)
        row[1].set_ylabel("thrust / max")
        for ax in row:
            ax.grid(alpha=0.3)
            ax.axhline(0, color="0.5", lw=0.6)
    for ax in axes[-1]:
        ax.set_xlabel("t / T_P")
    fig.tight_layout()
    return fig


def sweep_polar_figure(sweep):
    """σ(R) and σ(ψ) against the set-point heading: polar (top) and as Serraris (2009) Fig. 11 (bottom)."""
    h_deg = np.asarray(sweep.headings_deg, float)
    h = np.deg2rad(h_deg)
    sr = np.array([s["sigma_R"] if s["sigma_R"] is not None else np.nan for s in sweep.stats])
    sp = np.array([s["sigma_psi_deg"] if s["sigma_psi_deg"] is not None else np.nan for s in sweep.stats])
    off = np.array([bool(s["drift_off"] or s["persistent_saturation"]) for s in sweep.stats])
    fig = new_figure(figsize=(10, 8.6))
    for k, (values, label, unit) in enumerate(((sr, "σ(R) (m)", "m"), (sp, "σ(ψ) (deg)", "deg"))):
        ax = fig.add_subplot(2, 2, k + 1, projection="polar")
        ax.plot(h, values, "o-", color="tab:blue", ms=4)
        if off.any():
            ax.plot(h[off], values[off], "x", color="tab:red", ms=8, mew=2, label="drift-off / saturated")
            ax.legend(fontsize=7, loc="lower left")
        _heading_axes(ax, unit)             # after the data: the radial limit follows them
        ax.set_title(f"{label} against set-point heading", fontsize=9, pad=16)
        lin = fig.add_subplot(2, 2, k + 3)
        lin.plot(h_deg, values, "o-", color="tab:blue", ms=4)
        if off.any():
            lin.plot(h_deg[off], values[off], "x", color="tab:red", ms=8, mew=2, label="drift-off / saturated")
            lin.legend(fontsize=7)
        lin.set_xlabel("set-point heading (deg)")
        lin.set_ylabel(label)
        lin.grid(alpha=0.3)
    fig.tight_layout()
    return fig


def _heading_axes(ax, unit):
    """Compass headings (0° N at the top, clockwise), labels every 45°, at most four radial ticks carrying the unit."""
    from matplotlib.ticker import FuncFormatter, MaxNLocator

    ax.set_theta_zero_location("N")
    ax.set_theta_direction(-1)
    names = {0: "0° N", 90: "90° E", 180: "180° S", 270: "270° W"}
    ax.set_thetagrids(range(0, 360, 45), [names.get(a, f"{a}°") for a in range(0, 360, 45)], fontsize=9)
    ax.tick_params(axis="x", pad=6)
    ax.set_ylim(0.0, 1.1 * ax.get_ylim()[1])     # from the centre, with room beyond the largest value
    ax.yaxis.set_major_locator(MaxNLocator(nbins=4, min_n_ticks=2))
    ax.yaxis.set_major_formatter(FuncFormatter(lambda v, _: f"{v:g} {unit}" if v > 0 else ""))
    ax.set_rlabel_position(112.5)
    ax.tick_params(axis="y", labelsize=8)


def _traces_frame(traces) -> pd.DataFrame:
    frame = pd.DataFrame(traces)
    for name in ("psi", "psi_error", "psi_hat", "psi_meas"):
        if name in frame:
            frame[f"{name}_deg"] = np.rad2deg(frame[name])
    return frame


def write_dp_outputs(folder, summary, run, decays, sweep, sim, title):
    """Write the figures, CSV tables and report.html of a DP study into ``folder``."""
    from pathlib import Path

    folder = Path(folder)
    rep = HtmlReport(title)
    rep.text(f"Vessel {sim.vessel.name} ({sim.vessel.model_kind} model, {sim.plant.ndof} DOF), thrusters "
             f"{', '.join(sim.thrusters.names)}. Directions: where the environment comes FROM, clockwise, relative to "
             "the bow at the set-point heading.")
    g = sim.gains
    gains = pd.DataFrame({"DOF": ["surge", "sway", "yaw"], "P": g.P, "D": g.D, "I": g.I, "F_max": g.F_max,
                          "M + a": g.mass, "T_P (s)": g.natural_period, "ζ controller": g.damping_ratio})
    gain_headers = {"P": "P [N/m; yaw N·m/rad]", "D": "D [N·s/m; yaw N·m·s/rad]", "I": "I [N/(m·s); yaw N·m/(rad·s)]"}
    rep.heading("Controller")
    rep.text("Gains from the rules of thumb of Serraris (2009), eqs. (10)–(12): P delivers the largest force at "
             f"{100 * g.notes.get('stiffness_fraction', 0.6):.0f} % of the allowed excursion "
             f"({g.notes.get('excursion_m', 0):g} m, {g.notes.get('heading_excursion_deg', 0):g}°), D at "
             f"{100 * g.notes.get('damping_fraction', 0.6):.0f} % of critical.")
    rep.table(gains, float_format="{:.4g}", headers=gain_headers,
              caption="PID gains per DOF; the natural period is 2π√((M + a)/P)")
    gains.to_csv(folder / "gains.csv", index=False, float_format="%.8g")
    if run is not None:
        stats = run.stats
        rep.heading("Station keeping")
        sc = run.settings["scenario"]
        rep.text(f"Wind {sc['wind_speed']:g} m/s from {sc['wind_dir_deg']:g}° (gusts: {sc['gusts'] or 'none'}), current "
                 f"{sc['current_speed']:g} m/s from {sc['current_dir_deg']:g}°, Hs {sc['hs']:g} m"
                 + (f", Tp {sc['tp']:g} s" if sc.get("tp") else "") + f" from {sc['wave_dir_deg']:g}°; heading "
                 f"{sc['heading_deg']:g}°; {sc['duration']:g} s simulated, the first {stats['transient_s']:g} s not analysed.")
        keys = ["mean_R", "sigma_R", "max_R", "mean_psi_deg", "sigma_psi_deg", "max_abs_psi_deg", "mean_utilisation",
                "mean_power_kW", "fuel_kg", "saturated_fraction", "drift_off", "drift_off_time_s"]
        rep.table(_stats_table(stats, keys), float_format="{:.4g}",
                  caption=f"Statistics after the first {stats['transient_s']:g} s")
        travel = stats.get("azimuth_travel_deg_per_h") or {}
        if travel:
            rep.text("Azimuth travel (slewing, deg per hour): " + ", ".join(f"{k} {v:.0f}" for k, v in travel.items() if v is not None)
                     + ". The allocation minimises Σ(T/T_max)² at every step (Serraris eq. 13) with no penalty on turning, so a "
                     "small demand that changes sign swings an azimuth round; a DP engineer would add thrust biasing "
                     "(ThrusterSystem azimuth_bias) where that matters.")
        if stats["drift_off"]:
            rep.raw(f'<p class="warn">Drift-off at t = {stats["drift_off_time_s"]:.0f} s: the vessel left the '
                    f'{stats["drift_off_radius_m"]:g} m circle (or its heading limit).</p>')
        fig = offset_heading_figure(run.traces, stats, title)
        save_figure(fig, folder / "offset_heading")
        rep.figure(fig, "Distance R from the set point (top) and heading (bottom) against time, with their mean and "
                        "mean ± one standard deviation; the shaded start-up is left out of the statistics "
                        "(Serraris 2009, Fig. 10 style).", alt="offset and heading")
        fig = thrust_figure(run.traces, stats, sim.thrusters.names, title)
        save_figure(fig, folder / "thrust")
        rep.figure(fig, "Force and moment the controller asks for (grey) and the thrusters deliver (green) against time; "
                        "bottom: each thruster's mean and largest |T|/T_max.", alt="thrust")
        frame = _traces_frame(run.traces)
        _csv_with_units(frame, folder / "timeseries.csv")
        t = run.timing
        rep.text(f"Speed: {t['steps']} steps in {t['run_s']:.2f} s ({t['us_per_step']:.1f} µs per step, "
                 f"{t['real_time_factor']:.0f}× real time; compiled step of {t['n_instructions']} instructions).")
    if decays:
        rep.heading("Decay tests")
        rows = [{"DOF": d.dof, "amplitude": d.amplitude, "T_P predicted (s)": d.predicted["natural_period_s"],
                 "T_P fitted (s)": d.measured["natural_period_s"], "ζ predicted": d.predicted["damping_ratio"],
                 "ζ fitted": d.measured["damping_ratio"]} for d in decays]
        table = pd.DataFrame(rows)
        rep.table(table, float_format="{:.4g}", caption="Natural period and damping ratio: predicted from the gains, "
                                                        "fitted to the simulated decay")
        table.to_csv(folder / "decay.csv", index=False, float_format="%.8g")
        fig = decay_figure(decays)
        save_figure(fig, folder / "decay")
        rep.figure(fig, "Left: the released offset q/q0 of each DOF, simulated and as the linearised model predicts; "
                        "right: the thrust it takes, as a fraction of the largest. Time in natural periods "
                        "T_P = 2π√((M + a)/P) (Serraris 2009, Fig. 2 style).", alt="decay tests")
    if sweep is not None:
        rep.heading("Heading sweep")
        table = sweep.table()
        rep.table(table, float_format="{:.4g}", caption="Statistics per set-point heading")
        table.to_csv(folder / "sweep.csv", index=False, float_format="%.8g")
        off = sweep.drift_off_heading_deg
        rep.text("No drift-off in the headings swept." if off is None else
                 f"The vessel drifts off (or saturates persistently) from a set-point heading of {off:g}°.")
        fig = sweep_polar_figure(sweep)
        save_figure(fig, folder / "sweep_polar")
        rep.figure(fig, "Standard deviation of the offset (left) and of the heading (right) at each set-point heading, "
                        "as polars (compass headings, top) and against the heading (bottom); crosses mark drift-off or "
                        "persistent saturation (Serraris 2009, Fig. 11).", alt="heading sweep")
        rep.text(f"Sweep speed: {sweep.timing['simulated_s']:.0f} s simulated in {sweep.timing['wall_s']:.1f} s "
                 f"({sweep.timing['real_time_factor']:.0f}× real time in aggregate).")
    for note in summary.get("notes") or []:
        rep.note(str(note))
    rep.write(folder / "report.html")


def _stats_table(stats: dict, keys) -> pd.DataFrame:
    """Quantity / value / unit rows of the station-keeping statistics (human labels; the JSON keeps the keys)."""
    rows = []
    for key in keys:
        label, unit = quantity(key)
        rows.append({"Quantity": label, "Value": stats.get(key), "Unit": unit or "–"})
    return pd.DataFrame(rows, columns=["Quantity", "Value", "Unit"])


def _csv_with_units(frame, path):
    units = {**_UNITS, **{c: "deg" for c in frame.columns if c.endswith("_deg")}}
    with open(path, "w", encoding="utf-8", newline="") as fh:
        fh.write("# units: " + ",".join(units.get(c, "-") for c in frame.columns) + "\n")
        frame.to_csv(fh, index=False, float_format="%.7g")
