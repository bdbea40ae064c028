"""The HMPE rope and the taut elastic lines against the paper's eq. 8 by hand, and the [mooring.layout] table."""
from __future__ import annotations

import casadi as ca
import numpy as np
import pytest

from shipid.errors import PipelineError
from shipid.mooring.lines import MooringLayout, MooringLines, RopeType, default_layout, hmpe_mbl, layout_from_dict


def test_eq8_worked_example_of_the_paper():
    # §3.5: L = 620 m, F = 2450 kN, D = 76 mm, σ = 35 GPa give an elongation of 9.6 m
    rope = RopeType()
    dL = 4 * 2450e3 * 620 / (np.pi * 0.076**2 * 35e9)
    assert rope.elongation(2450e3, 620.0) == pytest.approx(dL)
    assert dL == pytest.approx(9.6, abs=0.05)


def test_tension_from_stretch_is_eq8_solved_for_the_force():
    # one line of 620 m unstretched whose chord is 620 m + ΔL(2450 kN): the model gives 2450 kN back
    dL = RopeType().elongation(2450e3, 620.0)
    chord = 620.0 + dL
    drop = 373.0
    horizontal = np.sqrt(chord**2 - drop**2)
    layout = MooringLayout(fairleads=((0, 0, 20.0),) * 3, anchors=((horizontal, 0, 393.0), (-400, 300, 393.0), (-400, -300, 393.0)))
    lines = MooringLines(layout)
    assert lines.stretched_lengths()[0] == pytest.approx(chord)
    _, T = lines.loads([0, 0, 0], [620.0, 1e4, 1e4])
    assert T[0] == pytest.approx(2450e3, rel=1e-12)
    assert T[1] == T[2] == 0.0                               # slack lines carry nothing
    # and linear in the stretch: half the stretch, half the tension
    lines2 = MooringLines(layout)
    L_half = chord / (1 + 0.5 * 2450e3 / layout.EA)
    assert lines2.loads([0, 0, 0], [L_half, 1e4, 1e4])[1][0] == pytest.approx(0.5 * 2450e3, rel=1e-12)


def test_default_rope_and_layout_numbers():
    layout = default_layout()
    rope = layout.rope
    assert rope.EA == pytest.approx(35e9 * np.pi / 4 * 0.076**2) and rope.EA == pytest.approx(158.78e6, rel=1e-4)
    assert rope.mbl == pytest.approx(hmpe_mbl(0.076)) and rope.mbl == pytest.approx(3.636e6, rel=1e-3)
    assert rope.wet_weight == pytest.approx(-1.441, abs=2e-3)          # slightly buoyant (MoorPy: −1.44 N/m)
    lines = MooringLines(layout)
    L = lines.initial_lengths()
    assert lines.stretched_lengths() == pytest.approx(np.full(4, np.sqrt(320**2 * 2 + 373**2)))
    assert L == pytest.approx(lines.stretched_lengths() / (1 + 500e3 / rope.EA))
    tau, T = lines.loads([0, 0, 0], L)
    assert T == pytest.approx(np.full(4, 500e3)) and np.abs(tau).max() < 1e-6
    K = lines.stiffness()
    assert K[0, 0] == pytest.approx(K[1, 1]) and K[0, 0] == pytest.approx(325.8e3, rel=1e-3)
    assert np.rad2deg(lines.bearings(np.zeros(3))) == pytest.approx([45, -45, -135, 135])
    assert lines.mid_span_sag() == pytest.approx(np.full(4, 0.0956), abs=1e-3)


def test_dynamic_stiffness_of_the_syrope_form():
    rope = RopeType(dynamic=(59.0, 54.0))
    assert rope.dynamic_EA(500e3) == pytest.approx(rope.mbl * (59 + 54 * 500e3 / rope.mbl))
    layout = default_layout(rope=rope)
    assert layout.EA == pytest.approx(59 * rope.mbl + 54 * 500e3)
    assert default_layout(rope=rope, mean_tension=1e6).EA == pytest.approx(59 * rope.mbl + 54e6)
    with pytest.raises(ValueError):
        RopeType().dynamic_EA(1e5)


