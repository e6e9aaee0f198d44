# Every target creates the virtual environment on first use, so a fresh clone needs only one command.
VENV ?= .venv
BIN := $(VENV)/bin
PYTHON ?= python3
export MUJOCO_GL ?= egl
export PYOPENGL_PLATFORM ?= egl

.PHONY: demo dmp-demo test test-slow lint bench browser clean

$(BIN)/.installed: pyproject.toml constraints.txt
	$(PYTHON) -m venv $(VENV)
	$(BIN)/pip install --quiet --upgrade pip
	$(BIN)/pip install --quiet -c constraints.txt -e '.[dev]'
	touch $@

# The main job: one run of a built-in scene with the rule-based planner (no model, no key).
demo: $(BIN)/.installed
	$(BIN)/langmp run "put the banana on the plate" --scene banana-plate-obstacle --out runs/demo --overwrite

dmp-demo: $(BIN)/.installed
	$(BIN)/langmp dmp-demo --out runs/dmp-demo

lint: $(BIN)/.installed
	$(BIN)/ruff check src tests bench
	$(BIN)/ruff format --check src tests bench
	$(BIN)/mypy
	$(BIN)/lint-imports

# Debian's headless Chromium, which the report test of langmp eval opens (installed when missing).
browser:
	@command -v chromium >/dev/null 2>&1 || { apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq chromium; }

test: lint
	$(BIN)/pytest -m "not slow" -q -n 2

test-slow: $(BIN)/.installed
	$(BIN)/pytest -m slow -q -n 2

bench: $(BIN)/.installed
	$(BIN)/python bench/run_all.py

clean:
	rm -rf $(VENV) runs .pytest_cache .mypy_cache .ruff_cache
