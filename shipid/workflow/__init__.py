"""The workflow layer: each stage of the loop as a function of plain inputs returning its result, above the
domain packages (identify, simulate, capability, dp, mooring) and the report, below the command line.

- :mod:`~shipid.workflow.fit` — fit a model to a campaign, export its vessel file, the PMM harmonic analysis.
- :mod:`~shipid.workflow.compare` — models on held-out runs, the analysis the comparison report shows.
- :mod:`~shipid.workflow.manoeuvre` — a zigzag or turning circle with its IMO checks; a free-running replay.
- :mod:`~shipid.workflow.capability` — the ``[capability]`` study per method (CPPP, DNV-ST-0111 Level 1).
- :mod:`~shipid.workflow.dp` — the ``[dp]`` station-keeping run, decay tests and heading sweep.
- :mod:`~shipid.workflow.mooring` — the ``[mooring]`` AHP-K study.

The report (:mod:`shipid.report`) is called from here only: it renders the results it is handed and computes
nothing itself.  ``shipid run`` finds a study section's runner as ``run_pipeline`` in the stage's module.
"""
