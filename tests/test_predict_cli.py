"""``shipid predict``: measured beside predicted, units in the headers, the campaign's own system
(SI or prime), DOF mismatches named, no partial output."""
from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from shipid.cli import main
from shipid.data import write_campaign_csv, write_campaign_hdf5
from shipid.units import PrimeSystem

from helpers import make_synthetic

_KINDS = {"u": "velocity", "v": "velocity", "p": "angular_velocity", "r": "angular_velocity", "t": "time",
          "X": "force", "Y": "force", "K": "moment", "N": "moment", "thrust": "force"}


def _write(folder, campaign, prime=False, hdf5=False):
    """The campaign as files, SI or prime (the inverse of the reader's conversion)."""
    part = dict(campaign.particulars.to_dict(), prime=prime)
    runs = campaign.runs.reset_index()
    samples = campaign.samples.drop(columns=["udot", "vdot", "pdot", "rdot"]).copy()
    if prime:
        system = PrimeSystem(campaign.particulars.L, campaign.particulars.rho)
        U = campaign.runs["U"].reindex(samples["run"]).to_numpy()
        for column, kind in _KINDS.items():
            if column in samples.columns:
                samples[column] = system.to_prime(samples[column].to_numpy(), kind, U)
    if hdf5:
        return write_campaign_hdf5(folder.with_suffix(".h5"), part, runs, samples)
    write_campaign_csv(folder, part, runs, samples, float_format="%.15g")
    return folder


@pytest.fixture(scope="module")
def files(tmp_path_factory):
    root = tmp_path_factory.mktemp("predict")
    four, _, _ = make_synthetic("lagrangian", noise=0.01, seed=5, rate=4.0)
    three, _, _ = make_synthetic("lagrangian", roll=False, noise=0.01, seed=6, rate=4.0)
    paths = {"si": _write(root / "si", four), "prime": _write(root / "prime", four, prime=True),
             "prime_h5": _write(root / "prime_h5", four, prime=True, hdf5=True), "three": _write(root / "three", three)}
    for name, source in (("model4", paths["si"]), ("model3", paths["three"])):
        paths[name] = root / f"{name}.vessel.json"
        assert main(["fit", str(source), "--model", "lagrangian", "-o", str(paths[name]), "--json"]) == 0
    return paths


def _r2(measured, predicted):
    measured, predicted = np.asarray(measured), np.asarray(predicted)
    return 1 - np.sum((measured - predicted) ** 2) / np.sum((measured - measured.mean()) ** 2)


def test_si_campaign_gets_si_columns_with_units(files, tmp_path, capsys):
    out = tmp_path / "p.csv"
    assert main(["predict", str(files["model4"]), str(files["si"]), "-o", str(out), "--units-in-header"]) == 0
    assert "SI units" in capsys.readouterr().out
    frame = pd.read_csv(out, dtype={"run": str})
    assert list(frame.columns) == ["run", "t [s]", "X [N]", "X_measured [N]", "Y [N]", "Y_measured [N]",
                                   "K [N m]", "K_measured [N m]", "N [N m]", "N_measured [N m]"]
    raw = pd.read_csv(files["si"] / "timeseries.csv", dtype={"run": str})
    assert (frame["run"] == raw["run"]).all() and frame["t [s]"].to_numpy() == pytest.approx(raw["t"].to_numpy())
    from shipid.data import read_campaign
    from shipid.vessel import load_vessel

    forces = load_vessel(files["model4"]).forces_of_campaign(read_campaign(files["si"]))
    for dof, unit in (("X", "N"), ("Y", "N"), ("K", "N m"), ("N", "N m")):
        assert frame[f"{dof}_measured [{unit}]"].to_numpy() == pytest.approx(raw[dof].to_numpy(), rel=1e-9, abs=1e-9)
        assert frame[f"{dof} [{unit}]"].to_numpy() == pytest.approx(forces[dof], rel=1e-9, abs=1e-6)
        assert _r2(frame[f"{dof}_measured [{unit}]"], frame[f"{dof} [{unit}]"]) > 0.5   # the model, not noise


