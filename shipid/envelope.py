"""The validity envelope of a vessel file's model: what :meth:`shipid.vessel.Vessel.forces` warns about.

A vessel file records the ranges the fitting data covered (``envelope``: U in m/s, v' = v/U and r' = rL/U
prime, p in rad/s, φ and δ in rad) and whether the model is valid at low speed (U → 0).  Evaluating the
model beyond them is extrapolation: :class:`EnvelopeGuard` checks the inputs of every forces call and
issues one :class:`EnvelopeWarning` per call naming each quantity outside, its covered range, the
largest value seen and the fraction of samples outside.

What counts as outside (the tolerances absorb the scatter of a campaign's nominal settings):

- ``U``: U above U_max + 5 % of (U_max − U_min) (5 % of U_max for a campaign at one speed);
- ``low_speed``: U below U_min − the same tolerance, only for a model *not* valid at low speed (a
  Taylor expansion about U0): a model valid at low speed (the Lagrangian one) is meant to be used there;
- |v'|, |r'|, |p|, |φ|, |δ| beyond 110 % of the largest magnitude covered.  v' and r' are checked
  only on samples with U at least max(U_min − tolerance, 5 % of U_max): as U → 0 the prime ratios lose
  their meaning (r' = rL/U grows without bound at station keeping) and the speed check covers them;
- a quantity the data never varied (range [0, 0], e.g. φ and p of a 3-DOF campaign, δ without a
  rudder) is checked only when the model responds to it (probed once by a small step at U0).

Hot paths (DP and capability sweeps, the time integration) call forces many times: a guard says each
quantity once per vessel instance, and once every quantity has been said the check costs nothing.
``Vessel.forces(..., check_envelope=False)`` skips it (used for the vessel's own finite differences).
The check is vectorised and reuses the call's U (no square root or division on the fast path): on
10 000 rows it costs a few per cent of the cheapest model's forces call (benchmarks/bench_fit.py).
"""
from __future__ import annotations

import dataclasses
import warnings

import numpy as np

__all__ = ["EnvelopeWarning", "EnvelopeFinding", "EnvelopeGuard", "QUANTITIES", "U_TOLERANCE", "RANGE_TOLERANCE"]

#: what is checked, in the order reported: the envelope's keys, "U" for a speed above the range and
#: "low_speed" for one below it (a model not valid at low speed only)
QUANTITIES = ("U", "low_speed", "v_prime", "r_prime", "p", "phi", "delta")
U_TOLERANCE = 0.05         # of the covered speed range
RANGE_TOLERANCE = 0.10     # of the largest covered magnitude
_LOW_SPEED_FRACTION = 0.05  # of U_max: below it the prime ratios are not checked
_LABELS = {"U": ("speed U", "m/s"), "low_speed": ("speed U", "m/s"), "v_prime": ("drift |v'| = |v|/U", ""), "r_prime": ("yaw rate |r'| = |r|L/U", ""),
           "p": ("roll rate |p|", "rad/s"), "phi": ("heel |φ|", "rad"), "delta": ("rudder angle |δ|", "rad")}
# a step (rad/s or rad) that any model depending on the quantity answers with a change of force
_PROBE = {"p": 0.01, "phi": 0.05, "delta": 0.05}


class EnvelopeWarning(UserWarning):
    """Forces were evaluated outside the validity envelope of the fitting data (the model is extrapolated).

    ``findings`` holds one :class:`EnvelopeFinding` per quantity outside.
    """

    def __init__(self, message: str, findings=()):
        super().__init__(message)
        self.findings = tuple(findings)


@dataclasses.dataclass(frozen=True)
class EnvelopeFinding:
    """One quantity outside: ``quantity`` (one of :data:`QUANTITIES`), ``side`` ("above" or "below"), the covered
    ``low``/``high`` (for |x| quantities: 0 and the largest magnitude), the allowed ``limit`` (tolerance
    included), the ``worst`` value seen and the ``fraction`` of the checked samples outside (0..1).
    Units: m/s for U and p (rad/s), rad for φ and δ, none for v' and r'."""

    quantity: str
    side: str
    low: float
    high: float
    limit: float
    worst: float
    fraction: float
    samples: int

    def describe(self) -> str:
        label, unit = _LABELS[self.quantity]
        unit = f" {unit}" if unit else ""
        deg = (lambda x: f" ({np.rad2deg(x):.3g}°)") if self.quantity in ("phi", "delta") else (lambda x: "")
        share = f"{100 * self.fraction:.3g} % of {self.samples} samples"
        if self.quantity == "low_speed":
            return (f"{label} down to {self.worst:.4g}{unit}, below the fitting data's lowest {self.low:.4g}{unit} "
                    f"(less 5 % of the range) and the model is not valid at low speed (U → 0), in {share}")
        if self.quantity == "U":
            return (f"{label} up to {self.worst:.4g}{unit}, beyond the fitting data's {self.low:.4g} to "
                    f"{self.high:.4g}{unit} (plus 5 % of the range), in {share}")
        covered = "never varied by the fitting data (range 0)" if self.high == 0 else \
            f"beyond the fitting data's {self.high:.4g}{unit}{deg(self.high)} (plus 10 %)"
        return f"{label} up to {self.worst:.4g}{unit}{deg(self.worst)}, {covered}, in {share}"


def _covered(envelope: dict, key: str):
    rng = envelope.get(key)
    if not isinstance(rng, (list, tuple)) or len(rng) != 2 or rng[0] is None or rng[1] is None:
        return None
    lo, hi = float(rng[0]), float(rng[1])
    return (lo, hi) if np.isfinite(lo) and np.isfinite(hi) else None


