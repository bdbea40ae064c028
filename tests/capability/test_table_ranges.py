"""No limit is reported beyond the range of the tables and relations behind it (Table 2-1, the wind sea)."""
import numpy as np

from shipid.capability import dnv_l1
from shipid.capability.loads import build_environment
from shipid.capability.sweep import CapabilityStudy, run_study


def test_dnv_l1_limit_is_capped_at_the_table(container_layout, container_hull):
    env = build_environment(container_hull, current="dnv", wind="dnv", drift="dnv", waves="wind-sea", dynamic_factor=1.25)
    st = CapabilityStudy(container_layout.scaled(20.0), env, "dnv-l1", (0.0,), 45.0, False, 0.01, 60.0,
                         float(container_hull.get("L")), True)
    cap = run_study(st, progress=False).capability
    assert (cap["max_wind"] <= dnv_l1.TABLE_WIND_MAX + 1e-9).all()
    assert cap["capped"].any() and (cap.loc[cap["capped"], "max_wind"] == dnv_l1.TABLE_WIND_MAX).all()
    assert (cap.loc[cap["capped"], "dp_number"] == 11).all() and not cap["capped"].all()


def test_cppp_wind_sea_beyond_beaufort_11_is_flagged(container_layout, container_hull):
    env = build_environment(container_hull, current="dnv", drift="dnv", waves="wind-sea")
    st = CapabilityStudy(container_layout.scaled(20.0), env, "cppp", (0.0,), 45.0, False, 0.01, 60.0,
                         float(container_hull.get("L")), False)
    res = run_study(st, progress=False)
    cap = res.capability
    assert "beyond_range" in cap
    np.testing.assert_array_equal(cap["beyond_range"].to_numpy(), cap["max_wind"].to_numpy() > dnv_l1.TABLE_WIND_MAX)
    assert cap["beyond_range"].any() and "beyond_range_note" in res.summary
