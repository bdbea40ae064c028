"""Which signals a campaign excites, judged run by run against each signal's scale and its noise.

A regressor built from a signal the campaign does not excite carries no information, only round-off or
noise: the accelerations differentiated from a constant carriage speed (1e-15 m/s²), the yaw rate of a
static drift run read from a gyro (noise about zero).  Fitted, such a column gives coefficients of any
size (a Y_v̇′ of 3.3e9 from round-off accelerations).  So before the design is built each signal of
each run is judged:

* a state signal (v, p, r, φ, δ) is excited in a run when its rms exceeds ``REL_FLOOR`` times its natural
  scale (V for v, V/L for p and r, 1 rad for φ and δ; V the run's rms speed √(u²+v²+(rL)²+(pL)²)) and it
  is not white noise about zero;
* an acceleration (u̇, v̇, ṗ, ṙ) is excited when the velocity it is the rate of varies in the run — its
  standard deviation over the run exceeds the same floor and its deviations from the run's mean are not
  white noise — and its own rms exceeds ``REL_FLOOR`` times V²/L (V²/L² for ṗ, ṙ).  A constant velocity
  has no acceleration, whatever the differentiation left behind.

"White noise" is decided on runs of at least ``MIN_SAMPLES`` samples: the deviations' lag-1 and lag-2
autocorrelations both below ``WHITE`` in size (and, about zero, a mean within 3 standard errors of 0).
No sampled sinusoid passes that (|cos θ| < 0.45 forces cos 2θ < −0.59), however coarse the sampling, and
noise that is coloured (filtered) is left in place: the test only removes what is certainly noise; the
fit's standard errors judge the rest (:mod:`shipid.identify.added_mass`).  A signal not excited in a run
is set to exactly 0 there, so that every regressor made of it alone is exactly zero (unexcited) and every
regressor that mixes it with excited signals (the Lagrangian added masses' Coriolis parts) keeps only
the excited part.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import pandas as pd

from shipid.models.base import Kinematics

__all__ = ["Excitation", "assess_excitation", "REL_FLOOR", "WHITE", "MIN_SAMPLES", "SIGNAL_TEXT"]

REL_FLOOR = 1e-4
WHITE = 0.45
MIN_SAMPLES = 50

_STATE = ("v", "p", "r", "phi", "delta")
_RATE_OF = {"udot": "u", "vdot": "v", "pdot": "p", "rdot": "r"}

SIGNAL_TEXT = {"v": "sway velocity v", "p": "roll rate p", "r": "yaw rate r", "phi": "heel φ", "delta": "rudder angle δ",
               "udot": "surge acceleration u̇", "vdot": "sway acceleration v̇", "pdot": "roll acceleration ṗ",
               "rdot": "yaw acceleration ṙ"}


@dataclass
class Excitation:
    """The verdict of :func:`assess_excitation`.

    ``kinematics``: the campaign's kinematics with every unexcited signal set to exactly 0 in the runs
    where it is not excited; ``excited_runs``: signal -> number of runs that excite it; ``zeroed``:
    signal -> ids of the runs where nonzero values (round-off or noise) were set to 0; ``n_runs``.
    """

    kinematics: Kinematics
    excited_runs: dict = field(default_factory=dict)
    zeroed: dict = field(default_factory=dict)
    n_runs: int = 0

    def excited(self, signal: str) -> bool:
        """Whether any run excites ``signal`` (u always counts as excited)."""
        return signal == "u" or self.excited_runs.get(signal, 0) > 0

    def notes(self) -> list:
        """Plain-words notes for the fit's diagnostics."""
        out = []
        cleaned = {s: runs for s, runs in self.zeroed.items() if runs}
        if cleaned:
            out.append("signals set to exactly 0 in runs that do not excite them (round-off below "
                       f"{REL_FLOOR:g} of the signal's scale, or white noise): "
                       + "; ".join(f"{SIGNAL_TEXT[s]} in {len(r)} run(s)" for s, r in cleaned.items()) + ".")
        missing = [SIGNAL_TEXT[s] for s in (*_STATE, *_RATE_OF) if s in self.excited_runs and not self.excited(s)]
        if missing:
            out.append("this campaign does not excite: " + ", ".join(missing) + ".")
        return out

    def to_dict(self) -> dict:
        return {"excited_runs": dict(self.excited_runs), "runs": self.n_runs,
                "zeroed_runs": {s: len(r) for s, r in self.zeroed.items() if r},
                "criterion": {"relative_floor": REL_FLOOR, "white_noise_autocorrelation": WHITE,
                              "min_samples_for_noise": MIN_SAMPLES}}


