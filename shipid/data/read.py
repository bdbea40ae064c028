"""Reading campaigns: a folder (vessel.json, runs.csv, timeseries.csv) or one HDF5 file.

Both forms go through one validation (:mod:`shipid.data.validate`), so a mistake gets the same typed
:class:`~shipid.errors.CampaignError` naming the file, run or row, column and what was expected.
"""
from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pandas as pd

from shipid.data.campaign import Campaign, hash_bytes
from shipid.data.derivatives import derive_accelerations
from shipid.data.validate import (
    SourceLabels,
    validate_particulars,
    validate_runs,
    validate_samples,
)
from shipid.errors import CampaignError

__all__ = ["read_campaign"]

HDF5_SUFFIXES = (".h5", ".hdf5", ".hdf")


def read_campaign(path, derive: str = "auto") -> Campaign:
    """Read and validate a campaign.

    Parameters
    ----------
    path : a campaign folder or an HDF5 file (``.h5``/``.hdf5``).
    derive : how to obtain missing accelerations: ``"auto"`` (harmonic fit for harmonic PMM runs,
        Savitzky-Golay otherwise), ``"harmonic"``, ``"savgol"``.
    """
    path = Path(path)
    if not path.exists():
        raise CampaignError("no such file or folder", file=path, expected="a campaign folder or an HDF5 file")
    if path.is_dir():
        meta, runs, samples, labels, digest = _read_folder(path)
    elif path.suffix.lower() in HDF5_SUFFIXES:
        meta, runs, samples, labels, digest = _read_hdf5(path)
    else:
        raise CampaignError("not a campaign", file=path, expected="a folder with vessel.json, runs.csv, timeseries.csv, or a .h5 file")
    return build_campaign(meta, runs, samples, labels, source=str(path), content_hash=digest, derive=derive)


def build_campaign(meta: dict, runs: pd.DataFrame, samples: pd.DataFrame, labels: SourceLabels,
                   source: str = "", content_hash: str = "", derive: str = "auto") -> Campaign:
    """Validate raw tables and turn them into a :class:`Campaign` in SI units."""
    particulars, flags = validate_particulars(meta, labels)
    runs = validate_runs(runs, labels)
    samples = validate_samples(samples, runs, labels, prime=flags["prime"])
    if flags["prime"]:
        samples = _prime_to_si(samples, runs, particulars)
    samples, accel_source = derive_accelerations(samples, runs, method=derive)
    if flags["forces_include_inertia"]:
        samples = _remove_rigid_body_inertia(samples, particulars)
    from shipid.data.validate import KNOWN_SAMPLE_COLUMNS

    ignored = tuple(c for c in samples.columns if c not in KNOWN_SAMPLE_COLUMNS)
    return Campaign(
        ignored_columns=ignored,
        particulars=particulars,
        runs=runs,
        samples=samples,
        acceleration_source=accel_source,
        source=source,
        content_hash=content_hash,
        forces_included_inertia=flags["forces_include_inertia"],
    )


