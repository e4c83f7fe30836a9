# The two commands of the README: `make pipeline` and `make test`.
VENV := .venv/bin
# dvc stages call `python -m flows.<stage>`: the venv's python must come first on PATH
export PATH := $(CURDIR)/.venv/bin:$(PATH)
export PREFECT_SERVER_ANALYTICS_ENABLED := false
export PYTHONDONTWRITEBYTECODE :=

.PHONY: setup pipeline smoke test bench

setup:
	@bash scripts/setup.sh

# the whole pipeline with the default profile (dvc repro); restores data.dvc's inputs first
pipeline: setup
	$(VENV)/python -m flows.inputs
	$(VENV)/python -m flows.server -- $(VENV)/dvc repro

# the same pipeline on the tiny smoke profile, without editing params.yaml
smoke: setup
	$(VENV)/python -m flows.inputs
	$(VENV)/python -m flows.server -- $(VENV)/dvc exp run -S profile=smoke -S 'finetune.seeds=[0]'

test: setup
	$(VENV)/python -m pytest -q --durations=15

bench: setup
	$(VENV)/python bench/collect.py
