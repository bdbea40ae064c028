"""Goodness-of-fit figures, shared by fits, comparisons and reports."""
from __future__ import annotations

import numpy as np

__all__ = ["dof_metrics"]


def dof_metrics(measured: np.ndarray, predicted: np.ndarray) -> dict:
    """R², RMSE (SI) and NRMSE (RMSE over the measured range) of one DOF."""
    measured = np.asarray(measured, dtype=float)
    residual = measured - np.asarray(predicted, dtype=float)
    rss = float(residual @ residual)
    centred = measured - measured.mean()
    tss = float(centred @ centred)
    rmse = float(np.sqrt(rss / len(measured))) if len(measured) else float("nan")
    spread = float(np.ptp(measured)) if len(measured) else 0.0
    return {
        "r2": 1.0 - rss / tss if tss > 0 else float("nan"),
        "rmse": rmse,
        "nrmse": rmse / spread if spread > 0 else float("nan"),
        "n": int(len(measured)),
    }
