"""First-order (wave-frequency) motion of a station-keeping vessel from response amplitude operators.

Conventions
-----------
* Waves come FROM ``rel_direction`` β (rad) relative to the bow, clockwise: 0 = head seas, π/2 = from
  starboard (DESIGN.md §2).  They travel towards β + π, i.e. along −(cos β, sin β) in the body frame.
* The elevation at the body origin is ζ(t) = Σ_j A_j cos(θ_j), θ_j = ω_j t + ε_j
  (:class:`~shipid.environment.seastate.WaveComponents`).
* An RAO is a complex transfer H_d(ω, β) per DOF d, per metre of wave amplitude (m/m for surge and
  sway, rad/m for yaw and roll), in the body frame (x forward, y to starboard, yaw positive bow to
  starboard, roll positive starboard down).  The response is a *phase lead* on the crest at the origin::

      x_d(t) = Σ_j A_j |H_d(ω_j, β)| cos(θ_j + arg H_d(ω_j, β)) = Re Σ_j A_j H_d e^{iθ_j}.

  (Tools that quote a phase lag: load the table with ``phase="lag"``.)

Mirror symmetry of a port/starboard-symmetric hull: H_surge(−β) = H_surge(β); sway, yaw and roll
change sign.  :class:`RAOTable` uses it to complete tables given for 0–180° only.
"""
from __future__ import annotations

import csv
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from shipid.environment.harmonics import harmonic_sums
from shipid.errors import InputError

__all__ = ["RAOTable", "SimpleRAO", "load_rao_table", "wave_frequency_motion", "DOFS", "MIRROR_SIGN"]

DOFS = ("surge", "sway", "yaw", "roll")
MIRROR_SIGN = {"surge": 1.0, "sway": -1.0, "yaw": -1.0, "roll": -1.0}
_TWO_PI = 2.0 * np.pi


class RAOTable:
    """Tabulated RAOs on a grid of ω (rad/s) × direction (rad, coming from, clockwise from the bow).

    ``amplitude`` and ``phase`` have shape (n_omega, n_direction, n_dof): amplitude per metre of wave
    amplitude (m/m, rad/m), phase lead in rad.  ``dofs`` names the last axis, surge, sway, yaw first
    and optionally roll.  Directions are taken modulo 2π; a table whose directions all lie in [0, π]
    is mirrored to the port side (``mirror=True``).

    Interpolation (:meth:`transfer`): linear in the complex value H = amplitude·e^{i·phase}, in ω
    (end values held outside the tabulated ω range, so give a table that covers the sea) and
    periodically in direction.
    """

    def __init__(self, omega, direction, amplitude, phase, dofs=DOFS[:3], mirror: bool = True):
        omega = np.asarray(omega, dtype=float).reshape(-1)
        direction = np.mod(np.asarray(direction, dtype=float).reshape(-1), _TWO_PI)
        amplitude = np.asarray(amplitude, dtype=float)
        phase = np.asarray(phase, dtype=float)
        dofs = tuple(dofs)
        if dofs not in (DOFS[:3], DOFS):
            raise ValueError(f"dofs must be {DOFS[:3]} or {DOFS}, got {dofs}")
        shape = (omega.size, direction.size, len(dofs))
        if amplitude.shape != shape or phase.shape != shape:
            raise ValueError(f"amplitude and phase must have shape {shape}, got {amplitude.shape}, {phase.shape}")
        if omega.size < 2 or np.any(np.diff(omega) <= 0) or omega[0] <= 0:
            raise ValueError("RAO frequencies must be > 0 rad/s, increasing, at least two")
        values = amplitude * np.exp(1j * phase)
        if mirror and np.all(direction <= np.pi + 1e-9):
            inner = (direction > 1e-9) & (direction < np.pi - 1e-9)
            sign = np.array([MIRROR_SIGN[d] for d in dofs])
            direction = np.concatenate([direction, _TWO_PI - direction[inner]])
            values = np.concatenate([values, values[:, inner, :] * sign], axis=1)
        order = np.argsort(direction)
        direction, values = direction[order], values[:, order, :]
        if np.any(np.diff(direction) <= 1e-12):
            raise ValueError("RAO directions must be distinct (modulo 360°)")
        self.omega = omega
        self.direction = direction
        self.values = values
        self.dofs = dofs

    def transfer(self, omega, rel_direction: float) -> np.ndarray:
        """Complex H (n, n_dof) at frequencies ``omega`` (n,) rad/s for waves from ``rel_direction`` (rad)."""
        omega = np.asarray(omega, dtype=float).reshape(-1)
        beta = float(np.mod(rel_direction, _TWO_PI))
        d = self.direction
        if d.size == 1:
            if abs(np.angle(np.exp(1j * (beta - d[0])))) > 1e-9:
                raise ValueError(f"this RAO table holds only direction {np.degrees(d[0]):g}°; "
                                 f"it cannot give {np.degrees(beta):g}°")
            i0 = i1 = 0
            w = 0.0
        else:
            i1 = int(np.searchsorted(d, beta, side="right")) % d.size
            i0 = (i1 - 1) % d.size
            span = np.mod(d[i1] - d[i0], _TWO_PI)
            w = np.mod(beta - d[i0], _TWO_PI) / span
        out = np.empty((omega.size, len(self.dofs)), dtype=complex)
        for k in range(len(self.dofs)):
            col = (1.0 - w) * self.values[:, i0, k] + w * self.values[:, i1, k]
            out[:, k] = np.interp(omega, self.omega, col.real) + 1j * np.interp(omega, self.omega, col.imag)
        return out


