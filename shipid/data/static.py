"""Static captive tables: one row of mean values per run (``static.csv``, or a ``static`` table in HDF5).

A model basin reports drift, rudder, drift-with-rudder, heel and rotating-arm runs as one row of mean
forces per run.  Read as such, each run is ONE sample (t = 0) with accelerations exactly 0, so standard
errors, t-values and information criteria count runs, not copies of a row.

Columns (``docs/campaign-format.md``; a unit may follow a name in brackets, ``U [m/s]``, and is checked):

=============  ============  ===========================================================================
column         SI unit       meaning (in a ``"prime": true`` campaign the unit of the prime value)
=============  ============  ===========================================================================
run            —             run id, unique
test_type      —             resistance, static_drift, static_rudder, drift_rudder, static_heel,
                             rotating_arm, other
U              m/s           carriage speed, always dimensional, > 0
beta_deg       deg           drift angle, optional: u = U cos β, v = −U sin β
delta_deg      deg           rudder angle, optional
phi_deg        deg           heel angle, optional
note           —             free text, optional
u, v           m/s  (−)      optional where beta_deg gives them (prime: u′ = u/U, v′ = v/U)
r, p           rad/s (−)     optional, 0 when blank (prime: r′ = rL/U, p′ = pL/U); a rotating arm gives r
phi, delta     rad           optional where phi_deg / delta_deg give them
n              1/s           propeller rate, optional (dimensional in both systems)
thrust         N    (−)      optional (prime: T′ = T/(½ρU²L²)); X_R, Y_R (measured rudder forces) likewise
X, Y           N    (−)      mean forces (prime: X′ = X/(½ρU²L²))
N, K           N m  (−)      mean moments, K only in 4 DOF (prime: N′ = N/(½ρU²L³))
=============  ============  ===========================================================================

Other columns are kept in the run table (a hold-out expression can use them) and listed as ignored.
"""
from __future__ import annotations

import math
import re

import numpy as np
import pandas as pd

from shipid.data.campaign import STATIC_TEST_TYPES, TEST_TYPES
from shipid.errors import CampaignError

__all__ = ["STATIC_COLUMNS", "parse_header", "static_runs_and_samples", "static_table", "header_with_unit",
           "collapse_repeated_rows"]

#: column -> (SI unit, unit in a prime campaign, prime kind or None); None units: no unit at all
STATIC_COLUMNS = {
    "run": (None, None, None), "test_type": (None, None, None), "note": (None, None, None),
    "U": ("m/s", "m/s", None),
    "beta_deg": ("deg", "deg", None), "delta_deg": ("deg", "deg", None), "phi_deg": ("deg", "deg", None),
    "u": ("m/s", "-", "velocity"), "v": ("m/s", "-", "velocity"),
    "r": ("rad/s", "-", "angular_velocity"), "p": ("rad/s", "-", "angular_velocity"),
    "phi": ("rad", "rad", None), "delta": ("rad", "rad", None),
    "n": ("1/s", "1/s", None),
    "thrust": ("N", "-", "force"), "X_R": ("N", "-", "force"), "Y_R": ("N", "-", "force"),
    "X": ("N", "-", "force"), "Y": ("N", "-", "force"), "K": ("N m", "-", "moment"), "N": ("N m", "-", "moment"),
}
_TEXT = ("run", "test_type", "note")
_REQUIRED = ("run", "test_type", "U", "X", "Y", "N")
#: numeric columns that, when present, need a value in every row
_FILLED = ("U", "X", "Y", "N", "K", "n", "thrust", "X_R", "Y_R")

# spellings accepted for each unit, compared after lower-casing and removing blanks, '·', '*' and '.'
_ALIASES = {
    "m/s": {"m/s", "ms^-1", "ms-1", "m/sec"},
    "rad/s": {"rad/s", "1/s", "s^-1", "s-1", "rads^-1", "rad/sec"},
    "1/s": {"1/s", "s^-1", "s-1", "hz", "rps", "rev/s"},
    "deg": {"deg", "°", "degree", "degrees"},
    "rad": {"rad", "radian", "radians"},
    "N": {"n", "newton", "newtons"},
    "N m": {"nm", "n-m", "newtonmetre", "newtonmeter"},
    "-": {"-", "", "1", "–", "—", "prime", "nondim", "dimensionless", "'", "′"},
}
_HEADER = re.compile(r"^\s*([^\[\]]*?)\s*(?:\[([^\[\]]*)\])?\s*$")

