"""DP capability: limiting wind speed per heading (CPPP, Mahfouz 2007) and DNV-ST-0111 Level 1.

- :mod:`~shipid.capability.loads` — the environment as load paths in s = V².
- :mod:`~shipid.capability.limits` — exact limits for one thruster case, allocation at the limit.
- :mod:`~shipid.capability.dnv_l1` — Table 2-1, DP numbers, L1(A, B, C, D).
- :mod:`~shipid.capability.sweep` — headings × currents × cases through :mod:`shipid.execute`.
- :mod:`~shipid.capability.oracle` — the paper's brute-force incremental search (test oracle, baseline).
- :mod:`~shipid.capability.surrogate` — the MLP of the paper's §5, portable JSON weights.
- :mod:`~shipid.capability.pipeline` — the inputs and checked studies that :mod:`shipid.workflow.capability` runs.
"""
from shipid.capability.sweep import CapabilityResult, CapabilityStudy, run_study

__all__ = ["CapabilityStudy", "CapabilityResult", "run_study"]
