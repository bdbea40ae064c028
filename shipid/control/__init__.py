"""Controllers and observers shared by the station-keeping pipelines (DP, mooring), below them.

- :mod:`shipid.control.pid` — PID gains by Serraris' rules of thumb and the DP control law.
- :mod:`shipid.control.observers` — the Fossen–Strand passive observer and an EKF.

All are casadi expression builders, so that a pipeline compiles its whole closed loop into one step.
"""
