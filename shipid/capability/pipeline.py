"""A capability study from plain options: the inputs, the studies and the checked sweep that
:mod:`shipid.workflow.capability` (behind ``shipid capability`` and ``shipid run``) runs and writes.

``[capability]`` keys of a pipeline TOML (paths relative to the TOML file):

    vessel = "../models/NAME.vessel.json"   # optional when current_model = "dnv" and [hull] has L, B, T; a
                                            # particulars-only file ("model": null, shipid vessel new) serves
                                            # dnv-l1 and cppp with current_model = "dnv" | "coefficients"
    thrusters = "container_thrusters.toml"  # [[thruster]] layout (+ optional [hull], [settings])
    method = "cppp"                         # "cppp" | "dnv-l1" | ["cppp", "dnv-l1"] (one subfolder each)
    currents = [0.0, 0.5, 1.0]              # m/s (cppp)
    waves = "wind-sea"                      # "wind-sea" (Hs = 0.21 V²/g) | "none" | Hs in m
    tp = 9.0                                # s, peak period for a fixed Hs (default: Pierson–Moskowitz)
    step_deg = 10.0                         # heading step
    failures = "all"                        # "single" | "groups" | "power" | "all" | "none" | a list of them;
                                            # true = "all", false = "none" (shipid.capability.failures)
    wind = "dnv"                            # "dnv" | "blocks" | "coefficients" (cppp)
    current_model = "model"                 # "model" (vessel file) | "dnv" | "coefficients"
    drift = "paper"                         # "paper" | "paper-regular" | "dnv" (cppp)
    dynamic_factor = 1.0                    # cppp (dnv-l1 always 1.25)
    wave_offset_deg = 0.0                   # waves / current from another direction than the wind
    current_offset_deg = 0.0
    tol = 0.01                              # m/s on the limiting wind
    surrogate = false                       # train the MLP (OUT/surrogate.json)
    scheduler = ""                          # Dask address; default in-process
    force = false                           # accept a [hull] that disagrees with the vessel file by > 5 % and
                                            # thrusters outside |x| ≤ 0.6 L, |y| ≤ 0.6 B (recorded, not silent)

Every key is checked (type, range, unknown keys) by :func:`shipid.capability.options.validate_options`
before anything is read or computed; options without effect (``currents`` with dnv-l1, ``tp`` without a
fixed Hs) are named on stderr.  A failed run leaves no output and no ``.study`` store behind.

No silent inputs: where every hull quantity came from (vessel file, its ``particulars.hull``, the
thruster file's ``[hull]``, a default) is printed on stderr as one block and written to summary.json
(``hull``) and the report; a ``[hull]`` value more than 5 % off the vessel file's, or a thruster outside
the hull's extent, is an error unless ``force``.  The skeg rule's base line is the vessel's draught.
After the limit search, :mod:`shipid.capability.verify` checks the power sources (``[[power]]``) and, for
dnv-l1, the utilisation at each Table 2-1 row tried.
"""
from __future__ import annotations

import logging
from pathlib import Path

import numpy as np
import pandas as pd

from shipid.errors import InputError

__all__ = ["load_inputs", "build_study", "train_surrogate_on", "surrogate_inputs", "run_cleanly", "say", "KEYS"]

from shipid.capability.options import KEYS  # noqa: E402  (re-exported)


def load_inputs(opts, base_dir):
    """(layout, vessel, hull, warnings): the thruster file, the vessel file (particulars-only allowed), the
    hull quantities with their origins, checked against each other (see the module docstring)."""
    from dataclasses import replace

    from shipid.environment.hull import resolve_hull
    from shipid.thrusters import load_thrusters
    from shipid.thrusters.layout import check_extent

    if not opts.get("thrusters"):
        raise InputError("no thruster file given", column="thrusters", expected="--thrusters FILE.toml")
    force = bool(opts.get("force", False))
    layout = load_thrusters(Path(base_dir) / opts["thrusters"])
    vessel, vessel_file = None, None
    if opts.get("vessel"):
        from shipid.vessel import load_vessel

        vessel_file = Path(base_dir) / opts["vessel"]
        vessel = load_vessel(vessel_file)
        methods = [opts.get("method", "cppp")] if isinstance(opts.get("method", "cppp"), str) else opts["method"]
        if "cppp" in methods and opts.get("current_model", "model") == "model" and not vessel.has_model:
            vessel.require_model("current_model = 'model' (current loads from the identified hull model, the default "
                                 "of cppp with a vessel file; --current-model dnv or coefficients needs none)")
    hull = resolve_hull(getattr(vessel, "particulars", None), layout.hull, layout.source, vessel_file=vessel_file,
                        force=force)
    warnings = [f"[hull] {c.describe()}: the vessel file's value is used (--force)" for c in hull.conflicts]
    warnings += check_extent(layout, hull.values.get("L"), hull.values.get("B"), force=force)
    if hull.values.get("T") is not None:
        layout = replace(layout, draught=float(hull.values["T"]))    # the skeg rule's base line
    return layout, vessel, hull, warnings
