"""Folds over whole runs: the split itself, the comparison of models on held-out runs, and the ridge
penalty's cross-validation (a fold's normal equations are those of whole training runs)."""
from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

import shipid.identify.crossval as crossval
from shipid.identify import OLS, Ridge, fit_model
from shipid.identify.folds import run_strata, split_folds
from shipid.identify.problem import LinearProblem, design_of


@settings(max_examples=40, deadline=None)
@given(st.integers(2, 40), st.integers(2, 8), st.integers(0, 1000), st.integers(1, 5))
def test_split_folds_is_a_partition_and_spreads_every_stratum(n_runs, folds, seed, n_strata):
    runs = [f"R{i:03d}" for i in range(n_runs)]
    strata = {r: i % n_strata for i, r in enumerate(runs)}
    for split in (split_folds(runs, folds, seed), split_folds(runs, folds, seed, strata=strata)):
        held = [r for fold in split for r in fold]
        assert sorted(held) == runs  # every run in exactly one fold
        assert len(split) == max(2, min(folds, n_runs))
    split = split_folds(runs, folds, seed, strata=strata)
    for label in set(strata.values()):
        members = [r for r in runs if strata[r] == label]
        per_fold = [sum(strata[r] == label for r in fold) for fold in split]
        # dealt round-robin: a stratum's runs differ by at most one between folds
        assert max(per_fold) - min(per_fold) <= 1, (label, per_fold, len(members))


def test_comparison_folds_keep_whole_runs(mariner_campaign, monkeypatch):
    """No run is split between training and held-out data, for k-fold and for a named hold-out."""
    campaign = mariner_campaign
    seen = []
    real_fit = crossval.fit_model

    def recording_fit(train, model, estimator, **options):
        seen.append(train)
        return real_fit(train, model, estimator, **options)

    monkeypatch.setattr(crossval, "fit_model", recording_fit)
    from shipid.models import model_for_campaign

    model = model_for_campaign("abkowitz", campaign)
    comparison = crossval.compare_models(campaign, {"abkowitz": model}, OLS, folds=4, seed=1)
    samples_per_run = campaign.samples.groupby("run").size()
    all_runs = set(campaign.runs.index)
    assert len(seen) == 4 + 1  # one fit per fold and the fit on every run
    for held, train in zip(comparison.splits, seen):
        train_runs = set(train.runs.index)
        assert train_runs.isdisjoint(held) and train_runs | set(held) == all_runs
        # every sample of a training run is in the training data, none of a held-out one
        counts = train.samples.groupby("run").size()
        assert set(counts.index) == train_runs
        assert all(counts[r] == samples_per_run[r] for r in train_runs)
    # each held-out sample is predicted by the fold that did not see its run, exactly once
    assert comparison.heldout_mask.all()
    assert sorted(r for fold in comparison.splits for r in fold) == sorted(all_runs)


def test_ridge_folds_hold_out_whole_runs(lagrangian_clean):
    """The ridge cross-validation's training normal equations (total minus held-out runs) are those
    of a problem built from the training runs alone."""
    campaign, model, _ = lagrangian_clean
    ridge = Ridge(folds=3)
    fit_model(campaign, model, ridge)
    problem = ridge.solved_problem  # the problem the penalty was chosen on
    pmap, weights = problem.pmap, problem.weights
    stats = problem.run_stats
    assert set(stats) == set(campaign.runs.index)
    s = problem.column_scale
    # the runs' sums make up the whole problem
    assert np.allclose(sum(g for g, *_ in stats.values()), problem.G, rtol=1e-10, atol=1e-12)
    folds = split_folds(list(stats), 3, 0, strata=problem.strata)
    for held in folds:
        train = campaign.select(runs=held, exclude=True)
        alone = LinearProblem(design_of(model, train), pmap, weights)
        by_difference = (problem.G - sum(stats[r][0] for r in held)) * np.outer(s, s)
        direct = alone.G * np.outer(alone.column_scale, alone.column_scale)
        assert np.allclose(by_difference, direct, rtol=1e-8, atol=1e-8 * np.abs(direct).max())
        b_difference = (problem.b - sum(stats[r][1] for r in held)) * s
        assert np.allclose(b_difference, alone.b * alone.column_scale, rtol=1e-8, atol=1e-8 * np.abs(b_difference).max())


def test_run_strata_are_test_type_and_speed(mariner_campaign):
    strata = run_strata(mariner_campaign)
    assert set(strata) == set(mariner_campaign.runs.index)
    row = mariner_campaign.runs.iloc[0]
    assert strata[mariner_campaign.runs.index[0]] == (row["test_type"], round(float(row["U"]), 3))


def test_crossval_reexports_the_holdout_and_folds():
    from shipid.identify import holdout

    assert crossval.Holdout is holdout.Holdout and crossval.parse_holdout is holdout.parse_holdout
    assert crossval.split_folds is split_folds
    with pytest.raises(ImportError):
        __import__("shipid.identify.validate")
