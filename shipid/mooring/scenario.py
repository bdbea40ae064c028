"""The AHP-K study's scenario file: one typed validation pass before anything runs.

``[mooring]`` keys (paths relative to the file; directions where the environment comes FROM, deg,
earth frame, clockwise from north):

    rig                  the rig's vessel file (identified from its captive campaign)
    modes                ["active", "ahpk", "dp"] (any subset, each once)
    dt                   control step, s (default 0.05: the paper's 20 Hz)
    current, current_dir uniform current (m/s, default 0.44) and direction
    seed                 random seed of the seas
    transition           s of equal-power cross-fade between weather cases (default 300)
    components           JONSWAP components per sea state (default 60)
    watch_circle         m, the accuracy criterion (default 14 = NORSOK)
    engage_offset        m, AHP-K engages the thruster beyond it (default 2) ...
    disengage_offset     m, ... and releases it inside it (default 0.05)
    gain_ramp            s, the linear transition of the thruster's PID gains (default 30)
    thruster             "perfect" (one ideal azimuth at the barycentre) or a thruster TOML file
    thruster_units       4 MW units the perfect thruster stands for (default 6: 4.18 MN, 24 MW)
    power_law            "linear" (the paper) | "momentum"
    energy_density       MJ/kg of MDO (default 42.7);  efficiency (0.3), price ($/t, 520), co2_per_t (3.17),
                         nox_kg_per_t (50)
    drift_reflection     R² of the rig's waterline for the mean wave drift (default 0.15: semis reflect
                         little [assumption, 0.05–0.3 typical])
    wind_model           "blocks" (the rig's building blocks, default) | "dnv" | "coefficients"
    duration_scale       multiplies every case's duration (tests, quick looks; default 1)
    [[mooring.weather]]  cases in order: hs (m), wind (m/s), duration (s), optional tp (s), wind_dir, wave_dir
                         (deg), gamma; documentation keys sector_pct, cumulative_pct, label
    [mooring.layout]     ropes, anchors, fairleads, winches (see shipid.mooring.lines)
"""
from __future__ import annotations

from shipid.errors import PipelineError
from shipid.validation import boolean, choice, fail, integer, number, text

__all__ = ["validate_scenario", "KEYS", "WEATHER_KEYS", "MODES"]

MODES = ("active", "ahpk", "dp")
KEYS = {"rig", "modes", "dt", "current", "current_dir", "seed", "transition", "components", "watch_circle",
        "engage_offset", "disengage_offset", "gain_ramp", "thruster", "thruster_units", "power_law", "energy_density",
        "efficiency", "price", "co2_per_t", "nox_kg_per_t", "drift_reflection", "wind_model", "duration_scale",
        "weather", "layout", "title", "keep_series"}
WEATHER_KEYS = {"hs", "wind", "duration", "tp", "wind_dir", "wave_dir", "gamma", "sector_pct", "cumulative_pct", "label"}


