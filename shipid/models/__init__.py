"""Manoeuvring models as term libraries: ``lagrangian`` (Ross, Perez & Fossen) and ``abkowitz``."""
from shipid.models.abkowitz import AbkowitzModel
from shipid.models.base import Design, Kinematics, ManoeuvringModel, Term
from shipid.models.lagrangian import LagrangianModel

MODELS = {"lagrangian": LagrangianModel, "abkowitz": AbkowitzModel}


def make_model(kind: str, dofs=("X", "Y", "K", "N"), **options) -> ManoeuvringModel:
    """A model of ``kind`` ('lagrangian' or 'abkowitz') for ``dofs`` with its options."""
    try:
        cls = MODELS[kind]
    except KeyError:
        raise ValueError(f"unknown model {kind!r}; known: {', '.join(MODELS)}") from None
    return cls(dofs=dofs, **options)


def model_from_spec(spec: dict) -> ManoeuvringModel:
    return make_model(spec["kind"], tuple(spec["dofs"]), **spec.get("options", {}))


def model_for_campaign(kind: str, campaign, **options) -> ManoeuvringModel:
    """A model whose DOFs, rudder and thrust terms match what the campaign measured."""
    options.setdefault("rudder", campaign.has_rudder)
    options.setdefault("thrust", campaign.has_thrust)
    if options.get("rudder") is None:
        options["rudder"] = campaign.has_rudder
    if options.get("thrust") is None:
        options["thrust"] = campaign.has_thrust
    return make_model(kind, campaign.dofs, **options)


__all__ = ["AbkowitzModel", "LagrangianModel", "ManoeuvringModel", "Term", "Kinematics", "Design",
           "MODELS", "make_model", "model_from_spec", "model_for_campaign"]
