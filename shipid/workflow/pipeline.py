"""Pipelines as files: ``shipid run pipelines/NAME.toml`` runs the stages of a TOML file in order.

A pipeline file is either one study section (``[capability]``, ``[dp]`` or ``[mooring]``: a one-stage pipeline
that writes straight into the output folder, as the bundled single-study files do) or a list of stages::

    [pipeline]
    title = "Container ship: from the PMM campaign to DP capability"

    [[stage]]
    name = "container_lagrangian"          # the stage's folder under the output folder; unique
    kind = "fit"                           # fit, compare, capability, dp, manoeuvre, mooring
    campaign = "../datasets/container_son_nomoto"

    [[stage]]
    name = "capability"
    kind = "capability"
    vessel = { from = "container_lagrangian" }   # the vessel file that stage writes: said, never guessed
    thrusters = "container_thrusters.toml"

The keys of each kind are listed in :mod:`shipid.workflow.stages`.  :func:`load_pipeline` checks the whole file
before anything runs: unknown keys and kinds, values, names, the input files (relative to the pipeline file) and
every ``{ from = ... }`` (an earlier stage that writes a vessel file); a mistake is a
:class:`~shipid.errors.PipelineError` naming the file, the stage and the key.
"""
from __future__ import annotations

import copy
import re
import time
from dataclasses import dataclass, field
from pathlib import Path

from shipid.errors import PipelineError
from shipid.workflow.stages import KINDS, VESSEL_KEYS, StageResult, check_stage, run_stage

__all__ = ["Stage", "Pipeline", "PipelineResult", "load_pipeline", "run_pipeline", "STUDY_SECTIONS"]

STUDY_SECTIONS = ("capability", "dp", "mooring")
"""Sections a one-study pipeline file may hold (each runs as a stage of that kind)."""

_NAME = re.compile(r"^[A-Za-z0-9][A-Za-z0-9_.-]*$")
_INPUT_KEYS = {"fit": ("campaign",), "compare": ("campaign",), "capability": ("vessel", "thrusters"),
               "dp": ("vessel", "thrusters", "rao"), "manoeuvre": ("vessel",), "mooring": ("rig",)}
"""Keys naming input files, per kind (checked to exist before anything runs)."""


@dataclass
class Stage:
    name: str
    kind: str
    options: dict                                   # the stage's keys as written (``{from}`` references kept)

    def needs(self) -> dict:
        """key -> name of the earlier stage whose vessel file it reads."""
        return {k: v["from"] for k, v in self.options.items() if isinstance(v, dict) and set(v) == {"from"}} | \
            {f"models[{i}]": m["from"] for i, m in enumerate(self.options.get("models", []) if self.kind == "compare" else [])
             if isinstance(m, dict) and "from" in m}


@dataclass
class Pipeline:
    path: Path
    title: str
    stages: list
    single_study: bool = False                      # a one-section file: its stage writes straight into OUT
    description: str = ""

    @property
    def base(self) -> Path:
        return self.path.parent

    def select(self, names) -> "Pipeline":
        """The pipeline with only the stages named (or of the kinds named) in ``names``."""
        wanted = set(names)
        known = {s.name for s in self.stages} | {s.kind for s in self.stages}
        missing = sorted(wanted - known)
        if missing:
            raise PipelineError(f"no stage named or of kind {', '.join(missing)}", file=self.path, column="--stages",
                                expected="stage names or kinds of this pipeline: " + ", ".join(s.name for s in self.stages))
        stages = [s for s in self.stages if s.name in wanted or s.kind in wanted]
        chosen = {s.name for s in stages}
        for s in stages:
            for key, ref in s.needs().items():
                if ref not in chosen:
                    raise PipelineError(f"stage '{s.name}' reads the vessel file of stage '{ref}', which is not selected",
                                        file=self.path, column="--stages", expected=f"'{ref}' selected too")
        return Pipeline(self.path, self.title, stages, self.single_study, self.description)


