"""Human column headers (with units) for the HTML tables.

The CSV files and JSON documents keep their machine names (``direction_deg``, ``max_wind``, …): users
and tests read them.  Only the HTML shows these headers, e.g. ``max_wind`` -> ``Max wind [m/s]``.

:func:`header` looks a name up in :data:`HEADERS`, then falls back to rules: a trailing unit suffix
(``_deg``, ``_m_s``, ``_kg``, …) becomes ``[unit]``, a trailing ``(unit)`` becomes ``[unit]``, known
abbreviations are spelled as people write them (RMS, DOF, Hs, σ, ψ) and underscores become spaces.
"""
from __future__ import annotations

import re

__all__ = ["HEADERS", "QUANTITIES", "header", "quantity", "human_words"]

# machine name -> (label, unit); unit "" = dimensionless by name (a ratio, a count, a verdict, text)
HEADERS: dict[str, tuple[str, str]] = {
    # capability
    "case": ("Case", ""), "kind": ("Case kind", ""), "current": ("Current", "m/s"),
    "direction_deg": ("Direction (from)", "deg"), "max_wind": ("Max wind", "m/s"), "capped": ("Capped", ""),
    "max_wind_extrapolated": ("Max wind, extrapolated", "m/s"), "max_wind_thrust": ("Max wind, thrust only", "m/s"),
    "dp_number": ("DP number", ""), "dp_wind": ("Wind of the DP number", "m/s"), "hs": ("Hs", "m"),
    "tp": ("Tp", "s"), "power_limited": ("Power limited", ""), "power_ratio": ("Power ratio", ""),
    "power_source": ("Power source", ""), "limiting_dof": ("Limiting DOF", ""),
    "limiting_thrusters": ("Limiting thrusters", ""), "dynamic_factor": ("Dynamic factor", ""),
    "capacity_kw": ("Capacity", "kW"), "available_kw": ("Available", "kW"), "usable_fraction": ("Usable fraction", ""),
    "thrusters": ("Thrusters", ""), "name": ("Name", ""), "from": ("Where it came from", ""),
    # identification
    "model": ("Model", ""), "dof": ("DOF", ""), "DOF": ("DOF", ""), "r2_train": ("R² training", ""),
    "r2_heldout": ("R² held out", ""), "nrmse_train": ("NRMSE training", ""), "nrmse_heldout": ("NRMSE held out", ""),
    "rmse_heldout": ("RMSE held out", "N or N·m"), "coefficients (free)": ("Free coefficients", ""),
    "condition number": ("Condition number", ""), "valid at low speed": ("Valid at low speed", ""),
    "run": ("Run", ""), "test_type": ("Test type", ""), "worst": ("Worst NRMSE", ""), "coefficient": ("Coefficient", ""),
    "prime_at_U0": ("Prime value at U0", ""), "stderr": ("Std. error", ""), "ci95_low": ("95 % interval, low", ""),
    "ci95_high": ("95 % interval, high", ""), "rel_stderr_%": ("Relative std. error", "%"), "vif": ("VIF", ""),
    "spread (std)": ("Spread (std. dev.)", ""), "test": ("Test", ""), "derivative": ("Derivative", ""),
    "1st": ("IMO 1st overshoot", ""), "2nd": ("IMO 2nd overshoot", ""),
    # DP
    "P": ("P", "N/m; yaw N·m/rad"), "D": ("D", "N·s/m; yaw N·m·s/rad"), "I": ("I", "N/(m·s); yaw N·m/(rad·s)"),
    "F_max": ("Largest force", "N; yaw N·m"), "M + a": ("Mass + added mass", "kg; yaw kg·m²"),
    "T_P (s)": ("Natural period", "s"), "ζ controller": ("Damping ratio ζ (controller)", ""),
    "amplitude": ("Release offset", "m; yaw deg"), "T_P predicted (s)": ("Natural period, predicted", "s"),
    "T_P fitted (s)": ("Natural period, fitted", "s"), "ζ predicted": ("ζ predicted", ""), "ζ fitted": ("ζ fitted", ""),
    "heading_deg": ("Set-point heading", "deg"), "mean_R": ("Mean offset R", "m"), "sigma_R": ("σ(R)", "m"),
    "max_R": ("Max offset R", "m"), "mean_psi_deg": ("Mean heading error", "deg"),
    "sigma_psi_deg": ("σ(ψ)", "deg"), "max_abs_psi_deg": ("Max |heading error|", "deg"),
    "mean_utilisation": ("Mean utilisation", ""), "mean_power_kW": ("Mean power", "kW"), "fuel_kg": ("Fuel", "kg"),
    "saturated_fraction": ("Saturated fraction", ""), "drift_off": ("Drift-off", ""),
    "drift_off_time_s": ("Drift-off time", "s"), "persistent_saturation": ("Persistent saturation", ""),
    # manoeuvres
    "rms_position_error_over_L": ("RMS position error / L", ""), "worst_run": ("Worst run", ""),
    "min_speed_ratio": ("Min speed ratio", ""), "runs": ("Runs", ""), "propulsion": ("Propulsion", ""),
    # mooring
    "mode": ("Mode", ""), "mdo_t": ("MDO", "t"), "cost_usd": ("Fuel cost", "USD"), "co2_t": ("CO₂", "t"),
    "nox_kg": ("NOx", "kg"), "max_offset_m": ("Max offset", "m"), "thruster_active_s": ("Thruster active", "s"),
    "holds_until_wind_mps": ("Holds until wind", "m/s"), "holds_until_hs_m": ("Holds until Hs", "m"),
    "energy_MWh": ("Energy", "MWh"),
    # turning circle: the time to a heading change (the "_deg_s" rule would read deg/s)
    "time_to_90_deg_s": ("Time to 90° heading change", "s"), "time_to_180_deg_s": ("Time to 180° heading change", "s"),
    "time_to_360_deg_s": ("Time to 360° heading change", "s"),
}

