"""Shared fixtures."""
from __future__ import annotations

import pytest

from helpers import make_synthetic


@pytest.fixture(scope="session")
def lagrangian_clean():
    return make_synthetic("lagrangian")


@pytest.fixture(scope="session")
def abkowitz_clean():
    return make_synthetic("abkowitz")


@pytest.fixture(scope="session")
def container_campaign():
    from pathlib import Path

    from shipid.data import read_campaign

    return read_campaign(Path(__file__).resolve().parents[1] / "datasets" / "container_son_nomoto")


@pytest.fixture(scope="session")
def mariner_campaign():
    from pathlib import Path

    from shipid.data import read_campaign

    return read_campaign(Path(__file__).resolve().parents[1] / "datasets" / "mariner")


@pytest.fixture(scope="session")
def fitted_container_vessels(container_campaign, tmp_path_factory):
    """kind -> path of a vessel file fitted here from the bundled container campaign, as `shipid demo` fits
    it (default model options and estimator): tests of what uses a vessel file check today's fit, not the
    committed models/*.vessel.json, which only `make models` refreshes."""
    from shipid.identify import fit_model
    from shipid.models import model_for_campaign

    folder = tmp_path_factory.mktemp("fitted_vessels")
    out = {}
    for kind in ("lagrangian", "abkowitz"):
        result = fit_model(container_campaign, model_for_campaign(kind, container_campaign))
        out[kind] = result.to_vessel().save(folder / f"container_son_nomoto_{kind}.vessel.json")
    return out
