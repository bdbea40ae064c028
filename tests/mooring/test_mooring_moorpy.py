"""The four-rope system's static restoring loads and stiffness against MoorPy's elastic catenary.

MoorPy (optional test dependency, in the ``test`` extra) solves each line as an elastic catenary with the
rope's wet weight (MoorPy's own 76 mm HMPE value, −1.44 N/m: slightly buoyant) and the same EA and
unstretched lengths; the straight-line model must agree within 1 % at offsets up to 30 m in 8
directions.  Frames: MoorPy's z is up, so the study's NED (north, east, down) maps to MoorPy's
(x, y, z) = (north, −east, −down) and its yaw is −ψ.  MoorPy 1.3's ``setLineType`` raises KeyError
('info') when a library value is overridden, so the library entry is edited after the call.
"""
from __future__ import annotations

from importlib import metadata

import numpy as np
import pytest

from shipid.mooring.lines import MooringLines, default_layout

mp = pytest.importorskip("moorpy", reason="MoorPy is not installed (pip install 'moorpy>=1.3', in the test extra): "
                                          "no cross-check of the mooring statics")
# moorpy.__version__ is None in 1.3.0: read the installed distribution's version instead
if tuple(int(p) for p in metadata.version("moorpy").split(".")[:2]) < (1, 3):
    pytest.skip(f"MoorPy {metadata.version('moorpy')} is older than 1.3: no cross-check of the mooring statics",
                allow_module_level=True)

S = np.diag([1.0, -1.0, -1.0])                     # (F_n, F_e, N) = S·(F_x, F_y, M_z) of MoorPy
RADII = (2.0, 5.0, 10.0, 20.0, 30.0)
DIRECTIONS = np.deg2rad(np.arange(0, 360, 45))


@pytest.fixture(scope="module")
def systems():
    lines = MooringLines(default_layout())
    layout = lines.layout
    ms = mp.System(depth=layout.water_depth)
    line_type = ms.setLineType(dnommm=1000 * layout.rope.diameter, material="hmpe", name="hmpe")
    line_type["EA"] = lines.EA                        # the study's EA (35 GPa), not MoorPy's 56·MBL
    body = ms.addBody(-1, np.zeros(6))
    L = lines.initial_lengths()
    for i, ((xb, yb, zb), (xa, ya, za)) in enumerate(zip(layout.fairleads, layout.anchors)):
        ms.addPoint(1, [xa, -ya, -za])
        ms.addPoint(1, [xb, -yb, -zb])
        body.attachPoint(2 * i + 2, [xb, -yb, -zb])
        ms.addLine(L[i], "hmpe", pointA=2 * i + 1, pointB=2 * i + 2)
    ms.initialize()
    return lines, ms, body, line_type


def _moorpy_at(ms, body, north, east):
    body.setPosition([north, -east, 0.0, 0.0, 0.0, 0.0])
    for line in ms.lineList:
        line.staticSolve(tol=1e-9)
    f6 = body.getForces(lines_only=True)
    return S @ f6[[0, 1, 5]]


def _offsets():
    return [(r * np.cos(a), r * np.sin(a)) for r in RADII for a in DIRECTIONS]


def test_same_rope_as_moorpy_and_pretension_at_rest(systems):
    lines, ms, body, line_type = systems
    assert line_type["w"] == pytest.approx(lines.layout.rope.wet_weight, rel=0.01)
    assert line_type["MBL"] == pytest.approx(lines.layout.rope.mbl, rel=1e-9)
    F = _moorpy_at(ms, body, 0.0, 0.0)
    assert np.abs(F).max() < 1.0
    # the buoyant rope's tension grows by |w|·Δz = 0.54 kN from fairlead to anchor around our uniform 500 kN
    for line in ms.lineList:
        assert line.TB == pytest.approx(500e3, rel=1e-3) and line.TA == pytest.approx(500e3, rel=1e-3)


def test_sag_neglected_by_the_straight_line_model(systems):
    lines, ms, body, _ = systems
    _moorpy_at(ms, body, 0.0, 0.0)
    line = ms.lineList[0]
    xs, ys, zs, _ = line.getLineCoords(0.0)
    pts = np.column_stack([xs, ys, zs])
    chord = pts[-1] - pts[0]
    off = np.linalg.norm(np.cross(pts - pts[0], chord / np.linalg.norm(chord)), axis=1)
    assert off.max() == pytest.approx(lines.mid_span_sag()[0], rel=0.05)       # ≈ 0.10 m over 586 m
    assert off.max() < 0.2


def test_restoring_loads_agree_with_moorpy_within_one_percent(systems):
    lines, ms, body, _ = systems
    offsets = np.array(_offsets())
    ours = lines.static_restoring(offsets)
    worst = 0.0
    for (n, e), F in zip(offsets, ours):
        ref = _moorpy_at(ms, body, n, e)
        err = np.linalg.norm(F[:2] - ref[:2]) / np.linalg.norm(ref[:2])
        worst = max(worst, err)
        assert err < 0.01, (n, e, F, ref)
        assert abs(F[2] - ref[2]) < 0.01 * np.linalg.norm(ref[:2]) * 35.0     # yaw moment: lever ~ fairlead radius
    assert worst < 0.01


def test_stiffness_agrees_with_moorpy_within_one_percent(systems):
    lines, ms, body, _ = systems
    for n, e in [(0.0, 0.0)] + _offsets()[::3]:
        _moorpy_at(ms, body, n, e)
        K6 = ms.getCoupledStiffness(dx=0.01, dth=1e-4, lines_only=True)
        ref = S @ K6[np.ix_([0, 1, 5], [0, 1, 5])] @ S
        K = lines.stiffness([n, e, 0.0])
        scale = np.sqrt(np.outer(np.diag(ref), np.diag(ref)))
        assert np.all(np.abs(K - ref) <= 0.01 * scale), (n, e, K, ref)
