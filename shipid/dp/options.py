"""One typed validation pass over the options of a DP simulation (``[dp]`` keys of a pipeline TOML and
the ``shipid dp-sim`` flags), before anything is read or computed.

Keys (paths relative to the pipeline file; directions where wind, waves and current come FROM,
clockwise, relative to the bow at the set-point heading, deg):

    vessel, thrusters                 files (required)
    wind, wind_dir                    mean wind at 10 m (m/s), direction; gusts = "npd" | "api" | "harris" | "davenport" | "none"
    current, current_dir              uniform current (m/s), direction
    hs, tp, wave_dir                  sea state (m, s; tp default: Pierson–Moskowitz), spectrum = "jonswap" | "pm", gamma
    heading                           set-point heading (deg, earth frame)
    duration, seed, dt                s (default 10800), random seed, control step (s, default 0.1)
    fail                              ["AZP@600", ...]: thruster NAME stops at TIME s; failure_aware = true
    observer                          "passive" | "ekf";  feed_forward = true (wind feed-forward)
    excursion, heading_excursion      allowed excursion (m) and heading excursion (deg) for the gains
    stiffness_fraction, damping_fraction, integral    rules of thumb (0.6, 0.6, true)
    wind_model, drift                 load models as capability: "dnv" | "blocks" | "coefficients"; "paper" | "dnv"
    thruster_effects                  current, hull and thruster–thruster interaction (default true)
    position_noise, heading_noise     σ of the slowly wandering error of the position reference (m) and gyro (deg)
    noise_time, position_jitter       its correlation time (s) and the white epoch-to-epoch part (m)
    transient                         s excluded from the statistics;  sfoc (g/kWh)
    decay                             ["surge", "sway", "yaw"] or "all": decay tests
    sweep                             headings (deg): a list, or "START:STOP:STEP"; sweep_duration (s)
    rao                               an RAO table (CSV, see shipid.environment.rao); default: the simple model
    force                             run a model not valid at low speed anyway
    title                             report title
"""
from __future__ import annotations

import numpy as np

from shipid.validation import boolean, choice, fail, integer, number, text

__all__ = ["validate_dp_options", "KEYS", "parse_failure", "parse_headings"]

KEYS = {"vessel", "thrusters", "wind", "wind_dir", "gusts", "current", "current_dir", "hs", "tp", "wave_dir", "spectrum",
        "gamma", "heading", "duration", "seed", "dt", "fail", "failure_aware", "observer", "feed_forward", "excursion",
        "heading_excursion", "stiffness_fraction", "damping_fraction", "integral", "wind_model", "drift",
        "thruster_effects", "position_noise", "heading_noise", "transient", "sfoc", "decay", "sweep", "sweep_duration",
        "rao", "force", "title", "station_keeping", "noise_time", "position_jitter", "demand_filter"}
GUSTS = ("npd", "api", "harris", "davenport", "none")


def parse_failure(item: str, file=None):
    """'NAME@TIME' -> (name, time s)."""
    name, sep, when = str(item).rpartition("@")
    if not sep or not name:
        fail("fail", f"cannot read failure {item!r}", "THRUSTER@TIME, e.g. AZP@600", file)
    return name, number("fail", when, "THRUSTER@TIME with TIME ≥ 0 in s, e.g. AZP@600", low=0.0, file=file)


def parse_headings(value, file=None) -> tuple:
    """A list of headings (deg) or 'START:STOP:STEP' (STOP included)."""
    if isinstance(value, str):
        parts = value.split(":")
        if len(parts) != 3:
            fail("sweep", f"cannot read headings {value!r}", "START:STOP:STEP in degrees, e.g. 0:40:5, or a list", file)
        a, b, step = (number("sweep", p, "START:STOP:STEP in degrees", file=file) for p in parts)
        if step <= 0 or b < a:
            fail("sweep", f"headings {value!r} give no steps", "START ≤ STOP and STEP > 0", file)
        values = np.arange(a, b + 0.5 * step, step)
        if len(values) > 361:
            fail("sweep", f"{len(values)} headings", "at most 361", file)
        return tuple(float(v) for v in values)
    if isinstance(value, (list, tuple)) and value:
        return tuple(number("sweep", v, "headings in degrees", low=-360.0, high=720.0, file=file) for v in value)
    fail("sweep", f"cannot read headings {value!r}", "a list of degrees or 'START:STOP:STEP'", file)