@dataclass(frozen=True)
class SimpleRAO:
    """A simple, documented RAO model for surge, sway and yaw when no RAO table exists.

    Model: the hull is a box L × B × T (m) that follows the wave particle motion averaged over its
    volume (G.I. Taylor's long-wave limit: Froude–Krylov plus diffraction force (ρ∇ + a)·u̇_fluid
    against the inertia (m + a) with m = ρ∇, so the body moves as the water).  Deep water,
    k = ω²/g (rad/m).  The horizontal particle displacement of a wave from β is
    −(cos β, sin β)·Re(−i ζ e^{kz}): a quarter period behind the elevation, along the travel
    direction, so at a crest the hull moves with the wave (head seas: along −x).  Averaging e^{i k·r}
    over the box gives

        G(ω, β) = sinc(k L cos β / 2) · sinc(k B sin β / 2) · (1 − e^{−kT})/(kT),  sinc u = sin u / u,

        H_surge = i cos β · G                                   (m/m)
        H_sway  = i sin β · G                                   (m/m)
        H_yaw   = −(L / (2 r_z²)) · g(u) · sin β · sinc(k B sin β / 2) · (1 − e^{−kT})/(kT)   (rad/m)
                  with u = k L cos β / 2,  g(u) = (sin u − u cos u)/u²,

    where the yaw is the lengthwise slope of the sway displacement (the moment ∫ x ξ_y dx over
    the hull divided by the yaw inertia ρ∇ r_z²).  r_z (m) defaults to L/√12, the box of water; for a
    ship with r_zz ≈ 0.25 L plus added inertia give your own.  Long waves: |H_surge| → |cos β|,
    |H_sway| → |sin β|, H_yaw → −k sin β cos β (the wave slope along the hull).

    Limits, honestly: no radiation damping and no frequency dependence of added mass (fine for these
    mass-controlled DOFs, which have no restoring and hence no wave-frequency resonance); no
    roll–sway–yaw coupling (no roll at all); a box, not a hull form — short-wave side lobes of the
    sinc are those of a box; no forward speed, deep water only.  Expect the right magnitude and
    phase for λ ≳ L and the right trend (falling off) for shorter waves, not design-grade RAOs.
    """

    L: float
    B: float
    T: float
    r_z: float | None = None
    g: float = 9.81
    dofs = DOFS[:3]

    def __post_init__(self):
        for name in ("L", "B", "T", "g"):
            value = float(getattr(self, name))
            if not (np.isfinite(value) and value > 0.0):
                raise ValueError(f"SimpleRAO: {name} must be > 0, got {getattr(self, name)!r}")
        if self.r_z is not None and not float(self.r_z) > 0.0:
            raise ValueError(f"SimpleRAO: r_z must be > 0 m, got {self.r_z!r}")

    def transfer(self, omega, rel_direction: float) -> np.ndarray:
        """Complex H (n, 3) [surge m/m, sway m/m, yaw rad/m] at ``omega`` (n,) rad/s, waves from β (rad)."""
        omega = np.asarray(omega, dtype=float).reshape(-1)
        beta = float(rel_direction)
        cb, sb = math.cos(beta), math.sin(beta)
        k = omega ** 2 / self.g
        kt = k * self.T
        depth = np.where(kt > 1e-8, -np.expm1(-kt) / np.where(kt > 1e-8, kt, 1.0), 1.0 - 0.5 * kt)
        u = 0.5 * k * self.L * cb
        beam = np.sinc(0.5 * k * self.B * sb / np.pi)   # numpy's sinc is sin(πx)/(πx)
        lengthwise = np.sinc(u / np.pi)
        g_u = _slope_kernel(u)
        r_z2 = self.L ** 2 / 12.0 if self.r_z is None else float(self.r_z) ** 2
        out = np.empty((omega.size, 3), dtype=complex)
        G = lengthwise * beam * depth
        out[:, 0] = 1j * cb * G
        out[:, 1] = 1j * sb * G
        out[:, 2] = -(self.L / (2.0 * r_z2)) * g_u * sb * beam * depth
        return out


