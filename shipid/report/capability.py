"""Capability figures and the HTML section: polar plots (0° = head-on at the top, clockwise, directions
the environment comes FROM), DP-number polar, surrogate parity plot."""
from __future__ import annotations

from pathlib import Path

import numpy as np

from shipid.report.columns import quantity
from shipid.report.figures import new_figure, subplots
from shipid.report.html import HtmlReport, save_figure

__all__ = ["polar_figure", "dp_number_figure", "parity_figure", "write_figures", "add_section", "conditions_text"]


# every 45° (12 labels at 30° crowd a 7-inch polar); the four principal directions say what they are
_COMPASS = {0: "0° head-on", 90: "90°\nstarboard", 180: "180° astern", 270: "270°\nport"}


def _polar_axes(fig, pos=111):
    ax = fig.add_subplot(*(pos if isinstance(pos, tuple) else (pos,)), projection="polar")
    ax.set_theta_zero_location("N")     # head-on at the top
    ax.set_theta_direction(-1)          # clockwise: 90° = from starboard
    angles = list(range(0, 360, 45))
    ax.set_thetagrids(angles, [_COMPASS.get(a, f"{a}°") for a in angles], fontsize=9)
    ax.tick_params(axis="x", pad=7)     # angle labels clear of the outer ring
    return ax


def _radial_units(ax, unit, nbins=4, integer=False):
    """At most ``nbins`` radial ticks, the unit on each label, on a white box so that curves do not hide them;
    the labels sit at 112.5°, between two angle labels."""
    from matplotlib.ticker import FuncFormatter, MaxNLocator

    ax.yaxis.set_major_locator(MaxNLocator(nbins=nbins, integer=integer, min_n_ticks=2))
    ax.yaxis.set_major_formatter(FuncFormatter(lambda v, _: (f"{v:g} {unit}".strip()) if v > 0 else ""))
    ax.set_rlabel_position(112.5)
    ax.yaxis.set_zorder(10)             # tick labels above the curves
    ax.tick_params(axis="y", labelsize=8)
    for label in ax.get_yticklabels():
        label.set_bbox({"facecolor": "white", "edgecolor": "none", "alpha": 0.8, "pad": 0.5})


def _closed(deg, val):
    th = np.radians(np.append(deg, deg[0] + 360.0))
    return th, np.append(val, val[0])


def _case_style(key, kind):
    """Intact thick and on top; redundancy-group failures (DNV's WCSF candidates) solid; single thrusters dashed."""
    if key == "intact":
        return {"lw": 2.6, "color": "black", "zorder": 6}
    if kind == "group":
        return {"lw": 1.6, "zorder": 4}
    return {"lw": 1.0, "ls": "--", "zorder": 3}


def conditions_text(summary) -> str:
    """One line with the environment behind a plot: sea, current model, dynamic factor."""
    if not summary:
        return ""
    if summary.get("method") == "dnv-l1":
        return ("DNV-ST-0111 Table 2-1 wind, Hs, Tp and current tied to the wind, collinear; "
                "DNV L1 load formulas; dynamic factor 1.25")
    waves = summary.get("waves", "")
    sea = {"wind-sea": "wind sea Hs = 0.21 V²/g", "none": "no waves"}.get(waves, f"Hs = {waves} m")
    cur = {"ModelCurrent": "current loads from the identified model", "DnvCurrent": "current loads: DNV L1 formula",
           "CoefficientCurrent": "current loads from coefficient tables"}.get(summary.get("current_model"), "")
    return "; ".join(x for x in (f"wind ({summary.get('wind_model', '')})", sea, cur, "collinear") if x)


