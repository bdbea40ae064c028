"""One typed validation pass over the options of a capability study (pipeline ``[capability]`` keys and
the ``shipid capability`` flags), before anything is read or computed.

:func:`validate_options` returns the normalised options and a list of notes (options that have no
effect in this combination, printed on stderr); a wrong value raises :class:`PipelineError` naming the
key and what would have been accepted.
"""
from __future__ import annotations

from shipid.validation import boolean as _bool, choice as _choice, fail as _fail, number as _number, numbers as _numbers, text as _text

__all__ = ["validate_options", "KEYS", "METHODS"]

METHODS = ("cppp", "dnv-l1")
CHOICES = {"wind": ("dnv", "blocks", "coefficients"), "current_model": ("model", "dnv", "coefficients"),
           "drift": ("paper", "paper-regular", "dnv")}
KEYS = {"vessel", "thrusters", "method", "currents", "waves", "tp", "step_deg", "failures", "wind", "current_model",
        "drift", "dynamic_factor", "wave_offset_deg", "current_offset_deg", "tol", "surrogate", "scheduler", "v_max",
        "surrogate_hs", "surrogate_currents", "surrogate_step_deg", "title", "force"}


def validate_options(opts: dict, file=None, given=None) -> tuple[dict, list[str]]:
    """Check every key of ``opts``; ``given`` (set of keys the user set explicitly; default: all keys
    present) decides which notes about ineffective options are due.  Returns (options, notes)."""
    given = set(opts) if given is None else set(given)
    unknown = set(opts) - KEYS
    if unknown:
        _fail(sorted(unknown)[0], f"unknown [capability] key(s): {', '.join(sorted(unknown))}", ", ".join(sorted(KEYS)), file)
    out = dict(opts)
    out["vessel"] = _text("vessel", opts.get("vessel"), file)
    out["thrusters"] = _text("thrusters", opts.get("thrusters"), file)
    if not out["thrusters"]:
        _fail("thrusters", "no thruster file given", "thrusters = 'FILE.toml' (--thrusters FILE.toml)", file)
    method = opts.get("method", "cppp")
    methods = [method] if isinstance(method, str) else method
    if not isinstance(methods, (list, tuple)) or not methods:
        _fail("method", f"'method' must be a method or a non-empty list of methods, got {method!r}",
              "'cppp', 'dnv-l1' or ['cppp', 'dnv-l1']", file)
    methods = [_choice("method", m, METHODS, file) for m in methods]
    if len(set(methods)) != len(methods):
        _fail("method", "a method is listed twice", "each method once", file)
    out["method"] = methods[0] if isinstance(method, str) else methods
    out["currents"] = _numbers("currents", opts.get("currents", (0.0, 0.5, 1.0)), "current speeds ≥ 0 in m/s, e.g. [0.0, 0.5, 1.0]", file)
    waves = opts.get("waves", "wind-sea")
    if isinstance(waves, str) and waves in ("wind-sea", "none"):
        out["waves"] = waves
    else:
        out["waves"] = _number("waves", waves, "'wind-sea', 'none' or a significant wave height ≥ 0 (m)", low=0.0, high=30.0, file=file)
    out["tp"] = None if opts.get("tp") is None else _number("tp", opts["tp"], "a peak period > 0 (s)", low=0.0, low_open=True, high=40.0, file=file)
    out["step_deg"] = _number("step_deg", opts.get("step_deg", 10.0), "a heading step in degrees dividing 360, e.g. 5, 10", low=0.0, low_open=True, high=90.0, file=file)
    from shipid.capability.failures import parse_failures
    from shipid.errors import PipelineError

    out["failures"] = parse_failures(opts.get("failures", False), "failures", file, PipelineError)
    out["force"] = _bool("force", opts.get("force", False), file)
    out["surrogate"] = _bool("surrogate", opts.get("surrogate", False), file)
    for key, allowed in CHOICES.items():
        if opts.get(key) is not None:
            out[key] = _choice(key, opts[key], allowed, file)
    out["dynamic_factor"] = _number("dynamic_factor", opts.get("dynamic_factor", 1.0), "a factor > 0 (e.g. 1.0 or 1.25)", low=0.0, low_open=True, high=10.0, file=file)
    for key in ("wave_offset_deg", "current_offset_deg"):
        out[key] = _number(key, opts.get(key, 0.0), "an angle in degrees", low=-360.0, high=360.0, file=file)
    out["tol"] = _number("tol", opts.get("tol", 0.01), "a tolerance > 0 in m/s, e.g. 0.01", low=0.0, low_open=True, high=5.0, file=file)
    out["v_max"] = _number("v_max", opts.get("v_max", 60.0), "a wind speed > 0 in m/s (≤ 100)", low=0.0, low_open=True, high=100.0, file=file)
    out["scheduler"] = _text("scheduler", opts.get("scheduler"), file)
    out["title"] = _text("title", opts.get("title"), file)
    if "surrogate_hs" in opts:
        out["surrogate_hs"] = _numbers("surrogate_hs", opts["surrogate_hs"], "wave heights ≥ 0 (m)", file)
    if "surrogate_currents" in opts:
        out["surrogate_currents"] = _numbers("surrogate_currents", opts["surrogate_currents"], "current speeds ≥ 0 (m/s)", file)
    if "surrogate_step_deg" in opts:
        out["surrogate_step_deg"] = _number("surrogate_step_deg", opts["surrogate_step_deg"], "a heading step dividing 360",
                                            low=0.0, low_open=True, high=90.0, file=file)
    for key in ("step_deg", "surrogate_step_deg"):
        if key in out and abs(360.0 / out[key] - round(360.0 / out[key])) > 1e-9:
            _fail(key, f"heading step {out[key]:g}° does not divide 360°", "e.g. 1, 5, 10, 15", file)
    notes = []
    if "cppp" not in methods:
        ignored = [k for k in ("currents", "waves", "tp", "wind", "drift", "dynamic_factor", "wave_offset_deg",
                               "current_offset_deg", "surrogate") if k in given and opts.get(k) is not None]
        if ignored:
            notes.append(f"{', '.join(ignored)}: ignored with method dnv-l1 (DNV-ST-0111 Table 2-1 sets the environment)")
    if "tp" in given and out["tp"] is not None and isinstance(out["waves"], str):
        notes.append(f"tp ignored: it applies to a fixed Hs (waves = a number), not waves = '{out['waves']}'")
    return out, notes
