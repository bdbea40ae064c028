"""Figures, tables and the HTML report of the AHP-K study (called by :mod:`shipid.mooring.pipeline`)."""
from __future__ import annotations

import html

import numpy as np
import pandas as pd

from shipid.report.figures import subplots
from shipid.report.html import HtmlReport, save_figure

__all__ = ["cost_energy_figure", "position_figure", "ahpk_figure", "write_mooring_outputs"]

_COLOURS = {"active": "tab:green", "ahpk": "tab:blue", "dp": "tab:red"}
_LABELS = {"active": "Active (winches)", "ahpk": "AHP-K", "dp": "DP"}


def _weather_axis(ax, study):
    """Shade the transitions and write each case's Hs/wind on a twin axis."""
    for k, (case, start) in enumerate(zip(study.weather.cases, study.weather.starts)):
        if k > 0:
            ax.axvspan(start, start + study.weather.transition, color="0.92", lw=0)
    twin = ax.twinx()
    t = np.linspace(0, study.weather.duration, 2000)
    twin.plot(t, study.weather.hs(t), color="0.4", lw=0.8, ls="--", label="Hs (m)")
    twin.plot(t, study.weather.wind(t) / 5.0, color="0.6", lw=0.8, ls=":", label="wind / 5 (m/s)")
    twin.set_ylabel("Hs (m), wind/5 (m/s)", fontsize=8, color="0.4")
    twin.legend(fontsize=7, loc="upper center")
    return twin


def cost_energy_figure(study, logs):
    """Cumulative fuel cost and thruster energy over the run, per mode (the paper's Fig. 7, top)."""
    fig, axes = subplots(2, 1, figsize=(10, 6), sharex=True)
    for mode, log in logs.items():
        dt = study.cost.log_interval
        energy = np.cumsum(log["power"]) * dt
        cost = study.cost.account(1.0)["cost_usd"] * energy
        axes[0].plot(log.t, cost, color=_COLOURS[mode], label=_LABELS[mode])
        axes[1].plot(log.t, energy / 3.6e9, color=_COLOURS[mode], label=_LABELS[mode])
    axes[0].set_ylabel("fuel cost ($)")
    axes[1].set_ylabel("thruster energy (MWh)")
    axes[1].set_xlabel("time (s)")
    for ax in axes:
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8, loc="upper left")
    _weather_axis(axes[0], study)
    fig.tight_layout()
    return fig


def position_figure(study, logs):
    """Horizontal offset over the run per mode, with the watch circle (the paper's Fig. 7, bottom)."""
    fig, ax = subplots(figsize=(10, 4.2))
    for mode, log in logs.items():
        ax.plot(log.t, log["R"], color=_COLOURS[mode], lw=0.9, label=_LABELS[mode])
    ax.axhline(study.options.watch_circle, color="k", lw=1.0, ls="--", label=f"watch circle {study.options.watch_circle:g} m")
    ax.set_yscale("symlog", linthresh=1.0)
    ax.set_ylim(bottom=0.0)
    ax.set_ylabel("offset from the wellhead (m)")
    ax.set_xlabel("time (s)")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, loc="upper left")
    _weather_axis(ax, study)
    fig.tight_layout()
    return fig


def ahpk_figure(study, log):
    """The AHP-K run in detail (the paper's Fig. 8): offset, thrust and power, line tensions."""
    fig, axes = subplots(3, 1, figsize=(10, 8), sharex=True)
    axes[0].plot(log.t, log["R"], color=_COLOURS["ahpk"], lw=0.9)
    axes[0].axhline(study.options.engage_offset, color="tab:orange", lw=0.8, ls=":", label=f"engage {study.options.engage_offset:g} m")
    axes[0].axhline(study.options.watch_circle, color="k", lw=0.8, ls="--", label="watch circle")
    axes[0].set_ylabel("offset (m)")
    axes[0].legend(fontsize=7)
    axes[1].plot(log.t, log["thrust"] / 1e3, color="tab:red", lw=0.8, label="thrust (kN)")
    axes[1].plot(log.t, log["power"] / 1e3 / 10.0, color="tab:purple", lw=0.6, label="power / 10 (kW)")
    axes[1].fill_between(log.t, 0, log["thruster_on"] * axes[1].get_ylim()[1] * 0.05, color="tab:red", alpha=0.3,
                         label="thruster active")
    axes[1].set_ylabel("thruster")
    axes[1].legend(fontsize=7)
    for i in range(study.lines.n):
        axes[2].plot(log.t, log[f"T_{i}"] / 1e3, lw=0.7, label=f"line {i}")
    axes[2].axhline(study.layout.winch.max_pull / 1e3, color="k", lw=0.8, ls="--", label="max pull")
    axes[2].set_ylabel("line tension (kN)")
    axes[2].set_xlabel("time (s)")
    axes[2].legend(fontsize=7, ncol=5)
    for ax in axes:
        ax.grid(alpha=0.3)
    fig.tight_layout()
    return fig


