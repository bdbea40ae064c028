"""What a DP run is asked to survive, and the per-step signals that realise it.

A :class:`DPScenario` fixes the set-point heading, the mean environment (wind, current, sea state)
with its directions, the random realisation (seed), the measurement noise and the thruster failures.
Directions are as in capability: where wind, waves and current come FROM, clockwise, relative to the
bow *at the set-point heading* (0 = head-on); the environment is fixed in the earth frame, so a
heading change during the run changes the relative directions the loads see.

:class:`ScenarioSignals` generates the prescribed inputs of the compiled step chunk by chunk (memory
bounded): the gusty wind speed, the slowly varying drift factor (Newman's approximation, mean 1),
the first-order wave-frequency motion at the set-point's relative wave direction (an RAO table or the
documented simple model), position/heading noise, the alive mask and the failure-known flag.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

__all__ = ["DPScenario", "ScenarioSignals", "Failure"]


@dataclass(frozen=True)
class Failure:
    """Thruster ``name`` stops delivering at ``time`` (s); the allocation learns it at that time when
    ``aware`` (Serraris: failure taken into account by the allocation or not)."""

    name: str
    time: float
    aware: bool = True


@dataclass
class DPScenario:
    heading_deg: float = 0.0                 # set-point heading, earth frame (deg, clockwise from north)
    wind_speed: float = 0.0                  # 1-hour mean at 10 m (m/s)
    wind_dir_deg: float = 0.0
    gusts: str | None = "npd"                # npd | api | harris | davenport | None (constant wind)
    current_speed: float = 0.0               # m/s, uniform
    current_dir_deg: float = 0.0
    hs: float = 0.0                          # m
    tp: float | None = None                  # s (default: Pierson–Moskowitz relation to Hs)
    wave_dir_deg: float = 0.0
    spectrum: str = "jonswap"                # jonswap | pm
    gamma: float | None = None
    wave_components: int = 100
    slow_drift: bool = True                  # Newman slowly varying drift (else the mean only)
    wave_motion: bool = True                 # first-order wave-frequency motion in the measurement
    duration: float = 3 * 3600.0             # s
    seed: int = 0
    failures: tuple = ()                     # (Failure, ...)
    position_noise: float = 0.3              # m, σ of the slowly wandering error of the position reference
    heading_noise_deg: float = 0.1           # deg, σ of the slowly wandering error of the gyro
    noise_time: float = 20.0                 # s, correlation time of those errors (first-order Gauss–Markov)
    position_jitter: float = 0.02            # m, σ of the epoch-to-epoch (white) part
    heading_jitter_deg: float = 0.01         # deg, σ of the white part of the gyro
    offset: tuple = (0.0, 0.0, 0.0)          # initial [dx (m), dy (m), dψ (deg)] in the earth frame (decay tests)
    setpoint_xy: tuple = (0.0, 0.0)

    @property
    def heading(self) -> float:
        return np.deg2rad(self.heading_deg)

    def earth_direction(self, rel_deg: float) -> float:
        """Earth-frame direction (rad) of an environment given relative to the bow at the set-point."""
        return np.deg2rad(self.heading_deg + rel_deg)

    def peak_period(self, g: float = 9.81) -> float | None:
        if self.hs <= 0:
            return self.tp
        if self.tp is not None:
            return float(self.tp)
        from shipid.environment.waves import tp_from_hs_pm

        return float(tp_from_hs_pm(self.hs, g))

    def to_dict(self) -> dict:
        d = dict(self.__dict__)
        d["failures"] = [f.__dict__ for f in self.failures]
        d["offset"] = list(self.offset)
        d["setpoint_xy"] = list(self.setpoint_xy)
        return d


@dataclass
class ScenarioSignals:
    """``inputs(k0, k1)`` -> (n_inputs, k1 − k0) for a :class:`DPScenario` and the loop's thrusters."""

    scenario: DPScenario
    thruster_names: tuple
    dt: float
    rao: object = None
    roll: bool = False
    noise_block: int = 4096
    _cache: dict = field(default_factory=dict, repr=False)
    _ends: dict = field(default_factory=dict, repr=False)
    _input_cache: dict = field(default_factory=dict, repr=False)

    def __post_init__(self):
        from shipid.environment.gusts import GustRealisation
        from shipid.environment.seastate import sea_components

        sc = self.scenario
        rng = np.random.SeedSequence(int(sc.seed)).spawn(3)
        self.gust = None
        if sc.wind_speed > 0 and sc.gusts not in (None, "none"):
            self.gust = GustRealisation(sc.wind_speed, sc.gusts, seed=np.random.default_rng(rng[0]))
        self.sea = None
        if sc.hs > 0:
            self.sea = sea_components(sc.hs, sc.peak_period(), sc.spectrum, sc.gamma, sc.wave_components,
                                      seed=np.random.default_rng(rng[1]))
        self._noise_seed = rng[2]
        names = list(self.thruster_names)
        for f in sc.failures:
            if f.name not in names:
                raise ValueError(f"unknown thruster '{f.name}' (known: {', '.join(names)})")

    @property
    def n_inputs(self) -> int:
        return 9 + len(self.thruster_names) + 1

    def _block(self, b):
        """Noise block ``b`` (3, noise_block): a first-order Gauss–Markov error (σ, correlation time
        ``noise_time``: how DGNSS and gyro errors wander) plus white jitter, each block continuing the
        previous one, so the samples do not depend on how a run is chunked."""
        from scipy.signal import lfilter

        block = self._cache.get(b)
        if block is not None:
            return block
        sc = self.scenario
        start = self._ends.get(b - 1)
        if b > 0 and start is None:
            for j in range(max(self._ends, default=-1) + 1, b):
                self._block(j)
            start = self._ends[b - 1]
        gen = np.random.default_rng(np.random.SeedSequence(self._noise_seed.entropy, spawn_key=(2, b)))
        drive = gen.standard_normal((3, self.noise_block))
        white = gen.standard_normal((3, self.noise_block))
        if start is None:
            start = gen.standard_normal(3)            # the stationary distribution at t = 0
        a = float(np.exp(-self.dt / sc.noise_time)) if sc.noise_time > 0 else 0.0
        wander, _ = lfilter([np.sqrt(1.0 - a * a)], [1.0, -a], drive, axis=1, zi=(a * start)[:, None])
        self._ends[b] = wander[:, -1]
        sigma = np.array([sc.position_noise, sc.position_noise, np.deg2rad(sc.heading_noise_deg)])[:, None]
        jitter = np.array([sc.position_jitter, sc.position_jitter, np.deg2rad(sc.heading_jitter_deg)])[:, None]
        block = self._cache[b] = sigma * wander + jitter * white
        if len(self._cache) > 4:
            self._cache.pop(min(self._cache))
        return block

    def _noise(self, k0, k1):
        """Position and heading errors (3, k1 − k0) of steps k0..k1−1."""
        out = []
        b0, b1 = k0 // self.noise_block, (k1 - 1) // self.noise_block
        for b in range(b0, b1 + 1):
            block = self._block(b)
            lo = max(k0 - b * self.noise_block, 0)
            hi = min(k1 - b * self.noise_block, self.noise_block)
            out.append(block[:, lo:hi])
        return np.hstack(out)

    def __call__(self, k0: int, k1: int) -> np.ndarray:
        """Inputs (n_inputs, k1 − k0) of steps k0..k1−1, assembled from fixed blocks of steps: the
        values of a step never depend on how a run is chunked (the loop's discrete choices — sector
        edges, astern running — would otherwise turn round-off differences into different runs)."""
        out = []
        b0, b1 = k0 // self.noise_block, (k1 - 1) // self.noise_block
        for b in range(b0, b1 + 1):
            block = self._inputs(b)
            lo = max(k0 - b * self.noise_block, 0)
            hi = min(k1 - b * self.noise_block, self.noise_block)
            out.append(block[:, lo:hi])
        return np.hstack(out)

    def _inputs(self, b) -> np.ndarray:
        cached = self._input_cache.get(b)
        if cached is not None:
            return cached
        from shipid.environment.rao import wave_frequency_motion

        sc = self.scenario
        n = self.noise_block
        t = (b * n + np.arange(n)) * self.dt
        w = np.zeros((self.n_inputs, n))
        w[0] = self.gust.speed(t) if self.gust is not None else sc.wind_speed
        if self.sea is not None:
            w[1] = self.sea.slow_drift_factor(t) if sc.slow_drift else 1.0
            if sc.wave_motion and self.rao is not None:
                motion = wave_frequency_motion(self.sea, self.rao, np.deg2rad(sc.wave_dir_deg), t)
                w[2:2 + motion.shape[1]] = motion.T[: 4 if self.roll else 3]
        else:
            w[1] = 1.0
        w[6:9] = self._block(b)
        alive = np.ones((len(self.thruster_names), n))
        known = np.zeros(n)
        for f in sc.failures:
            i = self.thruster_names.index(f.name)
            alive[i, t >= f.time] = 0.0
            if f.aware:
                known[t >= f.time] = 1.0
        w[9:9 + len(self.thruster_names)] = alive
        w[-1] = known
        self._input_cache[b] = w
        if len(self._input_cache) > 3:
            self._input_cache.pop(min(self._input_cache))
        return w
