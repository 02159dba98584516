# gearmon developer entry points. Only Python 3.11+ and make are needed: `make run`, `make test`.
PYTHON ?= python3
VENV ?= .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed
FIGURES ?= figures

.PHONY: setup run paper test lint bench clean

$(STAMP): pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -e '.[dev]'
	touch $(STAMP)

## setup: create .venv and install gearmon with its test and lint tools
setup: $(STAMP)

## run: the main job — a JSBSim landing of the default airframe (737) at 2 m/s, every strut assessed
run: $(STAMP)
	$(BIN)/gearmon simulate --sink-rate 2

## paper: recompute the paper beside the published values and draw its figures into figures/
paper: $(STAMP)
	$(BIN)/python scripts/reproduce_paper.py --plots $(FIGURES)

## test: the test suite, on two processes (pytest-xdist; the degradation scenario's tests share one: loadgroup)
test: $(STAMP)
	$(BIN)/python -m pytest -n 2 --dist loadgroup

## lint: ruff (lint + format), mypy, and the import-linter layering contract
lint: $(STAMP)
	$(BIN)/ruff check gearmon scripts tests
	$(BIN)/ruff format --check gearmon scripts tests
	$(BIN)/mypy
	$(BIN)/lint-imports

## bench: the speed benchmark (prints a table; BENCHMARKS.md records the figures)
bench: $(STAMP)
	$(BIN)/python scripts/bench.py
	$(BIN)/python scripts/bench_readers.py
	$(BIN)/python scripts/bench_analyze.py
	$(BIN)/python scripts/bench_fleet.py --cluster
	$(BIN)/python scripts/bench_report.py

clean:
	rm -rf $(VENV) $(FIGURES) .pytest_cache .mypy_cache .ruff_cache .hypothesis
