"""Time-domain DP simulation (Serraris 2009): observer, PID with wind feed-forward, thrust allocation
with forbidden zones, thruster failures and interaction losses, on the shared time-domain core.

- :mod:`shipid.dp.scenario` — what a run faces (environment, noise, failures) and its per-step signals.
- :mod:`shipid.control` (below the pipelines, shared with the mooring study) — the passive observer,
  the EKF, PID gains by the paper's rules of thumb and the control law.
- :mod:`shipid.dp.loop` — the closed loop compiled into one step.
- :mod:`shipid.dp.simulator` — a vessel + layout, runs of scenarios with streaming statistics.
- :mod:`shipid.dp.studies` — decay tests, heading sweep with drift-off detection.
- :mod:`shipid.dp.pipeline` — simulator and scenario from the ``[dp]`` options (run by :mod:`shipid.workflow.dp`).

This package never imports the manoeuvres (:mod:`shipid.simulate.manoeuvres`) or the other pipelines.
"""
from shipid.dp.scenario import DPScenario, Failure
from shipid.dp.simulator import DPOptions, DPRun, DPSimulator

__all__ = ["DPScenario", "Failure", "DPOptions", "DPRun", "DPSimulator"]
