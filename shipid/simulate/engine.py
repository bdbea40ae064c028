"""Compiled closed-loop steps and the chunked runner every simulation shares.

A user of the core (a manoeuvre, the DP loop, the mooring study) writes its closed loop once as
casadi expressions: the augmented state x_k (plant, controller, actuators, ...), the per-step inputs
w_k (prescribed signals such as wave-frequency motion, gusts, measurement noise, a rudder record)
and the constant parameters p, giving x_{k+1} = F(x_k, w_k, p) and the logged outputs y_k = G(x_k, w_k, p).
:class:`SteppedSystem` compiles that into one casadi Function and runs it with ``mapaccum`` over
chunks of steps: the Python interpreter is touched once per chunk, not once per step, which is what
makes hour-long runs at a 0.1 s step take seconds.  Outputs go to sinks chunk by chunk (memory stays
bounded for long runs: see :class:`HDF5Sink`).

Long runs are faster still with the step compiled to machine code: casadi generates C for it, the
system C compiler builds a shared library once (cached by the hash of the code in
``$SHIPID_CACHE_DIR``, default ``~/.cache/shipid/steps``), and the same mapaccum then runs it, giving
bit-for-bit the outputs of casadi's virtual machine ~5× faster.  ``compile="auto"`` (default) does it
once a system has run (or is asked to run) ``COMPILE_AFTER_STEPS`` steps, or at once when the library
is cached; with no C compiler (or ``SHIPID_COMPILE=never``) everything runs in the virtual machine.
"""
from __future__ import annotations

import hashlib
import json
import os
import shutil
import subprocess
import tempfile
from pathlib import Path

import numpy as np

from shipid.atomic import plain as _plain
from shipid.simulate.result import SimulationResult

__all__ = ["SteppedSystem", "MemorySink", "HDF5Sink", "Decimated", "compiled_function", "COMPILE_AFTER_STEPS"]

COMPILE_AFTER_STEPS = 50_000     # below this a compile (~2 s with -O1) does not pay for itself
_CFLAGS = ("-O1", "-shared", "-fPIC")


def _cache_dir() -> Path:
    root = os.environ.get("SHIPID_CACHE_DIR")
    if root:
        return Path(root) / "steps"
    base = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    return Path(base) / "shipid" / "steps"


