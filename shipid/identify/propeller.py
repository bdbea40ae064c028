"""Identification of the propeller's thrust model from a campaign that measured the rate n and the thrust T.

    T = ρ n|n| D⁴ K_T(J_s),   K_T = a₀ + a₁ J_s (+ a₂ J_s² ...),   J_s = u/(n D)

J_s is the *apparent* advance ratio, made with the ship's speed u instead of the propeller's inflow
speed u_A = (1 − w) u: the wake fraction w is folded into the coefficients (for a linear open-water
curve K_T = k₀ + k₁ J, a₀ = k₀ and a₁ = (1 − w) k₁).  That is what a simulation needs — the thrust
from the rate and the ship's speed — and it does not ask for w, which a PMM campaign does not give.

Only samples in straight flow at the propeller are used (|v'| and |r'| below ``max_cross_flow``):
in oblique flow the inflow to the propeller changes (the wake is swept aside), which a curve in J_s
alone does not describe; the straight-flow curve is the open-water-like line of the hull-propeller
combination.  Identifying the slope needs runs at more than one propeller loading (J_s) — resistance
runs at the self-propulsion point all have the same J_s, runs with n above and below it separate them.

:func:`rudder_slipstream_links` gives the momentum-theory links between a model's rudder terms in u²
and in T (``rudder_inflow="u"``), for campaigns whose rudder runs were all made at the self-propulsion
point (where u² and T are collinear and the split between them is not identified).

Campaigns that give the rate n but no thrust: :func:`propeller_from_hull` makes the propeller model from
the hull data's open-water curve (``hull.KT`` in J = u(1 − w)/(nD)), which the Lagrangian model with
``propeller="kt"`` uses too (:func:`kt_model_options` turns an identified K_T(J_s) into those options).
"""
from __future__ import annotations

import numpy as np

from shipid.errors import FitError
from shipid.vessel import PropellerModel

__all__ = ["fit_propeller", "propeller_for_campaign", "propeller_from_hull", "kt_model_options", "rudder_slipstream_links",
           "MAX_CROSS_FLOW"]

MAX_CROSS_FLOW = 0.02
"""Largest |v'| = |v|/U and |r'| = |r| L/U of a sample used for K_T (straight flow at the propeller)."""


def fit_propeller(campaign, degree: int = 1, max_cross_flow: float = MAX_CROSS_FLOW, diameter: float | None = None
                  ) -> PropellerModel:
    """Fit K_T(J_s) to a campaign's ``n`` (1/s) and ``thrust`` (N) columns by least squares.

    Parameters
    ----------
    campaign : a :class:`~shipid.data.campaign.Campaign` with columns n and thrust.
    degree : degree of the polynomial in J_s (1: the usual linear open-water line).
    max_cross_flow : samples with |v'| or |r'| above it are left out (oblique inflow).
    diameter : D (m); default ``particulars.hull["propeller_diameter"]``.

    Raises :class:`~shipid.errors.FitError` when the campaign cannot determine the curve.
    """
    part = campaign.particulars
    if not 1 <= int(degree) <= 3:
        raise FitError(f"K_T polynomial degree must be 1, 2 or 3, got {degree!r}")
    degree = int(degree)
    for column in ("n", "thrust"):
        if column not in campaign.samples.columns:
            raise FitError(f"the campaign has no '{column}' column: the propeller's thrust cannot be identified")
    D = float(part.hull.get("propeller_diameter", 0.0) or 0.0) if diameter is None else float(diameter)
    if not np.isfinite(D) or D <= 0:
        raise FitError("the propeller diameter is not known (particulars.hull.propeller_diameter)")
    u, v, r = campaign.column("u"), campaign.column("v"), campaign.column("r")
    n, T = campaign.column("n"), campaign.column("thrust")
    U = np.hypot(u, v)
    with np.errstate(divide="ignore", invalid="ignore"):
        straight = (np.abs(v) <= max_cross_flow * U) & (np.abs(r) * part.L <= max_cross_flow * U)
        keep = straight & (n > 0) & (u > 0) & np.isfinite(T)
        J = u / (n * D)
        KT = T / (part.rho * n**2 * D**4)
    keep &= np.isfinite(J) & np.isfinite(KT)
    levels = np.unique(np.round(J[keep], 3))
    if keep.sum() < 3 * (degree + 1) or len(levels) < degree + 1 or np.ptp(J[keep]) < 0.05:
        raise FitError(f"the campaign's straight-flow samples cover {len(levels)} propeller loading(s) "
                       f"(J_s {np.min(J[keep]) if keep.any() else np.nan:.3g} to {np.max(J[keep]) if keep.any() else np.nan:.3g}): "
                       f"a degree-{degree} K_T curve needs at least {degree + 1} (runs with n above and below "
                       "the self-propulsion point)")
    Jk, KTk = J[keep], KT[keep]
    A = np.vander(Jk, degree + 1, increasing=True)
    coef, *_ = np.linalg.lstsq(A, KTk, rcond=None)
    resid = KTk - A @ coef
    dof = max(len(KTk) - (degree + 1), 1)
    s2 = float(resid @ resid) / dof
    cov = s2 * np.linalg.inv(A.T @ A)
    se = np.sqrt(np.clip(np.diag(cov), 0.0, None))
    runs = campaign.samples["run"].to_numpy()[keep]
    stats = {"n_samples": int(keep.sum()), "n_runs": int(len(np.unique(runs))), "rms": float(np.sqrt(np.mean(resid**2))),
             "r2": float(1.0 - np.sum(resid**2) / max(np.sum((KTk - KTk.mean()) ** 2), 1e-300)),
             "loadings": int(len(levels))}
    return PropellerModel(
        diameter=D, kt=tuple(float(c) for c in coef), kt_stderr=tuple(float(s) for s in se),
        kt_covariance=tuple(tuple(float(c) for c in row) for row in cov),
        J_range=(float(Jk.min()), float(Jk.max())), statistics=stats,
        selection=f"samples in straight flow (|v'| <= {max_cross_flow:g}, |r'| <= {max_cross_flow:g}), n > 0, u > 0",
        note=("K_T is a polynomial in the apparent advance ratio Js = u/(n D) made with the ship's speed: the wake "
              "fraction is folded into the coefficients (slope = (1 - w) x open-water slope). Fitted in straight flow; "
              "the change of the propeller inflow in oblique flow (drift, yaw) is not modelled."))


