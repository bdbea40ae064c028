"""The study store of shipid.execute: one HDF5 file per finished case, error records, the consolidated study.h5."""
import json

import numpy as np
import pytest

from shipid.execute import StudyStore, TaskError, TaskFailure, read_study, run_tasks, task_key


def _value(seed=3):
    rng = np.random.default_rng(seed)
    floats = rng.normal(size=40).tolist()
    return {"case": "AZ1 failed", "n": 7, "short": [1.5, None], "nan": float("nan"),
            "rows": {"v": floats, "gap": [None if i % 3 else x for i, x in enumerate(floats)],
                     "k": list(range(40)), "ok": [bool(i % 2) for i in range(40)], "name": ["BT1", "AZ,2", "ü"] * 7,
                     "mixed": [1, 2.5] * 10},
            "arr": rng.normal(size=(3, 4)), "ints": np.arange(5, dtype=np.int32), "flags": np.array([True, False]),
            "text": np.array(["a", "long text"], dtype="U12"), "empty": np.zeros(0), "scalar": np.float64(2.5),
            "empty_text": np.zeros((0, 3), dtype="U4"), "text_grid": np.array([["a", "b"], ["c", "d"]])}


def _same(a, b):
    if isinstance(a, dict):
        assert set(a) == set(b)
        for k in a:
            _same(a[k], b[k])
    elif isinstance(a, np.ndarray):
        assert isinstance(b, np.ndarray) and a.dtype == b.dtype and a.shape == b.shape
        assert np.array_equal(a, b, equal_nan=a.dtype.kind == "f")
    elif isinstance(a, float) and a != a:
        assert b != b
    else:
        assert a == b and type(a) is type(b), (a, b)


def test_case_files_round_trip_exactly(tmp_path):
    store = StudyStore(tmp_path)
    value = _value()
    store.save("k1", {"case": "intact"}, value)
    assert (tmp_path / ".study" / "k1.h5").exists()
    ok, back = store.load("k1")
    value["scalar"] = 2.5                                 # numpy scalars come back as Python numbers
    assert ok
    _same(value, back)
    assert store.load("nothing") == (False, None)
    # a damaged case file is recomputed, not trusted
    (tmp_path / ".study" / "k2.h5").write_bytes(b"not hdf5")
    assert store.load("k2") == (False, None)


def test_finish_consolidates_and_removes_the_case_folder(tmp_path):
    def square(x):
        return {"x": x, "y": [float(x)] * 20}

    keys = [task_key({"x": i}) for i in range(3)]
    store = StudyStore(tmp_path)
    first = run_tasks(square, range(3), store=store, keys=keys, progress=False)
    assert len(list((tmp_path / ".study").glob("*.h5"))) == 3
    path = store.finish()
    assert path == tmp_path / "study.h5" and not (tmp_path / ".study").exists()
    data = read_study(path)
    assert data["schema"] == "shipid.study/1" and data["failures"] == []
    assert [data["cases"][k]["result"] for k in keys] == first and data["cases"][keys[1]]["task"] == 1
    # a rerun of the finished study reads study.h5 and computes nothing
    calls = []
    again = run_tasks(lambda x: calls.append(x) or square(x), range(3), store=StudyStore(tmp_path), keys=keys,
                      progress=False)
    assert calls == [] and again == first


def _fails_on_two(x):
    if x == 2:
        raise ValueError(f"bad case {x}")
    return {"x": x}


def test_failed_case_is_recorded_and_retried_on_the_next_run(tmp_path, caplog):
    keys = [f"k{i}" for i in range(4)]
    store = StudyStore(tmp_path)
    with caplog.at_level("WARNING", logger="shipid.execute"):
        res = run_tasks(_fails_on_two, range(4), store=store, keys=keys, progress=False)
    assert [r["x"] for i, r in enumerate(res) if i != 2] == [0, 1, 3]
    fail = res[2]
    assert isinstance(fail, TaskFailure) and fail.key == "k2" and fail.error == "ValueError: bad case 2"
    assert fail.attempts == 1 and "Traceback" in fail.traceback and not fail
    assert "k2" in caplog.text and "bad case 2" in caplog.text
    record = json.loads((tmp_path / ".study" / "k2.error.json").read_text())
    assert record["error_type"] == "ValueError" and record["attempts"] == 1 and "Traceback" in record["traceback"]
    store.finish()
    assert (tmp_path / ".study").exists()                     # kept: the rerun retries the failure
    data = read_study(tmp_path / "study.h5")
    assert len(data["cases"]) == 3 and [f["key"] for f in data["failures"]] == ["k2"]
    assert data["failures"][0]["message"] == "bad case 2" and data["failures"][0]["attempts"] == 1
    # the rerun computes only the failed case; now it succeeds and the store is cleaned up
    calls = []
    store = StudyStore(tmp_path)
    res = run_tasks(lambda x: calls.append(x) or {"x": x}, range(4), store=store, keys=keys, progress=False)
    assert calls == [2] and [r["x"] for r in res] == [0, 1, 2, 3]
    assert not (tmp_path / ".study" / "k2.error.json").exists()
    store.finish()
    assert not (tmp_path / ".study").exists() and read_study(tmp_path / "study.h5")["failures"] == []


def test_on_error_raise_and_bad_arguments(tmp_path):
    from shipid.errors import InputError

    with pytest.raises(TaskError, match="1 of 4 cases failed; first: ValueError: bad case 2") as info:
        run_tasks(_fails_on_two, range(4), progress=False, on_error="raise")
    assert info.value.failures[0].index == 2
    with pytest.raises(InputError, match="key"):
        run_tasks(_fails_on_two, range(2), store=StudyStore(tmp_path), progress=False)
    with pytest.raises(InputError, match="scheduler"):
        run_tasks(_fails_on_two, range(2), scheduler="processes:x", progress=False)
    with pytest.raises(InputError, match="jobs"):
        run_tasks(_fails_on_two, range(2), jobs=0, progress=False)
    assert not any(tmp_path.iterdir())                        # nothing written by the refused calls


def _complex_on_odd(i):
    return {"i": i, "z": np.array([1j])} if i % 2 else {"i": i}


def test_a_result_the_store_cannot_hold_fails_its_case_not_the_study(tmp_path):
    """Complex numbers have no place in the store: that case is a failure (recorded, retried on the next run),
    the other cases are stored and returned."""
    store = StudyStore(tmp_path)
    results = run_tasks(_complex_on_odd, [0, 1, 2, 3], keys=[f"k{i}" for i in range(4)], store=store, progress=False)
    assert [r["i"] for r in results if not isinstance(r, TaskFailure)] == [0, 2]
    lost = [r for r in results if isinstance(r, TaskFailure)]
    assert [f.index for f in lost] == [1, 3] and {f.error_type for f in lost} == {"ResultNotStorable"}
    assert "complex" in lost[0].message
    assert all(store.load(f"k{i}")[0] for i in (0, 2)) and not any(store.load(f"k{i}")[0] for i in (1, 3))
