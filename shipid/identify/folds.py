"""k-fold splits over whole runs, for the ridge penalty's cross-validation and for model comparison.

A run is never split: PMM samples within a run are strongly correlated, so a fold that trains on some
samples of a run and validates on the others would flatter every model.  This module depends on
nothing else in :mod:`shipid.identify`, so the estimators and the comparison of models can both use it.
"""
from __future__ import annotations

import numpy as np

__all__ = ["split_folds", "run_strata"]


def split_folds(run_ids, folds: int, seed: int = 0, strata=None) -> list:
    """Held-out run lists of a k-fold split over runs: every run in exactly one fold.

    ``folds`` is clipped to [2, number of runs].  With ``strata`` (run id -> a label such as
    (test type, speed)) the runs of each stratum are dealt round-robin over the folds, so no fold
    takes every run of a kind and leaves the model to extrapolate where the campaign does have data
    (stratified group k-fold).
    """
    run_ids = list(run_ids)
    folds = max(2, min(int(folds), len(run_ids)))
    rng = np.random.default_rng(seed)
    if strata is None:
        order = rng.permutation(len(run_ids))
        return [[run_ids[i] for i in order[j::folds]] for j in range(folds)]
    groups = {}
    for run_id in run_ids:
        groups.setdefault(strata[run_id], []).append(run_id)
    assignment = {}
    position = int(rng.integers(folds))
    for label in sorted(groups, key=str):
        members = [groups[label][i] for i in rng.permutation(len(groups[label]))]
        for run_id in members:
            assignment[run_id] = position % folds
            position += 1
    return [[r for r in run_ids if assignment[r] == j] for j in range(folds)]


def run_strata(campaign) -> dict:
    """(test type, speed in m/s to the mm/s) of each run: the strata of the default k-fold split."""
    return {run_id: (row["test_type"], round(float(row["U"]), 3)) for run_id, row in campaign.runs.iterrows()}