# row labels of quantity/value tables (validity envelope, DP statistics, hull quantities)
QUANTITIES: dict[str, tuple[str, str]] = {
    "U": ("Speed U", "m/s"), "u": ("Surge velocity u", "m/s"), "v": ("Sway velocity v", "m/s"),
    "v_prime": ("Sway velocity v′ = v/U", ""), "r_prime": ("Yaw rate r′ = rL/U", ""), "p": ("Roll rate p", "rad/s"),
    "r": ("Yaw rate r", "rad/s"), "phi": ("Heel φ", "rad"), "delta": ("Rudder angle δ", "rad"),
    "L": ("Length L", "m"), "B": ("Beam B", "m"), "T": ("Draught T", "m"), "Los": ("Submerged length Los", "m"),
    "rho": ("Water density ρ", "kg/m³"), "rho_air": ("Air density", "kg/m³"),
    "propeller_diameter": ("Propeller diameter", "m"), "rudder_area": ("Rudder area", "m²"),
    "bow_angle_deg": ("Bow angle", "deg"), "x_Los": ("x of the middle of Los", "m"),
    "x_lateral_underwater": ("x of the lateral underwater area centre", "m"),
    "x_lateral_wind": ("x of the lateral wind area centre", "m"),
    "z_frontal_wind": ("Height of the frontal wind area centre", "m"),
    "z_lateral_wind": ("Height of the lateral wind area centre", "m"),
    "displacement": ("Displacement", "m³"), "mass": ("Mass", "kg"), "GM": ("Metacentric height GM", "m"),
}

_UNIT_SUFFIXES = (  # longest first: "_deg_s" before "_s"
    ("_m_s", "m/s"), ("_mps", "m/s"), ("_deg_s", "deg/s"), ("_rad_s", "rad/s"), ("_deg", "deg"), ("_rad", "rad"),
    ("_kW", "kW"), ("_kw", "kW"), ("_kN", "kN"), ("_kg", "kg"), ("_usd", "USD"), ("_m2", "m²"), ("_m", "m"),
    ("_s", "s"), ("_t", "t"), ("_%", "%"),
)
# "(unit)" at the end of an already human header; other parentheses ("(free)", "(harmonic)") stay
_PAREN_UNIT = re.compile(r"^(.*\S)\s*\((s|m|m/s|deg|deg/s|rad|rad/s|N|kN|N·m|kN·m|MN·m|kg|t|kW|MW|MWh|%|m²|USD|\$)\)$")
_WORDS = {"rms": "RMS", "dof": "DOF", "hs": "Hs", "tp": "Tp", "nrmse": "NRMSE", "rmse": "RMSE", "r2": "R²", "psi": "ψ",
          "phi": "φ", "sigma": "σ", "co2": "CO₂", "nox": "NOx", "mdo": "MDO", "vif": "VIF", "dp": "DP", "imo": "IMO",
          "u": "u", "v": "v", "r": "r", "x": "x", "y": "y", "l": "L", "ci95": "95 % interval"}
_LOADS = re.compile(r"^([XYKN])_(\w+)$")


def human_words(name: str) -> str:
    """``rms_u_error`` -> ``RMS u error``: underscores to spaces, abbreviations spelled out, first letter up."""
    words = [_WORDS.get(w.lower(), w) for w in name.split("_") if w]
    text = " ".join(words)
    return text[:1].upper() + text[1:] if text[:1].islower() else text


def _split(name: str, row: bool = False) -> tuple[str, str]:
    if row and name in QUANTITIES:
        return QUANTITIES[name]
    if name in HEADERS:
        return HEADERS[name]
    match = _PAREN_UNIT.match(name)
    if match:
        label = match.group(1)
        return (label[:1].upper() + label[1:] if label[:1].islower() else label), match.group(2)
    loads = _LOADS.match(name)
    if loads and loads.group(2).isalpha() and loads.group(2).islower():
        # load components of the capability tables: X/Y forces (N), K/N moments (N·m)
        return f"{loads.group(1)} {human_words(loads.group(2)).lower()}", ("N" if loads.group(1) in "XY" else "N·m")
    match = re.match(r"^u_BF(\d+)$", name)
    if match:
        return f"Utilisation at Beaufort {match.group(1)}", ""
    for suffix, unit in _UNIT_SUFFIXES:
        if name.endswith(suffix) and len(name) > len(suffix):
            return human_words(name[: -len(suffix)]), unit
    return (human_words(name) if "_" in name or name[:1].islower() else name), ""


def header(name, unit: str | None = None) -> str:
    """The HTML header of column ``name``: ``Label [unit]`` (``unit`` overrides the vocabulary's)."""
    label, known = _split(str(name))
    unit = known if unit is None else unit
    return f"{label} [{unit}]" if unit else label


def quantity(name, unit: str | None = None) -> tuple[str, str]:
    """(label, unit) of a row of a quantity/value table (unit "" when dimensionless)."""
    label, known = _split(str(name), row=True)
    return label, (known if unit is None or unit == "" else unit)
