"""Manoeuvring models as term libraries: ``lagrangian`` (Ross, Perez & Fossen) and ``abkowitz``."""
import warnings

import numpy as np

from shipid.models.abkowitz import AbkowitzModel
from shipid.models.base import Design, Kinematics, ManoeuvringModel, Term
from shipid.models.lagrangian import LagrangianModel
from shipid.models.propulsion import propulsion_constants

MODELS = {"lagrangian": LagrangianModel, "abkowitz": AbkowitzModel}
SLENDER = 3.0
"""L/B from which model_for_campaign takes the Lagrangian cross-flow drag as the strip integral (slender-body
strip theory); below it (a semi-submersible, a barge) as Norrbin's separate terms."""


class PropulsionWarning(UserWarning):
    """The campaign gives the propeller rate n but the model cannot use it (what is missing is named)."""


def make_model(kind: str, dofs=("X", "Y", "K", "N"), **options) -> ManoeuvringModel:
    """A model of ``kind`` ('lagrangian' or 'abkowitz') for ``dofs`` with its options."""
    try:
        cls = MODELS[kind]
    except KeyError:
        raise ValueError(f"unknown model {kind!r}; known: {', '.join(MODELS)}") from None
    return cls(dofs=dofs, **options)


def model_from_spec(spec: dict) -> ManoeuvringModel:
    """The model of a spec (``model.spec()``, a vessel file's ``model``); a Lagrangian spec written before
    the options ``cubic``, ``rudder_inflow``, ``rudder_drift`` existed gets the terms it had then."""
    options = dict(spec.get("options", {}))
    if spec["kind"] == "lagrangian":
        options = LagrangianModel.legacy_options(options)
    return make_model(spec["kind"], tuple(spec["dofs"]), **options)


def _has_rate(campaign) -> bool:
    return "n" in campaign.samples.columns and bool(np.any(campaign.column("n") != 0))


def model_for_campaign(kind: str, campaign, **options) -> ManoeuvringModel:
    """A model whose DOFs, rudder and propeller terms match what the campaign measured.

    Lagrangian defaults (each only when not given): ``propeller`` "thrust" when the campaign measured the
    thrust, else "kt" when it gives the rate n and the hull data give the diameter and the open-water curve
    (``hull.propeller_diameter``, ``hull.KT``), else "none"; ``rudder_inflow`` "slipstream" when the
    rudder is used, there is a thrust (measured or from n) and the hull data give the diameter, η = D/H_R
    (``rudder_height``, or ``rudder_area`` and ``rudder_aspect_ratio``) and the slipstream factor κ
    (``slipstream_kappa``), else "u" (u² and thrust twins, see :mod:`shipid.identify.autolinks`);
    ``crossflow`` "strip" for a slender hull (L/B ≥ :data:`SLENDER`), else "norrbin".
    The choices are listed in ``model.notes`` (the fit reports them); a rate n that cannot be used
    gives a :class:`PropulsionWarning` naming what is missing.
    """
    options.setdefault("rudder", campaign.has_rudder)
    if options.get("rudder") is None:
        options["rudder"] = campaign.has_rudder
    notes = []
    if kind == "lagrangian":
        notes = _lagrangian_propulsion(campaign, options)
        part = campaign.particulars
        if options.get("crossflow") is None and part.L < SLENDER * part.B:
            # strip theory along the length needs a slender hull; a rig's members are not strips along x
            options["crossflow"] = "norrbin"
            notes.append(f"cross-flow drag as Norrbin's separate terms, not the strip integral along the length: the "
                         f"hull is not slender (L/B = {part.L / part.B:.2g} < {SLENDER:g})")
    else:
        options.setdefault("thrust", campaign.has_thrust)
        if options.get("thrust") is None:
            options["thrust"] = campaign.has_thrust
        if _has_rate(campaign) and options["thrust"]:
            notes.append(f"the propeller rate n is not used by the {kind} model: its thrust term uses the measured thrust")
        elif _has_rate(campaign):
            warnings.warn(f"the campaign gives the propeller rate n but no thrust, and the {kind} model cannot use n: its "
                          "surge force includes the propeller at the campaign's rates (the lagrangian model can use n "
                          "with the open-water curve, propeller='kt')", PropulsionWarning, stacklevel=2)
    model = make_model(kind, campaign.dofs, **options)
    model.notes = notes
    return model


