"""Cross-validation: comparing models on held-out runs, k-fold over whole runs or a named hold-out.

A run is never split: PMM samples within a run are strongly correlated, so validation on samples of
a run that was also fitted would flatter every model.  (Checking a campaign's files is
:mod:`shipid.data.validate`; the folds are :mod:`shipid.identify.folds`; which runs a hold-out
expression selects is :mod:`shipid.identify.holdout`.)
"""
from __future__ import annotations

import contextlib
import sys
from dataclasses import dataclass, field

import numpy as np

from shipid.errors import InputError
from shipid.identify.estimators import default_estimator
from shipid.identify.fit import fit_model
from shipid.identify.folds import run_strata, split_folds
from shipid.identify.holdout import Holdout, parse_holdout
from shipid.identify.metrics import dof_metrics

# Holdout, parse_holdout, split_folds and run_strata are re-exported for callers of the former identify.validate
__all__ = ["Holdout", "parse_holdout", "ModelComparison", "compare_models", "split_folds", "run_strata"]


@dataclass
class ModelComparison:
    """Per model: fits (one per split), held-out predictions, metrics on training and held-out runs."""

    campaign: object
    models: dict
    splits: list
    scheme: str
    fits: dict = field(default_factory=dict)
    full_fits: dict = field(default_factory=dict)
    heldout_predictions: dict = field(default_factory=dict)
    train_metrics: dict = field(default_factory=dict)
    heldout_metrics: dict = field(default_factory=dict)

    def summary_rows(self) -> list:
        rows = []
        for name in self.models:
            for dof in self.campaign.dofs:
                rows.append({
                    "model": name, "dof": dof,
                    "r2_train": self.train_metrics[name][dof]["r2"], "r2_heldout": self.heldout_metrics[name][dof]["r2"],
                    "nrmse_train": self.train_metrics[name][dof]["nrmse"], "nrmse_heldout": self.heldout_metrics[name][dof]["nrmse"],
                    "rmse_heldout": self.heldout_metrics[name][dof]["rmse"],
                })
        return rows

    def to_json(self) -> dict:
        return {
            "scheme": self.scheme,
            "splits": [list(s) for s in self.splits],
            "models": {
                name: {
                    "spec": self.models[name].spec(),
                    "train": self.train_metrics[name],
                    "heldout": self.heldout_metrics[name],
                    "aic": self.full_fits[name].statistics["aic"],
                    "bic": self.full_fits[name].statistics["bic"],
                    "condition_number": self.full_fits[name].diagnostics["condition_number"],
                    "n_free": self.full_fits[name].statistics["n_free"],
                } for name in self.models
            },
        }


def compare_models(campaign, models: dict, estimator_factory=None, holdout: Holdout | None = None, folds: int = 5,
                   seed: int = 0, progress=True, factories: dict | None = None, fixed=None, links=None,
                   auto_links: bool = True) -> ModelComparison:
    """Fit each model on the training runs of each split, predict the held-out runs.

    models : name -> ManoeuvringModel; estimator_factory : () -> a fresh estimator (default: the library default,
    :func:`~shipid.identify.estimators.default_estimator`), or
    ``factories`` : name -> such a factory, per model; ``fixed`` / ``links`` / ``auto_links`` as for
    :func:`fit_model` (coefficient names a model does not have are skipped for that model).
    With ``holdout`` there is one split; otherwise ``folds``-fold over runs.  ``full_fits`` are the fits
    on all runs (for the hold-out: on the training runs), used for coefficient tables.
    ``progress`` : a tqdm-like object updated once per fit, True (default) for a bar of its own on stderr when
    stderr is a terminal, None or False for none.
    """
    unknown = [n for n in list(fixed or {}) + list(links or {}) if not any(n in m.names for m in models.values())]
    if unknown:
        from shipid.errors import ModelSpecError

        raise ModelSpecError(f"coefficient {unknown[0]!r} is in none of the models compared")
    if holdout is None and int(folds) < 2:
        raise InputError(f"{folds} folds", column="--folds", expected="at least 2 folds")
    if holdout is not None:
        held = holdout.runs_of(campaign)
        if len(held) == len(campaign.runs):
            raise InputError("the hold-out takes every run: nothing is left to fit", column="--holdout",
                             expected="a subset of the runs")
        splits, scheme = [held], f"hold-out {holdout}"
    else:
        if int(folds) > len(campaign.runs):
            raise InputError(f"{folds} folds for {len(campaign.runs)} runs", column="--folds", expected=f"at most {len(campaign.runs)} folds")
        splits = split_folds(campaign.run_ids, folds, seed, strata=run_strata(campaign))
        scheme = f"{folds}-fold over runs (stratified by test type and speed)"
    comparison = ModelComparison(campaign, models, splits, scheme)
    run_col = campaign.samples["run"].to_numpy()
    fits_per_model = len(splits) + (0 if holdout is not None else 1)
    with _fits_bar(progress, len(models) * fits_per_model, ", ".join(models)) as progress:
        for name, model in models.items():
            make = (factories or {}).get(name) or estimator_factory or default_estimator
            own_fixed = {k: v for k, v in (fixed or {}).items() if k in model.names}
            own_links = {k: v for k, v in (links or {}).items() if k in model.names}
            predicted = {dof: np.full(len(run_col), np.nan) for dof in campaign.dofs}
            train_pairs = {dof: ([], []) for dof in campaign.dofs}
            fits = []
            for held in splits:
                train = campaign.select(runs=held, exclude=True)
                test = campaign.select(runs=held)
                result = fit_model(train, model, make(), fixed=own_fixed, links=own_links, auto_links=auto_links)
                fits.append(result)
                mask = np.isin(run_col, held)
                prediction = result.predict(test)
                train_prediction = result.predict(train)
                for dof in campaign.dofs:
                    predicted[dof][mask] = prediction[dof]
                    train_pairs[dof][0].append(train.column(dof))
                    train_pairs[dof][1].append(train_prediction[dof])
                if progress is not None:
                    progress.update(1)
            comparison.fits[name] = fits
            comparison.full_fits[name] = fits[0] if holdout is not None else fit_model(
                campaign, model, make(), fixed=own_fixed, links=own_links, auto_links=auto_links)
            if progress is not None and holdout is None:
                progress.update(1)
            held_mask = ~np.isnan(predicted[campaign.dofs[0]])
            comparison.heldout_predictions[name] = {dof: predicted[dof] for dof in campaign.dofs}
            comparison.heldout_metrics[name] = {dof: dof_metrics(campaign.column(dof)[held_mask], predicted[dof][held_mask])
                                                for dof in campaign.dofs}
            comparison.train_metrics[name] = {dof: dof_metrics(np.concatenate(train_pairs[dof][0]), np.concatenate(train_pairs[dof][1]))
                                              for dof in campaign.dofs}
    comparison.heldout_mask = np.isin(run_col, sorted({r for s in splits for r in s}))
    return comparison


@contextlib.contextmanager
def _fits_bar(progress, total: int, names: str):
    """``progress`` itself when it is a bar; for True a tqdm bar on stderr while stderr is a terminal (never in
    a pipe, a log or a test's captured output); else None."""
    if progress is not True:
        yield None if progress is False else progress
        return
    bar = None
    if sys.stderr.isatty():
        try:
            from tqdm import tqdm
        except ImportError:  # pragma: no cover - tqdm is a dependency; never fail a comparison over a bar
            tqdm = None
        if tqdm is not None:
            bar = tqdm(total=total, desc=f"cross-validation ({names})", unit="fit", file=sys.stderr, leave=False)
    try:
        yield bar
    finally:
        if bar is not None:
            bar.close()
