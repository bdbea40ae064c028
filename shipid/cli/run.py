"""``shipid run``: run a pipeline definition (TOML)."""
from __future__ import annotations

import sys
from pathlib import Path

from shipid.cli.common import RAW, add_output_options

HELP = """Run a pipeline definition: its stages in order, each into its own folder under OUT, then OUT/report.html
(a table of contents and a section per stage).  A file with one study section ([capability], [dp] or [mooring])
writes that study straight into OUT.  The whole file is checked before anything runs (unknown keys, missing
inputs, a stage reading the vessel file of a stage that does not come before it).  Stage kinds and their keys:
shipid/workflow/stages.py; the demo's file, pipelines/demo.toml, uses every kind.

examples:
  shipid run pipelines/demo.toml -o out/demo
  shipid run pipelines/demo.toml --check                          # check the file, run nothing
  shipid run pipelines/demo.toml --stages fit --export -o out/fits  # the fits only, bundled copies in models/
  shipid run pipelines/capability_container.toml -o out/capability --jobs 2
  SHIPID_SCHEDULER=tcp://10.0.0.5:8786 shipid run pipelines/dp_container.toml -o out/dp
"""


def register(sub):
    p = sub.add_parser("run", help="run a pipeline definition (pipelines/*.toml)", description=HELP, formatter_class=RAW)
    p.add_argument("pipeline", help="pipeline TOML file")
    add_output_options(p, execution=True)
    p.add_argument("--stages", metavar="NAMES", help="comma-separated stage names or kinds to run (default: all); "
                   "a selected stage must not read the vessel file of one left out")
    p.add_argument("--export", action="store_true",
                   help="fit stages also write their vessel file to the `export` path the pipeline names (unchanged "
                        "files are left as they are)")
    p.add_argument("--check", action="store_true", help="check the pipeline file and its inputs, run nothing")
    p.set_defaults(func=run)


def describe(res) -> str:
    """One line on a finished stage: where it wrote, its headline number, its time."""
    s = res.summary
    extra = ""
    if res.kind == "fit":
        extra = "R² " + ", ".join(f"{d} {m['r2']:.4f}" for d, m in s.get("metrics", {}).items())
        if s.get("exported"):
            extra += f"; {'wrote' if s['exported']['written'] else 'unchanged:'} {s['exported']['file']}"
    elif res.kind == "compare":
        extra = "; ".join(f"{m} held-out R² " + ", ".join(f"{d} {v['r2']:.3f}" for d, v in dofs.items())
                          for m, dofs in (s.get("heldout") or {}).items())
    elif res.kind == "capability":
        notations = [v.get("notation") for v in (s.values() if "notation" not in s else [s]) if isinstance(v, dict)]
        extra = ", ".join(n for n in notations if n)
    return f"{res.name} ({res.kind}, {res.seconds:.1f} s): {res.out_dir}" + (f"  [{extra}]" if extra else "")


def run(args) -> int:
    from shipid.cli.common import scheduler_of
    from shipid.workflow.output import claim_output
    from shipid.workflow.pipeline import load_pipeline, run_pipeline

    path = Path(args.pipeline)
    pipeline = load_pipeline(path)
    if args.stages:
        pipeline = pipeline.select([s.strip() for s in args.stages.split(",") if s.strip()])
    if args.check:
        print(f"{path}: {len(pipeline.stages)} stage(s), checked: " + ", ".join(f"{s.name} ({s.kind})" for s in pipeline.stages))
        return 0
    out = Path(args.output) if args.output else Path("out") / path.stem
    with claim_output(out, args.overwrite):
        result = run_pipeline(pipeline, out, scheduler=scheduler_of(args), progress=sys.stderr.isatty(),
                              export=args.export, on_stage=lambda res: print(describe(res), flush=True))
    if result.report is not None:
        print(f"report: {result.report.resolve()}")
    else:
        for res in result.stages:
            print(f"{res.kind}: wrote {res.out_dir}")
    return 0