def write_mooring_outputs(folder, study, logs, table, paper, summary):
    """Figures, CSV tables and report.html of an AHP-K study into ``folder``."""
    from pathlib import Path

    folder = Path(folder)
    rep = HtmlReport(study.opts.get("title") or "AHP-K: active hybrid position keeping in the Barents Sea")
    rep.text(f"Rig {study.vessel.name} ({study.vessel.model_kind} model identified from its captive campaign), four "
             f"{study.layout.rope.diameter * 1e3:.0f} mm HMPE ropes (EA {study.layout.rope.EA / 1e6:.1f} MN) to anchors in "
             f"{study.layout.water_depth:g} m of water, winches limited to {study.layout.winch.max_speed:g} m/s, "
             f"{study.layout.winch.max_acceleration:g} m/s², {study.layout.winch.max_pull / 1e3:.0f} kN; one perfect azimuth of "
             f"{study.options.thrust_max / 1e3:.0f} kN; current {study.opts['current']:g} m/s; {len(study.weather.cases)} weather "
             f"cases, {study.weather.duration:.0f} s, {study.opts['transition']:g} s equal-power cross-fades, dt "
             f"{study.options.dt:g} s, logged at 1 Hz.")
    rep.heading("Table 3: costs, emissions and positioning")
    rep.table(table, float_format="{:.4g}", caption="This study, the whole run")
    rep.table(paper, float_format="{:.4g}", caption="The paper's own Table 3 (Major et al.) for the same study")
    ex = pd.DataFrame([{"mode": m, **v["table3_excluding_transitions"]} for m, v in summary["modes"].items()])
    rep.table(ex[[c for c in table.columns if c in ex.columns]], float_format="{:.4g}",
              caption="This study without the transitions between weather cases")
    rows = []
    for case in study.weather.cases:
        wind = case.wind**2 * study.loop.wind(np.radians(case.wind_dir_deg))
        drift = case.hs**2 * study.loop.drift(np.radians(case.wave_dir_deg))
        rows.append({"case": case.label, "wind X (kN)": wind[0] / 1e3, "drift X (kN)": drift[0] / 1e3,
                     **{f"{m}: max offset (m)": next(c["max_offset_m"] for c in summary["modes"][m]["cases"] if c["case"] == case.label)
                        for m in summary["modes"]}})
    rep.heading("Weather cases")
    rep.text("Mean environmental loads along the rig's axis (head-on weather) and the largest offset per mode in "
             "each case (transitions excluded). The 0.44 m/s current adds "
             f"{-study.vessel.forces(np.array([study.opts['current'], 0, 0, 0]))[0] / 1e3:.0f} kN in surge.")
    frame = pd.DataFrame(rows)
    rep.table(frame, float_format="{:.4g}", headers={f"{m}: max offset (m)": f"{_LABELS.get(m, m)}: max offset [m]"
                                                     for m in summary["modes"]})
    frame.to_csv(folder / "weather_cases.csv", index=False, float_format="%.6g")
    for name, fig, caption in (
            ("cost_energy", cost_energy_figure(study, logs),
             "Cumulative fuel cost (top) and thruster energy (bottom) of each positioning mode over the run; dashed and "
             "dotted grey: the weather (Hs, wind/5), shaded: the cross-fades between cases (the paper's Fig. 7, top)."),
            ("position", position_figure(study, logs),
             "Distance from the wellhead of each mode against time on a symmetric-log scale, with the watch circle "
             "(the paper's Fig. 7, bottom).")):
        save_figure(fig, folder / name)
        rep.figure(fig, caption, alt=name.replace("_", " "))
    if "ahpk" in logs:
        fig = ahpk_figure(study, logs["ahpk"])
        save_figure(fig, folder / "ahpk")
        rep.figure(fig, "The AHP-K mode in detail: offset with the engage threshold and the watch circle (top), the "
                        "thruster's thrust and power and when it is on (middle), and the four line tensions against the "
                        "winches' largest pull (bottom) (the paper's Fig. 8).", alt="AHP-K run")
    t = summary["timing"]
    rep.text(f"Speed: {t['simulated_s']:.0f} s simulated in {t['wall_s']:.1f} s ({t['real_time_factor']:.0f}× real time; "
             f"one compiled step of {t['n_instructions']} instructions for all modes).")
    rep.heading("Why our numbers differ from the paper's")
    rep.raw("<ul>" + "".join(f"<li>{html.escape(item)}</li>" for item in _differences(study, summary)) + "</ul>")
    rep.write(folder / "report.html")


def _differences(study, summary) -> list:
    modes = summary["modes"]
    items = [
        "Loads: the paper's physics engine integrates drag on the 3D meshes; here the rig carries the hull forces "
        "identified from its captive campaign (current at the relative velocity), building-block wind and a mean "
        f"drift of R² = {study.opts['drift_reflection']:g} of a reflecting wall with Newman's slow drift — assumed "
        "values, documented in datasets/README.md and the scenario file.",
        "DP control: the paper's PID gains are not given; here P brings the thruster's maximum at 60 % of the watch "
        "circle and D is 70 % of critical (Serraris' rules of thumb), stiffer than the 'not aggressive' gains the "
        "paper blames for its 38.8 m DP peak.",
        "Current: the rig's identified hull model carries the linear damping of the MSS rig's time constants, and it "
        "acts on the velocity relative to the water, so the constant 0.44 m/s current loads the rig with "
        f"{-study.vessel.forces(np.array([study.opts['current'], 0, 0, 0]))[0] / 1e3:.0f} kN in every case (member drag "
        "alone would be about a quarter of that): a large share of the DP thrust, and so of the fuel, is the current.",
        "Thruster activity: a thruster counts as active when it delivers more than 1 % of its maximum thrust; in "
        "DP mode the braked winches hold only 294 kN, so the thruster carries the current throughout.",
        "Weather: Tp is not in the paper's Table 2 (Pierson–Moskowitz from Hs here); one 60-component realisation "
        "per case, head-on; the paper's case lengths are not given (here 4300–4600 s, 300 s fades).",
    ]
    if "dp" in modes and modes["dp"]["table3"]["holds_until_hs_m"] >= max(c.hs for c in study.weather.cases):
        items.append("The paper's DP loses the rig in the 25 m/s, Hs 7 m case; here the mean load of that case is "
                     "well below the 4.18 MN of the perfect thruster, so DP holds it.")
    return items
