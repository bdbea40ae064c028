"""Integrators of ẋ = f(x, u, p), separate from any manoeuvre or controller logic.

They are written with arithmetic only, so the same code integrates numpy arrays (for checks) and
builds casadi expressions (the compiled step functions of every simulation).  The inputs u are held
over a step (zero-order hold, as a digital controller or a sampled record gives them).

Fixed-step RK4 is the default everywhere: the dynamics of ships are smooth and slow next to a 0.1 s
step.  An adaptive Dormand–Prince scheme (scipy) is kept for checking step sizes
(:func:`integrate_adaptive`); the manoeuvre benchmark measures it against compiled RK4.
"""
from __future__ import annotations

import numpy as np

__all__ = ["rk4_step", "euler_step", "INTEGRATORS", "integrate_adaptive"]


def rk4_step(f, x, u, p, dt, substeps: int = 1):
    """Classical fourth-order Runge–Kutta over ``dt`` (s) in ``substeps`` equal steps, u held."""
    h = dt / substeps
    for _ in range(substeps):
        k1 = f(x, u, p)
        k2 = f(x + 0.5 * h * k1, u, p)
        k3 = f(x + 0.5 * h * k2, u, p)
        k4 = f(x + h * k3, u, p)
        x = x + (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
    return x


def euler_step(f, x, u, p, dt, substeps: int = 1):
    """Forward Euler (first order): only for comparisons with simulators that use it."""
    h = dt / substeps
    for _ in range(substeps):
        x = x + h * f(x, u, p)
    return x


INTEGRATORS = {"rk4": rk4_step, "euler": euler_step}


def integrate_adaptive(plant, x0, t_end: float, inputs, params=None, rtol: float = 1e-6, atol: float = 1e-8,
                       max_step: float = np.inf, t_start: float = 0.0, **options):
    """Integrate a :class:`~shipid.simulate.plant.Plant` with scipy's adaptive RK45 (Dormand–Prince).

    ``inputs(t, x) -> u`` gives the inputs (any state feedback allowed); the run goes from ``t_start``
    to ``t_end`` (s); ``options`` go to scipy's ``solve_ivp`` (``events`` — e.g. the heading crossing
    that switches a zigzag's rudder —, ``dense_output``, ``t_eval``).  Returns scipy's solution object.
    Used to check that a fixed step is small enough.
    """
    from scipy.integrate import solve_ivp

    params = np.zeros(len(plant.param_names)) if params is None else np.asarray(params, float)
    f = plant.function()

    def rhs(t, x):
        return np.asarray(f(x, inputs(t, x), params)).ravel()

    return solve_ivp(rhs, (float(t_start), float(t_end)), np.asarray(x0, float), method="RK45", rtol=rtol, atol=atol,
                     max_step=max_step, **options)
