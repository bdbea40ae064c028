"""The largest force a thruster layout can deliver in each DOF alone (for controller gains).

From the exact attainable set (:mod:`shipid.thrusters.attainable`) of the intact layout or of a failure
case; shared by the DP simulator and the mooring study, which size their PID gains by it.
"""
from __future__ import annotations

import numpy as np

__all__ = ["max_force_per_dof"]


def max_force_per_dof(layout, failed=frozenset(), n_seg: int = 24) -> np.ndarray:
    """The largest surge force, sway force (N) and yaw moment (N·m) the layout delivers in each DOF
    alone (the smaller of the two senses), from the exact attainable set."""
    from shipid.thrusters.attainable import AttainableSet
    from shipid.thrusters.cases import Case, case_shapes

    aset = AttainableSet(case_shapes(layout, Case("case", frozenset(failed), "single" if failed else "intact"), "cppp", n_seg))
    # the limit search walks s in [0, 1e4]: scale the directions so the limits fall near s = 100
    total = sum(max(t.rated()) for t in layout.thrusters)
    arm = max(max(abs(t.x), abs(t.y)) for t in layout.thrusters) or 1.0
    scale = np.array([total, total, total * arm]) / 100.0
    e = np.vstack([np.eye(3), -np.eye(3)]) * np.tile(scale, 2)[:, None]
    s, _, _ = aset.limit(np.zeros((6, 3)), e)
    f = np.maximum(s, 0.0) * np.tile(scale, 2)
    return np.minimum(f[:3], f[3:])
