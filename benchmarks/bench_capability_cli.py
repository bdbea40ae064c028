"""``shipid capability`` end to end, as a user runs it (issue 9's goal: < 5 s on one core for layouts of up to
8 thrusters with up to 6 azimuths and DNV forbidden zones, cppp and DNV-ST-0111 Level 1 alike).

    PYTHONPATH=. python benchmarks/bench_capability_cli.py [--repeat 3] [--layouts l6_semisub,...]

Each run is a fresh process (``shipid capability VESSEL --thrusters T --method M --current 0,0.5,1 --step 1
--failures all -o OUT``, everything written: limits, allocation and load tables, figures, report), pinned to one
core with ``taskset`` where it exists; the figure is the fastest of ``--repeat`` runs after one untimed run
(which compiles or loads numba's cached kernel).  The vessel is the bundled container ship (the semi-submersible
layout: the bundled rig), ``--force`` because the test layouts' ``[hull]`` estimates differ from its particulars.
The process's own start (``shipid capability --help``: the interpreter, numpy, pandas and the command line) is
measured and reported apart.  Each command is also run with the path solver's barrier kernel alone
(``path_limit.USE_PD = False``, the method before the primal-dual kernel) and the ratio printed: on this
shared machine the absolute figures move by ±15 % (and more) from day to day, the ratio much less.
Figures go to benchmarks/results.json (``record("capability_cli", ...)``).
"""
from __future__ import annotations

import argparse
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(Path(__file__).resolve().parent))
from results import record  # noqa: E402

LAYOUTS = [ROOT / "pipelines" / "container_thrusters.toml"] + sorted((ROOT / "tests" / "capability" / "data").glob("l*.toml"))
VESSELS = {"l6_semisub": ROOT / "models" / "semisub_rig_lagrangian.vessel.json"}
DEFAULT_VESSEL = ROOT / "models" / "container_son_nomoto_lagrangian.vessel.json"


def _pinned(cmd: list) -> list:
    return (["taskset", "-c", "0"] + cmd) if shutil.which("taskset") else cmd


def _wall(cmd: list, repeat: int, out: Path | None = None) -> float:
    times = []
    for _ in range(repeat):
        if out is not None and out.exists():
            shutil.rmtree(out)
        t0 = time.perf_counter()
        done = subprocess.run(_pinned(cmd), capture_output=True, text=True)
        times.append(time.perf_counter() - t0)
        if done.returncode != 0:
            raise SystemExit(f"{' '.join(cmd)} failed ({done.returncode}):\n{done.stderr[-2000:]}")
    return min(times)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--layouts", default="", help="comma-separated layout file stems (default: all)")
    ap.add_argument("--methods", default="cppp,dnv-l1")
    ap.add_argument("--no-baseline", dest="baseline", action="store_false",
                    help="skip the barrier-only runs (the ratio column)")
    args = ap.parse_args()
    shipid = [sys.executable, "-m", "shipid.cli.main"]
    # the same command with the path solver's barrier kernel alone (the method before the primal-dual one)
    barrier_only = [sys.executable, "-c", "import sys; import shipid.thrusters.path_limit as p; p.USE_PD = False; "
                    "from shipid.cli.main import main; sys.argv[0] = 'shipid'; sys.exit(main())"]
    start = _wall(shipid + ["capability", "--help"], args.repeat)
    print(f"process start and command line (capability --help): {start:.2f} s (included in every figure below)")
    figures = {"start_s": start, "workload": "--current 0,0.5,1 --step 1 --failures all, one core, whole CLI"}
    wanted = {s for s in args.layouts.split(",") if s}
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "out"
        print(f"{'layout':36s} {'method':7s} {'wall s':>7s} {'barrier-only s':>14s} {'ratio':>6s}")
        for path in LAYOUTS:
            if wanted and path.stem not in wanted:
                continue
            vessel = VESSELS.get(path.stem, DEFAULT_VESSEL)
            for method in args.methods.split(","):
                rest = ["capability", str(vessel), "--thrusters", str(path), "--method", method,
                        "--current", "0,0.5,1", "--step", "1", "--failures", "all", "--force", "-o", str(out)]
                _wall(shipid + rest, 1, out)                                 # compile or load the kernels
                wall = _wall(shipid + rest, args.repeat, out)
                base = _wall(barrier_only + rest, args.repeat, out) if args.baseline else float("nan")
                print(f"{path.stem:36s} {method:7s} {wall:7.2f} {base:14.2f} {base / wall:5.2f}x", flush=True)
                figures[f"{path.stem}_{method}_s"] = wall
                if args.baseline:
                    figures[f"{path.stem}_{method}_barrier_only_s"] = base
    # the surrogate's answer, in-process (the figure its users care about) and as a whole command
    from shipid.capability.surrogate import Surrogate

    bundled = ROOT / "models" / "container_son_nomoto_lagrangian.surrogate.json"
    model = Surrogate.load(bundled)
    n = 2000
    t0 = time.perf_counter()
    for k in range(n):
        model.predict(2.0, 0.5, float(k % 360))
    per_query = (time.perf_counter() - t0) / n
    query_cli = _wall(shipid + ["capability", "--surrogate", str(bundled), "--query", "2.0,0.5,45"], args.repeat)
    print(f"surrogate: {1e6 * per_query:.0f} us per query in-process; `capability --surrogate --query` {query_cli:.2f} s")
    figures.update({"surrogate_query_us": 1e6 * per_query, "surrogate_query_cli_s": query_cli})
    record("capability_cli", figures)


if __name__ == "__main__":
    main()
