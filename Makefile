# Two commands do all the set-up on a fresh machine:
#   make demo   create .venv, install uvms, run the main job on the built-in scenario
#   make test   create .venv with the dev tools, run ruff (format + lint), mypy and pytest
PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin

.PHONY: demo test lint typecheck pytest bench faults matrix clean clean-cache chromium

SUDO := $(shell [ "$$(id -u)" = 0 ] || echo sudo)

$(BIN)/python:
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip

$(VENV)/.installed: pyproject.toml | $(BIN)/python
	$(BIN)/python -m pip install --quiet -e .
	touch $@

$(VENV)/.installed-dev: pyproject.toml | $(BIN)/python
	$(BIN)/python -m pip install --quiet -e '.[dev]'
	touch $@ $(VENV)/.installed

demo: $(VENV)/.installed
	$(BIN)/uvms compare --out out --force
	$(BIN)/uvms report out

lint: $(VENV)/.installed-dev
	$(BIN)/ruff format --check src tests benchmarks scripts examples validation
	$(BIN)/ruff check src tests benchmarks scripts examples validation

typecheck: $(VENV)/.installed-dev
	$(BIN)/mypy

# The report's test opens the page in headless Chromium (Debian's package), installed when missing.
chromium:
	@command -v chromium >/dev/null 2>&1 || { $(SUDO) apt-get update -q && $(SUDO) apt-get install -y -q chromium; }

pytest: $(VENV)/.installed-dev chromium
	$(BIN)/pytest

test: lint typecheck pytest

# The whole fault suite (tests/faults; the default pytest run holds its lean part): interrupts,
# damaged files, concurrency, resources and Dask on every writer (and the sweep engine's Dask
# cluster faults, tests/sweeps/test_faults.py's `faults` cases), and the table of what came of it.
# The quick files first; faults.jsonl records each fault as it is tried (a stopped run keeps its
# tally), and scripts/faults_table.py prints the table from it at the end.
FAULT_FILES := stored replay_identify concurrency resources debug interrupts dask
faults: $(VENV)/.installed-dev
	rm -f faults.jsonl
	UVMS_FAULTS=all UVMS_FAULTS_RECORD=$(CURDIR)/faults.jsonl $(BIN)/pytest -q \
		$(foreach f,$(FAULT_FILES),tests/faults/test_$(f).py) tests/sweeps/test_faults.py; \
	status=$$?; $(BIN)/python scripts/faults_table.py faults.jsonl; exit $$status

# Every command on every machine (tests/cli/test_every_machine.py): the slow cells of all three
# machines; the default run holds them for alpha5-fixed only (tests/cli/conftest.py says why).
matrix: $(VENV)/.installed-dev chromium
	UVMS_MATRIX=all $(BIN)/pytest -q tests/cli/test_every_machine.py

bench: $(VENV)/.installed
	$(BIN)/python benchmarks/model.py
	$(BIN)/python benchmarks/closed_loop.py
	$(BIN)/python benchmarks/sweep.py

clean-cache:
	rm -rf "$${UVMS_CACHE_DIR:-$${XDG_CACHE_HOME:-$$HOME/.cache}/uvms}"
	find src tests benchmarks -name __pycache__ -type d -prune -exec rm -rf {} +

clean: clean-cache
	rm -rf $(VENV) .pytest_cache .mypy_cache .ruff_cache
