# The two commands a new user needs (README.md):
#   make run    set up .venv and start the live web app (sandbox serve) on group_b_open_ended
#   make test   set up .venv (plus the test and rl extras, and Chromium for the browser test) and run
#               the test suite
PYTHON ?= python3
VENV   ?= .venv
PY     := $(VENV)/bin/python
STAMP  := $(VENV)/.installed-stamp
TEST_STAMP := $(VENV)/.test-extras-stamp

.PHONY: run test bench clean browser-deps

# pip compiles every installed file's bytecode (keep it: where PYTHONDONTWRITEBYTECODE is set,
# Python writes none itself and would compile each module again at every import).
# The project and what a run needs. The extras are the tests' (pytest, Playwright, SciPy) and the
# learning environments' (Gymnasium, PettingZoo): the web sandbox needs none of them, and with SciPy
# installed numba imports it at start-up (its BLAS check), 0.3 s of every `sandbox run`.
$(STAMP): pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip
	$(PY) -m pip install --quiet -e .
	touch $(STAMP)

$(TEST_STAMP): $(STAMP)
	$(PY) -m pip install --quiet -e '.[test,rl]'
	touch $(TEST_STAMP)

# Only the default scenario's kernels are compiled before serving; another scenario compiles its own
# the first time it is opened.
run: $(STAMP)
	$(PY) -m sandbox.warm scenarios/group_b_open_ended.yaml
	$(VENV)/bin/sandbox serve scenarios/group_b_open_ended.yaml

# The browser test drives Debian's chromium through Playwright (installed by the test extra);
# `playwright install` (a browser download) is never run: it fails on closed networks.
browser-deps: $(TEST_STAMP)
	command -v chromium >/dev/null || (apt-get update && DEBIAN_FRONTEND=noninteractive apt-get install -y chromium)

# tests/unit and tests/integration run on every core; the browser tests then run alone, since
# Chromium's software renderer needs a core of its own to load its pages within the tests' waits.
# First the static type check of sandbox/ and web/ (pyproject.toml [tool.mypy]), beside the
# kernels' compile: of its two processes the realistic stages' ends about 28 s before the
# controller's, which leaves a core to the type check.
test: $(TEST_STAMP) browser-deps
	$(PY) -m mypy & types=$$!; $(PY) -m sandbox.warm || { kill $$types; exit 1; }; wait $$types
	$(PY) -m pytest tests/unit tests/integration
	$(PY) -m pytest -n 0 tests/browser

bench: $(STAMP)
	$(VENV)/bin/sandbox bench

clean:
	rm -rf $(VENV) runs .pytest_cache
