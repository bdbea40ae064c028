"""The result of a fit: coefficients with uncertainty, statistics, diagnostics, provenance."""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import pandas as pd

__all__ = ["Coefficient", "FitResult"]


@dataclass(frozen=True)
class Coefficient:
    """One coefficient (after lmfit's ``Parameter``): value, unit, status and, when fitted, its
    standard error and 95 % interval.

    ``status``: "fitted" (identified by the campaign), "at bound" (a physical sign constraint active),
    "fixed" (held at a value the user gave), "linked" (``link``: target and factor), "estimated" (added
    mass the campaign cannot identify, from the empirical formula named in ``source``) or "unidentified"
    (not excited by the campaign, then 0, or only a combination with others, then the minimum-norm split).
    ``advice``: for a coefficient the campaign does not identify, the test that would.
    """

    name: str
    value: float
    unit: str
    status: str = "fitted"
    stderr: float | None = None
    ci95: tuple | None = None
    group: str = ""
    link: tuple | None = None
    vif: float | None = None
    source: str | None = None
    advice: str | None = None


@dataclass
class FitResult:
    """What :func:`shipid.identify.fit_model` returns.

    ``model`` (term library), ``particulars``, ``coefficients`` (name -> Coefficient, model order),
    ``covariance`` (p × p over all coefficients, zeros for fixed ones), ``metrics`` (per DOF, SI),
    ``statistics`` (n_obs, n_free, aic, bic, sigma per DOF), ``diagnostics`` (condition number, VIF,
    correlated pairs, warnings), ``envelope`` (ranges covered by the data), ``settings`` (estimator,
    weights), ``campaign`` (source, hash, acceleration sources), ``propeller`` (the identified
    :class:`~shipid.vessel.PropellerModel` when the campaign measured n and thrust, else None).
    """

    model: object
    particulars: object
    coefficients: dict
    covariance: np.ndarray
    metrics: dict
    statistics: dict
    diagnostics: dict
    envelope: dict
    settings: dict
    campaign: dict = field(default_factory=dict)
    propeller: object = None

    @property
    def names(self) -> list:
        return list(self.coefficients)

    @property
    def values(self) -> np.ndarray:
        return np.array([c.value for c in self.coefficients.values()])

    def values_dict(self) -> dict:
        return {n: c.value for n, c in self.coefficients.items()}

    def coefficient_table(self) -> pd.DataFrame:
        """One row per coefficient: value (SI, or prime for a prime model), its prime value at U0,
        standard error, 95 % interval, unit, status, group and VIF."""
        rows = []
        for c in self.coefficients.values():
            lo, hi = c.ci95 if c.ci95 else (np.nan, np.nan)
            rel = abs(c.stderr / c.value) * 100 if c.stderr and c.value else np.nan
            prime = c.value * self.model.prime_factor(self.model.term(c.name), self.particulars)
            rows.append({"name": c.name, "value": c.value, "prime_at_U0": prime, "stderr": c.stderr if c.stderr is not None else np.nan,
                         "ci95_low": lo, "ci95_high": hi, "rel_stderr_%": rel, "unit": c.unit, "status": c.status,
                         "group": c.group, "vif": c.vif if c.vif is not None else np.nan,
                         "source / test that would identify it": c.source or c.advice or ""})
        return pd.DataFrame(rows)

    def identifiability(self) -> dict:
        """Status -> coefficient names: identified (fitted, at bound), estimated, fixed, linked, unidentified."""
        from shipid.identify.diagnostics import identifiability

        return identifiability(self.coefficients)

    def identified_in_yaw(self) -> tuple:
        """(bool, reason): whether the model may be used for manoeuvres that turn (see
        :func:`shipid.identify.diagnostics.yaw_identification`)."""
        from shipid.identify.diagnostics import yaw_identification

        return yaw_identification(self.coefficients, self.model, self.diagnostics.get("excitation"))

    def equations(self, precision: int = 4) -> str:
        return self.model.equations(self.values, precision=precision)

    def predict(self, campaign) -> dict:
        """Predicted forces (SI) per DOF for the samples of ``campaign``."""
        from shipid.models.base import Kinematics

        return self.model.forces(self.values, Kinematics.from_campaign(campaign), self.particulars)

    def report(self) -> str:
        """A readable text report (lmfit style)."""
        s = self.statistics
        lines = [
            f"[[Fit: {self.model.kind} model, {len(self.model.dofs)} DOF, estimator {self.settings.get('estimator', {}).get('estimator', '?')}]]",
            f"    campaign       : {self.campaign.get('source', '')}",
            f"    observations   : {s['n_obs']} ({s['n_samples']} samples x {len(self.model.dofs)} DOF)",
            f"    coefficients   : {s['n_free']} free, {s['n_fixed']} fixed, {s['n_linked']} linked",
            f"    AIC / BIC      : {s['aic']:.6g} / {s['bic']:.6g}",
            f"    condition no.  : {self.diagnostics['condition_number']:.4g}",
            "[[Per DOF]]",
        ]
        for dof, m in self.metrics.items():
            lines.append(f"    {dof}: R² = {m['r2']:.5f}   RMSE = {m['rmse']:.4g}   NRMSE = {m['nrmse']:.4f}")
        lines.append("[[Coefficients]]")
        for c in self.coefficients.values():
            if c.status == "fitted" and c.stderr is not None:
                rel = f"({abs(c.stderr / c.value) * 100:.1f}%)" if c.value else ""
                lines.append(f"    {c.name:12s} = {c.value: .6g} +/- {c.stderr:.3g} {rel:9s} [{c.unit}]")
            elif c.status == "linked":
                lines.append(f"    {c.name:12s} = {c.value: .6g} (linked: {c.link[1]:g} x {c.link[0]}) [{c.unit}]")
            elif c.status == "estimated":
                lines.append(f"    {c.name:12s} = {c.value: .6g} (estimated: {c.source}) [{c.unit}]")
            else:
                lines.append(f"    {c.name:12s} = {c.value: .6g} ({c.status}) [{c.unit}]")
        groups = self.identifiability()
        not_identified = [c for c in self.coefficients.values() if c.status in ("estimated", "unidentified")]
        lines.append("[[Identifiability]]")
        lines += [f"    {k:12s}: {len(v)}" + (f" ({', '.join(v)})" if v and k != "identified" else "")
                  for k, v in groups.items() if v]
        for c in not_identified:
            if c.advice:
                lines.append(f"    {c.name}: would be identified by {c.advice}")
        if self.diagnostics["warnings"]:
            lines.append("[[Warnings]]")
            lines += [f"    - {w}" for w in self.diagnostics["warnings"]]
        return "\n".join(lines)

    def to_vessel(self):
        from shipid.vessel import Vessel

        return Vessel.from_fit(self)
