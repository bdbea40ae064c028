"""The CPPP paper's brute-force search (§4): raise the wind one knot at a time until the thrusters can no
longer balance the environment.  Independent of the facet construction: every step is an LP over the
thrusters' polygon vertices (scipy/HiGHS).  Used as the test oracle and the benchmark baseline.
"""
from __future__ import annotations

import numpy as np

from shipid.thrusters.allocation import allocate

__all__ = ["KNOT", "feasible", "incremental_limit"]

KNOT = 1852.0 / 3600.0  # m/s


def feasible(shapes, choices, tau, beta=None) -> bool:
    """Can some piece combination deliver ``tau`` with utilisation ≤ 1?  (One LP per combination.)"""
    for choice in choices:
        _, u = allocate(shapes, choice, tau, beta)
        if u <= 1.0 + 1e-9:
            return True
    return False


def incremental_limit(shapes, choices, demand, step=KNOT, v_max=60.0) -> float:
    """Largest wind speed on the ``step`` grid such that every lower step balances; −1 if V = 0 fails.

    ``demand(V) -> tau (3,)`` is the force the thrusters must deliver at wind speed V.
    """
    v = 0.0
    if not feasible(shapes, choices, demand(0.0)):
        return -1.0
    while v + step <= v_max and feasible(shapes, choices, demand(v + step)):
        v += step
    return v
