"""The neural surrogate: it learns a limit table and saves as portable JSON (its query time: benchmarks/bench_capability_cli.py)."""
import json

import numpy as np
import pandas as pd
import pytest

from shipid.capability.surrogate import Surrogate, train_surrogate


def _synthetic_table():
    rows = []
    for hs in (0.0, 1.0, 2.0, 3.0):
        for vc in (0.0, 0.5, 1.0):
            for th in range(0, 360, 10):
                v = 30.0 - 12.0 * abs(np.sin(np.radians(th))) - 2.0 * hs - 4.0 * vc
                rows.append({"hs": hs, "current": vc, "direction_deg": float(th), "max_wind": v})
    return pd.DataFrame(rows)


def test_surrogate_learns_saves_and_answers_fast(tmp_path):
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("error")                   # no ConvergenceWarning may reach the user
        model, metrics = train_surrogate(_synthetic_table(), hidden=(33, 33), seed=1, max_iter=50)
    assert metrics["n_iter"] == 50 and metrics["converged"] is False
    model, metrics = train_surrogate(_synthetic_table(), hidden=(33, 33), seed=1)
    assert metrics["r2"] > 0.99 and metrics["max_error"] < 1.0
    path = model.save(tmp_path / "s.json")
    text = path.read_text()
    assert json.loads(text)["schema"] == "shipid.capability-surrogate/1"
    back = Surrogate.load(path)
    q = (2.0, 0.5, 45.0)
    assert float(back.predict(*q)) == pytest.approx(float(model.predict(*q)), rel=1e-12)
