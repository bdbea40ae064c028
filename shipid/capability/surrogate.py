"""The neural surrogate of Mahfouz (2007) §5: an MLP predicting the limiting wind speed from the sea state.

Inputs: Hs (m), current speed (m/s), direction as (sin θ, cos θ) — the paper used the angle itself; the
sin/cos pair removes the false jump at 0°/360°.  Output: max wind speed (m/s), capped at the range of the
training limits (``meta['y_range']``): a network extrapolates freely, a capability limit does not.
:meth:`Surrogate.answer` says so in its output (``capped``), and flags an answer at the search's
ceiling (``meta['v_max']``, 60 m/s by default, within twice the held-out RMSE: the limit was not reached
there, so it is "at least").  Default: two hidden layers
of 33 tanh units, as in the paper, trained with scikit-learn (L-BFGS).  The trained network is saved as
plain JSON (weights, biases, input/output scaling): no pickle, and :class:`Surrogate` evaluates it with
numpy in microseconds.
"""
from __future__ import annotations

import json
import sys
import time
import warnings
from pathlib import Path

import numpy as np

from shipid.atomic import atomic_write_json
from shipid.errors import InputError
from shipid.execute import single_threaded_blas

__all__ = ["Surrogate", "train_surrogate", "features", "SCHEMA"]

SCHEMA = "shipid.capability-surrogate/1"


def features(hs, current, direction_deg) -> np.ndarray:
    th = np.radians(np.asarray(direction_deg, float))
    hs, current, th = np.broadcast_arrays(np.asarray(hs, float), np.asarray(current, float), th)
    return np.stack([hs, current, np.sin(th), np.cos(th)], axis=-1)