@pytest.mark.parametrize("source", ["prime", "prime_h5"])
def test_prime_campaign_gets_prime_columns(files, tmp_path, capsys, source):
    out = tmp_path / "p.csv"
    assert main(["predict", str(files["model4"]), str(files[source]), "-o", str(out), "--units-in-header"]) == 0
    assert "prime units" in capsys.readouterr().out
    frame = pd.read_csv(out, dtype={"run": str})
    assert list(frame.columns) == ["run", "t'", "X'", "X'_measured", "Y'", "Y'_measured", "K'", "K'_measured",
                                   "N'", "N'_measured"]
    # measured: exactly the prime file's values; predicted: the SI prediction over the run's ½ρU²L² (L³)
    raw = pd.read_csv(files["prime"] / "timeseries.csv", dtype={"run": str})
    si_out = tmp_path / "si.csv"
    assert main(["predict", str(files["model4"]), str(files["si"]), "-o", str(si_out), "--units-in-header"]) == 0
    si = pd.read_csv(si_out, dtype={"run": str})
    runs = pd.read_csv(files["si"] / "runs.csv", dtype={"run": str}).set_index("run")
    U = runs["U"].reindex(si["run"]).to_numpy()
    import json

    part = json.loads((files["si"] / "vessel.json").read_text())
    q = 0.5 * part["rho"] * U**2 * part["L"] ** 2
    assert frame["t'"].to_numpy() == pytest.approx(raw["t"].to_numpy(), rel=1e-9, abs=1e-12)
    for dof, scale, unit in (("X", q, "N"), ("Y", q, "N"), ("K", q * part["L"], "N m"), ("N", q * part["L"], "N m")):
        assert frame[f"{dof}'_measured"].to_numpy() == pytest.approx(raw[dof].to_numpy(), rel=1e-8, abs=1e-12)
        assert frame[f"{dof}'"].to_numpy() == pytest.approx(si[f"{dof} [{unit}]"].to_numpy() / scale, rel=1e-6, abs=1e-9)
    # prime values are O(1e-3), SI ones O(1e3+): the columns really are in different systems
    assert np.abs(frame["Y'_measured"]).max() < 1.0 < np.abs(si["Y_measured [N]"]).max()


def test_three_dof_model_on_four_dof_campaign_warns_and_leaves_out_k(files, tmp_path, capsys):
    out = tmp_path / "p.csv"
    assert main(["predict", str(files["model3"]), str(files["si"]), "-o", str(out), "--units-in-header"]) == 0
    err = capsys.readouterr().err
    assert "warning" in err and "3 DOF" in err and "without roll" in err and "K is not predicted" in err
    columns = list(pd.read_csv(out, nrows=1).columns)
    assert "K_measured [N m]" in columns and "K [N m]" not in columns and "Y [N]" in columns


def test_four_dof_model_on_three_dof_campaign_warns(files, tmp_path, capsys):
    out = tmp_path / "p.csv"
    assert main(["predict", str(files["model4"]), str(files["three"]), "-o", str(out), "--units-in-header"]) == 0
    err = capsys.readouterr().err
    assert "warning" in err and "4 DOF" in err and "upright" in err
    columns = list(pd.read_csv(out, nrows=1).columns)
    assert "K [N m]" in columns and "K_measured [N m]" not in columns


def test_matching_campaign_gives_no_warning(files, tmp_path, capsys):
    assert main(["predict", str(files["model3"]), str(files["three"]), "-o", str(tmp_path / "p.csv")]) == 0
    assert "warning" not in capsys.readouterr().err


def test_errors_exit_2_and_leave_nothing(files, tmp_path, capsys):
    out = tmp_path / "never.csv"
    no_rudder = tmp_path / "no_rudder"          # the model has rudder terms, the campaign no delta column
    no_rudder.mkdir()
    (no_rudder / "vessel.json").write_bytes((files["si"] / "vessel.json").read_bytes())
    runs = pd.read_csv(files["si"] / "runs.csv", dtype={"run": str})
    runs.drop(columns=[c for c in ("delta_deg",) if c in runs.columns]).to_csv(no_rudder / "runs.csv", index=False)
    pd.read_csv(files["si"] / "timeseries.csv", dtype={"run": str}).drop(columns=["delta"]).to_csv(
        no_rudder / "timeseries.csv", index=False)
    assert main(["predict", str(files["model4"]), str(no_rudder), "-o", str(out), "--units-in-header"]) == 2
    assert "delta" in capsys.readouterr().err
    assert main(["predict", str(tmp_path / "missing.vessel.json"), str(files["si"]), "-o", str(out), "--units-in-header"]) == 2
    assert main(["predict", str(files["model4"]), str(files["si"]), "-o", str(tmp_path)]) == 2   # a folder
    assert not out.exists() and not [p for p in tmp_path.iterdir() if p.name.startswith(".")]
