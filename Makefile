# Two commands on a fresh machine: `make demo` (the main job) and `make test` (the tests).
PYTHON ?= python3
VENV ?= .venv
PY := $(VENV)/bin/python
# pip install --no-compile, then COMPILE: pip byte-compiles every file it installs one at a
# time (40 of the base install's 67 s here); compileall does it on every core and skips the
# packages' own test suites, which a cogarch run never imports (10 s).
PIP := $(PY) -m pip --disable-pip-version-check -q
COMPILE = $(PY) -m compileall -q -j 0 -x '/tests?/|/testing/' cogarch \
	$$($(PY) -c 'import sysconfig; print(sysconfig.get_paths()["purelib"])')
OUT ?= out
# Extra pytest arguments, e.g. make test PYTEST_ARGS="-x --durations=10".
PYTEST_ARGS ?=

.PHONY: demo test test-slow test-all bench install install-dev clean

$(PY):
	$(PYTHON) -m venv $(VENV)

# The base install (no torch): enough for the simulator, planner and missions.
$(VENV)/.installed-base: pyproject.toml | $(PY)
	$(PIP) install --no-compile -e .
	$(COMPILE)
	touch $@

# Everything the tests need. torch==2.13.0 is the CPU build on this machine; installing it
# first keeps pip from pulling a multi-GB CUDA build for the `vision` extra. `ros` carries the
# bag formats and the Foxglove server, `planners` the engines the portfolio picks from.
$(VENV)/.installed-dev: pyproject.toml examples/custom_skill/pyproject.toml | $(PY)
	$(PIP) install --no-compile torch==2.13.0
	$(PIP) install --no-compile -e '.[dev,vision,dist,ros,planners]'
	$(PIP) install --no-compile --no-deps -e examples/custom_skill
	$(COMPILE)
	touch $(VENV)/.installed-base $@

install: $(VENV)/.installed-base
install-dev: $(VENV)/.installed-dev

demo: $(VENV)/.installed-base
	$(VENV)/bin/cogarch run examples/elevator_challenge --out $(OUT)/elevator_challenge

test: $(VENV)/.installed-dev
	$(PY) -m pytest -q $(PYTEST_ARGS)

# Only the tests marked slow (CI runs them after `make test`).
test-slow: $(VENV)/.installed-dev
	$(PY) -m pytest -q -m slow $(PYTEST_ARGS)

test-all: $(VENV)/.installed-dev
	$(PY) -m pytest -q -m '' $(PYTEST_ARGS)

bench: $(VENV)/.installed-dev
	$(PY) benchmarks/run.py --out $(OUT)/benchmarks

clean:
	rm -rf $(OUT) .pytest_cache
