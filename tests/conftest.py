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