def _compact(x):
    """``x`` as a float array without the repeats of a broadcast (a scalar φ broadcast to n rows is one value)."""
    x = np.asarray(x, dtype=float)
    while x.ndim and x.strides and x.strides[0] == 0:
        x = x[0]
    return x.reshape(-1)


class EnvelopeGuard:
    """Checks the inputs of a vessel's forces calls and says each quantity outside once (per instance)."""

    __slots__ = ("warned", "_responds")

    def __init__(self):
        self.warned = set()       # quantities already said
        self._responds = {}       # quantity -> whether the model's forces depend on it (probed once)

    def check(self, vessel, k, phi, delta, stacklevel: int = 3) -> list:
        """Warn (one :class:`EnvelopeWarning`) about the quantities of Kinematics ``k`` (with the raw
        ``phi`` and ``delta`` arguments, rad, None for zero) outside ``vessel``'s envelope that were not
        said before; returns the new findings."""
        if len(self.warned) >= len(QUANTITIES) or not vessel.envelope:
            return []
        found = self.findings(vessel, k, phi, delta, skip=self.warned)
        if found:
            self.warned.update(f.quantity for f in found)
            where = f" ({vessel.source})" if vessel.source else ""
            text = (f"vessel '{vessel.name}'{where}: forces evaluated outside the validity envelope of the fitting "
                    f"data, where the model is extrapolated: " + "; ".join(f.describe() for f in found) +
                    ". Said once per vessel and quantity; Vessel.forces(..., check_envelope=False) skips the check.")
            warnings.warn(EnvelopeWarning(text, found), stacklevel=stacklevel)
        return found

    def findings(self, vessel, k, phi, delta, skip=()) -> list:
        """The quantities outside the envelope (a list of :class:`EnvelopeFinding`), none of ``skip``.

        ``k`` is the :class:`~shipid.models.base.Kinematics` of the call (its U = √(u² + v²), m/s, is reused)."""
        env = vessel.envelope or {}
        out = []
        U = k.U
        n = int(U.size)
        if n == 0:
            return out
        U_min, U_max = float(np.min(U)), float(np.max(U))
        U_rng = _covered(env, "U")
        U_prime = 0.0
        if U_rng is not None:
            lo, hi = U_rng
            tol = U_TOLERANCE * ((hi - lo) if hi > lo else abs(hi))
            U_prime = max(lo - tol, _LOW_SPEED_FRACTION * hi, 0.0)
            if "U" not in skip and U_max > hi + tol:
                out.append(EnvelopeFinding("U", "above", lo, hi, hi + tol, U_max, float(np.mean(U > hi + tol)), n))
            if "low_speed" not in skip and not vessel.valid_at_low_speed and U_min < lo - tol:
                out.append(EnvelopeFinding("low_speed", "below", lo, hi, lo - tol, U_min, float(np.mean(U < lo - tol)), n))
        L = float(vessel.particulars.L)
        values = {"v_prime": (k.v, 1.0), "r_prime": (k.r, L), "p": (k.p, None), "phi": (phi, None), "delta": (delta, None)}
        # the prime ratios are checked on the samples fast enough for them (all of them, usually: no mask then)
        keep = None if U_min >= U_prime and U_min > 0 else (U >= U_prime) & (U > 0)
        for key, (x, scale) in values.items():
            rng = _covered(env, key)
            if key in skip or rng is None or x is None:
                continue
            cover = max(abs(rng[0]), abs(rng[1]))
            if cover == 0 and not self._depends(vessel, key):
                continue
            limit = (1.0 + RANGE_TOLERANCE) * cover + 1e-12
            a = np.abs(x if scale is not None else _compact(x))
            if a.size == 0:
                continue
            if scale is None:
                if np.max(a) > limit:
                    out.append(EnvelopeFinding(key, "above", 0.0, cover, limit, float(np.nanmax(a)),
                                               float(np.mean(a > limit)), n))
                continue
            # |x| scale / U ≤ limit for every sample when max|x| scale ≤ limit min U: no per-sample ratio needed
            if keep is None and np.max(a) * scale <= limit * U_min:
                continue
            outside = a * scale > limit * U
            if keep is not None:
                outside &= keep
            if outside.any():
                kept = slice(None) if keep is None else keep
                ratio = a[kept] * scale / U[kept]
                m = int(ratio.size)
                out.append(EnvelopeFinding(key, "above", 0.0, cover, limit, float(np.nanmax(ratio)),
                                           float(np.count_nonzero(outside) / max(m, 1)), m))
        return out

    def _depends(self, vessel, key: str) -> bool:
        """Whether the model's forces change with ``key`` (p, phi or delta), probed once at straight running."""
        if key not in self._responds:
            U = vessel.particulars.U0 or (_covered(vessel.envelope, "U") or (1.0, 1.0))[1] or 1.0
            nu = np.array([float(U), 0.0, 0.0, 0.0])
            step = _PROBE.get(key)
            if step is None:
                self._responds[key] = True
            else:
                base = vessel.forces(nu, check_envelope=False)
                if key == "p":
                    moved = vessel.forces(nu + np.array([0.0, 0.0, step, 0.0]), check_envelope=False)
                else:
                    moved = vessel.forces(nu, check_envelope=False, **{key: step})
                scale = max(float(np.max(np.abs(base))), 1.0)
                self._responds[key] = bool(np.max(np.abs(moved - base)) > 1e-12 * scale)
        return self._responds[key]