@dataclass
class PipelineResult:
    """The stages' results in order, the output folder, the combined report (None for a one-study file) and
    the wall time (s)."""

    pipeline: Pipeline
    out_dir: Path
    stages: list = field(default_factory=list)
    report: Path | None = None
    seconds: float = 0.0

    def to_dict(self) -> dict:
        return {"pipeline": str(self.pipeline.path), "title": self.pipeline.title, "out_dir": str(self.out_dir),
                "seconds": self.seconds, "report": None if self.report is None else str(self.report),
                "stages": [{"name": s.name, "kind": s.kind, "out_dir": str(s.out_dir), "seconds": s.seconds,
                            "report": None if s.report is None else str(s.report),
                            "products": {k: [str(x) for x in v] if isinstance(v, list) else str(v) for k, v in s.products.items()}}
                           for s in self.stages]}


def load_pipeline(path) -> Pipeline:
    """Read and check a pipeline file (see the module docstring); nothing is run."""
    from shipid.validation import load_toml

    path = Path(path)
    config = load_toml(path)
    if "stage" in config or "pipeline" in config:
        pipeline = _staged(path, config)
    else:
        studies = [k for k in config if k in STUDY_SECTIONS]
        if not studies:
            raise PipelineError("no [[stage]] list and no study section", file=path,
                                expected="[[stage]] tables, or one of " + ", ".join(f"[{k}]" for k in STUDY_SECTIONS)
                                + " (a thruster layout or scenario file is read by a pipeline, not run)")
        other = sorted(set(config) - set(STUDY_SECTIONS))
        if other:
            raise PipelineError(f"unknown section(s) {', '.join(other)}", file=path, column=other[0],
                                expected="only " + ", ".join(f"[{k}]" for k in studies))
        stages = [Stage(k, k, _section(config, k, path)) for k in studies]
        pipeline = Pipeline(path, path.stem, stages, single_study=len(stages) == 1)
    _check(pipeline)
    return pipeline


def _section(config, key, path) -> dict:
    section = config[key]
    if not isinstance(section, dict):
        raise PipelineError(f"[{key}] must be a table", file=path, column=key, expected=f"a [{key}] table")
    return copy.deepcopy(section)


def _staged(path: Path, config: dict) -> Pipeline:
    unknown = sorted(set(config) - {"pipeline", "stage"})
    if unknown:
        raise PipelineError(f"unknown top-level key(s) {', '.join(unknown)}", file=path, column=unknown[0],
                            expected="[pipeline] and [[stage]] tables")
    head = config.get("pipeline", {})
    if not isinstance(head, dict) or set(head) - {"title", "description"}:
        raise PipelineError("cannot read [pipeline]", file=path, column="pipeline", expected="a table with title, description")
    raw = config.get("stage")
    if not isinstance(raw, list) or not raw:
        raise PipelineError("no stages", file=path, column="stage", expected="one or more [[stage]] tables")
    stages = []
    for i, entry in enumerate(raw, 1):
        if not isinstance(entry, dict):
            raise PipelineError(f"stage {i} is not a table", file=path, row=i, column="stage", expected="[[stage]] tables")
        name, kind = entry.get("name"), entry.get("kind")
        if not isinstance(name, str) or not _NAME.match(name):
            raise PipelineError(f"stage {i} has no usable name ({name!r})", file=path, row=i, column="name",
                                expected="name = 'letters, digits, _ . -' (it names the stage's output folder)")
        if kind not in KINDS:
            raise PipelineError(f"stage '{name}': unknown kind {kind!r}", file=path, row=i, column="kind", expected=", ".join(KINDS))
        options = copy.deepcopy(entry)
        if "include" in options:
            options = _included(path, name, kind, options)
        stages.append(Stage(name, kind, options))
    return Pipeline(path, str(head.get("title") or path.stem), stages, description=str(head.get("description", "")))


def _included(path: Path, name: str, kind: str, options: dict) -> dict:
    """A study stage's keys from the ``[kind]`` section of its ``include`` file (input paths made relative to that
    file's folder, as they are written there), this stage's own keys on top."""
    from shipid.validation import load_toml

    ref = options.pop("include")
    if kind not in STUDY_SECTIONS or not isinstance(ref, str):
        raise PipelineError(f"stage '{name}': 'include' takes a study file for a {', '.join(STUDY_SECTIONS)} stage",
                            file=path, column="include", expected="include = 'FILE.toml' with a [" + "] or [".join(STUDY_SECTIONS) + "] section")
    source = path.parent / ref
    if not source.is_file():
        raise PipelineError(f"stage '{name}': included file {ref!r} does not exist", file=path, column="include",
                            expected="a study file relative to the pipeline file")
    section = load_toml(source).get(kind)
    if not isinstance(section, dict):
        raise PipelineError(f"stage '{name}': {ref} has no [{kind}] section", file=path, column="include",
                            expected=f"a file with a [{kind}] table")
    keys = _INPUT_KEYS.get(kind, ()) + (("thruster",) if kind == "mooring" else ())
    for key in keys:
        value = section.get(key)
        if isinstance(value, str) and value and not Path(value).is_absolute() and not (kind == "mooring" and value == "perfect"):
            section[key] = str((source.parent / value).resolve())
    return {**section, **options}


