"""Loading RAO tables from CSV: the grid, mirroring, phase conventions, and typed errors."""
from __future__ import annotations

import numpy as np
import pytest

from shipid.environment.rao import load_rao_table
from shipid.errors import InputError

HEADER = "omega,direction_deg,surge_amp,surge_phase_deg,sway_amp,sway_phase_deg,yaw_amp,yaw_phase_deg"


def _rows(omegas=(0.3, 0.6, 0.9), degs=(0, 90, 180), roll=False):
    out = []
    for w in omegas:
        for d in degs:
            c, s = np.cos(np.radians(d)), np.sin(np.radians(d))
            row = f"{w},{d},{abs(c) * w:.6f},{90 if c >= 0 else -90},{abs(s) * w:.6f},30,{0.01 * w:.6f},-45"
            if roll:
                row += f",{0.02 * w:.6f},10"
            out.append(row)
    return out


def _write(tmp_path, lines, name="rao.csv"):
    path = tmp_path / name
    path.write_text("\n".join(lines) + "\n")
    return path


def test_load_grid_and_values(tmp_path):
    table = load_rao_table(_write(tmp_path, [HEADER] + _rows()))
    assert table.dofs == ("surge", "sway", "yaw")
    np.testing.assert_allclose(table.omega, [0.3, 0.6, 0.9])
    np.testing.assert_allclose(np.degrees(table.direction), [0, 90, 180, 270])   # 270 mirrored from 90
    H = table.transfer([0.6], np.pi / 2)[0]
    assert H[1] == pytest.approx(0.6 * np.exp(1j * np.radians(30)))
    assert H[2] == pytest.approx(0.006 * np.exp(-1j * np.radians(45)))
    mirrored = table.transfer([0.6], 3 * np.pi / 2)[0]
    assert mirrored[1] == pytest.approx(-H[1]) and mirrored[2] == pytest.approx(-H[2])


def test_phase_lag_convention_flips_the_sign(tmp_path):
    path = _write(tmp_path, [HEADER] + _rows())
    lead = load_rao_table(path).transfer([0.3, 0.9], 0.4)
    lag = load_rao_table(path, phase="lag").transfer([0.3, 0.9], 0.4)
    np.testing.assert_allclose(lag, np.conj(lead), rtol=1e-12)


def test_roll_columns_and_extra_columns(tmp_path):
    header = HEADER + ",roll_amp,roll_phase_deg"
    lines = [header + ",heave_amp"] + [r + ",0.5" for r in _rows(roll=True)]
    table = load_rao_table(_write(tmp_path, lines))
    assert table.dofs == ("surge", "sway", "yaw", "roll")
    assert table.transfer([0.3], np.pi / 2).shape == (1, 4)


def test_full_circle_with_360_repeating_0(tmp_path):
    degs = (0, 90, 180, 270)
    rows = _rows(degs=degs)
    rows += [r.replace(",0,", ",360,", 1) for r in _rows(degs=(0,))]
    table = load_rao_table(_write(tmp_path, [HEADER] + rows))
    np.testing.assert_allclose(np.degrees(table.direction), [0, 90, 180, 270])


def _error(tmp_path, lines, **kw):
    path = _write(tmp_path, lines)
    with pytest.raises(InputError) as info:
        load_rao_table(path, **kw)
    assert info.value.file == str(path)
    return info.value


def test_missing_file(tmp_path):
    with pytest.raises(InputError, match="cannot read") as info:
        load_rao_table(tmp_path / "nowhere.csv")
    assert "nowhere.csv" in str(info.value)


def test_empty_file(tmp_path):
    assert "empty" in _error(tmp_path, [""]).message


def test_missing_column_is_named(tmp_path):
    header = HEADER.replace(",yaw_phase_deg", "")
    err = _error(tmp_path, [header] + [r.rsplit(",", 1)[0] for r in _rows()])
    assert err.column == "yaw_phase_deg"


def test_non_numeric_cell_names_row_and_column(tmp_path):
    rows = _rows()
    rows[4] = rows[4].replace(",30,", ",thirty,")
    err = _error(tmp_path, [HEADER] + rows)
    assert (err.row, err.column) == (6, "sway_phase_deg")      # file line 6: header + 4 rows before
    assert "finite number" in err.expected


def test_negative_amplitude_and_zero_frequency(tmp_path):
    rows = _rows()
    rows[0] = "0.3,0,-1.0,90,0,30,0.003,-45"
    err = _error(tmp_path, [HEADER] + rows)
    assert (err.row, err.column) == (2, "surge_amp")
    rows = _rows()
    rows[2] = rows[2].replace("0.3,180", "0,180", 1)
    err = _error(tmp_path, [HEADER] + rows)
    assert (err.row, err.column) == (4, "omega")


def test_duplicate_and_missing_grid_points(tmp_path):
    rows = _rows()
    err = _error(tmp_path, [HEADER] + rows + [rows[1]])
    assert err.column == "direction_deg" and err.row == 11 and "second row" in err.message
    err = _error(tmp_path, [HEADER] + rows[:-1])
    assert "no row for omega = 0.9, direction_deg = 180" in err.message


def test_roll_amplitude_without_phase(tmp_path):
    err = _error(tmp_path, [HEADER + ",roll_amp"] + [r + ",0.1" for r in _rows()])
    assert err.column == "roll_phase_deg"


def test_ragged_row(tmp_path):
    rows = _rows()
    rows[3] += ",7"
    err = _error(tmp_path, [HEADER] + rows)
    assert err.row == 5


def test_single_frequency_is_refused(tmp_path):
    err = _error(tmp_path, [HEADER] + _rows(omegas=(0.5,)))
    assert err.column == "omega"
