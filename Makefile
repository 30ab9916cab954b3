# Set-up-to-result targets for a fresh clone.  `make run` runs the main job, `make test` the tests.
# TORCH: this machine's CPU build by default; on a CUDA machine use `make run TORCH=torch`.
PYTHON ?= python3
TORCH ?= torch==2.13.0
VENV := .venv
BIN := $(VENV)/bin

$(BIN)/graspal: pyproject.toml setup.py plugins/graspal_ros/pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(BIN)/pip install -q --upgrade pip setuptools wheel
	$(BIN)/pip install -q "$(TORCH)"
	$(BIN)/pip install -q --config-settings editable_mode=compat -e .
	$(BIN)/pip install -q --no-deps --config-settings editable_mode=compat -e plugins/graspal_ros
	touch $@

# The test extras (baal, scikit-learn, the sweep launchers, tensorboard) only for the tests.
$(VENV)/.test-extras: $(BIN)/graspal
	$(BIN)/pip install -q --config-settings editable_mode=compat -e ".[test]"
	touch $@

.PHONY: setup run test
setup: $(VENV)/.test-extras

run: $(BIN)/graspal
	$(BIN)/graspal +backend=pybullet motivator=hybrid

# The tests on TEST_WORKERS processes (each file on one, so its fixtures are built once), then those marked
# `alone` (wall-clock rates and timings) with nothing beside them.
TEST_WORKERS ?= 2
test: $(VENV)/.test-extras
	$(BIN)/python -m pytest -n $(TEST_WORKERS) --dist loadfile -m "not alone"
	$(BIN)/python -m pytest -m alone
