"""Fixtures for the time-domain thruster tests (helpers in td_helpers.py)."""
from __future__ import annotations

import pytest

from td_helpers import container_layout, drillship_layout


@pytest.fixture(scope="session")
def container():
    return container_layout()


@pytest.fixture(scope="session")
def container_free():
    """The bundled layout without interaction rules: no forbidden sectors, a convex attainable set."""
    return container_layout(free=True)


@pytest.fixture(scope="session")
def drillship():
    return drillship_layout()


@pytest.fixture(scope="session")
def drillship_free():
    return drillship_layout(free=True)
