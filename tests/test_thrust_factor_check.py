"""The thrust factor XT (1 − t) is checked against the particulars' thrust deduction: a static table run at the
self-propulsion rate of each speed confounds the thrust with the hull's u² resistance (KVLCC2: XT 0.997
against 1 − t = 0.78, and 2.09 for the Abkowitz fit), and the fit says so; a campaign that separates them
(the container's: XT 0.824 against 0.825) gets no warning."""
import json
from pathlib import Path

import pytest

from shipid.data import read_campaign
from shipid.identify import fit_model
from shipid.models import model_for_campaign


@pytest.mark.parametrize("kind", ["lagrangian", "abkowitz"])
def test_a_confounded_thrust_factor_is_named_with_its_fix(kind):
    campaign = read_campaign(Path(__file__).resolve().parents[1] / "datasets" / "kvlcc2_static")
    result = fit_model(campaign, model_for_campaign(kind, campaign))
    said = [w for w in result.diagnostics["warnings"] if w.startswith("XT,")]
    assert len(said) == 1 and "1 − t = 0.78" in said[0] and f"--fix {kind}.XT=0.78" in said[0]


def test_a_thrust_factor_near_the_particulars_is_not_flagged(fitted_container_vessels):
    vessel = json.loads(Path(fitted_container_vessels["lagrangian"]).read_text())
    assert abs(vessel["coefficients"]["XT"]["value"] - (1 - vessel["particulars"]["hull"]["thrust_deduction"])) < 0.05
    assert not [w for w in vessel["fit"]["warnings"] if w.startswith("XT,")]
