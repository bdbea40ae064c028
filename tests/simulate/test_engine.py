"""The compiled chunked runner: chunking does not change a run, sinks keep every sample."""
from __future__ import annotations

import casadi as ca
import numpy as np

from shipid.simulate import HDF5Sink, MemorySink, SteppedSystem, read_result_hdf5


def _oscillator(dt=0.1):
    x = ca.SX.sym("x", 2)
    w = ca.SX.sym("w", 1)
    p = ca.SX.sym("p", 1)
    xdot = ca.vertcat(x[1], -p[0] ** 2 * x[0] - 0.1 * x[1] + w[0])
    x_next = x + dt * xdot
    return SteppedSystem(x, w, p, x_next, ca.vertcat(x[0], w[0]), dt, ("q", "qd"), ("force",), ("omega",),
                         ("q", "force"), {"q": "m", "force": "N"})


def test_chunk_size_does_not_change_the_run():
    system = _oscillator()
    forcing = np.sin(0.3 * np.arange(1000))[None, :]

    def inputs(k0, k1):
        return forcing[:, k0:k1]

    a = system.simulate([1.0, 0.0], 1000, inputs, [0.5], chunk=1000)
    b = system.simulate([1.0, 0.0], 1000, inputs, [0.5], chunk=77)
    assert np.array_equal(a["q"], b["q"]) and np.array_equal(a.t, b.t)
    assert a.t[0] == 0.0 and a.t[-1] == 99.9
    assert np.array_equal(a["force"], forcing[0])


def test_hdf5_sink_streams_the_same_result(tmp_path):
    system = _oscillator()
    mem = MemorySink(system.output_names, system.output_units)
    h5 = HDF5Sink(tmp_path / "run.h5", system.output_names, system.output_units, {"case": "test"})
    system.run([1.0, 0.0], 500, np.array([0.2]), [0.5], chunk=64, sinks=(mem, h5))
    h5.close()
    back = read_result_hdf5(tmp_path / "run.h5")
    ref = mem.result()
    assert np.array_equal(back["q"], ref["q"]) and back.units["q"] == "m" and back.settings["case"] == "test"
    assert not list(tmp_path.glob(".*tmp"))


def test_stop_ends_a_run_after_the_chunk():
    system = _oscillator()
    result = system.simulate([1.0, 0.0], 1000, None, [0.5], chunk=100, stop=lambda t, y, x: t[-1] > 30)
    assert len(result.t) == 400


def test_compiled_step_gives_the_virtual_machine_results_bit_for_bit(tmp_path, monkeypatch):
    import shutil

    import pytest

    from shipid.simulate.engine import compiled_function

    if not (shutil.which("gcc") or shutil.which("cc")):
        pytest.skip("no C compiler: the virtual machine runs everything")
    monkeypatch.setenv("SHIPID_CACHE_DIR", str(tmp_path))
    system = _oscillator()
    assert compiled_function(system.step, build=False) is None        # nothing cached yet
    forcing = np.sin(0.3 * np.arange(2000))[None, :]
    vm = system.simulate([1.0, 0.0], 2000, lambda a, b: forcing[:, a:b], [0.5])
    fast = _oscillator()
    fast.compile = "always"
    compiled = fast.simulate([1.0, 0.0], 2000, lambda a, b: forcing[:, a:b], [0.5])
    assert fast.is_compiled and not system.is_compiled
    assert np.array_equal(vm["q"], compiled["q"])
    assert list(tmp_path.glob("steps/*.so"))
    # a cached library is used at once, even for a short run
    again = _oscillator()
    again.simulate([1.0, 0.0], 10, None, [0.5])
    assert again.is_compiled
