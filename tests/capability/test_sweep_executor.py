"""The sweep executor (shipid.execute.run_tasks): per-task cache, resume, local process pool."""
from shipid.execute import run_tasks


def _square(x):
    return {"x": x, "y": x * x}


def test_run_tasks_resumes_from_cache(tmp_path):
    keys = [f"k{i}" for i in range(4)]
    first = run_tasks(_square, range(4), cache_dir=tmp_path, keys=keys, progress=False)
    assert [r["y"] for r in first] == [0, 1, 4, 9]
    (tmp_path / "k2.json").unlink()                      # as if interrupted before case 2 finished
    calls = []

    def counting(x):
        calls.append(x)
        return _square(x)

    again = run_tasks(counting, range(4), cache_dir=tmp_path, keys=keys, progress=False)
    assert calls == [2] and again == first
    pooled = run_tasks(_square, range(4), scheduler="processes:2", progress=False)
    assert pooled == first
