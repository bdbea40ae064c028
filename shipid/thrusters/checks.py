"""Layout checks that need the attainable force sets, and the readers that apply them.

:mod:`shipid.thrusters.layout` parses and checks what a file says; the check here asks what the intact
layout can do: each of ±X, ±Y, ±N must be deliverable in some amount (with the forbidden sectors of the
interaction rules).  It runs the capability solver's gauge on those six directions, so it costs a few
milliseconds whatever the number of forbidden-sector pieces.
"""
from __future__ import annotations

import numpy as np

from shipid.errors import ThrusterFileError
from shipid.thrusters import layout as _layout
from shipid.thrusters.cases import Case, case_shapes
from shipid.thrusters.convex_pieces import piece_tables
from shipid.thrusters.path_limit import PolyPath, solve_paths

__all__ = ["load_thrusters", "parse_thrusters", "check_directions"]

_NAMES = ("ahead (+X)", "astern (−X)", "to starboard (+Y)", "to port (−Y)", "bow to starboard (+N)", "bow to port (−N)")


def check_directions(layout, file=None) -> None:
    """Raise :class:`ThrusterFileError` if the intact layout cannot push some way along ±X, ±Y or ±N."""
    shapes = case_shapes(layout, Case("intact"), "cppp", 32)
    if not shapes:
        return
    tab = piece_tables(shapes)
    e = np.vstack([np.eye(3), -np.eye(3)])[[0, 3, 1, 4, 2, 5]]
    path = PolyPath(np.zeros_like(e), e, np.zeros_like(e), np.ones((6, len(shapes))))
    x = np.nan_to_num(solve_paths(tab, path, 6, float(len(shapes) + 1)).x, nan=0.0)
    for name, xk in zip(_NAMES, x):
        if not xk > 1e-6:
            raise ThrusterFileError(f"impossible layout: the thrusters cannot push {name} (forbidden sectors and "
                                    "thruster directions leave no way to)", file=file, column="thruster",
                                    expected="thrusters able to push ahead and astern, to port and starboard, and to turn both ways")


def parse_thrusters(data: dict, file=None):
    """:func:`shipid.thrusters.layout.parse_thrusters`, then :func:`check_directions`."""
    out = _layout.parse_thrusters(data, file=file)
    check_directions(out, file)
    return out


def load_thrusters(path):
    """:func:`shipid.thrusters.layout.load_thrusters`, then :func:`check_directions`."""
    out = _layout.load_thrusters(path)
    check_directions(out, path)
    return out