def _group_stats(x, codes, n_groups):
    """Per-run count, mean, mean square of ``x`` (vectorised)."""
    count = np.bincount(codes, minlength=n_groups).astype(float)
    mean = np.bincount(codes, weights=x, minlength=n_groups) / np.maximum(count, 1)
    msq = np.bincount(codes, weights=x * x, minlength=n_groups) / np.maximum(count, 1)
    return count, mean, msq


def _white(d, codes, n_groups, count):
    """Per run: whether the deviations ``d`` look like white noise (lag-1 and lag-2 autocorrelations
    small; False for runs shorter than MIN_SAMPLES)."""
    energy = np.bincount(codes, weights=d * d, minlength=n_groups)
    rho = []
    for lag in (1, 2):
        same = codes[lag:] == codes[:-lag]
        cov = np.bincount(codes[lag:][same], weights=(d[lag:] * d[:-lag])[same], minlength=n_groups)
        rho.append(np.abs(cov) / np.maximum(energy, 1e-300))
    return (count >= MIN_SAMPLES) & (rho[0] < WHITE) & (rho[1] < WHITE) & (energy > 0)


def assess_excitation(campaign) -> Excitation:
    """Judge every signal of every run of ``campaign`` (see the module text); never changes the campaign."""
    k = Kinematics.from_campaign(campaign)
    n = k.n
    L = float(campaign.particulars.L)
    runs = campaign.samples["run"].to_numpy() if n else np.array([])
    codes, uniques = pd.factorize(runs)
    codes = np.asarray(codes, dtype=np.intp)
    g = len(uniques)
    out = Excitation(kinematics=k, n_runs=g)
    if n == 0:
        return out
    signals = {name: np.asarray(getattr(k, name), dtype=float) for name in Kinematics.SIGNALS}
    speed2 = signals["u"] ** 2 + signals["v"] ** 2 + (L * signals["r"]) ** 2 + (L * signals["p"]) ** 2
    count, mean_speed2, _ = _group_stats(speed2, codes, g)
    V = np.sqrt(mean_speed2)
    scale = {"u": V, "v": V, "p": V / L, "r": V / L, "phi": np.ones(g), "delta": np.ones(g)}
    accel_scale = {"udot": V**2 / L, "vdot": V**2 / L, "pdot": V**2 / L**2, "rdot": V**2 / L**2}
    varies = {}
    level = {}
    for name in ("u", *_STATE):
        x = signals[name]
        _, mean, msq = _group_stats(x, codes, g)
        rms = np.sqrt(msq)
        std = np.sqrt(np.maximum(msq - mean**2, 0.0))
        white = _white(x - mean[codes], codes, g, count)
        about_zero = np.abs(mean) <= 3.0 * std / np.sqrt(np.maximum(count, 1))
        level[name] = (rms > REL_FLOOR * scale[name]) & ~(white & about_zero)
        varies[name] = (std > REL_FLOOR * scale[name]) & ~white
    cleaned = {}
    for name in _STATE:
        x = signals[name]
        keep = level[name]
        nonzero = np.bincount(codes, weights=(x != 0).astype(float), minlength=g) > 0
        out.excited_runs[name] = int(np.count_nonzero(keep))
        out.zeroed[name] = [str(uniques[i]) for i in np.flatnonzero(~keep & nonzero)]
        cleaned[name] = np.where(keep[codes], x, 0.0)
    for name, of in _RATE_OF.items():
        a = signals[name]
        _, _, msq = _group_stats(a, codes, g)
        keep = varies[of] & (np.sqrt(msq) > REL_FLOOR * accel_scale[name]) & (msq > 0)
        nonzero = np.bincount(codes, weights=(a != 0).astype(float), minlength=g) > 0
        out.excited_runs[name] = int(np.count_nonzero(keep))
        out.zeroed[name] = [str(uniques[i]) for i in np.flatnonzero(~keep & nonzero)]
        cleaned[name] = np.where(keep[codes], a, 0.0)
    out.kinematics = Kinematics(**{name: cleaned.get(name, signals[name]) for name in Kinematics.SIGNALS})
    return out
