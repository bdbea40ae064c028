"""The sweep executor (shipid.execute.run_tasks): per-task cache, resume, local process pool."""
from shipid.execute import run_tasks


def _square(x):
    return {"x": x, "y": x * x}


def test_run_tasks_resumes_from_cache(tmp_path):
    keys = [f"k{i}" for i in range(4)]
    first = run_tasks(_square, range(4), cache_dir=tmp_path, keys=keys, progress=False)
    assert [r["y"] for r in first] == [0, 1, 4, 9]
    assert sorted(p.name for p in tmp_path.iterdir()) == [f"k{i}.h5" for i in range(4)]
    (tmp_path / "k2.h5").unlink()                       # as if interrupted before case 2 finished
    calls = []

    def counting(x):
        calls.append(x)
        return _square(x)

    again = run_tasks(counting, range(4), cache_dir=tmp_path, keys=keys, progress=False)
    assert calls == [2] and again == first
    pooled = run_tasks(_square, range(4), scheduler="processes:2", progress=False)
    assert pooled == first


def test_cache_codec_is_exact_and_never_unpickles(tmp_path):
    import numpy as np
    import pytest

    from shipid.execute import decode_result, encode_result

    rng = np.random.default_rng(3)
    floats = rng.normal(size=50).tolist()
    value = {
        "case": "AZ1 failed", "n": 7, "short": [1.5, None],
        "rows": {"v": floats, "gap": [None if i % 3 else x for i, x in enumerate(floats)],
                 "k": list(range(40)), "ok": [bool(i % 2) for i in range(40)], "name": ["BT1", "AZ,2"] * 20,
                 "mixed": [1, 2.5] * 10, "nan": [float("nan")] + floats},
    }
    back = decode_result(encode_result(value))
    assert back["rows"]["v"] == floats and all(type(x) is float for x in back["rows"]["v"])
    assert back["rows"]["gap"] == value["rows"]["gap"]
    assert back["rows"]["k"] == value["rows"]["k"] and type(back["rows"]["k"][0]) is int
    assert back["rows"]["ok"] == value["rows"]["ok"] and back["rows"]["name"] == value["rows"]["name"]
    assert back["rows"]["mixed"] == value["rows"]["mixed"] and type(back["rows"]["mixed"][0]) is int
    assert np.isnan(back["rows"]["nan"][0]) and back["rows"]["nan"][1:] == floats
    assert {k: back[k] for k in ("case", "n", "short")} == {k: value[k] for k in ("case", "n", "short")}
    # an object array (what a pickle would carry) is refused, not loaded
    path = tmp_path / "evil.npz"
    np.savez(path, __meta__=np.frombuffer(b"{}", np.uint8), a0=np.array([object()], dtype=object))
    with pytest.raises(ValueError):
        decode_result(path)


def test_cache_codec_keeps_numpy_arrays():
    import numpy as np

    from shipid.execute import decode_result, encode_result

    a = np.array([1.0, np.nan, 3.0])
    back = decode_result(encode_result({"v": a, "i": np.arange(3), "s": np.array(["x", "y"])}))
    assert np.array_equal(back["v"], a, equal_nan=True) and back["v"].dtype == np.float64
    assert back["i"].tolist() == [0, 1, 2] and back["s"].tolist() == ["x", "y"]


def test_a_failed_case_is_listed_and_the_study_goes_on(tmp_path, caplog):
    """One thruster case raises: the others are in the tables, the failure in summary["task_failures"], the
    store keeps .study/ with its error record, and the rerun computes that case only."""
    import json
    import sys
    from pathlib import Path

    sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
    from execute_helpers import capability_study

    import shipid.capability.sweep as sweep
    from shipid.capability.pipeline import run_cleanly
    from shipid.execute import read_study

    study = capability_study(failures="single")
    names = [c.name for c in study.cases()]
    victim = names[1]
    real, calls, tries = sweep.run_case, [], []

    def flaky(task):
        calls.append(task["case"].name)
        if task["case"].name == victim:
            tries.append(1)
            if len(tries) == 1:                       # fails on its first attempt only
                raise ArithmeticError("the solver diverged")
        return real(task)

    out = tmp_path / "out"
    sweep.run_case = flaky
    try:
        with caplog.at_level("WARNING", logger="shipid.execute"):
            res = run_cleanly(study, None, out, False, out)
        assert set(res.capability["case"]) == set(names) - {victim}
        [fail] = res.summary["task_failures"]
        assert fail["task"]["case"] == victim and fail["error_type"] == "ArithmeticError"
        assert victim not in [c["case"] for c in res.summary["cases"]] and "the solver diverged" in caplog.text
        errors = list((out / ".study").glob("*.error.json"))
        assert len(errors) == 1 and json.loads(errors[0].read_text())["message"] == "the solver diverged"
        assert [f["key"] for f in read_study(out / "study.h5")["failures"]] == [errors[0].name.split(".")[0]]
        calls.clear()
        again = run_cleanly(study, None, out, False, out)
    finally:
        sweep.run_case = real
    assert calls == [victim] and set(again.capability["case"]) == set(names)
    assert "task_failures" not in again.summary and not (out / ".study").exists()


def test_a_study_with_the_identified_hull_model_runs_on_local_processes(tmp_path, fitted_container_vessels):
    """The current loads from the fitted model (a vessel object, whose terms are closures) go to the pool's
    workers as the vessel file's content: the same bits as in-process (this was a pickling traceback)."""
    from pathlib import Path

    from shipid.capability.outputs import read_table
    from shipid.workflow.capability import run_capability

    thrusters = Path(__file__).resolve().parents[2] / "pipelines" / "container_thrusters.toml"
    opts = {"vessel": str(fitted_container_vessels["lagrangian"]), "thrusters": str(thrusters),
            "current_model": "model", "currents": [0.5], "step_deg": 45.0, "failures": "single"}
    run_capability(opts, tmp_path, tmp_path / "inline", progress=False)
    run_capability({**opts, "scheduler": "processes:2"}, tmp_path, tmp_path / "pool", progress=False)
    a, b = (read_table(tmp_path / name / "capability.csv") for name in ("inline", "pool"))
    assert a["case"].nunique() > 1 and a.equals(b)


def test_a_vessel_pickles_as_its_file_content(fitted_container_vessels):
    import pickle

    import numpy as np

    from shipid.vessel import load_vessel

    vessel = load_vessel(fitted_container_vessels["lagrangian"])
    back = pickle.loads(pickle.dumps(vessel))
    nu = np.array([[7.0, 0.3, 0.01, 0.02], [2.0, -0.8, 0.0, 0.01]])
    kw = dict(phi=0.05, delta=0.1, check_envelope=False)
    assert np.array_equal(back.forces(nu, **kw), vessel.forces(nu, **kw)) and back.source == vessel.source