def polar_figure(cap, by="current", case="intact", title="", conditions=""):
    """Limiting wind speed polar: one curve per current (``by='current'``) or per case (``by='case'``)."""
    fig = new_figure(figsize=(7.0, 7.4))
    ax = _polar_axes(fig)
    kinds = dict(zip(cap["case"], cap["kind"])) if "kind" in cap.columns else {}
    if by == "current":
        sub = cap[cap["case"] == case]
        groups = sub.groupby("current")
        label = lambda k: f"{k:g} m/s"      # noqa: E731
        legend_title = f"{case}, current speed"
    else:
        groups = cap.groupby("case", sort=False)
        label = str
        legend_title = "case"
    for key, g in groups:
        g = g.sort_values("direction_deg")
        th, r = _closed(g["direction_deg"].to_numpy(), g["max_wind"].to_numpy())
        style = _case_style(key, kinds.get(key, "")) if by == "case" else {"lw": 1.8}
        ax.plot(th, r, marker="." if len(g) <= 72 else None, ms=4, label=label(key), **style)
    ax.set_ylim(bottom=0.0)
    _radial_units(ax, "m/s")
    head = (title + "\n" if title else "") + "Limiting mean wind speed at 10 m [m/s] — direction the environment comes FROM"
    ax.set_title(head, fontsize=9, pad=18)
    if conditions:
        fig.text(0.5, 0.015, conditions, ha="center", fontsize=7, wrap=True)
    ax.legend(loc="upper left", bbox_to_anchor=(-0.16, -0.04), fontsize=7.5, ncol=3, title=legend_title,
              title_fontsize=8, frameon=False)
    fig.subplots_adjust(bottom=0.2, top=0.88)
    return fig


def polar_cases_figure(cap, title="", conditions=""):
    """One polar panel per current speed, one curve per case (intact thick, groups solid, singles dashed):
    one figure instead of one per current (a third of the drawing time)."""
    currents = sorted(cap["current"].unique())
    n = len(currents)
    fig = new_figure(figsize=(5.2 * n, 6.4))
    kinds = dict(zip(cap["case"], cap["kind"])) if "kind" in cap.columns else {}
    top = float(cap["max_wind"].max()) * 1.05 if len(cap) else 1.0
    for i, vc in enumerate(currents):
        ax = _polar_axes(fig, (1, n, i + 1))
        for key, g in cap[cap["current"] == vc].groupby("case", sort=False):
            g = g.sort_values("direction_deg")
            th, r = _closed(g["direction_deg"].to_numpy(), g["max_wind"].to_numpy())
            ax.plot(th, r, label=str(key), **_case_style(key, kinds.get(key, "")))
        ax.set_ylim(0.0, top)
        _radial_units(ax, "m/s")
        ax.set_title(f"current {vc:g} m/s", fontsize=9, pad=14)
    handles, labels = fig.axes[0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="lower center", ncol=min(6, len(labels)), fontsize=7.5, frameon=False, title="case",
               title_fontsize=8, bbox_to_anchor=(0.5, 0.06))
    head = (title + "\n" if title else "") + "Limiting mean wind speed at 10 m [m/s] per case — direction the environment comes FROM"
    fig.suptitle(head, fontsize=9)
    if conditions:
        fig.text(0.5, 0.015, conditions, ha="center", fontsize=7, wrap=True)
    fig.subplots_adjust(bottom=0.24, top=0.84, wspace=0.35)
    return fig


def dp_number_figure(cap, title="", conditions=""):
    """DNV-ST-0111 Level 1 DP capability numbers per heading, one curve per case."""
    fig = new_figure(figsize=(7.0, 7.4))
    ax = _polar_axes(fig)
    kinds = dict(zip(cap["case"], cap["kind"])) if "kind" in cap.columns else {}
    for key, g in cap.groupby("case", sort=False):
        g = g.sort_values("direction_deg")
        th, r = _closed(g["direction_deg"].to_numpy(), g["dp_number"].to_numpy())
        # intact on top and thicker: failure curves often coincide with it
        ax.plot(th, r, marker=".", ms=4, label=str(key), **_case_style(key, kinds.get(key, "")))
    ax.set_rlim(0, 11)
    _radial_units(ax, "", nbins=6, integer=True)    # 2, 4, … 10: eleven labels would overlap
    ax.set_title((title + "\n" if title else "") + "DP capability number (Beaufort) — direction the environment comes FROM",
                 fontsize=9, pad=18)
    if conditions:
        fig.text(0.5, 0.015, conditions, ha="center", fontsize=7, wrap=True)
    ax.legend(loc="upper left", bbox_to_anchor=(-0.16, -0.04), fontsize=7.5, ncol=3, title="case", title_fontsize=8,
              frameon=False)
    fig.subplots_adjust(bottom=0.2, top=0.88)
    return fig


