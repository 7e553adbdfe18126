# Two commands do all the set-up on a fresh machine:
#   make demo   - loops and one simulated grasp of the built-in cup: HTML + JSON in out/
#   make test   - the test suite (fast: slow end-to-end tests deselected)
# Both create .venv and install exactly the locked set (requirements.lock, with hashes) and
# the package itself when needed.
#   make docs        - the API reference and design notes (Sphinx, warnings as errors)
#   make lock        - recompile requirements.lock after a change to pyproject.toml
#   make lock-upgrade - the same, taking the newest versions the ranges allow
#   make test-latest - the suite on the newest versions, in .venv-latest (not run by CI)

PYTHON ?= python3
VENV   := .venv
PY     := $(VENV)/bin/python
STAMP  := $(VENV)/.installed
LOCK   := requirements.lock
LATEST := .venv-latest
# One lock for every platform and Python >= 3.11; CI tests its Python 3.11 branch.
COMPILE = $(VENV)/bin/uv pip compile pyproject.toml --extra test --extra docs --extra dev \
	--generate-hashes --universal --python-version 3.11 --quiet -o $(LOCK)

COLLECT := .venv-collect

.PHONY: collect-objects install demo test test-all test-latest lock lock-upgrade check-lock lint bench docs clean

check-lock:
	@$(PYTHON) tools/lock.py check

$(STAMP): pyproject.toml $(LOCK)
	@$(PYTHON) tools/lock.py check
	$(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --require-hashes --no-deps -r $(LOCK)
	$(PY) -m pip install --quiet --no-deps --no-build-isolation -e .
	$(PY) -m pip check
	touch $(STAMP)

install: $(STAMP)

demo: $(STAMP)
	$(VENV)/bin/holegrasp loops cup --noise 0.003 --json out/cup_loops.json --html out/cup_loops.html
	$(VENV)/bin/holegrasp grasp cup --noise 0.003 --json out/cup_grasp.json --record out/cup_grasp.html

# The suite runs on both cores of the reference machine (pytest-xdist); TEST_WORKERS=1 for one.
TEST_WORKERS ?= 2

test: check-lock $(STAMP)
	$(VENV)/bin/ruff check .
	$(PY) -m pytest -m "not slow" -q -n $(TEST_WORKERS)

test-all: check-lock $(STAMP)
	$(PY) -m pytest -q

$(VENV)/bin/uv:
	$(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet 'uv>=0.5'

lock: $(VENV)/bin/uv
	$(COMPILE)
	$(PYTHON) tools/lock.py stamp

lock-upgrade: $(VENV)/bin/uv
	$(COMPILE) --upgrade
	$(PYTHON) tools/lock.py stamp

test-latest:
	rm -rf $(LATEST)
	$(PYTHON) -m venv $(LATEST)
	$(LATEST)/bin/pip install --quiet --upgrade pip
	$(LATEST)/bin/pip install --quiet --upgrade -e '.[test]'
	$(LATEST)/bin/pip freeze --exclude-editable > $(LATEST)/versions.txt
	$(LATEST)/bin/ruff check .
	HOLEGRASP_UNLOCKED=1 $(LATEST)/bin/python -m pytest -m "not slow" -q -p no:cacheprovider

bench: $(STAMP)
	$(PY) benchmarks/loops.py

# The API reference and design notes, as HTML in docs/_build/html; any warning fails it.
docs: $(STAMP)
	$(VENV)/bin/sphinx-build -W --keep-going -q -b html docs docs/_build/html

clean:
	rm -rf $(VENV) $(LATEST) out .pytest_cache .ruff_cache docs/_build

# The benchmark's object set, copied from the packages that ship it (objects/benchmark/).
# gymnasium-robotics and robosuite are installed without their dependencies (tools/collect.in,
# locked in tools/collect.lock by `uv pip compile --no-deps`): only their files are read.
collect-objects: $(STAMP)
	$(PYTHON) -m venv $(COLLECT)
	$(COLLECT)/bin/python -m pip install --quiet --require-hashes --no-deps -r $(LOCK)
	$(COLLECT)/bin/python -m pip install --quiet --require-hashes --no-deps -r tools/collect.lock
	$(COLLECT)/bin/python -m pip install --quiet --no-deps --no-build-isolation -e .
	$(COLLECT)/bin/python tools/collect_benchmark_objects.py
