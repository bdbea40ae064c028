"""``shipid demo``: the whole loop on the bundled campaigns (pipelines/demo.toml)."""
from __future__ import annotations

import sys
from pathlib import Path

from shipid.cli.common import RAW, add_output_options

HELP = """Run the whole loop on the bundled sample campaigns: pipelines/demo.toml (fits of both models to each
campaign, their comparison on held-out runs, DP capability with CPPP and DNV-ST-0111 Level 1, IMO manoeuvres,
a DP simulation with a heading sweep, the AHP-K mooring study), ending in OUT/report.html.  The fitted vessel
files go to the output folder; the bundled ones in models/ are regenerated only by `make models`
(`shipid run pipelines/demo.toml --stages fit --export`).  Run it from a clone of the repository (the sample
campaigns are in its datasets/ folder).

examples:
  shipid demo                                   # -> out/demo/report.html
  shipid demo -o /tmp/demo --overwrite --jobs 2
"""


def register(sub):
    p = sub.add_parser("demo", help="the whole loop on the bundled data", description=HELP, formatter_class=RAW)
    p.add_argument("--pipeline", default="pipelines/demo.toml", help="the demo's pipeline file")
    add_output_options(p, execution=True, default="out/demo")
    p.set_defaults(func=run)


def run(args) -> int:
    from shipid.cli.common import scheduler_of
    from shipid.cli.run import describe
    from shipid.errors import InputError
    from shipid.workflow.output import claim_output
    from shipid.workflow.pipeline import load_pipeline, run_pipeline

    path = Path(args.pipeline)
    if not path.is_file():
        # outside the repository there is neither the pipeline nor the sample data: say so, write nothing
        raise InputError(f"no demo pipeline at {path.resolve()}", column="--pipeline",
                         expected="the repository's pipelines/demo.toml: run `shipid demo` from a clone of the "
                                  "repository (its datasets/ folder holds the sample campaigns), or give --pipeline PATH")
    pipeline = load_pipeline(path)
    out = Path(args.output)
    print(f"shipid demo: {len(pipeline.stages)} stages of {path} -> {out}", flush=True)
    with claim_output(out, args.overwrite):
        result = run_pipeline(pipeline, out, scheduler=scheduler_of(args), progress=sys.stderr.isatty(),
                              on_stage=lambda res: print("  " + describe(res), flush=True))
    print(f"\ndemo finished in {result.seconds:.0f} s")
    print(f"report: {result.report.resolve()}")
    return 0