#: tolerances of the consistency of explicit state and descriptors (why: means of measured signals
#: differ a little from the set values; a sign or unit slip differs by far more)
BETA_TOLERANCE_DEG = 0.5
ANGLE_RELATIVE_TOLERANCE = 0.05
DELTA_TOLERANCE_DEG = 0.25
SPEED_TOLERANCE = 0.10
ANGLE_LIMIT_RAD = 1.2  # as in validate: beyond it a radian column most likely holds degrees
DEG_PER_RAD = 180.0 / math.pi


def _normalise(unit: str) -> str:
    return re.sub(r"[\s·*.]", "", unit.strip().lower())


def header_with_unit(name: str, prime: bool) -> str:
    """``name`` with its expected unit in brackets (``U [m/s]``; ``X [-]`` in a prime campaign)."""
    spec = STATIC_COLUMNS.get(name)
    if spec is None or spec[0] is None:
        return name
    return f"{name} [{spec[1] if prime else spec[0]}]"


def split_header(raw) -> tuple[str, str | None]:
    match = _HEADER.match(str(raw))
    if match is None:
        return str(raw).strip(), None
    return match.group(1), match.group(2)


def parse_header(headers, prime: bool, file) -> list[str]:
    """The column names of a static table's header, its bracketed units checked.

    Returns the names without units; raises CampaignError naming the header that is unreadable,
    repeated or carries a unit other than the expected one (deg/s where rad/s is expected, N in a
    prime campaign, kN for N, ...)."""
    names = []
    for raw in headers:
        match = _HEADER.match(str(raw))
        if match is None or not match.group(1):
            raise CampaignError(f"cannot read the header {str(raw)!r}", file=file, column=str(raw),
                                expected="a column name, optionally followed by its unit in brackets, e.g. 'U [m/s]'")
        name, unit = match.group(1), match.group(2)
        if name in names:
            raise CampaignError(f"column {name!r} appears twice", file=file, column=str(raw), expected="each column once")
        names.append(name)
        spec = STATIC_COLUMNS.get(name)
        if unit is None or spec is None:
            continue
        expected = spec[1] if prime else spec[0]
        if expected is None:
            if _normalise(unit) not in _ALIASES["-"]:
                raise CampaignError(f"unit [{unit}] on a column without one", file=file, column=str(raw),
                                    expected=f"no unit on {name!r}")
            continue
        if _normalise(unit) in _ALIASES[expected]:
            continue
        why = ""
        if prime and expected == "-":
            why = " — the campaign is prime (\"prime\": true in vessel.json), so this column holds the prime value"
        elif not prime and _normalise(unit) in _ALIASES["-"]:
            why = " — vessel.json does not say \"prime\": true, so this column is read in SI units"
        elif "deg" in _normalise(unit) and expected in ("rad/s", "rad"):
            why = " — convert degrees to radians (× π/180)"
        raise CampaignError(f"unit [{unit}] in the header {str(raw)!r}", file=file, column=str(raw),
                            expected=f"[{expected}]{why}")
    return names


def _numeric(table, column, file, row_offset, runs, required):
    raw = table[column]
    values = pd.to_numeric(raw, errors="coerce").to_numpy(dtype=float)
    blank = raw.isna().to_numpy() | (raw.astype(str).str.strip() == "").to_numpy()
    bad = (~blank & ~np.isfinite(values)) | (blank & required)
    if bad.any():
        i = int(np.flatnonzero(bad)[0])
        what = "empty" if blank[i] else f"not a finite number: {raw.iloc[i]!r}"
        raise CampaignError(what, file=file, row=i + row_offset, run=runs[i], column=column,
                            expected="a finite number" + ("" if required else " or blank"))
    return np.where(blank, np.nan, values)


def _ratio_hint(state, descriptor):
    """' — … looks like radians' when state/descriptor is the degree factor, else ''."""
    if descriptor == 0 or not np.isfinite(descriptor):
        return ""
    ratio = abs(state / descriptor)
    if 0.8 * DEG_PER_RAD <= ratio <= 1.25 * DEG_PER_RAD:
        return f" — the ratio is {ratio:.1f} ≈ 180/π: the degree column holds radians"
    if 0.8 / DEG_PER_RAD <= ratio <= 1.25 / DEG_PER_RAD:
        return f" — the ratio is 1/{1 / ratio:.1f} ≈ π/180: the radian column holds degrees"
    return ""