def build_study(opts, method, layout, vessel, hull, waves_override=None, base_dir=None):
    from shipid.capability.failures import FailureStudy
    from shipid.environment.assemble import build_environment
    from shipid.environment.constants import DNV_DYNAMIC_FACTOR

    g = float(getattr(getattr(vessel, "particulars", None), "g", 9.81) or 9.81)
    if method == "dnv-l1":
        env = build_environment(hull, vessel=vessel, wind="dnv", current="dnv", drift="dnv",  # Level 1 strictly
                                waves="wind-sea", dynamic_factor=DNV_DYNAMIC_FACTOR, g=g)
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
    kinds = tuple(opts.get("failures") or ())
    return FailureStudy(layout, env, method, currents, step, bool(kinds), float(opts.get("tol", 0.01)),
                        float(opts.get("v_max", 60.0)), float(hull.get("L", "yaw normalisation")), True, label, files,
                        failure_kinds=kinds)


def train_surrogate_on(opts, layout, vessel, hull, scheduler):
    from shipid.capability.surrogate import train_surrogate
    from shipid.capability.sweep import run_study

    from shipid.capability.verify import verify_result

    frames = []
    for hs in opts.get("surrogate_hs", (0.0, 1.0, 2.0, 3.0, 4.0, 5.0, 6.0)):
        st = build_study({**opts, "failures": (), "currents": opts.get("surrogate_currents", (0.0, 0.25, 0.5, 0.75, 1.0, 1.25, 1.5)),
                     "step_deg": opts.get("surrogate_step_deg", 5.0)}, "cppp", layout, vessel, hull, waves_override=float(hs))
        st.details = False
        res = verify_result(st, run_study(st, scheduler=scheduler, progress=False), scheduler)   # power limits too
        frames.append(res.capability.assign(hs=float(hs)))
    model, metrics = train_surrogate(pd.concat(frames, ignore_index=True), v_max=st.v_max)
    model.meta["study"] = surrogate_inputs(st, hull)
    return model, metrics


def surrogate_inputs(study, hull) -> dict:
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


def run_cleanly(study, scheduler, target, progress, out_dir, notes=(), jobs=None):
    """run_study and the checks after it, each finished case stored as it finishes in ``target/.study/``
    (:class:`shipid.execute.StudyStore`) and the study consolidated into ``target/study.h5``; ``.study/`` is
    removed when every case succeeded and kept when some failed (a rerun retries only those).  An interruption
    (KeyboardInterrupt, SIGTERM, a kill) leaves ``.study/`` for the rerun to resume from; on an error the
    store and any folders this call created are removed again, so a failed run writes nothing.
    ``scheduler`` / ``jobs``: where the cases run (:func:`shipid.execute.run_tasks`)."""
    import shutil

    from shipid.capability.sweep import run_study
    from shipid.capability.verify import verify_result
    from shipid.execute import StudyStore

    store = StudyStore(target)
    created = [p for p in (out_dir, target, store.cases_dir) if not p.exists()]
    final_existed = store.path.exists()
    try:
        result = run_study(study, scheduler=scheduler, progress=progress, jobs=jobs, store=store)
        result = verify_result(study, result, scheduler, None, progress, notes, jobs=jobs, store=store)
        store.finish()
        return result
    except Exception:
        for p in created[::-1]:
            shutil.rmtree(p, ignore_errors=True)
        if not final_existed and store.path.exists():
            store.path.unlink(missing_ok=True)
        raise


_log = logging.getLogger("shipid.capability")


def say(message: str) -> None:
    """What a run tells its user, logged for the command line to print: notes and warnings at WARNING (so a
    library user sees them even without logging set up), the hull origins at INFO."""
    _log.log(logging.WARNING if message.startswith(("note:", "warning:")) else logging.INFO, message)
