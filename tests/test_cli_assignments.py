"""--fix / --link per model: qualifiers, units, close names (the parsing and resolution, no fitting)."""
from __future__ import annotations

import pytest

from shipid.cli.common import (conversion_to_prime, describe_fixed, parse_fix_items, parse_link_items,
                               resolve_assignments, same_units)
from shipid.errors import InputError
from shipid.models import make_model
from shipid.synthetic import example_particulars

PART = example_particulars(True)
MODELS = {kind: make_model(kind, ("X", "Y", "K", "N"), rudder=True, thrust=True) for kind in ("lagrangian", "abkowitz")}


def fixes(*items, models=MODELS):
    return resolve_assignments(parse_fix_items(items), models, PART, "--fix")


def links(*items, models=MODELS):
    return resolve_assignments(parse_link_items(items), models, PART, "--link")


def test_qualified_values_go_to_their_model_only():
    out = fixes("lagrangian.Yvdot=-2.3e7", "abkowitz.Yvdot=-0.007")
    assert out == {"lagrangian": {"Yvdot": -2.3e7}, "abkowitz": {"Yvdot": -0.007}}


def test_bare_name_read_in_different_units_is_refused():
    with pytest.raises(InputError) as info:
        fixes("Yvdot=-2322")
    message = str(info.value)
    assert info.value.column == "--fix"
    assert "kg in lagrangian" in message and "prime (non-dimensional) in abkowitz" in message
    assert "--fix lagrangian.Yvdot=-2322" in message and "--fix abkowitz.Yvdot=-2322" in message


def test_bare_name_of_one_model_or_of_equal_units_is_accepted():
    only = next(n for n in MODELS["lagrangian"].names if n not in MODELS["abkowitz"].names)
    assert fixes(f"{only}=0") == {"lagrangian": {only: 0.0}, "abkowitz": {}}
    # the thrust factor XT (X = XT·T, X' = XT·T') is one number in both systems
    assert "XT" in MODELS["lagrangian"].names and "XT" in MODELS["abkowitz"].names
    assert same_units(MODELS, "XT", PART) and not same_units(MODELS, "Yvdot", PART)
    assert fixes("XT=-0.2") == {"lagrangian": {"XT": -0.2}, "abkowitz": {"XT": -0.2}}
    # with one model there is nothing to qualify
    assert fixes("Yvdot=-0.007", models={"abkowitz": MODELS["abkowitz"]}) == {"abkowitz": {"Yvdot": -0.007}}


def test_conversion_factor_is_the_prime_scale():
    L, rho = PART.L, PART.rho
    assert conversion_to_prime(MODELS["lagrangian"], "Yvdot", PART) == pytest.approx(1 / (0.5 * rho * L**3))
    assert conversion_to_prime(MODELS["lagrangian"], "Nrdot", PART) == pytest.approx(1 / (0.5 * rho * L**5))
    assert conversion_to_prime(MODELS["abkowitz"], "Yvdot", PART) == 1.0
    line = describe_fixed(MODELS["lagrangian"], {"Yvdot": -0.007}, PART)[0]
    assert line.startswith("Yvdot = -0.007 kg (SI") and f"{-0.007 / (0.5 * rho * L**3):.4g}" in line
    line = describe_fixed(MODELS["abkowitz"], {"Yvdot": -0.007}, PART)[0]
    assert "prime" in line and f"{-0.007 * 0.5 * rho * L**3:.4g} kg in SI" in line


@pytest.mark.parametrize("items, words", [
    (["Yvdto=-1"], ["Yvdot", "close names"]),
    (["lagrangian.Nrdto=-1"], ["Nrdot", "lagrangian model"]),
    (["lagrangain.Yvdot=-1"], ["did you mean lagrangian"]),
    (["Yvdot=-1", "lagrangian.Yvdot=-2"], ["twice"]),
    (["Yvdot"], ["NAME=NUMBER"]),
    (["Yvdot=inf"], ["NAME=NUMBER"]),
    (["lagrangian.Y vdot=1"], ["not a coefficient name"]),
])
def test_fix_errors(items, words):
    with pytest.raises(InputError) as info:
        fixes(*items, models={"lagrangian": MODELS["lagrangian"]} if "lagrangian.Yvdot=-2" in items else MODELS)
    assert info.value.column == "--fix"
    for word in words:
        assert word in str(info.value)


def test_qualifier_of_a_model_not_compared():
    with pytest.raises(InputError, match="abkowitz model is not being fitted"):
        fixes("abkowitz.Yvdot=-0.007", models={"lagrangian": MODELS["lagrangian"]})


def test_links():
    assert links("lagrangian.Yrdot=0.5*Yvdot") == {"lagrangian": {"Yrdot": ("Yvdot", 0.5)}, "abkowitz": {}}
    # one model: a bare link needs no qualifier
    assert links("Yrdot=Yvdot", models={"abkowitz": MODELS["abkowitz"]}) == {"abkowitz": {"Yrdot": ("Yvdot", 1.0)}}
    with pytest.raises(InputError, match="one number cannot be both"):
        links("Yrdot=0.5*Yvdot")             # kg m / kg in lagrangian, prime / prime in abkowitz
    with pytest.raises(InputError, match="Yvdot"):
        links("Yrdot=Yvdto")
    with pytest.raises(InputError, match="NAME=TARGET"):
        links("Yrdot=0.5*")
