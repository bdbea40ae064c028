"""The AHP-K active-mooring study (Major et al., "Virtual prototyping: a case study of positioning systems
for drilling operations in the Barents Sea"): a drilling rig on four HMPE ropes with winches, alone
("active"), beside a DP thruster ("ahpk"), or braked while the thruster keeps station ("dp").

- :mod:`shipid.mooring.lines` — the rope (eq. 8, optional Syrope dynamic stiffness), the ``[mooring.layout]``
  table and the taut elastic lines: loads on the rig as casadi expressions, numpy statics and stiffness.
- :mod:`shipid.mooring.winches` — winch state [L, L̇] under speed, acceleration and maximum-pull limits.
- :mod:`shipid.mooring.winch_control` — the paper's eqs. 9–12 (PID → two active winches) with
  constant-tension lee winches, and the DP mode's brake.
- :mod:`shipid.mooring.loop` — the winch-only closed loop as one compiled step (the paper's Active mode).

The study itself (scenario, weather, costs, the three modes' runs) is built on these pieces.

A pipeline beside :mod:`shipid.dp` and :mod:`shipid.capability`: it builds on the time-domain core
(:mod:`shipid.simulate`) and the shared controllers (:mod:`shipid.control`), never on the DP pipeline.
"""