def _polynomial(coefficients, variable="J") -> str:
    """'0.527 − 0.455 J + 0.1 J²' for [0.527, -0.455, 0.1]."""
    text = ""
    for i, a in enumerate(coefficients):
        term = f"{abs(a):.4g}" + ("" if i == 0 else f" {variable}" + ("" if i == 1 else "²³"[i - 2]))
        text += (("− " if a < 0 else "") + term) if i == 0 else ((" − " if a < 0 else " + ") + term)
    return text


def _lagrangian_propulsion(campaign, options) -> list:
    """Choose the Lagrangian propeller and rudder-inflow options from the campaign (see model_for_campaign)."""
    notes = []
    has_rate, has_thrust = _has_rate(campaign), campaign.has_thrust
    if options.get("thrust") is None:
        options.pop("thrust", None)
    consts = propulsion_constants(options, campaign.particulars)
    if options.get("propeller") is None:
        if options.get("thrust") is not None:
            options["propeller"] = "thrust" if options["thrust"] else "none"
        elif has_thrust:
            options["propeller"] = "thrust"
        elif has_rate and consts.diameter and consts.kt:
            options["propeller"] = "kt"
            notes.append(f"propeller: the thrust from the rate n by the open-water curve K_T(J) = {_polynomial(consts.kt)}, "
                         f"J = u(1 − w)/(nD), D = {consts.diameter:g} m, w = {consts.wake:g} "
                         f"({consts.sources.get('kt', 'hull.KT')}); the campaign has no thrust column")
        else:
            options["propeller"] = "none"
            if has_rate:
                missing = consts.missing_for("kt", "u")
                warnings.warn("the campaign gives the propeller rate n but the lagrangian model cannot use it: the "
                              f"hull data lack {' and '.join(missing)} (particulars.hull), and no thrust was measured; "
                              "the surge force is fitted with the propeller lumped into the hull", PropulsionWarning,
                              stacklevel=3)
    options.pop("thrust", None)
    if options.get("rudder") and options.get("rudder_inflow") is None:
        missing = consts.missing_for(options["propeller"], "slipstream") if options["propeller"] != "none" else []
        if options["propeller"] != "none" and not missing and consts.kappa_given:
            options["rudder_inflow"] = "slipstream"
            notes.append(f"rudder inflow with the propeller slipstream (MMG): η = D/H_R = {consts.eta:.3g} "
                         f"({consts.sources.get('rudder_eta', 'option')}), κ = {consts.kappa:g} "
                         f"({consts.sources.get('slipstream_kappa', 'option')}), w = {consts.wake:g}, "
                         f"D = {consts.diameter:g} m, from the "
                         + ("measured thrust" if options["propeller"] == "thrust" else "thrust from n"))
        else:
            options["rudder_inflow"] = "u"
            if options["propeller"] != "none":
                lacking = missing + ([] if consts.kappa_given else ["slipstream_kappa"])
                notes.append("rudder inflow u² + k·T (thrust twins of the rudder terms, linked by momentum theory when the "
                             "campaign cannot separate them), not the MMG slipstream: the hull data lack "
                             + ", ".join(lacking) + " (rudder_inflow='slipstream' with slipstream_kappa to use it)")
    return notes


__all__ = ["AbkowitzModel", "LagrangianModel", "ManoeuvringModel", "Term", "Kinematics", "Design",
           "MODELS", "make_model", "model_from_spec", "model_for_campaign", "PropulsionWarning"]
