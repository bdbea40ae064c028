"""Automatic momentum-theory links for the rudder terms a campaign cannot separate.

(For the Lagrangian model with ``rudder_inflow="u"``.  With ``rudder_inflow="slipstream"`` the rudder terms
carry the MMG inflow u_R²(u, T) of :mod:`shipid.models.propulsion`, one regressor per rudder force, and
there is no pair to split or link.)

A Lagrangian model fitted to a campaign that measured the thrust has, for each rudder force, a term in
u² (``Xuudd``: u² sin²δ; ``Yuud``, ``Kuud``, ``Nuud``: u² sinδ cosδ) and one in the thrust T (``XTdd``,
``YTd``, ``KTd``, ``NTd``: the same with T for u²) — the rudder in the propeller's slipstream,
u_R² = u² + k·T.  The campaign tells the two apart only through the propeller loading T/u² of its
rudder samples: when every rudder run is at one loading (the self-propulsion point, as in most PMM
campaigns) the two regressor columns are proportional, least squares splits the rudder force between
them arbitrarily, and the split decides the rudder force as soon as the ship slows with the propeller
rate held (turning circles, zigzags).

Criterion (per pair): the uncentred correlation of the two regressor columns over the campaign's samples,
ρ = a·b / (|a| |b|), a the thrust column and b the u² column.  Sample by sample a = (T/u²)·b, so
ρ² = 1/(1 + c²) with c the rms relative spread of the loading T/u² over the rudder samples (weighted by
b²): ρ > ``SEPARATION_CORRELATION`` = 0.995 means the loading varies by less than 10 % rms, i.e. the rudder
runs are at one propeller loading up to measurement noise and drift (the bundled container campaign:
ρ = 0.99998, c = 0.65 %; two extra rudder runs at 0.8 and 1.2 × n_SP already give ρ ≈ 0.92).  It
depends only on the campaign's kinematics and thrust — not on weights, noise or the other terms — so
it is the same for every estimator and every cross-validation fold of such a campaign.

When a pair is not separated, neither coefficient was fixed or linked by the user (nor is the target of a
user link), both are excited and the propeller diameter D is known (``particulars.hull.propeller_diameter``;
the wake fraction w from ``hull.wake_fraction``, 0 when missing), the thrust term is linked to the u² term:
θ_T = k·θ_u², k = 8/(ρπD²(1−w)²) (:func:`shipid.identify.propeller.rudder_slipstream_links`).  The fit
then says so in a warning; ``fit_model(..., auto_links=False)`` / ``shipid fit --no-auto-links`` fits them
freely, ``--fix`` / ``--link`` sets another split.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from shipid.identify.propeller import rudder_slipstream_links

__all__ = ["SEPARATION_CORRELATION", "SlipstreamLinks", "slipstream_autolinks", "regressor_correlation"]

SEPARATION_CORRELATION = 0.995
"""|ρ| of a thrust/u² rudder pair's regressor columns above which the campaign does not separate them
(the propeller loading T/u² of the rudder samples varies by less than 10 % rms)."""

RUDDER_PAIRS = {"XTdd": "Xuudd", "YTd": "Yuud", "KTd": "Kuud", "NTd": "Nuud"}
"""thrust term -> its u² term."""


@dataclass
class SlipstreamLinks:
    """What :func:`slipstream_autolinks` decided.

    ``links``: name -> (target, factor) applied; ``correlation``: thrust term -> ρ of each pair examined;
    ``not_linkable``: pairs not separated that could not be linked (diameter unknown); ``separated``:
    pairs the campaign separates (fitted freely); ``factor``, ``diameter``, ``wake``, ``wake_given``.
    """

    links: dict = field(default_factory=dict)
    correlation: dict = field(default_factory=dict)
    not_linkable: list = field(default_factory=list)
    separated: list = field(default_factory=list)
    factor: float | None = None
    diameter: float | None = None
    wake: float = 0.0
    wake_given: bool = False
    enabled: bool = True

    def _pairs_text(self, names) -> str:
        return ", ".join(f"{n}/{RUDDER_PAIRS[n]} {self.correlation[n]:.5f}" for n in names)

    def warning(self) -> str | None:
        """The plain warning of the fit when links were applied, else None."""
        if not self.links:
            return None
        names = list(self.links)
        spread = max(_spread(self.correlation[n]) for n in names)
        wake = (f"w = {self.wake:g} from the particulars" if self.wake_given
                else "w = 0: the particulars give no wake fraction (hull.wake_fraction), so none is assumed")
        example = f"{names[-1]}={self.factor / 2:.3g}*{self.links[names[-1]][0]}"
        return ("the campaign does not separate the rudder's thrust terms from its u² terms (its rudder samples are all "
                f"at one propeller loading: T/u² varies by {100 * spread:.2g} % rms; correlation of the regressor columns "
                f"{self._pairs_text(names)}, above {SEPARATION_CORRELATION}), so they are LINKED by momentum theory "
                "instead of fitted: " + ", ".join(f"{n} = k·{t}" for n, (t, _) in self.links.items())
                + f" with k = 8/(ρπD²(1−w)²) = {self.factor:.4g} 1/N (D = {self.diameter:g} m, {wake}). Their values "
                "and standard errors follow from the u² terms under that assumption. To fit them freely instead: "
                "shipid fit --no-auto-links (fit_model(..., auto_links=False)); to choose another split: --link or "
                f"--fix them (e.g. --link {example}: half the slipstream).")

    def notes(self) -> list:
        out = []
        if self.separated:
            out.append("rudder thrust and u² terms fitted freely: the campaign varies the propeller loading of its "
                       f"rudder samples (correlation {self._pairs_text(self.separated)}, at most {SEPARATION_CORRELATION}).")
        if self.not_linkable:
            out.append("the campaign does not separate the rudder's thrust and u² terms (correlation "
                       f"{self._pairs_text(self.not_linkable)}) and they were left free: "
                       + ("the propeller diameter is not known (particulars.hull.propeller_diameter) or the wake "
                          "fraction is not in [0, 1), so the momentum-theory links cannot be made: fix or link "
                          "them." if self.enabled else
                          "automatic links are off (auto_links=False / --no-auto-links)."))
        return out

    def settings(self) -> dict:
        """For the fit's settings and the vessel file's provenance (only when links were applied)."""
        return {"rule": "momentum theory: theta_T = k theta_u2, k = 8/(rho pi D^2 (1-w)^2)",
                "criterion": f"uncentred correlation of the pair's regressor columns > {SEPARATION_CORRELATION}",
                "links": {n: [t, float(k)] for n, (t, k) in self.links.items()},
                "correlation": {n: float(self.correlation[n]) for n in self.links},
                "diameter": self.diameter, "wake_fraction": self.wake, "wake_fraction_given": self.wake_given}


def _spread(rho: float) -> float:
    """The rms relative spread c of the loading from the correlation: ρ² = 1/(1 + c²)."""
    rho = min(abs(float(rho)), 1.0)
    return float(np.sqrt(max(1.0 / rho**2 - 1.0, 0.0))) if rho > 0 else float("inf")


def regressor_correlation(design, a: str, b: str) -> float:
    """Uncentred correlation of the regressor columns of coefficients ``a`` and ``b`` over all samples
    (both in one DOF's block; 0 when either column is zero)."""
    for dof in design.dofs:
        A, index = design.blocks[dof]
        names = [design.names[i] for i in index]
        if a in names and b in names:
            x, y = A[:, names.index(a)], A[:, names.index(b)]
            norm = float(np.sqrt((x @ x) * (y @ y)))
            return float(x @ y) / norm if norm > 0 else 0.0
    return 0.0


def slipstream_autolinks(model, particulars, design, *, held=(), user=(), enabled: bool = True) -> SlipstreamLinks:
    """Decide the automatic slipstream links of a fit (see the module docstring).

    held : coefficients already fixed (set by default, unexcited); user : every name the user fixed or
    linked (either side of a link) — their pairs are left alone; enabled : False examines the pairs (for
    the notes) but links none.
    """
    held, user = set(held), set(user)
    names = set(model.names)
    out = SlipstreamLinks(enabled=enabled)
    pairs = [(t, u2) for t, u2 in RUDDER_PAIRS.items()
             if t in names and u2 in names and not {t, u2} & (held | user)]
    if not pairs:
        return out
    momentum = rudder_slipstream_links(model, particulars)
    hull = particulars.hull or {}
    out.diameter = float(hull.get("propeller_diameter", 0.0) or 0.0) or None
    out.wake_given = hull.get("wake_fraction") is not None
    out.wake = float(hull.get("wake_fraction", 0.0) or 0.0)
    for t, u2 in pairs:
        rho = regressor_correlation(design, t, u2)
        out.correlation[t] = rho
        if abs(rho) <= SEPARATION_CORRELATION:
            out.separated.append(t)
        elif enabled and t in momentum:
            out.links[t] = momentum[t]
            out.factor = float(momentum[t][1])
        else:
            out.not_linkable.append(t)
    return out