def static_runs_and_samples(table: pd.DataFrame, particulars, prime: bool, file, row_offset: int = 2):
    """Validate a static table (raw headers) and return ``(runs, samples, extra_columns, given)`` in SI.

    ``runs`` is indexed by run id with ``test_type``, ``U``, ``beta_deg``, ``delta_deg``/``phi_deg``
    (from the state where blank), ``note``, ``static`` = True and any extra columns; ``samples`` has one
    row per run (t = 0) with u, v, r (p, phi and K in 4 DOF), delta, the controls and the forces;
    ``given`` says which rows gave their state explicitly (for the plausibility checks).
    ``row_offset`` maps a 0-based row to the row named in messages (2: the file line of a CSV)."""
    names = parse_header(table.columns, prime, file)
    table = table.set_axis(names, axis=1)
    for column in _REQUIRED:
        if column not in names:
            raise CampaignError("missing column", file=file, column=column,
                                expected="columns run, test_type, U, X, Y, N (K in 4 DOF) and optional descriptors and state; "
                                         "units, if any, in brackets: 'X [N]'")
    if len(table) == 0:
        raise CampaignError("no runs", file=file, expected="one row of mean values per run")
    ids = []
    for i, value in enumerate(table["run"]):
        if not isinstance(value, str) or not value.strip():
            raise CampaignError("empty run id", file=file, row=i + row_offset, column="run", expected="a non-empty id")
        ids.append(value.strip())
    seen = {}
    for i, run_id in enumerate(ids):
        if run_id in seen:
            raise CampaignError(f"duplicate run id {run_id!r} (also in row {seen[run_id] + row_offset})", file=file,
                                row=i + row_offset, run=run_id, column="run", expected="unique run ids")
        seen[run_id] = i
    types = []
    for i, value in enumerate(table["test_type"]):
        kind = value.strip() if isinstance(value, str) else value
        if kind not in STATIC_TEST_TYPES:
            why = (f" ({kind} is a harmonic test: give its time series in runs.csv and timeseries.csv)"
                   if kind in TEST_TYPES else "")
            raise CampaignError(f"unknown static test type {value!r}{why}", file=file, row=i + row_offset, run=ids[i],
                                column="test_type", expected="one of " + ", ".join(STATIC_TEST_TYPES))
        types.append(kind)
    types = np.asarray(types, dtype=object)
    col = {}
    for name in names:
        if name in _TEXT or name not in STATIC_COLUMNS:
            continue
        col[name] = _numeric(table, name, file, row_offset, ids, required=name in _FILLED)
    U = col["U"]
    if np.any(U <= 0):
        i = int(np.flatnonzero(U <= 0)[0])
        raise CampaignError(f"U = {U[i]:g}", file=file, row=i + row_offset, run=ids[i], column="U",
                            expected="a positive carriage speed in m/s (dimensional also in a prime campaign)")
    n_rows = len(table)
    given = {name: col[name] if name in col else np.full(n_rows, np.nan) for name in STATIC_COLUMNS if name not in _TEXT}
    if prime:
        from shipid.units import PrimeSystem

        ps = PrimeSystem(particulars.L, particulars.rho)
        for name, (_, _, kind) in STATIC_COLUMNS.items():
            if kind is not None and name in col:
                given[name] = ps.from_prime(given[name], kind, U)

    def fail(i, column, message, expected):
        raise CampaignError(message, file=file, row=int(i) + row_offset, run=ids[int(i)], column=column, expected=expected)

    for name in ("phi", "delta"):
        big = np.abs(np.nan_to_num(given[name])) > ANGLE_LIMIT_RAD
        if big.any():
            i = np.flatnonzero(big)[0]
            fail(i, name, f"{given[name][i]:g} rad is implausible (degrees in a radian column?)",
                 f"radians, |{name}| <= {ANGLE_LIMIT_RAD} (or the {name}_deg column)")
    arm = (types == "rotating_arm") & np.isnan(given["r"])
    if arm.any():
        fail(np.flatnonzero(arm)[0], "r", "a rotating-arm run without its yaw rate",
             "r of the arm (rad/s; r' = rL/U in a prime campaign)")

    # state from the descriptors where not given (u = U cos β, v = −U sin β)
    beta = np.deg2rad(given["beta_deg"])
    has_beta = np.isfinite(beta)
    u_given, v_given = np.isfinite(given["u"]), np.isfinite(given["v"])
    u_from_v = np.sqrt(np.maximum(U**2 - np.nan_to_num(given["v"]) ** 2, 0.0))
    u = np.where(u_given, given["u"], np.where(has_beta, U * np.cos(np.nan_to_num(beta)), np.where(v_given, u_from_v, U)))
    v = np.where(v_given, given["v"], np.where(has_beta, -U * np.sin(np.nan_to_num(beta)), 0.0))
    explicit = u_given | v_given
    beta_state = np.degrees(np.arctan2(-v, u)) + 0.0  # + 0.0: no −0° for a run without drift
    tol = np.maximum(BETA_TOLERANCE_DEG, ANGLE_RELATIVE_TOLERANCE * np.abs(np.nan_to_num(given["beta_deg"])))
    difference = (beta_state - np.nan_to_num(given["beta_deg"]) + 180.0) % 360.0 - 180.0  # −180° is 180°
    off = explicit & has_beta & (np.abs(difference) > tol)
    if off.any():
        i = np.flatnonzero(off)[0]
        fail(i, "beta_deg", f"beta_deg = {given['beta_deg'][i]:g} but the row's u, v give β = atan2(−v, u) = "
             f"{beta_state[i]:.4g}°{_ratio_hint(beta_state[i], given['beta_deg'][i])}",
             "a drift angle in degrees agreeing with u, v (u = U cos β, v = −U sin β), or u, v blank")
    speed = np.hypot(u, v) / U
    off = explicit & ((speed < 1 - SPEED_TOLERANCE) | (speed > 1 + SPEED_TOLERANCE))
    if off.any():
        i = np.flatnonzero(off)[0]
        column = "u" if u_given[i] else "v"
        hint = (" — a prime campaign gives u' = u/U, v' = v/U" if prime else
                " — give u, v in m/s (or set \"prime\": true in vessel.json for u/U, v/U)")
        fail(i, column, f"the row's u, v give a speed of {speed[i] * U[i]:.4g} m/s but U = {U[i]:g} m/s{hint}",
             f"u, v with hypot(u, v) within {SPEED_TOLERANCE:.0%} of U")

    angles = {}
    for name, tol_deg in (("delta", DELTA_TOLERANCE_DEG), ("phi", DELTA_TOLERANCE_DEG)):
        deg = given[f"{name}_deg"]
        explicit_angle = np.isfinite(given[name])
        from_deg = np.deg2rad(deg)
        tol = np.deg2rad(np.maximum(tol_deg, ANGLE_RELATIVE_TOLERANCE * np.abs(np.nan_to_num(deg))))
        off = explicit_angle & np.isfinite(deg) & (np.abs(given[name] - np.nan_to_num(from_deg)) > tol)
        if off.any():
            i = np.flatnonzero(off)[0]
            fail(i, f"{name}_deg", f"{name}_deg = {deg[i]:g} but {name} = {given[name][i]:g} rad "
                 f"({np.degrees(given[name][i]):.4g}°){_ratio_hint(np.degrees(given[name][i]), deg[i])}",
                 f"{name}_deg in degrees equal to {name} in radians, or one of them blank")
        angles[name] = np.where(explicit_angle, given[name], np.nan_to_num(from_deg))
        angles[f"{name}_present"] = f"{name}" in col or f"{name}_deg" in col

    roll = "K" in col
    if not roll:
        for name in ("p", "phi"):
            if name in col and np.any(np.nan_to_num(col[name]) != 0):
                i = np.flatnonzero(np.nan_to_num(col[name]) != 0)[0]
                fail(i, "K", f"{name} is given but the table has no K column",
                     "a K column (4 DOF) with p, phi, or no p, phi (3 DOF)")

    samples = {"run": np.asarray(ids, dtype=object), "t": np.zeros(n_rows), "u": u, "v": v,
               "r": np.nan_to_num(given["r"])}
    if roll:
        samples["p"] = np.nan_to_num(given["p"])
        samples["phi"] = angles["phi"]
    if angles["delta_present"]:
        samples["delta"] = angles["delta"]
    for name in ("n", "thrust", "X_R", "Y_R", "X", "Y", "K", "N"):
        if name in col:
            samples[name] = given[name]
    samples = pd.DataFrame(samples)

    runs = pd.DataFrame({"test_type": types, "U": U}, index=pd.Index(ids, name="run"))
    runs["beta_deg"] = np.where(has_beta, given["beta_deg"], beta_state)
    if angles["delta_present"]:
        runs["delta_deg"] = np.where(np.isfinite(given["delta_deg"]), given["delta_deg"], np.degrees(angles["delta"]))
    if angles["phi_present"] or roll:
        runs["phi_deg"] = np.where(np.isfinite(given["phi_deg"]), given["phi_deg"], np.degrees(angles["phi"]))
    runs["note"] = table["note"].fillna("").astype(str).str.strip().to_numpy() if "note" in names else ""
    extra = [c for c in names if c not in STATIC_COLUMNS]
    for name in extra:
        values = table[name]
        numeric = pd.to_numeric(values, errors="coerce")
        runs[name] = (numeric if numeric.notna().sum() == values.notna().sum() else values).to_numpy()
    runs["static"] = True
    raw_state = {"u_given": u_given, "v_given": v_given, "delta_given": np.isfinite(given["delta"]),
                 "beta_deg": given["beta_deg"], "delta_deg": given["delta_deg"]}
    return runs, samples, tuple(extra), raw_state