class Surrogate:
    """A trained MLP in portable form: ``predict(hs, current, direction_deg)`` -> max wind (m/s)."""

    def __init__(self, weights, biases, x_mean, x_scale, y_mean, y_scale, activation="tanh", meta=None):
        self.weights = [np.asarray(w, float) for w in weights]
        self.biases = [np.asarray(b, float) for b in biases]
        self.x_mean, self.x_scale = np.asarray(x_mean, float), np.asarray(x_scale, float)
        self.y_mean, self.y_scale = float(y_mean), float(y_scale)
        self.activation = activation
        self.meta = meta or {}

    def check(self, hs, current, direction_deg) -> None:
        """A typed error for a query the network was not trained for: NaN, or Hs / current outside the
        training ranges (``meta['ranges']``)."""
        for name, value in (("hs", hs), ("current", current), ("direction_deg", direction_deg)):
            v = np.asarray(value, float)
            if not np.all(np.isfinite(v)):
                raise InputError(f"surrogate query {name} is not a finite number", column=name, expected="finite numbers")
            rng = self.meta.get("ranges", {}).get(name)
            if rng is not None and (v.min() < rng[0] - 1e-9 or v.max() > rng[1] + 1e-9):
                raise InputError(f"surrogate query {name} = {v.min():g}..{v.max():g} is outside the training range",
                                 column=name, expected=f"{rng[0]:g} ≤ {name} ≤ {rng[1]:g}")

    def raw(self, hs, current, direction_deg) -> np.ndarray:
        """The network's output (m/s), not capped."""
        self.check(hs, current, direction_deg)
        a = (features(hs, current, direction_deg) - self.x_mean) / self.x_scale
        for k, (w, b) in enumerate(zip(self.weights, self.biases)):
            a = a @ w + b
            if k < len(self.weights) - 1:
                a = np.tanh(a) if self.activation == "tanh" else np.maximum(a, 0.0)
        return a[..., 0] * self.y_scale + self.y_mean

    def predict(self, hs, current, direction_deg) -> np.ndarray:
        """Max wind (m/s), within [0, ∞) and the training range of the limits (``meta['y_range']``)."""
        y = np.maximum(self.raw(hs, current, direction_deg), 0.0)
        rng = self.meta.get("y_range")
        return np.clip(y, rng[0], rng[1]) if rng else y

    def answer(self, hs, current, direction_deg) -> dict:
        """One query as a plain dict: max_wind (m/s), whether it was capped at the training range, and
        whether it sits at the search ceiling (the limit was not reached: at least that much)."""
        raw = float(np.maximum(self.raw(hs, current, direction_deg), 0.0))
        value = float(self.predict(hs, current, direction_deg))
        rng, ceiling = self.meta.get("y_range"), self.meta.get("v_max")
        out = {"hs": float(hs), "current": float(current), "direction_deg": float(direction_deg), "max_wind": round(value, 3),
               "capped": bool(rng is not None and abs(raw - value) > 1e-9)}
        if rng is not None:
            out["training_range"] = list(rng)
        else:
            out["note"] = "this surrogate file records no training range (an older file): the answer is not capped"
        near = max(0.01, 2.0 * float(self.meta.get("rmse", 0.0) or 0.0))   # within 2 RMSE of the held-out error
        if ceiling is not None and value >= float(ceiling) - near:
            out["at_search_ceiling"] = True
            out["note"] = (f"at the search ceiling v_max = {float(ceiling):g} m/s: the training limits were not reached "
                           "there, so the limit is at least this")
        elif out["capped"]:
            out["note"] = f"the network's {raw:.3f} m/s is outside the training limits {rng[0]:g}–{rng[1]:g} m/s: capped"
        return out

    def to_dict(self) -> dict:
        return {"schema": SCHEMA, "activation": self.activation, "inputs": ["hs_m", "current_m_s", "sin_dir", "cos_dir"],
                "output": "max_wind_m_s", "weights": [w.tolist() for w in self.weights],
                "biases": [b.tolist() for b in self.biases], "x_mean": self.x_mean.tolist(), "x_scale": self.x_scale.tolist(),
                "y_mean": self.y_mean, "y_scale": self.y_scale, "meta": self.meta}

    def save(self, path) -> Path:
        """Write the surrogate, unless ``path`` holds the same one to 1e-9 relative (a rerun that another
        BLAS build changes in the last digits leaves the file, and a git checkout, untouched)."""
        from shipid.atomic import json_close

        data = json.loads(json.dumps(self.to_dict()))
        try:
            old = json.loads(Path(path).read_text(encoding="utf-8"))
            if json_close(data, old):
                return Path(path)
        except (OSError, ValueError):
            pass
        return atomic_write_json(path, self.to_dict())

    @classmethod
    def load(cls, path) -> "Surrogate":
        try:
            data = json.loads(Path(path).read_text(encoding="utf-8"))
        except (OSError, json.JSONDecodeError) as exc:
            raise InputError(f"cannot read surrogate: {exc}", file=path, expected=f"a {SCHEMA} JSON file") from exc
        if not isinstance(data, dict) or data.get("schema") != SCHEMA:
            raise InputError("not a capability surrogate", file=path, column="schema", expected=SCHEMA)
        for key in ("weights", "biases", "x_mean", "x_scale", "y_mean", "y_scale"):
            if key not in data:
                raise InputError(f"surrogate file has no '{key}'", file=path, column=key, expected=f"a complete {SCHEMA} file")
        try:
            model = cls(data["weights"], data["biases"], data["x_mean"], data["x_scale"], data["y_mean"], data["y_scale"],
                        data.get("activation", "tanh"), data.get("meta"))
            if not isinstance(model.meta, dict):
                raise TypeError("meta is not a table")
            width = 4
            if len(model.weights) != len(model.biases) or not model.weights:
                raise ValueError("as many weight matrices as bias vectors are needed")
            for w, b in zip(model.weights, model.biases):
                if w.ndim != 2 or w.shape[0] != width or b.shape != (w.shape[1],):
                    raise ValueError("layer shapes do not chain")
                width = w.shape[1]
            if width != 1 or model.x_mean.shape != (4,) or model.x_scale.shape != (4,):
                raise ValueError("inputs must be 4 features and the output one number")
        except (TypeError, ValueError) as exc:
            raise InputError(f"malformed surrogate: {exc}", file=path, column="weights", expected=f"a {SCHEMA} file") from exc
        return model