def parity_figure(actual, predicted, title="surrogate"):
    """Predicted against computed limiting wind speed (the paper's Fig. 12)."""
    fig, ax = subplots(figsize=(5, 5))
    ax.scatter(actual, predicted, s=6, alpha=0.6)
    lim = [0, max(float(np.max(actual)), float(np.max(predicted))) * 1.05]
    ax.plot(lim, lim, "k--", lw=1)
    ax.set_xlim(lim)
    ax.set_ylim(lim)
    ax.set_xlabel("computed max wind speed [m/s]")
    ax.set_ylabel("MLP max wind speed [m/s]")
    ax.set_title(title)
    return fig


def write_figures(result, out_dir, title="") -> dict:
    """polar.png/svg (intact, one curve per current); for cppp with failures polar_cases.png (one panel per
    current, one curve per case); for dnv-l1 polar.* (limiting wind per case) and dp_numbers.*."""
    out = Path(out_dir)
    figs = {}
    cap = result.capability
    summary = result.summary
    method = summary.get("method")
    cond = conditions_text(summary)
    if method == "cppp":
        figs["polar"] = polar_figure(cap, "current", "intact", title, cond)
        if cap["case"].nunique() > 1:
            figs["polar_cases"] = polar_cases_figure(cap, title, cond)
    else:
        figs["polar"] = polar_figure(cap, "case", title=title, conditions=cond)
        figs["dp_numbers"] = dp_number_figure(cap, title=f"{title} — {summary.get('notation', '')}", conditions=cond)
    paths = {}
    for name, fig in figs.items():
        # SVG for the figures a report quotes first; PNG for every figure
        formats = ("png", "svg") if name in ("polar", "dp_numbers") else ("png",)
        # the multi-panel figure is wide: 90 dpi keeps its panels as sharp as the single polar at 110
        paths[name] = save_figure(fig, out / name, formats=formats, dpi=90 if name == "polar_cases" else 110, tight=False)
    return paths


def _inputs_section(report: HtmlReport, s: dict) -> None:
    """Where every hull quantity came from, what was forced, the power sources and the checks' cost."""
    import pandas as pd

    for w in s.get("forced", []):
        report.note(f"accepted with --force: {w}")
    if s.get("hull"):
        rows = []
        for k, v in s["hull"].items():
            if k in ("note", "source"):
                continue
            label, unit = quantity(k, v["unit"])
            rows.append({"Quantity": label, "Key": k, "Value": f"{v['value']:.6g}" if isinstance(v["value"], (int, float))
                         else str(v["value"]), "Unit": unit or "–", "Where it came from": v["origin"]})
        frame = pd.DataFrame(rows)
        report.table(frame, caption="Hull quantities and where each came from (the vessel file wins where both files give "
                                    "one, after checking that they agree to 5 %)")
    if s.get("power_sources"):
        report.table(pd.DataFrame(s["power_sources"]).assign(thrusters=lambda f: f["thrusters"].map(", ".join)),
                     caption="Power sources (DNV-ST-0111 3.12)")
        report.text(s.get("power_note", ""))
    if s.get("checks"):
        c = s["checks"]
        report.text(f"Checks after the limit search ({c['what']}): {c['seconds']:.2f} s, {c['lp_solves']} LP and "
                    f"{c['program_solves']} power-cone solves, {c['power_limited_rows']} heading(s) limited by the power.")
    for note in s.get("failure_notes", []):
        report.text(f"Failure cases: {note}.")


