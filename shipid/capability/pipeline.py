"""A capability study from plain options: shared by ``shipid capability`` and ``shipid run``.

``[capability]`` keys of a pipeline TOML (paths relative to the TOML file):

    vessel = "../models/NAME.vessel.json"   # optional when current_model = "dnv" and [hull] has L, B, T
    thrusters = "container_thrusters.toml"  # [[thruster]] layout (+ optional [hull], [settings])
    method = "cppp"                         # "cppp" | "dnv-l1" | ["cppp", "dnv-l1"] (one subfolder each)
    currents = [0.0, 0.5, 1.0]              # m/s (cppp)
    waves = "wind-sea"                      # "wind-sea" (Hs = 0.21 V²/g) | "none" | Hs in m
    tp = 9.0                                # s, peak period for a fixed Hs (default: Pierson–Moskowitz)
    step_deg = 10.0                         # heading step
    failures = true                         # every single thruster and redundancy group
    wind = "dnv"                            # "dnv" | "blocks" | "coefficients" (cppp)
    current_model = "model"                 # "model" (vessel file) | "dnv" | "coefficients"
    drift = "paper"                         # "paper" | "paper-regular" | "dnv" (cppp)
    dynamic_factor = 1.0                    # cppp (dnv-l1 always 1.25)
    wave_offset_deg = 0.0                   # waves / current from another direction than the wind
    current_offset_deg = 0.0
    tol = 0.01                              # m/s on the limiting wind
    surrogate = false                       # train the MLP (saved next to the vessel file)
    scheduler = ""                          # Dask address; default in-process

Every key is checked (type, range, unknown keys) by :func:`shipid.capability.options.validate_options`
before anything is read or computed; options without effect (``currents`` with dnv-l1, ``tp`` without a
fixed Hs) are named on stderr.  A failed run leaves no output and no ``.cases`` cache behind.
"""
from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pandas as pd

from shipid.atomic import atomic_directory
from shipid.errors import InputError, PipelineError

__all__ = ["run_pipeline", "run_capability", "KEYS"]

from shipid.capability.options import KEYS, validate_options  # noqa: E402  (re-exported)


def _load_inputs(opts, base_dir):
    from shipid.environment.hull import resolve_hull
    from shipid.thrusters import load_thrusters

    if not opts.get("thrusters"):
        raise InputError("no thruster file given", column="thrusters", expected="--thrusters FILE.toml")
    layout = load_thrusters(Path(base_dir) / opts["thrusters"])
    vessel = None
    if opts.get("vessel"):
        from shipid.vessel import load_vessel

        vessel = load_vessel(Path(base_dir) / opts["vessel"])
    hull = resolve_hull(getattr(vessel, "particulars", None), layout.hull, layout.source)
    return layout, vessel, hull


def _study(opts, method, layout, vessel, hull, waves_override=None, base_dir=None):
    from shipid.environment.assemble import build_environment
    from shipid.capability.sweep import CapabilityStudy

    g = float(getattr(getattr(vessel, "particulars", None), "g", 9.81) or 9.81)
    if method == "dnv-l1":
        env = build_environment(hull, vessel=vessel, wind="dnv", current="dnv", drift="dnv",  # Level 1 strictly
                                waves="wind-sea", dynamic_factor=1.25, g=g)
    elif method == "cppp":
        env = build_environment(hull, vessel=vessel, wind=opts.get("wind", "dnv"), current=opts.get("current_model", "model"),
                                drift=opts.get("drift", "paper"), waves=waves_override if waves_override is not None else opts.get("waves", "wind-sea"),
                                tp=opts.get("tp"), dynamic_factor=float(opts.get("dynamic_factor", 1.0)),
                                wave_offset_deg=float(opts.get("wave_offset_deg", 0.0)),
                                current_offset_deg=float(opts.get("current_offset_deg", 0.0)), g=g,
                                vessel_file=opts.get("vessel"))
    else:
        raise InputError(f"unknown method '{method}'", column="method", expected="cppp | dnv-l1")
    currents = tuple(float(c) for c in opts.get("currents", (0.0, 0.5, 1.0)))
    if any(c < 0 or not np.isfinite(c) for c in currents):
        raise InputError("current speeds must be non-negative numbers", column="currents", expected="e.g. 0,0.5,1.0")
    step = float(opts.get("step_deg", 10.0))
    if not 0 < step <= 90 or abs(360.0 / step - round(360.0 / step)) > 1e-9:
        raise InputError(f"heading step {step}° does not divide 360°", column="step", expected="e.g. 1, 5, 10, 15")
    label = {"vessel": getattr(getattr(vessel, "particulars", None), "name", None), "thrusters": layout.source,
             "current_model": type(env.current).__name__, "wind_model": type(env.wind).__name__,
             "drift_model": type(env.drift).__name__ if env.drift is not None else None, "waves": str(env.waves)}
    files = {"thrusters": layout.source}
    if opts.get("vessel"):
        files["vessel"] = str(Path(base_dir) / opts["vessel"]) if base_dir is not None else opts["vessel"]
    return CapabilityStudy(layout, env, method, currents, step, bool(opts.get("failures", False)), float(opts.get("tol", 0.01)),
                           float(opts.get("v_max", 60.0)), float(hull.get("L", "yaw normalisation")), True, label, files)


