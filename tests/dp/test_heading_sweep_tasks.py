"""The DP heading sweep as tasks of plain data (shipid.dp.studies.heading_task): the same bits in-process, on
local processes and as the serial loop over a simulator object; the sweep's study store in the output folder."""
from dataclasses import replace

from conftest import THRUSTERS, VESSEL

from shipid.dp.options import validate_dp_options
from shipid.dp.pipeline import scenario_from_options, simulator_from_options
from shipid.dp.studies import heading_sweep, heading_sweep_tasks
from shipid.execute import StudyStore, read_study

HEADINGS = (0.0, 15.0, 30.0)


def small_options(**extra):
    """A short gusty, wavy scenario (the random realisation matters) of the bundled container."""
    return validate_dp_options({"vessel": str(VESSEL), "thrusters": str(THRUSTERS), "wind": 10.0, "wind_dir": 20.0,
                                "current": 0.4, "current_dir": 20.0, "hs": 2.0, "tp": 8.0, "wave_dir": 20.0,
                                "duration": 120.0, "seed": 5, "sweep": list(HEADINGS), "sweep_duration": 120.0,
                                "decay": [], **extra})


def _bits(sweep):
    import json

    return json.dumps(sweep.stats, sort_keys=True)


def test_heading_tasks_give_the_serial_bits_in_process_and_on_two_processes():
    opts = small_options()
    inline = heading_sweep_tasks(opts, "/", HEADINGS, 120.0, jobs=1)
    pooled = heading_sweep_tasks(opts, "/", HEADINGS, 120.0, jobs=2)
    sim = simulator_from_options(opts, "/")
    serial = heading_sweep(sim, replace(scenario_from_options(opts, sim.thrusters.names), duration=120.0), HEADINGS)
    assert list(inline.headings_deg) == list(HEADINGS) == list(pooled.headings_deg)
    assert _bits(inline) == _bits(pooled) == _bits(serial)
    assert inline.failures == [] and inline.timing["simulated_s"] == 3 * 120.0
    other_seed = heading_sweep_tasks(opts, "/", HEADINGS[:1], 120.0, seed=6)
    assert other_seed.stats[0]["sigma_R"] != inline.stats[0]["sigma_R"]     # the seed is the task's


def test_sweep_store_resumes_and_consolidates(tmp_path):
    opts = small_options()
    store = StudyStore(tmp_path)
    first = heading_sweep_tasks(opts, "/", HEADINGS[:2], 120.0, store=store)
    assert len(list((tmp_path / ".study").glob("*.h5"))) == 2
    # a rerun with one more heading computes only that one (the finished ones load from .study/)
    store = StudyStore(tmp_path)
    second = heading_sweep_tasks(opts, "/", HEADINGS, 120.0, store=store)
    assert _bits(first) == _bits(replace(second, stats=second.stats[:2]))
    store.finish()
    data = read_study(tmp_path / "study.h5")
    assert not (tmp_path / ".study").exists() and len(data["cases"]) == 3 and data["failures"] == []
    assert sorted(c["task"]["heading_deg"] for c in data["cases"].values()) == list(HEADINGS)


def test_run_dp_writes_the_sweep_store(tmp_path):
    from shipid.workflow.dp import run_dp

    out = tmp_path / "out"
    summary = run_dp({"vessel": str(VESSEL), "thrusters": str(THRUSTERS), "wind": 8.0, "duration": 60.0,
                      "sweep": "0:10:10", "sweep_duration": 60.0, "station_keeping": False}, "/", out,
                     progress=False, jobs=2)
    assert summary["sweep"]["headings_deg"] == [0.0, 10.0] and "task_failures" not in summary
    assert (out / "study.h5").exists() and not (out / ".study").exists() and (out / "stats.json").exists()
    assert len(read_study(out / "study.h5")["cases"]) == 2


def test_an_edited_vessel_file_is_not_run_with_the_simulator_built_from_the_old_one(tmp_path):
    """A process keeps the simulators it built (a sweep's headings, a long-lived Dask worker): after the vessel
    file changes, the same process must simulate the new file, as a fresh process would."""
    import json
    import shutil

    from shipid.dp import studies

    vessel = shutil.copy(VESSEL, tmp_path / "v.vessel.json")
    opts = small_options(vessel=str(vessel))
    before = heading_sweep_tasks(opts, tmp_path, [0.0], 60.0).stats[0]
    v = json.loads(vessel.read_text())
    v["particulars"]["mass"] *= 3.0
    v["particulars"]["Iz"] *= 3.0
    vessel.write_text(json.dumps(v))
    after = heading_sweep_tasks(opts, tmp_path, [0.0], 60.0).stats[0]
    assert after["mean_R"] != before["mean_R"]
    studies._SIMULATORS.clear()                              # what a fresh process computes
    assert heading_sweep_tasks(opts, tmp_path, [0.0], 60.0).stats[0] == after
