"""Run every benchmarks/bench_*.py in turn (``make bench``); each records its figures in benchmarks/results.json
(see results.py), printed as one table at the end."""
import runpy
import sys
from pathlib import Path

here = Path(__file__).resolve().parent
sys.path.insert(0, str(here))
from results import RESULTS, table  # noqa: E402

only = sys.argv[1:]          # `python benchmarks/run_all.py dp capability` runs those only
for script in sorted(here.glob("bench_*.py")):
    if only and script.stem.removeprefix("bench_") not in only:
        continue
    print(f"=== {script.name}", flush=True)
    sys.argv = [str(script)]
    runpy.run_path(str(script), run_name="__main__")
print(f"\n=== figures ({RESULTS})")
print(table())
