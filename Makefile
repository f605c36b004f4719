# The two commands of the README.  `make` installs everything into .venv and runs the main job.
PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin

.PHONY: all install main test bench

all: install main

$(BIN)/twin: pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(BIN)/pip install --upgrade pip
	$(BIN)/pip install -e ".[test]"
	touch $(BIN)/twin

install: $(BIN)/twin

main: install
	$(BIN)/twin rollout box-pushing --policy scripted --episodes 100 -o grid=10
	$(BIN)/twin bench quick --jobs 2 --out runs/bench/quick

test: install
	$(BIN)/python -m pytest

bench: install
	$(BIN)/python benchmarks/env_speed.py
