"""Capability figures and the HTML section: polar plots (0° = head-on at the top, clockwise, directions
the environment comes FROM), DP-number polar, surrogate parity plot."""
from __future__ import annotations

from pathlib import Path

import numpy as np

from shipid.report.html import HtmlReport, save_figure

__all__ = ["polar_figure", "dp_number_figure", "parity_figure", "write_figures", "add_section"]


def _polar_axes(fig):
    ax = fig.add_subplot(111, projection="polar")
    ax.set_theta_zero_location("N")     # head-on at the top
    ax.set_theta_direction(-1)          # clockwise: 90° = from starboard
    ax.set_thetagrids(range(0, 360, 30))
    return ax


def _closed(deg, val):
    th = np.radians(np.append(deg, deg[0] + 360.0))
    return th, np.append(val, val[0])


def polar_figure(cap, by="current", case="intact", title=""):
    """Limiting wind speed polar: one curve per current (``by='current'``) or per case (``by='case'``)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig = plt.figure(figsize=(6.4, 6.4))
    ax = _polar_axes(fig)
    if by == "current":
        sub = cap[cap["case"] == case]
        groups = sub.groupby("current")
        label = lambda k: f"current {k:g} m/s"
    else:
        groups = cap.groupby("case", sort=False)
        label = str
    for key, g in groups:
        g = g.sort_values("direction_deg")
        th, r = _closed(g["direction_deg"].to_numpy(), g["max_wind"].to_numpy())
        ax.plot(th, r, marker=".", label=label(key), lw=2.5 if key == "intact" else 1.2, zorder=5 if key == "intact" else 2)
    ax.set_rlabel_position(135)
    ax.set_title((title + "\n" if title else "") + "limiting mean wind speed [m/s]; direction the environment comes FROM, 0° = head-on",
                 fontsize=9)
    ax.legend(loc="lower left", bbox_to_anchor=(-0.12, -0.14), fontsize=8, ncol=2)
    return fig


def dp_number_figure(cap, title=""):
    """DNV-ST-0111 Level 1 DP capability numbers per heading, one curve per case."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig = plt.figure(figsize=(6.4, 6.4))
    ax = _polar_axes(fig)
    for key, g in cap.groupby("case", sort=False):
        g = g.sort_values("direction_deg")
        th, r = _closed(g["direction_deg"].to_numpy(), g["dp_number"].to_numpy())
        # intact on top and thicker: failure curves often coincide with it
        ax.plot(th, r, marker=".", label=str(key), lw=2.5 if key == "intact" else 1.2, zorder=5 if key == "intact" else 2)
    ax.set_rlim(0, 11)
    ax.set_rticks(range(0, 12))
    ax.set_title((title + "\n" if title else "") + "DP capability number (Beaufort); direction coming FROM, 0° = head-on", fontsize=9)
    ax.legend(loc="lower left", bbox_to_anchor=(-0.12, -0.14), fontsize=8, ncol=2)
    return fig


def parity_figure(actual, predicted, title="surrogate"):
    """Predicted against computed limiting wind speed (the paper's Fig. 12)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(5, 5))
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
    """polar.png/svg (per current, intact), polar_cases.png/svg (per case), dp_numbers.* for dnv-l1."""
    import matplotlib.pyplot as plt

    out = Path(out_dir)
    figs = {}
    cap = result.capability
    method = result.summary.get("method")
    if method == "cppp":
        figs["polar"] = polar_figure(cap, "current", "intact", title)
        if cap["case"].nunique() > 1:
            first = sorted(cap["current"].unique())[0]
            figs["polar_cases"] = polar_figure(cap[cap["current"] == first], "case", title=f"{title} (current {first:g} m/s)")
    else:
        figs["polar"] = polar_figure(cap, "case", title=title)
        figs["dp_numbers"] = dp_number_figure(cap, title=f"{title} {result.summary.get('notation', '')}")
    paths = {}
    for name, fig in figs.items():
        paths[name] = save_figure(fig, out / name)
    for fig in figs.values():
        plt.close(fig)
    return paths


def add_section(report: HtmlReport, result, title="DP capability", surrogate=None) -> None:
    """The capability section: notation, polar plots, per-heading tables (the paper's Table 2)."""
    import matplotlib.pyplot as plt

    s = result.summary
    cap = result.capability
    report.heading(title, 2)
    report.text(f"Method: {s.get('method')}. Directions are where wind, waves and current come FROM, clockwise from "
                f"the bow (0° = head-on, 90° = from starboard). Limiting wind speeds are exact to {s.get('tolerance_m_s')} m/s "
                "(inner polygonal thrust sets: every value shown can be held).")
    if "notation" in s:
        report.note(f"{s['notation']}  (A, B: intact within ±30° of the bow and over 360°; C, D: worst-case single failure)", "ok")
    if s.get("method") == "cppp":
        report.figure(polar_figure(cap, "current", "intact"), "Limiting wind speed, intact, per current speed")
        if cap["case"].nunique() > 1:
            first = sorted(cap["current"].unique())[0]
            report.figure(polar_figure(cap[cap["current"] == first], "case"), f"Limiting wind speed per case, current {first:g} m/s")
    else:
        report.figure(dp_number_figure(cap), "DP capability numbers per case")
        report.figure(polar_figure(cap, "case"), "Limiting wind speed per case (Table 2-1 environment)")
    plt.close("all")
    cols = [c for c in ("case", "current", "direction_deg", "max_wind", "hs", "dp_number", "limiting_dof", "limiting_thrusters") if c in cap.columns]
    report.table(cap[cols].head(200), caption="Limiting wind per heading (first 200 rows; all in capability.csv)")
    if len(result.loads):
        show = result.loads[result.loads["case"] == "intact"].head(36)
        report.table(show, caption="Loads at the limit, intact (the paper's Table 2; N and N·m)")
    if surrogate is not None:
        report.heading("Neural surrogate", 3)
        report.text(f"MLP {surrogate['hidden']} tanh, inputs Hs, current, sin/cos direction: held-out R² = "
                    f"{surrogate['r2']:.4f}, max |error| = {surrogate['max_error']:.3f} m/s, RMSE = {surrogate['rmse']:.3f} m/s.")
        if "parity" in surrogate:
            fig = parity_figure(*surrogate["parity"])
            report.figure(fig, "Parity of the surrogate on held-out grid points (cf. Mahfouz 2007, Fig. 12)")
            plt.close(fig)