def validate_scenario(opts: dict, file=None) -> dict:
    """The normalised ``[mooring]`` options; a wrong key or value raises PipelineError naming it."""
    if not isinstance(opts, dict):
        fail("mooring", "the [mooring] section is not a table", "a [mooring] table", file)
    unknown = set(opts) - KEYS
    if unknown:
        fail(sorted(unknown)[0], f"unknown [mooring] key(s): {', '.join(sorted(unknown))}", ", ".join(sorted(KEYS)), file)
    out = dict(opts)
    out["rig"] = text("rig", opts.get("rig"), file)
    if not out["rig"]:
        fail("rig", "no rig vessel file given", "rig = 'PATH.vessel.json'", file)
    modes = opts.get("modes", list(MODES))
    modes = [modes] if isinstance(modes, str) else modes
    if not isinstance(modes, (list, tuple)) or not modes:
        fail("modes", f"cannot read modes {modes!r}", "a list of active, ahpk, dp", file)
    out["modes"] = [choice("modes", m, MODES, file) for m in modes]
    if len(set(out["modes"])) != len(out["modes"]):
        fail("modes", "a mode is listed twice", "each mode once", file)
    out["dt"] = number("dt", opts.get("dt", 0.05), "a control step in (0, 0.5] s", low=0.0, low_open=True, high=0.5, file=file)
    out["current"] = number("current", opts.get("current", 0.44), "a current speed in [0, 3] m/s", low=0.0, high=3.0, file=file)
    out["current_dir"] = number("current_dir", opts.get("current_dir", 0.0), "an angle in degrees", low=-360.0, high=720.0, file=file)
    out["seed"] = integer("seed", opts.get("seed", 0), "a whole number ≥ 0", low=0, file=file)
    out["transition"] = number("transition", opts.get("transition", 300.0), "a fade time in [0, 3600] s", low=0.0, high=3600.0, file=file)
    out["components"] = integer("components", opts.get("components", 60), "10 to 1000 components", low=10, high=1000, file=file)
    out["watch_circle"] = number("watch_circle", opts.get("watch_circle", 14.0), "a radius > 0 in m", low=0.0, low_open=True, high=500.0, file=file)
    out["engage_offset"] = number("engage_offset", opts.get("engage_offset", 2.0), "an offset > 0 in m", low=0.0, low_open=True, high=100.0, file=file)
    out["disengage_offset"] = number("disengage_offset", opts.get("disengage_offset", 0.05), "an offset ≥ 0 in m", low=0.0, high=100.0, file=file)
    if out["disengage_offset"] >= out["engage_offset"]:
        fail("disengage_offset", f"disengage_offset {out['disengage_offset']:g} m is not below engage_offset "
             f"{out['engage_offset']:g} m", "a release radius smaller than the engaging one", file)
    out["gain_ramp"] = number("gain_ramp", opts.get("gain_ramp", 30.0), "a ramp time ≥ 0 in s", low=0.0, high=600.0, file=file)
    thruster = opts.get("thruster", "perfect")
    out["thruster"] = text("thruster", thruster, file) or "perfect"
    out["thruster_units"] = integer("thruster_units", opts.get("thruster_units", 6), "1 to 16 units", low=1, high=16, file=file)
    out["power_law"] = choice("power_law", opts.get("power_law", "linear"), ("linear", "momentum"), file)
    out["energy_density"] = number("energy_density", opts.get("energy_density", 42.7), "an MDO heating value in [35, 50] MJ/kg", low=35.0, high=50.0, file=file)
    out["efficiency"] = number("efficiency", opts.get("efficiency", 0.3), "an efficiency in (0, 1]", low=0.0, low_open=True, high=1.0, file=file)
    out["price"] = number("price", opts.get("price", 520.0), "a price ≥ 0 in $/t", low=0.0, high=1e5, file=file)
    out["co2_per_t"] = number("co2_per_t", opts.get("co2_per_t", 3.17), "t CO2 per t MDO in [2, 4]", low=2.0, high=4.0, file=file)
    out["nox_kg_per_t"] = number("nox_kg_per_t", opts.get("nox_kg_per_t", 50.0), "kg NOx per t MDO in [0, 200]", low=0.0, high=200.0, file=file)
    out["drift_reflection"] = number("drift_reflection", opts.get("drift_reflection", 0.15), "R² in [0, 1]", low=0.0, high=1.0, file=file)
    out["wind_model"] = choice("wind_model", opts.get("wind_model", "blocks"), ("blocks", "dnv", "coefficients"), file)
    out["duration_scale"] = number("duration_scale", opts.get("duration_scale", 1.0), "a factor in (0, 10]", low=0.0, low_open=True, high=10.0, file=file)
    out["title"] = text("title", opts.get("title"), file)
    out["keep_series"] = boolean("keep_series", opts.get("keep_series", True), file)
    weather = opts.get("weather")
    if not isinstance(weather, list) or not weather:
        fail("weather", "no weather cases", "[[mooring.weather]] tables with hs, wind, duration", file)
    cases = []
    for row, case in enumerate(weather, start=1):
        if not isinstance(case, dict):
            raise PipelineError("a weather case must be a table", file=file, row=row, column="weather")
        bad = set(case) - WEATHER_KEYS
        if bad:
            raise PipelineError(f"unknown key(s) in weather case {row}: {', '.join(sorted(bad))}", file=file, row=row,
                                column=sorted(bad)[0], expected=", ".join(sorted(WEATHER_KEYS)))
        for key in ("hs", "wind", "duration"):
            if key not in case:
                raise PipelineError(f"weather case {row} has no '{key}'", file=file, row=row, column=key,
                                    expected="hs (m), wind (m/s), duration (s)")
        c = {"hs": number("hs", case["hs"], "Hs in [0, 20] m", low=0.0, high=20.0, file=file),
             "wind": number("wind", case["wind"], "a wind speed in [0, 60] m/s", low=0.0, high=60.0, file=file),
             "duration": number("duration", case["duration"], "a duration > 0 in s", low=0.0, low_open=True, high=1e6, file=file),
             "tp": None if case.get("tp") is None else number("tp", case["tp"], "Tp in [2, 25] s", low=2.0, high=25.0, file=file),
             "wind_dir": number("wind_dir", case.get("wind_dir", 0.0), "an angle in degrees", low=-360.0, high=720.0, file=file),
             "wave_dir": number("wave_dir", case.get("wave_dir", 0.0), "an angle in degrees", low=-360.0, high=720.0, file=file),
             "gamma": None if case.get("gamma") is None else number("gamma", case["gamma"], "γ in [1, 10]", low=1.0, high=10.0, file=file),
             "label": str(case.get("label") or f"Hs {case['hs']:g} m, wind {case['wind']:g} m/s")}
        if row > 1 and c["duration"] * out["duration_scale"] <= out["transition"]:
            raise PipelineError(f"weather case {row} lasts {c['duration'] * out['duration_scale']:g} s, not longer than the "
                                f"{out['transition']:g} s transition", file=file, row=row, column="duration",
                                expected="a case longer than the transition into it")
        cases.append(c)
    out["weather"] = cases
    layout = opts.get("layout", {})
    if not isinstance(layout, dict):
        fail("layout", "[mooring.layout] is not a table", "a table of rope, anchor and winch keys", file)
    out["layout"] = layout
    return out
