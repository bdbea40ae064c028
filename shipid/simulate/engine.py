"""Compiled closed-loop steps and the chunked runner every simulation shares.

A user of the core (a manoeuvre, the DP loop, the mooring study) writes its closed loop once as
casadi expressions: the augmented state x_k (plant, controller, actuators, ...), the per-step inputs
w_k (prescribed signals such as wave-frequency motion, gusts, measurement noise, a rudder record)
and the constant parameters p, giving x_{k+1} = F(x_k, w_k, p) and the logged outputs y_k = G(x_k, w_k, p).
:class:`SteppedSystem` compiles that into one casadi Function and runs it with ``mapaccum`` over
chunks of steps: the Python interpreter is touched once per chunk, not once per step, which is what
makes hour-long runs at a 0.1 s step take seconds.  Outputs go to sinks chunk by chunk (memory stays
bounded for long runs: see :class:`HDF5Sink`).
"""
from __future__ import annotations

import json
import os
from pathlib import Path

import numpy as np

from shipid.simulate.result import SimulationResult, _plain

__all__ = ["SteppedSystem", "MemorySink", "HDF5Sink"]


class SteppedSystem:
    """x_{k+1} = F(x_k, w_k, p), y_k = G(x_k, w_k, p), compiled once.

    Parameters
    ----------
    x, w, p : casadi SX symbols of the state, the per-step inputs and the parameters.
    x_next, y : casadi expressions of the next state and of the outputs logged at step k.
    dt : step (s).
    state_names, input_names, param_names, output_names : names of the entries.
    output_units : name -> unit text for the logged outputs.
    """

    def __init__(self, x, w, p, x_next, y, dt: float, state_names, input_names, param_names, output_names,
                 output_units=None, name: str = "step"):
        import casadi as ca

        self.dt = float(dt)
        self.state_names = tuple(state_names)
        self.input_names = tuple(input_names)
        self.param_names = tuple(param_names)
        self.output_names = tuple(output_names)
        self.output_units = dict(output_units or {})
        for what, names, sym in (("state", self.state_names, x), ("input", self.input_names, w),
                                 ("parameter", self.param_names, p), ("output", self.output_names, y)):
            if len(names) != sym.numel():
                raise ValueError(f"{len(names)} {what} names for {sym.numel()} entries")
        self.step = ca.Function(name, [x, w, p], [x_next, y], ["x", "w", "p"], ["x_next", "y"])
        self._chunked = {}

    @property
    def n_instructions(self) -> int:
        return int(self.step.n_instructions())

    def _accumulated(self, n: int):
        fn = self._chunked.get(n)
        if fn is None:
            fn = self._chunked[n] = self.step.mapaccum(f"{self.step.name()}_x{n}", n)
        return fn

    def run(self, x0, n_steps: int, inputs=None, params=None, chunk: int = 6000, sinks=(), t0: float = 0.0,
            progress=None, stop=None) -> np.ndarray:
        """Run ``n_steps`` steps from ``x0``; returns the state after the last step run.

        ``inputs``: None (no per-step inputs), a vector (held constant), or ``inputs(k0, k1)`` returning
        an array (n_inputs, k1 − k0) for steps k0..k1−1.  Each chunk's outputs go to every sink's
        ``write(t, y)`` (t (n,), y (n_outputs, n)).  ``stop(t, y, x)`` may end the run after a chunk
        (e.g. a diverging model); ``progress`` is a tqdm-like object updated with steps done.
        """
        x = np.asarray(x0, float).reshape(-1)
        if x.size != len(self.state_names):
            raise ValueError(f"x0 has {x.size} entries, the system {len(self.state_names)}")
        p = np.zeros(len(self.param_names)) if params is None else np.asarray(params, float).reshape(-1)
        n_in = len(self.input_names)
        constant = None
        if inputs is None or not callable(inputs):
            constant = np.zeros((n_in, 1)) if inputs is None else np.asarray(inputs, float).reshape(n_in, 1)
        k = 0
        while k < n_steps:
            n = min(chunk, n_steps - k)
            w = constant if constant is not None else np.asarray(inputs(k, k + n), float).reshape(n_in, n)
            xs, ys = self._accumulated(n)(x, w, p)
            xs, ys = np.asarray(xs), np.asarray(ys)
            t = t0 + self.dt * np.arange(k, k + n)
            for sink in sinks:
                sink.write(t, ys)
            x = xs[:, -1].copy()
            k += n
            if progress is not None:
                progress.update(n)
            if stop is not None and stop(t, ys, x):
                break
        self.last_step_count = k
        return x

    def simulate(self, x0, n_steps: int, inputs=None, params=None, chunk: int = 6000, settings=None, t0: float = 0.0,
                 stop=None) -> SimulationResult:
        """Run and keep every output in memory: a :class:`SimulationResult`."""
        sink = MemorySink(self.output_names, self.output_units)
        self.final_state = self.run(x0, n_steps, inputs, params, chunk, (sink,), t0, stop=stop)
        return sink.result(settings)


