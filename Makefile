# The two commands of the Quickstart do all the set-up: `make demo` and `make test`.
PYTHON ?= python3
VENV := .venv
PY := $(VENV)/bin/python
STAMP := $(VENV)/.installed

.PHONY: demo test bench models datasets clean

$(STAMP): pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip
	$(PY) -m pip install --quiet -e ".[test]"
	touch $(STAMP)

# the whole loop (pipelines/demo.toml) into out/demo, replacing an earlier demo's folder; the fitted vessel files
# stay in out/demo: the tracked models/ change only by `make models`
demo: $(STAMP)
	$(VENV)/bin/shipid demo --overwrite

# regenerate the bundled vessel files in models/ from datasets/ (a file whose fit did not change is left as it is)
models: $(STAMP)
	$(VENV)/bin/shipid run pipelines/demo.toml --stages fit --export --overwrite -o out/models

test: $(STAMP)
	$(PY) -m pytest -q -n 2

bench: $(STAMP)
	$(PY) benchmarks/run_all.py

datasets: $(STAMP)
	$(PY) datasets/generate.py --out datasets --seed 1

clean:
	rm -rf $(VENV) out .pytest_cache
