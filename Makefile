# Two commands do all the set-up on a fresh machine:
#   make demo   - loops and one simulated grasp of the built-in cup: HTML + JSON in out/
#   make test   - the test suite (fast: slow end-to-end tests deselected)
# Both create .venv and install the package with its test extras when needed.

PYTHON ?= python3
VENV   := .venv
PY     := $(VENV)/bin/python
STAMP  := $(VENV)/.installed

.PHONY: install demo test test-all lint bench clean

$(STAMP): pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip
	$(PY) -m pip install --quiet -e '.[test]'
	touch $(STAMP)

install: $(STAMP)

demo: $(STAMP)
	$(VENV)/bin/holegrasp loops cup --noise 0.003 --json out/cup_loops.json --html out/cup_loops.html
	$(VENV)/bin/holegrasp grasp cup --noise 0.003 --json out/cup_grasp.json --record out/cup_grasp.html

test: $(STAMP)
	$(VENV)/bin/ruff check .
	$(PY) -m pytest -m "not slow" -q

test-all: $(STAMP)
	$(PY) -m pytest -q

bench: $(STAMP)
	$(PY) benchmarks/loops.py

clean:
	rm -rf $(VENV) out .pytest_cache .ruff_cache