def train_surrogate(table, hidden=(33, 33), holdout=0.2, seed=0, max_iter=4000, v_max=None, progress=True):
    """Fit the MLP on ``table`` (columns hs, current, direction_deg, max_wind); hold out a fraction of the
    grid points (chosen at random with ``seed``) and report R², max and RMS error on them (m/s).
    ``v_max``: the ceiling of the limit search behind the table (answers there are flagged).
    ``progress``: a tqdm bar of the L-BFGS loss evaluations on stderr when stderr is a terminal (the
    training takes ~10 s); the trained network is the same with or without it.

    Returns (Surrogate, metrics dict with 'parity' = (actual, predicted) of the held-out points).
    """
    from sklearn.exceptions import ConvergenceWarning
    from sklearn.metrics import r2_score
    from sklearn.neural_network import MLPRegressor

    x = features(table["hs"].to_numpy(), table["current"].to_numpy(), table["direction_deg"].to_numpy())
    y = table["max_wind"].to_numpy(float)
    rng = np.random.default_rng(seed)
    test = rng.random(len(y)) < holdout
    x_mean, x_scale = x[~test].mean(axis=0), x[~test].std(axis=0)
    x_scale[x_scale == 0] = 1.0
    y_mean, y_scale = float(y[~test].mean()), float(y[~test].std() or 1.0)
    bar = _training_bar(max_iter) if progress else None
    mlp = (MLPRegressor if bar is None else _counted_mlp(MLPRegressor, bar))(
        hidden_layer_sizes=hidden, activation="tanh", solver="lbfgs", max_iter=max_iter, tol=1e-8, random_state=seed)
    t0 = time.perf_counter()
    # Single-threaded BLAS: for a 33×33 network on a few thousand points the thread hand-offs cost more
    # than they save (measured: 4000 L-BFGS iterations in ~10 s instead of 60–100 s on 2 cores).  Running
    # out of iterations is normal for this fit (the held-out metrics below are what count): the
    # ConvergenceWarning is recorded in the metrics instead of being printed at the user.
    with warnings.catch_warnings(record=True) as caught, single_threaded_blas():
        warnings.simplefilter("always", ConvergenceWarning)
        try:
            mlp.fit((x[~test] - x_mean) / x_scale, (y[~test] - y_mean) / y_scale)
        finally:
            if bar is not None:
                bar.close()
    seconds = time.perf_counter() - t0
    converged = not any(issubclass(w.category, ConvergenceWarning) for w in caught)
    for w in caught:
        if not issubclass(w.category, ConvergenceWarning):
            warnings.warn_explicit(w.message, w.category, w.filename, w.lineno)
    meta = {"hidden": list(hidden), "n_train": int((~test).sum()), "n_test": int(test.sum()),
            "y_range": [float(y.min()), float(y.max())]}
    if v_max is not None:
        meta["v_max"] = float(v_max)
    model = Surrogate(mlp.coefs_, mlp.intercepts_, x_mean, x_scale, y_mean, y_scale, "tanh", meta)
    pred = model.predict(table["hs"].to_numpy()[test], table["current"].to_numpy()[test], table["direction_deg"].to_numpy()[test])
    err = pred - y[test]
    metrics = {"hidden": list(hidden), "r2": float(r2_score(y[test], pred)), "max_error": float(np.abs(err).max()),
               "rmse": float(np.sqrt(np.mean(err ** 2))), "n_train": int((~test).sum()), "n_test": int(test.sum()),
               "n_iter": int(mlp.n_iter_), "converged": bool(converged), "train_seconds": round(seconds, 3),
               "parity": (y[test], pred)}
    # run timing belongs to the run (summary.json), not to the saved model: the file is reproducible
    model.meta.update({k: v for k, v in metrics.items() if k not in ("parity", "train_seconds")})
    model.meta["ranges"] = {"hs": [float(table["hs"].min()), float(table["hs"].max())],
                            "current": [float(table["current"].min()), float(table["current"].max())]}
    return model, metrics


def _training_bar(max_iter: int):
    """A tqdm bar on stderr while stderr is a terminal (never in a pipe, a log or a test); else None."""
    if not sys.stderr.isatty():
        return None
    try:
        from tqdm import tqdm
    except ImportError:  # pragma: no cover - tqdm is a dependency; never fail a training over a bar
        return None
    return tqdm(total=max_iter, desc="training the capability surrogate (L-BFGS)", unit="eval", file=sys.stderr,
                leave=False)


def _counted_mlp(base, bar):
    """``base`` (sklearn's MLPRegressor) whose L-BFGS loss evaluations tick ``bar``: sklearn offers no callback
    for its L-BFGS solver, and each evaluation is about one iteration (at most max_iter, the bar's total).
    The override only counts: the fit is the same; a sklearn without the method simply shows no progress."""

    class CountedMLPRegressor(base):
        def _loss_grad_lbfgs(self, *args, **kwargs):
            bar.update(1)
            return super()._loss_grad_lbfgs(*args, **kwargs)

    return CountedMLPRegressor
