"""Winch limits are never exceeded: speed 1 m/s, acceleration 1 m/s², no haul-in against the 1471 kN pull."""
from __future__ import annotations

import casadi as ca
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from shipid.mooring.lines import MooringLines
from shipid.mooring.winches import WinchLimits, applied_command, haul_in_limit, winch_state, winch_step

LIM = WinchLimits()
TOL = 1e-12


def _check_step(state, new, cmd, T, dt, lim=LIM):
    n = len(state) // 2
    L, Ld, L1, Ld1 = state[:n], state[n:], new[:n], new[n:]
    assert np.all(np.abs(Ld1) <= lim.max_speed + TOL)
    assert np.all(np.abs(Ld1 - Ld) <= lim.max_acceleration * dt * (1 + 1e-12) + TOL)
    assert L1 == pytest.approx(L + 0.5 * dt * (Ld + Ld1), rel=1e-14, abs=1e-12)
    over = T >= lim.max_pull
    # at or above the maximum pull: never hauls in faster, never starts hauling in
    assert np.all(~over | (Ld1 >= Ld - TOL) | (Ld1 >= -TOL))
    # well above it: accelerates pay-out at the full rate, up to full speed
    far = T >= lim.max_pull + lim.render_band
    assert np.all(~far | np.isclose(Ld1, np.minimum(Ld + lim.max_acceleration * dt, lim.max_speed), atol=1e-12)
                  | (Ld > lim.max_speed - TOL))
    # well below it: follows the command within the speed limit at the acceleration limit
    free = T < lim.max_pull - lim.render_band
    target = np.clip(cmd, -lim.max_speed, lim.max_speed)
    step = np.clip(target - Ld, -lim.max_acceleration * dt, lim.max_acceleration * dt)
    assert np.allclose(Ld1[free], (Ld + step)[free], atol=1e-12)


speeds = st.floats(-5.0, 5.0, allow_nan=False)
tensions = st.floats(0.0, 4e6, allow_nan=False)


@settings(max_examples=150, deadline=None)
@given(dt=st.sampled_from([0.01, 0.05, 0.1, 0.25, 0.5]),
       v0=st.lists(st.floats(-1.0, 1.0), min_size=4, max_size=4),
       steps=st.lists(st.tuples(st.lists(speeds, min_size=4, max_size=4), st.lists(tensions, min_size=4, max_size=4)),
                      min_size=1, max_size=60))
def test_random_commands_and_tensions_never_break_the_limits(dt, v0, steps):
    state = winch_state(np.full(4, 585.0), v0)
    for cmd, T in steps:
        cmd, T = np.asarray(cmd), np.asarray(T)
        new = winch_step(state, cmd, T, dt, LIM)
        _check_step(state, new, cmd, T, dt)
        state = new


def test_casadi_step_is_the_numpy_step():
    s, c, T = ca.SX.sym("s", 8), ca.SX.sym("c", 4), ca.SX.sym("T", 4)
    f = ca.Function("w", [s, c, T], [winch_step(s, c, T, 0.05, LIM)])
    rng = np.random.default_rng(0)
    for _ in range(50):
        state = winch_state(rng.uniform(500, 600, 4), rng.uniform(-1, 1, 4))
        cmd, ten = rng.uniform(-3, 3, 4), rng.uniform(0, 3e6, 4)
        assert np.asarray(f(state, cmd, ten)).ravel() == pytest.approx(winch_step(state, cmd, ten, 0.05, LIM), abs=1e-12)


def test_haul_in_limit_shape():
    T_max, band = LIM.max_pull, LIM.render_band
    assert haul_in_limit(np.array([0.0, T_max - band]), LIM) == pytest.approx([-1.0, -1.0])
    assert haul_in_limit(np.array([T_max - band / 2, T_max, T_max + band / 2, T_max + 2 * band]), LIM) == \
        pytest.approx([-0.5, 0.0, 0.5, 1.0])
    assert applied_command(np.array([-1.0, 1.0, 3.0]), np.array([T_max, T_max, 0.0]), LIM) == pytest.approx([0.0, 1.0, 1.0])


def _pull_away(v_pull, duration, dt=0.05, T0=1.2e6, cmd=-1.0):
    """One default line whose anchor end is dragged away at ``v_pull`` (m/s along the line) while the
    controller keeps asking full haul-in: the winch must render."""
    lines = MooringLines()
    EA = lines.EA
    d = lines.stretched_lengths()[0]
    state = winch_state([d / (1 + T0 / EA)], [-1.0])
    Ts, states = [], [state]
    for k in range(int(duration / dt)):
        L = state[0]
        T = np.array([EA * max(d + v_pull * k * dt - L, 0.0) / L])
        new = winch_step(state, np.array([cmd]), T, dt, LIM)
        _check_step(state, new, np.array([cmd]), T, dt)
        Ts.append(T[0])
        states.append(new)
        state = new
    return np.array(Ts), np.array(states)


def test_renders_against_a_load_moving_away():
    v = 0.5
    T, states = _pull_away(v, 120.0)
    t = 0.05 * np.arange(len(T))
    # transient: the drive turns from full haul-in to pay-out at 1 m/s² — the tension overshoots the limit
    # (by 181 kN here: this is what is *not* guaranteed)
    assert T.max() < LIM.max_pull + 250e3
    # then it renders at the speed of the load, just above the limit: T_band·v_line/v_max
    v_line = v / (1 + LIM.max_pull / MooringLines().EA)          # pay-out that keeps the stretch constant
    late = t > 30
    assert np.all(T[late] <= LIM.max_pull + LIM.render_band * v_line / LIM.max_speed + 2e3)
    assert np.all(T[late] >= LIM.max_pull)
    assert states[-1][1] == pytest.approx(v_line, rel=1e-3)


def test_back_at_the_limit_when_the_load_stops():
    T, states = _pull_away(0.0, 200.0, T0=1.7e6)
    assert T[0] > LIM.max_pull
    assert T[-1] == pytest.approx(LIM.max_pull, abs=2e3)          # hauls in no further than the maximum pull
    assert np.abs(states[-1][1]) < 1e-3


def test_a_full_speed_haul_in_stops_at_the_limit():
    T, _ = _pull_away(0.0, 200.0, T0=1.0e6)
    assert T.max() < LIM.max_pull + 1e3
    assert T[-1] == pytest.approx(LIM.max_pull, abs=2e3)


def test_limits_validated():
    with pytest.raises(ValueError):
        WinchLimits(max_speed=0.0)
    with pytest.raises(ValueError):
        WinchLimits(render_band=-1.0)
    assert WinchLimits().render_band == pytest.approx(0.1 * 1471e3)