def static_table(campaign, prime: bool = False, units: bool = True) -> pd.DataFrame:
    """The static runs of ``campaign`` as a static table (SI, or prime with ``prime=True``); headers
    carry their units in brackets unless ``units=False``.  Reading it back gives the same runs."""
    from shipid.units import PrimeSystem

    runs = campaign.runs.loc[campaign.static_runs]
    samples = campaign.samples.set_index("run").loc[list(runs.index)]
    out = {"run": list(runs.index), "test_type": runs["test_type"].to_numpy(), "U": runs["U"].to_numpy(dtype=float)}
    for name in ("beta_deg", "delta_deg", "phi_deg"):
        if name in runs.columns:
            out[name] = runs[name].to_numpy(dtype=float)
    if "note" in runs.columns:
        out["note"] = runs["note"].fillna("").astype(str).to_numpy()
    U = out["U"]
    ps = PrimeSystem(campaign.particulars.L, campaign.particulars.rho)
    for name in ("u", "v", "r", "p", "phi", "delta", "n", "thrust", "X_R", "Y_R", "X", "Y", "K", "N"):
        if name in samples.columns:
            values = samples[name].to_numpy(dtype=float)
            kind = STATIC_COLUMNS[name][2]
            out[name] = ps.to_prime(values, kind, U) if prime and kind is not None else values
    frame = pd.DataFrame(out)
    if units:
        frame.columns = [header_with_unit(c, prime) for c in frame.columns]
    return frame


