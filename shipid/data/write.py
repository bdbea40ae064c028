"""Writing campaigns (CSV folder or HDF5), atomically.  Used by the sample-data generator and the tests."""
from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pandas as pd

from shipid.atomic import atomic_directory, atomic_path

__all__ = ["write_campaign_csv", "write_campaign_hdf5"]


def write_campaign_csv(folder, vessel: dict, runs: pd.DataFrame, samples: pd.DataFrame, float_format="%.10g") -> Path:
    folder = Path(folder)
    with atomic_directory(folder) as tmp:
        (tmp / "vessel.json").write_text(json.dumps(vessel, indent=2) + "\n")
        runs.to_csv(tmp / "runs.csv", index=False, float_format=float_format)
        samples.to_csv(tmp / "timeseries.csv", index=False, float_format=float_format)
    return folder


def write_campaign_hdf5(file, vessel: dict, runs: pd.DataFrame, samples: pd.DataFrame) -> Path:
    """One file: vessel.json content as root attributes, a ``runs`` group (one dataset per column)
    and ``timeseries/<run>`` groups (one dataset per column)."""
    import h5py

    file = Path(file)
    string = h5py.string_dtype("utf-8")
    with atomic_path(file, suffix=".h5") as tmp:
        with h5py.File(tmp, "w") as h5:
            for key, value in vessel.items():
                h5.attrs[key] = json.dumps(value) if isinstance(value, dict) else value
            group = h5.create_group("runs")
            for column in runs.columns:
                values = runs[column]
                if values.dtype.kind in ("O", "U", "S") or values.dtype.name in ("string", "str"):
                    group.create_dataset(column, data=values.fillna("").astype(str).to_numpy().astype(object), dtype=string)
                else:
                    group.create_dataset(column, data=values.to_numpy(dtype=float))
            ts = h5.create_group("timeseries")
            for run_id, frame in samples.groupby("run", sort=False):
                g = ts.create_group(str(run_id))
                for column in frame.columns:
                    if column != "run":
                        g.create_dataset(column, data=np.asarray(frame[column], dtype=float))
    return file