def propeller_from_hull(particulars) -> PropellerModel | None:
    """The propeller model of the hull data's open-water curve (``hull.KT`` in J = u(1 − w)/(nD),
    ``hull.propeller_diameter``, ``hull.wake_fraction``, 0 when missing), written in the apparent advance
    ratio J_s = u/(nD) of :class:`~shipid.vessel.PropellerModel`: kt_s[k] = KT[k] (1 − w)^k.  None when
    the hull data lack the curve or the diameter (or it has no positive bollard thrust)."""
    hull = dict(getattr(particulars, "hull", None) or {})
    try:
        D = float(hull.get("propeller_diameter") or 0.0)
        kt = [float(a) for a in (hull.get("KT") or [])]
        w = float(hull.get("wake_fraction") or 0.0)
    except (TypeError, ValueError):
        return None
    if not (np.isfinite(D) and D > 0) or not 2 <= len(kt) <= 4 or not all(np.isfinite(kt)) or not kt[0] > 0 \
            or not 0 <= w < 1:
        return None
    apparent = tuple(a * (1.0 - w) ** i for i, a in enumerate(kt))
    return PropellerModel(diameter=D, kt=apparent, kt_stderr=(), kt_covariance=(), J_range=(), statistics={},
                          selection="hull data (particulars.hull.KT, propeller_diameter, wake_fraction)",
                          note=(f"the open-water curve of the hull data, K_T(J) = {' + '.join(f'{a:.4g} J^{i}' for i, a in enumerate(kt))} "
                                f"with J = (1 - w) Js, w = {w:g}: not identified from the campaign (it measured no thrust)."))


def kt_model_options(propeller: PropellerModel) -> dict:
    """Lagrangian model options (``propeller="kt"``) that use a propeller model's K_T(J_s): its
    coefficients are in the apparent advance ratio, so the wake fraction is 0 there."""
    return {"propeller": "kt", "kt": [float(a) for a in propeller.kt], "wake_fraction": 0.0,
            "propeller_diameter": float(propeller.diameter)}


def propeller_for_campaign(campaign, notes: list | None = None):
    """The propeller model of a campaign: identified from its n and thrust (and the diameter) when it
    measured both, else the hull data's open-water curve (:func:`propeller_from_hull`) when it gives n
    alone, else None; why not is appended to ``notes`` when the campaign measured thrust or n."""
    columns = campaign.samples.columns
    if "n" in columns and "thrust" not in columns:
        prop = propeller_from_hull(campaign.particulars)
        if notes is not None:
            notes.append("propeller model: the hull data's open-water curve (no thrust measured)" if prop is not None else
                         "no propeller model: the campaign gives n but no thrust, and the hull data give no open-water "
                         "curve (hull.KT) and diameter (hull.propeller_diameter)")
        return prop
    if "n" not in columns or "thrust" not in columns:
        return None
    try:
        return fit_propeller(campaign)
    except FitError as exc:
        if notes is not None:
            notes.append(f"no propeller model: {exc}")
        return None


def rudder_slipstream_links(model, particulars, kk: float = 1.0, wake_fraction: float | None = None) -> dict:
    """Links θ(T-term) = k · θ(u²-term) between a Lagrangian model's rudder terms from momentum theory.

    The rudder sees the propeller's slipstream: u_R² ≈ u_A² + kk · 8 T/(ρ π D²) with u_A = (1 − w) u
    (kk = 1: the fully developed slipstream), so a rudder force ∝ u_R² has its T part k = kk · 8/(ρ π D² (1 − w)²)
    times its u² part.  Returns ``{"YTd": ("Yuud", k), "NTd": ("Nuud", k), ...}`` for :func:`fit_model`'s
    ``links`` (empty when the model has no such terms or the diameter is unknown).
    """
    D = float(particulars.hull.get("propeller_diameter", 0.0) or 0.0)
    w = float(particulars.hull.get("wake_fraction", 0.0) or 0.0) if wake_fraction is None else float(wake_fraction)
    if D <= 0 or not 0 <= w < 1:
        return {}
    k = kk * 8.0 / (particulars.rho * np.pi * D**2 * (1.0 - w) ** 2)
    pairs = {"XTdd": "Xuudd", "YTd": "Yuud", "KTd": "Kuud", "NTd": "Nuud"}
    names = set(model.names)
    return {t: (u2, k) for t, u2 in pairs.items() if t in names and u2 in names}