def _read_folder(folder: Path):
    files = {name: folder / name for name in ("vessel.json", "runs.csv", "timeseries.csv")}
    for name, file in files.items():
        if not file.is_file():
            raise CampaignError(f"missing {name}", file=file, expected="vessel.json, runs.csv and timeseries.csv in the folder")
    raw = {name: file.read_bytes() for name, file in files.items()}
    try:
        meta = json.loads(raw["vessel.json"].decode("utf-8"))
    except (UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise CampaignError(f"not valid JSON: {exc}", file=files["vessel.json"], expected="a JSON object") from None
    runs = _read_csv(files["runs.csv"], dtype={"run": str, "test_type": str, "note": str})
    samples = _read_csv(files["timeseries.csv"], dtype={"run": str})
    labels = SourceLabels(vessel=str(files["vessel.json"]), runs=str(files["runs.csv"]),
                          samples=str(files["timeseries.csv"]), row_offset=2)
    return meta, runs, samples, labels, hash_bytes(raw[k] for k in sorted(raw))


def _read_csv(file: Path, dtype: dict) -> pd.DataFrame:
    import warnings

    try:
        with warnings.catch_warnings():
            # a row with more fields than the header: pandas would drop the extra values with a warning
            warnings.simplefilter("error", pd.errors.ParserWarning)
            # index_col=False: such a row must not shift every column to the right either
            frame = pd.read_csv(file, dtype=dtype, skipinitialspace=True, engine="c", index_col=False)
    except pd.errors.EmptyDataError:
        raise CampaignError("the file is empty", file=file, expected="a CSV file with a header row") from None
    except (pd.errors.ParserWarning, pd.errors.ParserError) as exc:
        if isinstance(exc, pd.errors.ParserError) and "Expected" not in str(exc):
            raise CampaignError(f"cannot parse CSV: {str(exc).strip().splitlines()[0]}", file=file,
                                expected="comma-separated values with a header row") from None
        line, fields, header = _ragged_line(file)
        raise CampaignError(f"{fields} fields where the header has {header}", file=file, row=line,
                            expected="the same number of comma-separated fields in every row") from None
    except (UnicodeDecodeError, ValueError) as exc:
        message = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
        raise CampaignError(f"cannot parse CSV: {message}", file=file, expected="comma-separated values with a header row") from None
    frame.columns = [str(c).strip() for c in frame.columns]
    return frame


def _ragged_line(file: Path):
    """(line number, fields, header fields) of the first row whose field count differs from the header's."""
    import csv

    with open(file, newline="", encoding="utf-8", errors="replace") as handle:
        rows = csv.reader(handle)
        header = len(next(rows, []))
        for number, row in enumerate(rows, start=2):
            if row and len(row) != header:
                return number, len(row), header
    return None, header, header


def _read_hdf5(file: Path):
    import h5py

    raw = file.read_bytes()
    try:
        with h5py.File(file, "r") as h5:
            meta = {}
            for key, value in h5.attrs.items():
                if isinstance(value, bytes):
                    value = value.decode("utf-8")
                if isinstance(value, np.generic):
                    value = value.item()
                if isinstance(value, str) and value.startswith("{") and key == "hull":
                    try:
                        value = json.loads(value)
                    except json.JSONDecodeError:
                        raise CampaignError("attribute is not valid JSON", file=file, column="hull", expected="a JSON object") from None
                meta[key] = value
            if "runs" not in h5 or not isinstance(h5["runs"], h5py.Group):
                raise CampaignError("missing group 'runs'", file=file, expected="a group 'runs' with one dataset per column")
            columns = {name: _h5_column(ds) for name, ds in h5["runs"].items()}
            if len({len(v) for v in columns.values()}) > 1:
                raise CampaignError("the run table's columns have different lengths", file=file, column="runs",
                                    expected="one dataset per column, all of the same length")
            runs = pd.DataFrame(columns)
            if "timeseries" not in h5 or not isinstance(h5["timeseries"], h5py.Group):
                raise CampaignError("missing group 'timeseries'", file=file, expected="a group 'timeseries' with one group per run")
            frames = []
            for run_id, group in h5["timeseries"].items():
                if not isinstance(group, h5py.Group):
                    raise CampaignError("not a group", file=file, run=run_id, expected="one group per run with one dataset per column")
                columns = {name: _h5_column(ds) for name, ds in group.items()}
                lengths = {len(v) for v in columns.values()}
                if len(lengths) > 1:
                    raise CampaignError("columns of different lengths", file=file, run=run_id, expected="equal-length datasets")
                frame = pd.DataFrame(columns)
                frame.insert(0, "run", run_id)
                frames.append(frame)
    except OSError as exc:
        raise CampaignError(f"not a readable HDF5 file ({exc})", file=file, expected="an HDF5 campaign") from None
    samples = pd.concat(frames, ignore_index=True) if frames else pd.DataFrame(columns=["run"])
    if "run" in runs.columns:
        runs["run"] = runs["run"].astype(str)
    labels = SourceLabels(vessel=f"{file}:/ (attributes)", runs=f"{file}:/runs", samples=f"{file}:/timeseries", row_offset=0)
    return meta, runs, samples, labels, hash_bytes([raw])


def _h5_column(ds):
    data = ds[()]
    if data.dtype.kind in ("S", "O"):
        return np.array([x.decode("utf-8") if isinstance(x, bytes) else str(x) for x in np.atleast_1d(data)], dtype=object)
    return np.atleast_1d(data)


def _prime_to_si(samples: pd.DataFrame, runs: pd.DataFrame, part) -> pd.DataFrame:
    from shipid.units import PrimeSystem

    ps = PrimeSystem(part.L, part.rho)
    U = runs["U"].reindex(samples["run"]).to_numpy()
    kinds = {
        "u": "velocity", "v": "velocity", "p": "angular_velocity", "r": "angular_velocity",
        "udot": "acceleration", "vdot": "acceleration", "pdot": "angular_acceleration", "rdot": "angular_acceleration",
        "X": "force", "Y": "force", "K": "moment", "N": "moment", "thrust": "force", "X_R": "force", "Y_R": "force",
        "t": "time",
    }
    out = samples.copy()
    for column, kind in kinds.items():
        if column in out.columns:
            out[column] = ps.from_prime(out[column].to_numpy(), kind, U)
    if "n" in out.columns:  # n' = n L / U
        out["n"] = out["n"].to_numpy() * U / part.L
    return out


def _remove_rigid_body_inertia(samples: pd.DataFrame, part) -> pd.DataFrame:
    """Forces measured with the rigid-body inertia in them, in the water-on-hull sign convention:
    the dynamometer between the PMM and the model reads F = τ_H − (M_RB ν̇ + C_RB(ν) ν) (Newton:
    M_RB ν̇ + C_RB ν = τ_H + F_PMM, and the gauge reports −F_PMM), so an in-air run reads
    −(M_RB ν̇ + C_RB ν).  The hydrodynamic force is τ_H = F + M_RB ν̇ + C_RB(ν) ν."""
    from shipid.kinetics import inertial_force, rigid_body_inertia_matrix

    M = rigid_body_inertia_matrix(part.mass, part.Ix, part.Iz, part.xG, part.zG)
    col = {c: samples[c].to_numpy() if c in samples.columns else np.zeros(len(samples))
           for c in ("u", "v", "p", "r", "udot", "vdot", "pdot", "rdot")}
    X, Y, K, N = inertial_force(M, col["u"], col["v"], col["p"], col["r"], col["udot"], col["vdot"], col["pdot"], col["rdot"])
    out = samples.copy()
    for name, value in (("X", X), ("Y", Y), ("K", K), ("N", N)):
        if name in out.columns:
            out[name] = out[name].to_numpy() + value
    return out
