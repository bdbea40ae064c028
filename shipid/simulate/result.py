"""One result type for every simulation: named signals on a time grid, with units and settings.

``SimulationResult`` holds what a run produced (time ``t`` in s, ``signals`` name -> array, ``units``
name -> unit text, ``settings`` the options that made it, with the shipid version).  ``to_pandas()``
gives a frame with unit-annotated columns on request; ``save_hdf5`` / ``save_csv`` write it atomically.
Plotting lives in :mod:`shipid.report`, not here.
"""
from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pandas as pd

from shipid.atomic import atomic_path, plain as _plain

__all__ = ["SimulationResult", "read_result_hdf5"]


@dataclass
class SimulationResult:
    """Time series of a simulation.  ``t`` (s); ``signals[name]`` arrays of len(t); ``units[name]``."""

    t: np.ndarray
    signals: dict
    settings: dict = field(default_factory=dict)
    units: dict = field(default_factory=dict)

    def __post_init__(self):
        from shipid import __version__

        self.settings.setdefault("shipid_version", __version__)

    def __getitem__(self, name: str) -> np.ndarray:
        if name == "t":
            return self.t
        return self.signals[name]

    def __contains__(self, name: str) -> bool:
        return name == "t" or name in self.signals

    @property
    def names(self) -> list:
        return list(self.signals)

    def to_pandas(self, units_in_names: bool = False) -> pd.DataFrame:
        """A frame with column ``t`` and one column per signal; angles also in degrees (``*_deg``)."""
        data = {"t": self.t, **self.signals}
        for name in ("phi", "psi", "delta"):
            if name in self.signals and f"{name}_deg" not in self.signals:
                data[f"{name}_deg"] = np.rad2deg(self.signals[name])
        frame = pd.DataFrame(data)
        if units_in_names:
            units = {"t": "s", **self.units, **{f"{n}_deg": "deg" for n in ("phi", "psi", "delta")}}
            frame.columns = [f"{c} [{units[c]}]" if units.get(c) else c for c in frame.columns]
        return frame

    def slice(self, t_start: float = -np.inf, t_end: float = np.inf) -> "SimulationResult":
        keep = (self.t >= t_start) & (self.t <= t_end)
        return SimulationResult(self.t[keep], {k: v[keep] for k, v in self.signals.items()}, dict(self.settings),
                                dict(self.units))

    def save_csv(self, path) -> Path:
        """CSV with a units row under the header (``# units:`` comment line first)."""
        frame = self.to_pandas()
        units = {"t": "s", **self.units, **{f"{n}_deg": "deg" for n in ("phi", "psi", "delta")}}
        with atomic_path(path) as tmp:
            with open(tmp, "w", encoding="utf-8", newline="") as fh:
                fh.write("# units: " + ",".join(units.get(c, "-") for c in frame.columns) + "\n")
                frame.to_csv(fh, index=False, float_format="%.9g")
        return Path(path)

    def save_hdf5(self, path) -> Path:
        """HDF5: one dataset per signal (``units`` attribute), ``t``, settings as JSON in the root."""
        import h5py

        with atomic_path(path, suffix=".h5") as tmp:
            with h5py.File(tmp, "w") as h5:
                h5.attrs["settings"] = json.dumps(_plain(self.settings))
                h5.create_dataset("t", data=self.t)
                h5["t"].attrs["units"] = "s"
                for name, values in self.signals.items():
                    h5.create_dataset(f"signals/{name}", data=values, compression="gzip", compression_opts=1)
                    h5[f"signals/{name}"].attrs["units"] = self.units.get(name, "-")
        return Path(path)


def read_result_hdf5(path) -> SimulationResult:
    """Read a result written by :meth:`SimulationResult.save_hdf5` or the streaming writer."""
    import h5py

    with h5py.File(path, "r") as h5:
        t = h5["t"][()]
        signals = {name: ds[()] for name, ds in h5["signals"].items()}
        units = {name: ds.attrs.get("units", "-") for name, ds in h5["signals"].items()}
        settings = json.loads(h5.attrs.get("settings", "{}"))
    return SimulationResult(t, signals, settings, units)