def _slope_kernel(u):
    """(sin u − u cos u)/u², odd, ≈ u/3 − u³/30 near 0 where the closed form cancels."""
    u = np.asarray(u, dtype=float)
    small = np.abs(u) < 1e-3
    safe = np.where(small, 1.0, u)
    return np.where(small, u / 3.0 - u ** 3 / 30.0, (np.sin(safe) - safe * np.cos(safe)) / safe ** 2)


def wave_frequency_motion(components, rao, rel_direction: float, t) -> np.ndarray:
    """Body-frame wave-frequency displacement at times ``t`` (s): shape ``t.shape + (n_dof,)``.

    Columns: surge (m), sway (m), yaw (rad) and, when the RAO has it, roll (rad).  ``components``: a
    :class:`~shipid.environment.seastate.WaveComponents`; ``rao``: :class:`RAOTable`,
    :class:`SimpleRAO` or anything with ``transfer(omega, rel_direction) -> (n, n_dof)`` complex;
    ``rel_direction``: where the waves come from relative to the bow, clockwise (rad), held constant.
    """
    H = np.asarray(rao.transfer(components.omega, rel_direction), dtype=complex)
    if H.ndim != 2 or H.shape[0] != components.n:
        raise ValueError(f"RAO transfer must have shape ({components.n}, n_dof), got {H.shape}")
    k = H.shape[1]
    aH = components.amplitude[:, None] * H
    c, s = harmonic_sums(t, components.omega, components.phase, np.hstack([aH.real, aH.imag]))
    # Re(a H e^{iθ}) = Re(aH) cos θ − Im(aH) sin θ
    return c[..., :k] - s[..., k:]


# --- CSV loader ----------------------------------------------------------------------------------

_REQUIRED = ("omega", "direction_deg", "surge_amp", "surge_phase_deg", "sway_amp", "sway_phase_deg",
             "yaw_amp", "yaw_phase_deg")
_ROLL = ("roll_amp", "roll_phase_deg")