def collapse_repeated_rows(samples: pd.DataFrame, runs: pd.DataFrame):
    """Collapse each time-series run whose rows are copies of one row (every column but ``t``) to that
    one row, and mark it ``static``: a static run typed as repeated samples must count once.

    ``samples`` must hold each run's rows together (as validation leaves them).  Returns
    ``(samples, runs, collapsed run ids)``."""
    if len(samples) == 0:
        return samples, runs, []
    run_values = samples["run"].to_numpy()
    boundaries = np.flatnonzero(run_values[1:] != run_values[:-1]) + 1
    starts = np.concatenate([[0], boundaries])
    lengths = np.diff(np.concatenate([starts, [len(samples)]]))
    first = np.repeat(starts, lengths)
    same = np.ones(len(samples), dtype=bool)
    for column in samples.columns:
        if column in ("run", "t"):
            continue
        values = samples[column].to_numpy()
        ref = values[first]
        equal = values == ref
        if values.dtype.kind in "fO":
            equal = equal | (pd.isna(values) & pd.isna(ref))
        same &= np.asarray(equal, dtype=bool)
    whole = np.logical_and.reduceat(same, starts) & (lengths > 1)
    if not whole.any():
        return samples, runs, []
    collapsed = [str(r) for r in run_values[starts[whole]]]
    keep = np.ones(len(samples), dtype=bool)
    keep[np.repeat(whole, lengths)] = False
    keep[starts[whole]] = True
    runs = runs.copy()
    runs.loc[collapsed, "static"] = True
    return samples.loc[keep].reset_index(drop=True), runs, collapsed