def test_casadi_builder_and_numpy_twin_agree_and_frames_are_consistent():
    lines = MooringLines()
    eta_s, L_s = ca.SX.sym("eta", 3), ca.SX.sym("L", 4)
    f = ca.Function("f", [eta_s, L_s], list(lines.line_loads(eta_s, L_s)))
    rng = np.random.default_rng(3)
    L0 = lines.initial_lengths()
    for _ in range(20):
        eta = np.array([*rng.uniform(-15, 15, 2), rng.uniform(-0.3, 0.3)])
        L = L0 + rng.uniform(-2, 2, 4)
        tau, T = lines.loads(eta, L)
        tau_c, T_c = (np.asarray(v).ravel() for v in f(eta, L))
        assert tau_c == pytest.approx(tau, rel=1e-12, abs=1e-6) and T_c == pytest.approx(T, rel=1e-12, abs=1e-6)
        F, T_e = lines.earth_loads(eta, L)
        c, s = np.cos(eta[2]), np.sin(eta[2])
        assert tau[:2] == pytest.approx([c * F[0] + s * F[1], -s * F[0] + c * F[1]], abs=1e-6)
        assert tau[2] == pytest.approx(F[2]) and T_e == pytest.approx(T)


def test_restoring_loads_point_back_and_yaw_moment_opposes_yaw():
    lines = MooringLines()
    F = lines.static_restoring([[10, 0], [0, -10], [7, 7]])
    assert F[0, 0] < 0 and abs(F[0, 1]) < 1e-6 and F[1, 1] > 0 and F[2, 0] < 0 and F[2, 1] < 0
    assert F[2, 0] == pytest.approx(F[2, 1])
    N = lines.earth_loads([0, 0, np.deg2rad(2)], lines.initial_lengths())[0][2]
    assert N < 0                                             # ψ clockwise positive, the lines turn it back


def test_stiffness_is_the_derivative_of_the_restoring_loads():
    lines = MooringLines()
    L = lines.initial_lengths()
    for eta in ([0, 0, 0], [4, -3, 0.05], [1.5, 1.0, -0.1]):
        K = lines.stiffness(eta)
        num = np.zeros((3, 3))
        for j, h in enumerate((1e-4, 1e-4, 1e-7)):
            e = np.zeros(3)
            e[j] = h
            num[:, j] = -(lines.earth_loads(np.add(eta, e), L)[0] - lines.earth_loads(np.subtract(eta, e), L)[0]) / (2 * h)
        scale = np.sqrt(np.outer(np.abs(np.diag(K)), np.abs(np.diag(K))))
        assert np.abs(K - num).max() / scale.max() < 1e-6
        assert np.all(np.abs(K - num) <= 1e-5 * scale + 1e-3)


def test_layout_table_defaults_and_seabed_anchors():
    assert layout_from_dict({}) == default_layout()
    layout = layout_from_dict({"anchors": [[400, 400], [400, -400], [-400, -400], [-400, 400]], "water_depth": 500,
                               "pretension": 300e3, "dynamic_stiffness": [59, 54], "max_pull": 2e6})
    assert all(a[2] == 500 for a in layout.anchors)
    assert layout.lee_tension == 300e3 and layout.mean_tension == 300e3 and layout.winch.max_pull == 2e6
    assert layout.rope.dynamic == (59.0, 54.0)


@pytest.mark.parametrize("table, key", [
    ({"anchor": [[1, 2]] * 4}, "anchor"),
    ({"pretension": -1.0}, "pretension"),
    ({"pretension": 2e6}, "pretension"),                  # above the 1471 kN maximum pull
    ({"lee_tension": "high"}, "lee_tension"),
    ({"diameter": 0.0}, "diameter"),
    ({"youngs_modulus": 35.0}, "youngs_modulus"),         # GPa given where Pa are expected
    ({"dynamic_stiffness": [59]}, "dynamic_stiffness"),
    ({"fairleads": [[35, 35, 20]] * 3}, "fairleads"),     # three fairleads for four anchors
    ({"anchors": [[355, 355, 500]] * 4}, "anchors"),      # below the seabed
    ({"fairleads": [[355, 355, 20]] + [[35, 35, 20]] * 3}, "anchors"),   # an anchor under its fairlead
    ({"max_speed": 0}, "max_speed"),
    ({"brake_tension": 1e7}, "brake_tension"),            # above MBL
])
def test_layout_table_errors_name_the_key(table, key):
    with pytest.raises(PipelineError) as err:
        layout_from_dict(table, file="rig.toml")
    assert err.value.column == key and err.value.expected
    assert "rig.toml" in str(err.value)
