"""``shipid run``: run a pipeline definition (TOML)."""
from __future__ import annotations

from shipid.cli.common import RAW, import_optional

HELP = """Run a pipeline definition.

A pipeline file names a vessel file and one study section ([capability], ...); paths are relative
to the pipeline file.

example:
  shipid run pipelines/capability_container.toml -o out/capability
"""


def register(sub):
    p = sub.add_parser("run", help="run a pipeline definition (pipelines/*.toml)", description=HELP, formatter_class=RAW)
    p.add_argument("pipeline", help="pipeline TOML file")
    p.add_argument("-o", "--output", help="output folder (default: out/<pipeline name>)")
    p.set_defaults(func=run)


_RUNNERS = {"capability": "shipid.workflow.capability", "dp": "shipid.workflow.dp", "mooring": "shipid.workflow.mooring"}


def study_runners() -> dict:
    """Section name -> runner(config, base_dir, out_dir) of the pipelines that are installed.

    A pipeline module that is absent is left out; one that fails to import (a broken import inside it,
    a missing dependency) raises, instead of turning its section into an "unknown" one."""
    runners = {}
    for key, module_name in _RUNNERS.items():
        module = import_optional(module_name)
        if module is not None:
            runners[key] = module.run_pipeline
    return runners


def load_pipeline(path):
    from shipid.validation import load_toml

    return load_toml(path)


def run(args) -> int:
    from pathlib import Path

    from shipid.errors import PipelineError

    path = Path(args.pipeline)
    config = load_pipeline(path)
    out = Path(args.output) if args.output else Path("out") / path.stem
    runners = study_runners()
    studies = [key for key in config if key in runners]
    if not studies:
        raise PipelineError("no study section the installed pipelines know", file=path,
                            expected="one of: " + ", ".join(f"[{k}]" for k in runners) if runners else "a study section")
    for key in studies:
        target = out if len(studies) == 1 else out / key       # one study section: straight into OUT
        summary = runners[key](config, path.parent, target, source=path)
        print(f"{key}: wrote {target}" + (f" ({summary.get('notation')})" if isinstance(summary, dict) and summary.get("notation") else ""))
    return 0