def add_section(report: HtmlReport, result, title="DP capability", surrogate=None, figure_files=None) -> None:
    """The capability section: notation, polar plots, per-heading tables (the paper's Table 2).

    ``figure_files``: what :func:`write_figures` returned; the report then embeds those PNGs instead of
    drawing the figures a second time."""
    files = {k: next((p for p in v if str(p).endswith(".png")), None) for k, v in (figure_files or {}).items()}

    def show(name, make, caption):
        if files.get(name) is not None:
            report.image(files[name], caption)
        else:
            report.figure(make(), caption)

    s = result.summary
    cap = result.capability
    report.heading(title, 2)
    report.text(f"Method: {s.get('method')}. Directions are where wind, waves and current come FROM, clockwise from "
                f"the bow (0° = head-on, 90° = from starboard). Limiting wind speeds are exact to {s.get('tolerance_m_s')} m/s "
                "(thrust sets with exact arcs; the solver's bracket is max_wind_upper: every value shown can be held).")
    if "notation" in s:
        report.note(f"{s['notation']}  (A, B: intact within ±30° of the bow and over 360°; C, D: worst-case single failure)", "ok")
    report.heading("Capability plots", 3)
    if s.get("method") == "cppp":
        cond = conditions_text(s)
        show("polar", lambda: polar_figure(cap, "current", "intact", conditions=cond),
             "The intact vessel, one curve per current speed: the radius is the highest mean wind the thrusters hold "
             "with the environment coming from that direction; inside the curve the vessel keeps station.")
        if cap["case"].nunique() > 1:
            show("polar_cases", lambda: polar_cases_figure(cap, conditions=cond),
                 "One panel per current speed, one curve per failure case (intact thick, redundancy groups solid, single "
                 "thrusters dashed): how much of the intact envelope each failure keeps.")
    else:
        cond = conditions_text(s)
        show("dp_numbers", lambda: dp_number_figure(cap, conditions=cond),
             "The highest Table 2-1 row (Beaufort number) held at each heading, one curve per case; intact thick.")
        show("polar", lambda: polar_figure(cap, "case", conditions=cond),
             "The same study as limiting wind speeds (wind, waves and current of Table 2-1 tied to the wind), one "
             "curve per case.")
    cols = [c for c in ("case", "current", "direction_deg", "max_wind", "dp_number", "dp_wind", "capped",
                        "max_wind_extrapolated", "max_wind_thrust", "power_limited", "power_ratio", "power_source", "hs",
                        "limiting_dof", "limiting_thrusters") if c in cap.columns]
    report.heading("Limiting wind per heading", 3)
    report.table(cap[cols].head(200), caption="Limiting wind per heading (first 200 rows; every row in capability.csv)")
    rows = [c for c in cap.columns if c.startswith("u_BF")]
    if rows:
        intact = cap[cap["case"] == "intact"][["direction_deg", "dp_number", *rows]]
        report.table(intact, caption="Utilisation u at each Table 2-1 row tried, intact (rows 1, 2, … up to the first "
                                     "that fails; u > 1: the thrusters cannot hold that row)")
    report.heading("Inputs", 3)
    _inputs_section(report, s)
    if len(result.loads):
        report.heading("Loads at the limit", 3)
        intact_loads = result.loads[result.loads["case"] == "intact"].head(36)
        report.table(intact_loads, caption="Loads at the limit, intact (the paper's Table 2)")
    if surrogate is not None:
        report.heading("Neural surrogate", 3)
        report.text(f"MLP {surrogate['hidden']} tanh, inputs Hs, current, sin/cos direction: held-out R² = "
                    f"{surrogate['r2']:.4f}, max |error| = {surrogate['max_error']:.3f} m/s, RMSE = {surrogate['rmse']:.3f} m/s "
                    f"on {surrogate.get('n_test', '?')} held-out points ({surrogate.get('n_train', '?')} for training; "
                    f"{surrogate.get('n_iter', '?')} L-BFGS iterations, {surrogate.get('train_seconds', '?')} s).")
        if "parity" in surrogate:
            fig = parity_figure(*surrogate["parity"])
            report.figure(fig, "Limiting wind predicted by the surrogate against the computed one on held-out grid points; "
                               "points on the dashed diagonal are exact (cf. Mahfouz 2007, Fig. 12).")