def load_rao_table(path, *, phase: str = "lead", mirror: bool = True) -> RAOTable:
    """Read an RAO table from a plain CSV file (comma-separated, one header row).

    Columns: ``omega`` (rad/s, > 0), ``direction_deg`` (waves coming FROM, relative to the bow,
    clockwise, degrees), and for surge, sway, yaw (optionally roll) ``<dof>_amp`` (m/m, or rad/m for
    yaw and roll; ≥ 0) and ``<dof>_phase_deg`` (degrees, a lead on the crest at the body origin;
    ``phase="lag"`` flips it).  Other columns are ignored.  One row per (omega, direction_deg) pair,
    all pairs present; 360° duplicating 0° is accepted when its values are equal.  Directions only in
    0–180° are mirrored to port (:class:`RAOTable`).  Bad input raises :class:`InputError` naming
    the file, row (file line) and column.
    """
    path = Path(path)
    if phase not in ("lead", "lag"):
        raise ValueError(f"phase must be 'lead' or 'lag', got {phase!r}")
    try:
        with path.open(newline="", encoding="utf-8-sig") as handle:
            lines = list(csv.reader(handle))
    except OSError as exc:
        raise InputError(f"cannot read the RAO table: {exc.strerror or exc}", file=path,
                         expected="a readable CSV file") from None
    except (UnicodeDecodeError, csv.Error) as exc:
        raise InputError(f"not a text CSV file: {exc}", file=path, expected="comma-separated UTF-8 text") from None
    if not lines or not any(cell.strip() for cell in lines[0]):
        raise InputError("the file is empty", file=path, expected="a header row: " + ", ".join(_REQUIRED))
    header = [cell.strip().lower() for cell in lines[0]]
    for name in _REQUIRED:
        if name not in header:
            raise InputError("missing column", file=path, column=name,
                             expected="columns " + ", ".join(_REQUIRED) + " [, " + ", ".join(_ROLL) + "]")
    has_roll = [name in header for name in _ROLL]
    if any(has_roll) and not all(has_roll):
        missing = _ROLL[has_roll.index(False)]
        raise InputError("roll needs both amplitude and phase", file=path, column=missing,
                         expected="both roll_amp and roll_phase_deg, or neither")
    dofs = DOFS if all(has_roll) else DOFS[:3]
    columns = ["omega", "direction_deg"] + [f"{d}_{part}" for d in dofs for part in ("amp", "phase_deg")]
    index = {name: header.index(name) for name in columns}
    records = []
    for line_no, row in enumerate(lines[1:], start=2):
        if not any(cell.strip() for cell in row):
            continue
        if len(row) != len(header):
            raise InputError(f"{len(row)} fields where the header has {len(header)}", file=path, row=line_no,
                             expected="the same number of comma-separated fields in every row")
        values = []
        for name in columns:
            text = row[index[name]].strip()
            try:
                value = float(text)
            except ValueError:
                value = math.nan
            if not math.isfinite(value):
                raise InputError(f"'{text}' is not a number", file=path, row=line_no, column=name,
                                 expected="a finite number")
            values.append(value)
        if values[0] <= 0.0:
            raise InputError(f"omega = {values[0]:g}", file=path, row=line_no, column="omega",
                             expected="a frequency > 0 rad/s")
        for j, name in enumerate(columns):
            if name.endswith("_amp") and values[j] < 0.0:
                raise InputError(f"{name} = {values[j]:g}", file=path, row=line_no, column=name,
                                 expected="an amplitude >= 0 (per metre of wave amplitude)")
        records.append((line_no, values))
    if not records:
        raise InputError("no data rows", file=path, expected="one row per (omega, direction_deg) pair")
    return _grid(path, records, columns, dofs, phase, mirror)


def _grid(path, records, columns, dofs, phase, mirror) -> RAOTable:
    cells = {}
    for line_no, values in records:
        w, deg = values[0], float(np.mod(values[1], 360.0))
        key = (w, deg)
        if key in cells:
            first_row, first_deg, first_values = cells[key]
            if first_deg != values[1] and first_values == values[2:]:
                continue  # e.g. 360° repeating 0° with equal values
            raise InputError(f"a second row for omega = {w:g}, direction_deg = {values[1]:g} (first on row "
                             f"{first_row}; directions are taken modulo 360°)", file=path, row=line_no,
                             column="direction_deg", expected="one row per (omega, direction_deg) pair")
        cells[key] = (line_no, values[1], values[2:])
    omegas = sorted({w for w, _ in cells})
    degs = sorted({d for _, d in cells})
    if len(omegas) < 2:
        raise InputError(f"only {len(omegas)} distinct omega", file=path, column="omega",
                         expected="at least two frequencies")
    for w in omegas:
        for d in degs:
            if (w, d) not in cells:
                raise InputError(f"no row for omega = {w:g}, direction_deg = {d:g}", file=path,
                                 column="direction_deg", expected="one row for every (omega, direction_deg) pair")
    data = np.array([[cells[(w, d)][2] for d in degs] for w in omegas])   # (nw, nd, 2·ndof)
    amplitude = data[..., 0::2]
    phase_rad = np.radians(data[..., 1::2]) * (1.0 if phase == "lead" else -1.0)
    return RAOTable(omegas, np.radians(degs), amplitude, phase_rad, dofs=dofs, mirror=mirror)