def _check(pipeline: Pipeline) -> None:
    seen: dict = {}
    file = pipeline.path
    for stage in pipeline.stages:
        if stage.name in seen:
            raise PipelineError(f"two stages are named '{stage.name}'", file=file, column="name", expected="unique stage names")
        for key, ref in stage.needs().items():
            if ref not in seen:
                later = any(s.name == ref for s in pipeline.stages)
                raise PipelineError(f"stage '{stage.name}' reads the vessel file of stage '{ref}', "
                                    + ("which runs after it" if later else "and there is no such stage"), file=file,
                                    column=key, expected="the name of an earlier stage")
            if seen[ref].kind != "fit":
                raise PipelineError(f"stage '{stage.name}': stage '{ref}' is a {seen[ref].kind} stage and writes no vessel file",
                                    file=file, column=key, expected="the name of an earlier fit stage")
        for key, value in stage.options.items():
            if isinstance(value, dict) and "from" in value and (set(value) != {"from"} or key != VESSEL_KEYS.get(stage.kind)):
                raise PipelineError(f"stage '{stage.name}': {{ from = ... }} cannot give '{key}'", file=file, column=key,
                                    expected=f"{{ from = 'FIT_STAGE' }} for '{VESSEL_KEYS.get(stage.kind, 'no key of this kind')}'")
        check_stage(stage.name, stage.kind, stage.options, pipeline.base, file)
        for key in _INPUT_KEYS.get(stage.kind, ()):
            value = stage.options.get(key)
            if isinstance(value, str) and value and not (pipeline.base / value).exists():
                raise PipelineError(f"stage '{stage.name}': input {value!r} does not exist (paths are relative to the "
                                    "pipeline file)", file=file, column=key, expected="an existing file or folder")
        thruster = stage.options.get("thruster") if stage.kind == "mooring" else None
        if isinstance(thruster, str) and thruster != "perfect" and not (pipeline.base / thruster).exists():
            raise PipelineError(f"stage '{stage.name}': input {thruster!r} does not exist", file=file, column="thruster",
                                expected="'perfect' or an existing thruster file")
        seen[stage.name] = stage


def _resolved(stage: Stage, done: dict) -> dict:
    options = copy.deepcopy(stage.options)
    for key, value in list(options.items()):
        if isinstance(value, dict) and set(value) == {"from"}:
            options[key] = str(done[value["from"]].products["vessel"].resolve())
    return options


def run_pipeline(pipeline: Pipeline, out_dir, jobs=None, scheduler=None, progress: bool = True, export: bool = False,
                 on_stage=None) -> PipelineResult:
    """Run the stages in order into ``out_dir`` (one folder per stage; a one-study file straight into it), then
    the combined report of a staged file.  ``on_stage(result)`` is called after each stage (the command line
    prints a line)."""
    out_dir = Path(out_dir)
    result = PipelineResult(pipeline, out_dir)
    t0 = time.perf_counter()
    done: dict = {}
    for stage in pipeline.stages:
        target = out_dir if pipeline.single_study else out_dir / stage.name
        res = run_stage(stage.name, stage.kind, _resolved(stage, done), pipeline.base, target, pipeline.path, jobs=jobs,
                        scheduler=scheduler, progress=progress, export=export, earlier=done)
        done[stage.name] = res
        result.stages.append(res)
        if on_stage is not None:
            on_stage(res)
    if not pipeline.single_study:
        from shipid.workflow.demo import write_pipeline_report

        result.report = write_pipeline_report(result)
    result.seconds = time.perf_counter() - t0
    return result