def _train(opts, layout, vessel, hull, scheduler):
    from shipid.capability.surrogate import train_surrogate
    from shipid.capability.sweep import run_study

    frames = []
    for hs in opts.get("surrogate_hs", (0.0, 1.0, 2.0, 3.0, 4.0, 5.0, 6.0)):
        st = _study({**opts, "failures": False, "currents": opts.get("surrogate_currents", (0.0, 0.25, 0.5, 0.75, 1.0, 1.25, 1.5)),
                     "step_deg": opts.get("surrogate_step_deg", 5.0)}, "cppp", layout, vessel, hull, waves_override=float(hs))
        st.details = False
        res = run_study(st, scheduler=scheduler, progress=False)
        frames.append(res.capability.assign(hs=float(hs)))
    model, metrics = train_surrogate(pd.concat(frames, ignore_index=True))
    model.meta["study"] = _surrogate_inputs(st, hull)
    return model, metrics


def _surrogate_inputs(study, hull) -> dict:
    """What the surrogate was trained on: the layout file's hash, hull values, load models, sea states."""
    import hashlib
    from dataclasses import fields

    def plain(v):
        return v if isinstance(v, (str, bool, int, float)) or v is None else repr(v)

    src = study.layout.source
    digest = hashlib.sha256(Path(src).read_bytes()).hexdigest() if src and Path(src).is_file() else None
    env = study.environment
    hull_values = {k: plain(v) for k, v in sorted(getattr(hull, "values", {}).items())}
    return {"thrusters_file": Path(src).name if src else None, "thrusters_sha256": digest, "hull": hull_values,
            "wind_model": repr(env.wind), "current_model": type(env.current).__name__,
            "drift_model": repr(env.drift), "sea": "fixed Hs per training row (hs input)",
            "tp": env.tp, "dynamic_factor": env.dynamic_factor,
            "wave_offset_deg": float(np.degrees(env.wave_offset)), "current_offset_deg": float(np.degrees(env.current_offset)),
            **{f.name: plain(getattr(study, f.name)) for f in fields(study) if f.name in ("step_deg", "tol", "v_max")}}


def _run_cleanly(study, scheduler, target, progress, out_dir):
    """run_study with the resume cache in target/.cases; on an error (not an interruption) the cache and
    any folders this call created are removed again, so a failed run writes nothing."""
    import shutil

    from shipid.capability.sweep import run_study

    cache = target / ".cases"
    created = [p for p in (out_dir, target, cache) if not p.exists()]
    try:
        return run_study(study, scheduler=scheduler, cache_dir=cache, progress=progress)
    except Exception:
        for p in created[::-1]:
            shutil.rmtree(p, ignore_errors=True)
        raise


def run_capability(opts: dict, base_dir, out_dir, progress=True, source=None, given=None) -> dict:
    """Run the study described by ``opts`` (the ``[capability]`` keys) and write everything into ``out_dir``."""
    from shipid.capability.outputs import write_tables
    from shipid.capability.sweep import run_study
    from shipid.report.capability import add_section, parity_figure, write_figures
    from shipid.report.html import HtmlReport, save_figure

    opts, notes = validate_options(opts, file=source, given=given)
    for note in notes:
        print(f"shipid capability: note: {note}", file=sys.stderr)
    layout, vessel, hull = _load_inputs(opts, base_dir)
    methods = opts.get("method", "cppp")
    methods = [methods] if isinstance(methods, str) else list(methods)
    out_dir = Path(out_dir)
    scheduler = opts.get("scheduler") or None
    summaries = {}
    studies = [(m, _study(opts, m, layout, vessel, hull, base_dir=base_dir)) for m in methods]     # validate everything first
    for method, study in studies:
        target = out_dir if len(methods) == 1 else out_dir / method
        result = _run_cleanly(study, scheduler, target, progress, out_dir)
        surrogate = None
        if opts.get("surrogate") and method == "cppp":
            model, surrogate = _train(opts, layout, vessel, hull, scheduler)
            # metrics and the run's timing (train_seconds) go into summary.json, not into the saved model
            result.summary["surrogate"] = {k: v for k, v in surrogate.items() if k != "parity"}
        title = opts.get("title") or f"{study.label.get('vessel') or 'vessel'} — {method}"
        with atomic_directory(target) as tmp:
            write_tables(result, tmp)
            write_figures(result, tmp, title)
            report = HtmlReport(f"DP capability: {title}")
            add_section(report, result, surrogate=surrogate)
            report.write(tmp / "report.html")
            if surrogate is not None:
                model.save(tmp / "surrogate.json")
                import matplotlib.pyplot as plt

                fig = parity_figure(*surrogate["parity"])
                save_figure(fig, tmp / "surrogate_parity")
                plt.close(fig)
        if surrogate is not None and opts.get("vessel"):
            vpath = Path(base_dir) / opts["vessel"]
            stem = vpath.name[: -len(".vessel.json")] if vpath.name.endswith(".vessel.json") else vpath.stem
            model.save(vpath.with_name(f"{stem}.surrogate.json"))
            result.summary["surrogate_file"] = str(vpath.with_name(f"{stem}.surrogate.json"))
        summaries[method] = {**result.summary, "out_dir": str(target)}
    return summaries if len(methods) > 1 else summaries[methods[0]]


def run_pipeline(config: dict, base_dir: Path, out_dir: Path, source=None) -> dict:
    """Entry point for ``shipid run``: the ``[capability]`` section of a pipeline TOML."""
    section = config.get("capability")
    if not isinstance(section, dict):
        raise PipelineError("no [capability] section", column="capability", expected="a [capability] table")
    return run_capability(dict(section), base_dir, out_dir, progress=True, source=source)