class MemorySink:
    """Collects outputs chunk by chunk; ``result()`` joins them into a :class:`SimulationResult`."""

    def __init__(self, names, units=None, keep=None):
        self.names = tuple(names)
        self.units = dict(units or {})
        self.keep = None if keep is None else [self.names.index(n) for n in keep]
        self._t, self._y = [], []

    def write(self, t, y):
        self._t.append(np.asarray(t, float))
        self._y.append(np.asarray(y if self.keep is None else y[self.keep], float))

    def result(self, settings=None) -> SimulationResult:
        names = self.names if self.keep is None else [self.names[i] for i in self.keep]
        t = np.concatenate(self._t) if self._t else np.zeros(0)
        y = np.concatenate(self._y, axis=1) if self._y else np.zeros((len(names), 0))
        return SimulationResult(t, {n: y[i] for i, n in enumerate(names)}, dict(settings or {}),
                                {n: self.units.get(n, "-") for n in names})


class HDF5Sink:
    """Streams outputs into an HDF5 file (resizable datasets, one per signal), written under a temporary
    name and renamed onto ``path`` by :meth:`close`; ``abort`` removes it.  The layout is the one of
    :meth:`SimulationResult.save_hdf5` (``t``, ``signals/NAME`` with a ``units`` attribute, settings)."""

    def __init__(self, path, names, units=None, settings=None, dtype="f8"):
        import h5py

        self.path = Path(path)
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self._tmp = self.path.with_name(f".{self.path.name}.{os.getpid()}.tmp")
        self._h5 = h5py.File(self._tmp, "w")
        self.names = tuple(names)
        units = dict(units or {})
        self._h5.attrs["settings"] = json.dumps(_plain(settings or {}))
        self._t = self._h5.create_dataset("t", shape=(0,), maxshape=(None,), dtype="f8", chunks=(8192,))
        self._t.attrs["units"] = "s"
        self._ds = []
        for name in self.names:
            ds = self._h5.create_dataset(f"signals/{name}", shape=(0,), maxshape=(None,), dtype=dtype, chunks=(8192,),
                                         compression="gzip", compression_opts=1)
            ds.attrs["units"] = units.get(name, "-")
            self._ds.append(ds)

    def write(self, t, y):
        n0, n = self._t.shape[0], len(t)
        self._t.resize((n0 + n,))
        self._t[n0:] = t
        for ds, row in zip(self._ds, y):
            ds.resize((n0 + n,))
            ds[n0:] = row

    def set_settings(self, settings):
        self._h5.attrs["settings"] = json.dumps(_plain(settings))

    def close(self) -> Path:
        self._h5.close()
        os.chmod(self._tmp, 0o644)
        os.replace(self._tmp, self.path)
        return self.path

    def abort(self):
        try:
            self._h5.close()
        finally:
            if self._tmp.exists():
                self._tmp.unlink()
