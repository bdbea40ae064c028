"""A sequence of weather cases in time, with cross-faded seas (the AHP-K study's environment).

Each case holds its wind (1-hour mean, constant within the case), wave direction and sea state (one
JONSWAP realisation of ``n_components`` components per case).  Between cases the sea is cross-faded
over ``transition`` seconds from the realisation of the case before to that of the case after (the
paper's eq. 7) with **equal-power** weights

    ζ(t) = w_s(t) ζ_s(t) + w_e(t) ζ_e(t),   w_s = cos(πβ/2),  w_e = sin(πβ/2),  β: 0 → 1 over the transition,

so that w_s² + w_e² = 1 and the expected variance passes smoothly from m0_s to m0_e.  The paper's linear
weights (1 − α, α) make two uncorrelated seas lose half their energy mid-fade ((1 − α)² + α² = ½ at
α = ½): :func:`fade_weights` gives both, and the tests measure the dip.

The slowly varying drift of each realisation is Newman's difference-frequency part of ζ² (see
:meth:`WaveComponents.slow_drift_factor`); in the sequence it is carried as ``hs2`` = 16·½|Z|²·w², the
squared significant wave height the load formulas scale with (mean Hs² within a case), one per active
realisation (the cross term of two uncorrelated seas has zero mean and is left out).  Wind speed and
direction change linearly over the transition.  All signals are pure functions of time, evaluated in
chunks.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from shipid.environment.seastate import sea_components
from shipid.environment.waves import tp_from_hs_pm

__all__ = ["WeatherCase", "WeatherSequence", "fade_weights"]


def fade_weights(beta, kind: str = "equal-power"):
    """(w_start, w_end) for fade progress ``beta`` in [0, 1]: 'equal-power' (cos/sin, w_s² + w_e² = 1)
    or 'linear' (1 − β, β: the paper's eq. 7 as written)."""
    beta = np.clip(np.asarray(beta, float), 0.0, 1.0)
    if kind == "equal-power":
        return np.cos(0.5 * np.pi * beta), np.sin(0.5 * np.pi * beta)
    if kind == "linear":
        return 1.0 - beta, beta
    raise ValueError(f"unknown fade '{kind}' (equal-power | linear)")


@dataclass(frozen=True)
class WeatherCase:
    """Wind speed (m/s, 10 m), wave height Hs (m), peak period Tp (s; None: Pierson–Moskowitz from Hs),
    directions where wind and waves come FROM (deg, earth frame, clockwise from north), duration (s)."""

    hs: float
    wind: float
    duration: float
    tp: float | None = None
    wind_dir_deg: float = 0.0
    wave_dir_deg: float = 0.0
    gamma: float | None = None
    label: str = ""

    @property
    def peak_period(self) -> float:
        return float(self.tp) if self.tp else float(tp_from_hs_pm(self.hs))


@dataclass
class WeatherSequence:
    """Cases one after the other with ``transition`` s of cross-fade between neighbours.

    Case k occupies [start_k, start_k + duration_k); the fade from k to k + 1 takes the first
    ``transition`` seconds of case k + 1 (so case durations include their incoming transition).
    """

    cases: tuple
    transition: float = 300.0
    n_components: int = 60
    seed: int = 0
    fade: str = "equal-power"
    seas: list = field(default_factory=list, repr=False)

    def __post_init__(self):
        if not self.cases:
            raise ValueError("a weather sequence needs at least one case")
        seeds = np.random.SeedSequence(int(self.seed)).spawn(len(self.cases))
        self.seas = [sea_components(c.hs, c.peak_period, "jonswap", c.gamma, self.n_components, np.random.default_rng(s))
                     if c.hs > 0 else None for c, s in zip(self.cases, seeds)]
        self.starts = np.concatenate([[0.0], np.cumsum([c.duration for c in self.cases])[:-1]])
        self.duration = float(sum(c.duration for c in self.cases))
        if any(c.duration <= self.transition for c in self.cases[1:]):
            raise ValueError("every case after the first must last longer than the transition")

    def index(self, t) -> np.ndarray:
        """Case index at times ``t`` (s)."""
        return np.clip(np.searchsorted(self.starts, np.asarray(t, float), side="right") - 1, 0, len(self.cases) - 1)

    def progress(self, t):
        """(case index k, fade progress β ∈ [0, 1] from case k − 1 into case k; 1 outside fades)."""
        t = np.asarray(t, float)
        k = self.index(t)
        beta = np.where(k > 0, np.clip((t - self.starts[k]) / self.transition, 0.0, 1.0), 1.0) if self.transition > 0 \
            else np.ones_like(t)
        return k, beta

    def in_transition(self, t) -> np.ndarray:
        k, beta = self.progress(t)
        return (k > 0) & (beta < 1.0)

    def _scalar(self, t, name):
        k, beta = self.progress(t)
        now = np.array([getattr(c, name) for c in self.cases], float)
        prev = np.concatenate([now[:1], now[:-1]])
        return prev[k] + beta * (now[k] - prev[k])

    def wind(self, t) -> np.ndarray:
        """Wind speed (m/s), constant within a case, linear over a transition."""
        return self._scalar(t, "wind")

    def wind_direction(self, t) -> np.ndarray:
        """Where the wind comes from (rad, earth frame), turning the short way over a transition."""
        k, beta = self.progress(t)
        now = np.radians([c.wind_dir_deg for c in self.cases])
        prev = np.concatenate([now[:1], now[:-1]])
        turn = np.angle(np.exp(1j * (now - prev)))
        return prev[k] + beta * turn[k]

    def hs(self, t) -> np.ndarray:
        """The significant wave height the expected variance gives (m): √(w_s² Hs_s² + w_e² Hs_e²)."""
        k, beta = self.progress(t)
        ws, we = fade_weights(beta, self.fade)
        now = np.array([c.hs for c in self.cases])
        prev = np.concatenate([now[:1], now[:-1]])
        return np.sqrt(ws**2 * prev[k] ** 2 + we**2 * now[k] ** 2)

    def _realisation(self, j, t, what):
        sea = self.seas[j]
        if sea is None:
            return np.zeros_like(t)
        if what == "elevation":
            return sea.elevation(t)
        return 16.0 * sea.m0 * sea.slow_drift_factor(t)          # = 8|Z|²: Hs² on average

    def _faded(self, t, what):
        """(start-side, end-side) contributions at each t: weights × the two realisations' signals."""
        t = np.asarray(t, float)
        k, beta = self.progress(t)
        ws, we = fade_weights(beta, self.fade)
        power = what != "elevation"
        start, end = np.zeros_like(t), np.zeros_like(t)
        for j in np.unique(k):
            sel = k == j
            e = self._realisation(j, t[sel], what)
            end[sel] = (we[sel] ** 2 if power else we[sel]) * e
            if j > 0:
                fading = sel & (beta < 1.0)
                if fading.any():
                    s = self._realisation(j - 1, t[fading], what)
                    start[fading] = (ws[fading] ** 2 if power else ws[fading]) * s
        return start, end

    def elevation(self, t) -> np.ndarray:
        """ζ(t) (m) at the rig's reference point: the cross-faded realisations."""
        s, e = self._faded(t, "elevation")
        return s + e

    def drift_hs2(self, t):
        """(Hs² of the fading-out sea, Hs² of the fading-in sea) (m²) as slowly varying signals: the drift
        load of each is its load per Hs² (at its own direction) times this."""
        return self._faded(t, "drift")

    def wave_directions(self, t):
        """(direction of the fading-out sea, of the fading-in sea) (rad, coming from, earth frame)."""
        k = self.index(t)
        now = np.radians([c.wave_dir_deg for c in self.cases])
        prev = np.concatenate([now[:1], now[:-1]])
        return prev[k], now[k]

    def case_windows(self, exclude_transitions: bool = True) -> list:
        """[(case, t_start, t_end)] (s): each case's time, without its incoming transition when asked."""
        out = []
        for k, c in enumerate(self.cases):
            t0 = self.starts[k] + (self.transition if (exclude_transitions and k > 0) else 0.0)
            out.append((c, float(t0), float(self.starts[k] + c.duration)))
        return out
