"""Figures of the identification report, and the figure constructors every report module uses.

Figures are :class:`matplotlib.figure.Figure` objects made without pyplot: importing or calling the
report never selects a backend nor registers figures with pyplot, so a Jupyter session keeps its own
backend and no figure needs closing (each is freed with its last reference).
"""
from __future__ import annotations

import numpy as np
from matplotlib.figure import Figure

__all__ = ["timeseries_figure", "parity_figure", "zigzag_figure", "new_figure", "subplots"]


def new_figure(figsize=None, **kw) -> Figure:
    """A figure that is not managed by pyplot (no backend selected, nothing to close)."""
    return Figure(figsize=figsize, **kw)


def subplots(nrows=1, ncols=1, *, figsize=None, **kw):
    """(figure, axes) like ``pyplot.subplots``, on a :func:`new_figure`."""
    fig = new_figure(figsize=figsize)
    return fig, fig.subplots(nrows, ncols, **kw)

_UNITS = {"X": "N", "Y": "N", "K": "N·m", "N": "N·m"}
_NAMES = {"X": "Surge force X", "Y": "Sway force Y", "K": "Roll moment K", "N": "Yaw moment N"}
_STYLE = {0: dict(color="tab:red", lw=1.4), 1: dict(color="tab:blue", lw=1.2, ls="--"), 2: dict(color="tab:green", lw=1.2, ls=":")}


def timeseries_figure(t, measured: dict, predicted: dict, dofs, title: str):
    """Measured vs predicted forces of one run, one panel per DOF (the style of Ross et al., Fig. 3).

    measured : dof -> array; predicted : model name -> dof -> array.
    """
    order = [d for d in ("X", "Y", "N", "K") if d in dofs]
    fig, axes = subplots(len(order), 1, figsize=(8, 1.9 * len(order) + 0.6), sharex=True)
    axes = np.atleast_1d(axes)
    for ax, dof in zip(axes, order):
        ax.plot(t, measured[dof], color="0.35", lw=0.8, label="PMM test")
        for i, (name, pred) in enumerate(predicted.items()):
            ax.plot(t, pred[dof], label=f"{name} model", **_STYLE[i % 3])
        ax.set_ylabel(f"{dof} ({_UNITS[dof]})")
        ax.set_title(_NAMES[dof], fontsize=9, loc="left")
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=8, ncol=3, loc="upper right")
    axes[-1].set_xlabel("time (s)")
    fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    return fig


def parity_figure(measured: dict, predicted: dict, dofs, title: str, max_points: int = 4000):
    """Predicted vs measured on held-out samples, one panel per DOF, one colour per model."""
    order = [d for d in ("X", "Y", "K", "N") if d in dofs]
    fig, axes = subplots(1, len(order), figsize=(3.3 * len(order), 3.4))
    axes = np.atleast_1d(axes)
    rng = np.random.default_rng(0)
    for ax, dof in zip(axes, order):
        y = measured[dof]
        pick = rng.choice(len(y), size=min(max_points, len(y)), replace=False) if len(y) > max_points else slice(None)
        lo, hi = float(np.min(y)), float(np.max(y))
        for i, (name, pred) in enumerate(predicted.items()):
            ax.scatter(y[pick], pred[dof][pick], s=3, alpha=0.4, color=_STYLE[i % 3]["color"], label=name)
        ax.plot([lo, hi], [lo, hi], color="k", lw=0.8)
        ax.set_xlabel(f"measured {dof} ({_UNITS[dof]})")
        ax.set_ylabel(f"predicted {dof} ({_UNITS[dof]})")
        ax.grid(alpha=0.3)
        ax.ticklabel_format(style="sci", scilimits=(-3, 4))
    axes[0].legend(fontsize=8, markerscale=3)
    fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    return fig


def zigzag_figure(results: dict, title: str):
    """Heading and rudder angle of zigzag simulations, one line per model."""
    fig, axes = subplots(2, 1, figsize=(8, 5), sharex=True)
    for i, (name, res) in enumerate(results.items()):
        style = _STYLE[i % 3]
        axes[0].plot(res.t, np.rad2deg(res.signals["psi"]), label=f"{name}: heading ψ", **style)
        axes[0].plot(res.t, np.rad2deg(res.signals["delta"]), color=style["color"], lw=0.8, alpha=0.6, label=f"{name}: rudder δ")
        axes[1].plot(res.t, np.rad2deg(res.signals["phi"]), label=name, **style)
    axes[0].set_ylabel("angle (deg)")
    axes[0].legend(fontsize=8, ncol=2)
    axes[1].set_ylabel("roll φ (deg)")
    axes[1].set_xlabel("time (s)")
    for ax in axes:
        ax.grid(alpha=0.3)
    fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    return fig
