"""Writing campaigns (CSV folder or HDF5), atomically.  Used by the sample-data generator and the tests.

Both writers take the time-series form (``runs``, ``samples``), the static table (``static``: one row
of mean values per run, see :mod:`shipid.data.static`), or both.  The static table's headers get their
units in brackets (``U [m/s]``; ``X [-]`` in a prime campaign) unless ``units=False``; a header that
already carries a unit is kept as it is.
"""
from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pandas as pd

from shipid.atomic import atomic_directory, atomic_path
from shipid.data.static import STATIC_COLUMNS, header_with_unit, split_header

__all__ = ["write_campaign_csv", "write_campaign_hdf5", "write_static_csv"]


def _check_forms(runs, samples, static):
    if (runs is None) != (samples is None):
        raise ValueError("runs and samples go together: give both (the time-series form) or neither")
    if runs is None and static is None:
        raise ValueError("nothing to write: give runs and samples, a static table, or both")


def _static_headers(static: pd.DataFrame, vessel: dict, units: bool) -> list[str]:
    prime = bool(vessel.get("prime", False))
    out = []
    for column in static.columns:
        name, unit = split_header(column)
        out.append(header_with_unit(name, prime) if units and unit is None else str(column))
    return out


def write_campaign_csv(folder, vessel: dict, runs: pd.DataFrame | None = None, samples: pd.DataFrame | None = None,
                       float_format="%.10g", static: pd.DataFrame | None = None, units: bool = True) -> Path:
    """A campaign folder: vessel.json, runs.csv + timeseries.csv (if ``runs``/``samples``) and
    static.csv (if ``static``)."""
    _check_forms(runs, samples, static)
    folder = Path(folder)
    with atomic_directory(folder) as tmp:
        (tmp / "vessel.json").write_text(json.dumps(vessel, indent=2) + "\n")
        if runs is not None:
            runs.to_csv(tmp / "runs.csv", index=False, float_format=float_format)
            samples.to_csv(tmp / "timeseries.csv", index=False, float_format=float_format)
        if static is not None:
            static.to_csv(tmp / "static.csv", index=False, float_format=float_format,
                          header=_static_headers(static, vessel, units))
    return folder


def write_static_csv(folder, vessel: dict, static: pd.DataFrame, float_format="%.10g", units: bool = True) -> Path:
    """A static captive campaign folder: vessel.json and static.csv."""
    return write_campaign_csv(folder, vessel, static=static, float_format=float_format, units=units)


def _text_column(values) -> bool:
    return values.dtype.kind in ("O", "U", "S") or values.dtype.name in ("string", "str")


def write_campaign_hdf5(file, vessel: dict, runs: pd.DataFrame | None = None, samples: pd.DataFrame | None = None,
                        static: pd.DataFrame | None = None, units: bool = True) -> Path:
    """One file: vessel.json content as root attributes, a ``runs`` group (one dataset per column)
    and ``timeseries/<run>`` groups (one dataset per column); the static table as a ``static`` group,
    one dataset per column named without its unit, the unit in the dataset's ``unit`` attribute."""
    import h5py

    _check_forms(runs, samples, static)
    file = Path(file)
    string = h5py.string_dtype("utf-8")
    with atomic_path(file, suffix=".h5") as tmp:
        with h5py.File(tmp, "w") as h5:
            for key, value in vessel.items():
                h5.attrs[key] = json.dumps(value) if isinstance(value, dict) else value
            if runs is not None:
                group = h5.create_group("runs")
                for column in runs.columns:
                    values = runs[column]
                    if _text_column(values):
                        group.create_dataset(column, data=values.fillna("").astype(str).to_numpy().astype(object), dtype=string)
                    else:
                        group.create_dataset(column, data=values.to_numpy(dtype=float))
                ts = h5.create_group("timeseries")
                for run_id, frame in samples.groupby("run", sort=False):
                    g = ts.create_group(str(run_id))
                    for column in frame.columns:
                        if column != "run":
                            g.create_dataset(column, data=np.asarray(frame[column], dtype=float))
            if static is not None:
                group = h5.create_group("static")
                prime = bool(vessel.get("prime", False))
                for column in static.columns:
                    name, unit = split_header(column)
                    values = static[column]
                    if _text_column(values):
                        ds = group.create_dataset(name, data=values.fillna("").astype(str).to_numpy().astype(object), dtype=string)
                    else:
                        ds = group.create_dataset(name, data=values.to_numpy(dtype=float))
                    spec = STATIC_COLUMNS.get(name)
                    if unit is None and units and spec is not None and spec[0] is not None:
                        unit = spec[1] if prime else spec[0]
                    if unit is not None:
                        ds.attrs["unit"] = unit
    return file