def validate_dp_options(opts: dict, file=None) -> dict:
    unknown = set(opts) - KEYS
    if unknown:
        fail(sorted(unknown)[0], f"unknown [dp] key(s): {', '.join(sorted(unknown))}", ", ".join(sorted(KEYS)), file)
    out = dict(opts)
    out["vessel"] = text("vessel", opts.get("vessel"), file)
    out["thrusters"] = text("thrusters", opts.get("thrusters"), file)
    if not out["vessel"]:
        fail("vessel", "no vessel file given", "a *.vessel.json file", file)
    if not out["thrusters"]:
        fail("thrusters", "no thruster file given", "thrusters = 'FILE.toml' (--thrusters FILE.toml)", file)
    speed = {"wind": 80.0, "current": 5.0}
    for key, high in speed.items():
        out[key] = number(key, opts.get(key, 0.0), f"a speed ≥ 0 in m/s (≤ {high:g})", low=0.0, high=high, file=file)
    for key in ("wind_dir", "current_dir", "wave_dir", "heading"):
        out[key] = number(key, opts.get(key, 0.0), "an angle in degrees", low=-360.0, high=720.0, file=file)
    out["hs"] = number("hs", opts.get("hs", 0.0), "a significant wave height ≥ 0 (m, ≤ 25)", low=0.0, high=25.0, file=file)
    out["tp"] = None if opts.get("tp") is None else number("tp", opts["tp"], "a peak period > 0 (s, ≤ 30)", low=2.0, high=30.0, file=file)
    out["gamma"] = None if opts.get("gamma") is None else number("gamma", opts["gamma"], "a JONSWAP γ in [1, 10]", low=1.0, high=10.0, file=file)
    out["gusts"] = choice("gusts", opts.get("gusts", "npd"), GUSTS, file)
    out["spectrum"] = choice("spectrum", opts.get("spectrum", "jonswap"), ("jonswap", "pm"), file)
    out["duration"] = number("duration", opts.get("duration", 10800.0), "a duration > 0 in s (≤ 7 days)", low=0.0, low_open=True, high=7 * 86400.0, file=file)
    out["dt"] = number("dt", opts.get("dt", 0.1), "a control step in (0, 1] s", low=0.0, low_open=True, high=1.0, file=file)
    out["seed"] = integer("seed", opts.get("seed", 0), "a whole number ≥ 0", low=0, file=file)
    fails = opts.get("fail", [])
    fails = [fails] if isinstance(fails, str) else fails
    if not isinstance(fails, (list, tuple)):
        fail("fail", f"cannot read failures {fails!r}", "a list of THRUSTER@TIME", file)
    out["fail"] = [parse_failure(f, file) for f in fails]
    out["failure_aware"] = boolean("failure_aware", opts.get("failure_aware", True), file)
    out["observer"] = choice("observer", opts.get("observer", "passive"), ("passive", "ekf"), file)
    for key in ("feed_forward", "integral", "thruster_effects", "force", "station_keeping"):
        out[key] = boolean(key, opts.get(key, key != "force"), file)
    out["excursion"] = number("excursion", opts.get("excursion", 10.0), "an allowed excursion > 0 in m", low=0.0, low_open=True, high=1000.0, file=file)
    out["heading_excursion"] = number("heading_excursion", opts.get("heading_excursion", 5.0), "an angle in (0, 90] deg", low=0.0, low_open=True, high=90.0, file=file)
    out["stiffness_fraction"] = number("stiffness_fraction", opts.get("stiffness_fraction", 0.6), "a fraction in (0, 1] (0.5–0.7)", low=0.0, low_open=True, high=1.0, file=file)
    out["damping_fraction"] = number("damping_fraction", opts.get("damping_fraction", 0.6), "a fraction of critical in [0, 2] (0.5–0.7)", low=0.0, high=2.0, file=file)
    out["wind_model"] = choice("wind_model", opts.get("wind_model", "dnv"), ("dnv", "blocks", "coefficients"), file)
    out["drift"] = choice("drift", opts.get("drift", "paper"), ("paper", "dnv"), file)
    out["position_noise"] = number("position_noise", opts.get("position_noise", 0.3), "σ ≥ 0 in m", low=0.0, high=50.0, file=file)
    out["heading_noise"] = number("heading_noise", opts.get("heading_noise", 0.1), "σ ≥ 0 in deg", low=0.0, high=10.0, file=file)
    out["noise_time"] = number("noise_time", opts.get("noise_time", 20.0), "a correlation time ≥ 0 in s (0: white)", low=0.0, high=3600.0, file=file)
    out["position_jitter"] = number("position_jitter", opts.get("position_jitter", 0.02), "σ ≥ 0 in m", low=0.0, high=10.0, file=file)
    out["demand_filter"] = number("demand_filter", opts.get("demand_filter", 0.0), "a time constant ≥ 0 in s", low=0.0, high=60.0, file=file)
    out["transient"] = None if opts.get("transient") is None else number("transient", opts["transient"], "a time ≥ 0 in s", low=0.0, file=file)
    if out["transient"] is not None and out["transient"] >= out["duration"]:
        fail("transient", f"transient {out['transient']:g} s ≥ duration {out['duration']:g} s", "a transient shorter than the run", file)
    out["sfoc"] = number("sfoc", opts.get("sfoc", 210.0), "a specific fuel consumption in g/kWh (150–400)", low=100.0, high=500.0, file=file)
    decay = opts.get("decay", [])
    if decay == "all":
        decay = ["surge", "sway", "yaw"]
    decay = [decay] if isinstance(decay, str) else decay
    if not isinstance(decay, (list, tuple)):
        fail("decay", f"cannot read decay tests {decay!r}", "'all' or a list of surge, sway, yaw", file)
    out["decay"] = [choice("decay", d, ("surge", "sway", "yaw"), file) for d in decay]
    out["sweep"] = parse_headings(opts["sweep"], file) if opts.get("sweep") not in (None, "", []) else ()
    out["sweep_duration"] = number("sweep_duration", opts.get("sweep_duration", out["duration"]), "a duration > 0 in s", low=0.0, low_open=True, high=7 * 86400.0, file=file)
    out["rao"] = text("rao", opts.get("rao"), file)
    out["title"] = text("title", opts.get("title"), file)
    return out