def compiled_function(fn, build: bool = True):
    """``fn`` (a casadi Function) as a compiled external Function, or None (no compiler, build=False
    and nothing cached, or any failure: the caller keeps the virtual machine)."""
    import casadi as ca

    if os.environ.get("SHIPID_COMPILE", "").lower() == "never":
        return None
    compiler = os.environ.get("CC") or shutil.which("gcc") or shutil.which("cc")
    try:
        with tempfile.TemporaryDirectory(prefix="shipid-step-") as tmp:
            stem = f"step_{fn.name()}"
            gen = ca.CodeGenerator(stem)
            gen.add(fn)
            gen.generate(tmp + os.sep)
            source = Path(tmp) / f"{stem}.c"
            code = source.read_bytes()
            key = hashlib.sha256(code + repr((_CFLAGS, ca.__version__)).encode()).hexdigest()[:24]
            target = _cache_dir() / f"{stem}_{key}.so"
            if not target.exists():
                if not build or compiler is None:
                    return None
                target.parent.mkdir(parents=True, exist_ok=True)
                partial = target.with_name(f".{target.name}.{os.getpid()}.tmp")
                subprocess.run([compiler, *_CFLAGS, "-o", str(partial), str(source), "-lm"], check=True,
                               capture_output=True, timeout=600)
                os.replace(partial, target)
            return ca.external(fn.name(), str(target))
    except (OSError, subprocess.SubprocessError, RuntimeError):
        return None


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
                 output_units=None, name: str = "step", compile: str = "auto"):
        import casadi as ca

        if compile not in ("auto", "always", "never"):
            raise ValueError("compile must be 'auto', 'always' or 'never'")
        self.compile = compile
        self._compiled = None                 # None: not tried yet; False: tried, not available
        self._steps_run = 0
        self._cache_checked = False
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

    @property
    def is_compiled(self) -> bool:
        return bool(self._compiled)

    def _kernel(self, n_steps: int):
        """The step to accumulate: compiled when it pays (see the module notes), else the VM's."""
        if self._compiled is None and self.compile != "never":
            cached_only = self.compile == "auto" and self._steps_run + n_steps < COMPILE_AFTER_STEPS
            if not (cached_only and self._cache_checked):
                fn = compiled_function(self.step, build=not cached_only)
                self._cache_checked = True
                if fn is not None or not cached_only:
                    self._compiled = fn if fn is not None else False
                    self._chunked = {}
        return self._compiled or self.step

    def _accumulated(self, n: int, kernel) -> "_Chunk":
        fn = self._chunked.get(n)
        if fn is None:
            fn = self._chunked[n] = _Chunk(kernel.mapaccum(f"{self.step.name()}_x{n}", n), n, len(self.state_names),
                                           len(self.input_names), len(self.param_names), len(self.output_names))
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
        kernel = self._kernel(n_steps)
        k = 0
        while k < n_steps:
            n = min(chunk, n_steps - k)
            w = constant if constant is not None else np.asarray(inputs(k, k + n), float).reshape(n_in, n)
            ys, x = self._accumulated(n, kernel)(x, w, p)
            t = t0 + self.dt * np.arange(k, k + n)
            for sink in sinks:
                sink.write(t, ys)
            k += n
            if progress is not None:
                progress.update(n)
            if stop is not None and stop(t, ys, x):
                break
        self.last_step_count = k
        self._steps_run += k
        return x

    def simulate(self, x0, n_steps: int, inputs=None, params=None, chunk: int = 6000, settings=None, t0: float = 0.0,
                 stop=None) -> SimulationResult:
        """Run and keep every output in memory: a :class:`SimulationResult`."""
        sink = MemorySink(self.output_names, self.output_units)
        self.final_state = self.run(x0, n_steps, inputs, params, chunk, (sink,), t0, stop=stop)
        return sink.result(settings)


class _Chunk:
    """One accumulated Function of ``n`` steps evaluated in place on numpy buffers (casadi's
    FunctionBuffer): no conversion through casadi matrices, which costs more than the steps themselves
    for long outputs.  casadi is column-major: a (rows, n) matrix is the C-order (n, rows) array."""

    def __init__(self, fn, n, nx, nw, npar, ny):
        self.fn = fn
        self.buf, self.evaluate = fn.buffer()
        self.x = np.zeros(nx)
        self.w = np.zeros((n, nw))
        self.p = np.zeros((n, npar))
        self.xs = np.zeros((n, nx))
        self.ys = np.zeros((n, ny))
        for i, a in enumerate((self.x, self.w, self.p)):
            self.buf.set_arg(i, memoryview(a.reshape(-1)))
        for i, a in enumerate((self.xs, self.ys)):
            self.buf.set_res(i, memoryview(a.reshape(-1)))

    def __call__(self, x, w, p):
        """(outputs (n_outputs, n) — a fresh array, state after the last step)."""
        self.x[:] = x
        self.w[:] = np.broadcast_to(w.T, self.w.shape)
        self.p[:] = p
        self.evaluate()
        return self.ys.T.copy(), self.xs[-1].copy()


class Decimated:
    """Passes to ``sink`` only the samples on a grid of ``interval`` s (e.g. a 1 Hz logger on a 20 Hz
    loop): the samples whose time is a whole multiple of the interval, whatever the chunking."""

    def __init__(self, sink, interval: float):
        self.sink = sink
        self.interval = float(interval)

    def write(self, t, y):
        t = np.asarray(t, float)
        k = np.round(t / self.interval)
        keep = np.abs(t - k * self.interval) < 1e-6 * max(self.interval, 1.0)
        if keep.any():
            self.sink.write(t[keep], y[:, keep])

    def __getattr__(self, name):
        return getattr(self.sink, name)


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
