PYTHON ?= python3.11
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed

.PHONY: demo test test-fast bench clean

$(BIN)/python:
	$(PYTHON) -m venv $(VENV)

$(STAMP): pyproject.toml | $(BIN)/python
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -e '.[test]'
	touch $(STAMP)

demo: $(STAMP)
	$(BIN)/vtirun simulate configs/parametric_crossing.yaml -o demo_run.h5
	$(BIN)/vtirun summary demo_run.h5

test: $(STAMP)
	$(BIN)/ruff check vtirun tests scripts
	$(BIN)/mypy vtirun
	$(BIN)/python -m pytest -q

test-fast: $(STAMP)
	$(BIN)/python -m pytest -q -x --ignore=tests/test_fuzz.py --ignore=tests/test_fuzz_simulate.py

bench: $(STAMP)
	$(BIN)/python scripts/bench.py

clean:
	rm -rf $(VENV) *.egg-info demo_run.h5
