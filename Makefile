# gaitkeeper: the user's single entry point.  `make sim` runs the main job,
# `make test` runs every test.  Every target depends on `setup`, which is
# idempotent and fast when there is nothing to do.

SHELL      := /bin/bash
PYTHON     ?= python3
VENV       := .venv
PY         := $(VENV)/bin/python
GK         := $(VENV)/bin/gaitkeeper
STAMP      := $(VENV)/.gaitkeeper-installed
SPEC       ?= specs/pickup.ltl
SEED       ?= 0
SLUGS_BIN  := slugs/build/slugs
# `make test` spreads the test files over every CPU (pytest-xdist; a file stays on one
# worker, so its fixtures are built once), in collection order, which starts with the slowest
# files (tests/conftest.py, SLOWEST_FIRST); TEST_JOBS=0 runs them all in this process.
TEST_JOBS  ?= auto
# The C++ synthesizer compiles on every CPU.
BUILD_JOBS ?= $(shell nproc 2>/dev/null || echo 2)

# Debian packages: the native build (g++, make, BuDDy) and headless rendering
# with MuJoCo (EGL through Mesa; OSMesa as the fallback).
DEB_PACKAGES := g++ make libbdd-dev libegl1 libegl-mesa0 libgl1-mesa-dri libosmesa6

# The offline Cassie model on development and CI machines, when present.
ifeq ($(origin MENAGERIE_ROOT),undefined)
  ifneq ($(wildcard ../shared/menagerie/agility_cassie),)
    export MENAGERIE_ROOT := $(abspath ../shared/menagerie)
  endif
endif
export MUJOCO_GL ?= egl
export PYOPENGL_PLATFORM ?= egl

.PHONY: all setup deb-packages build synth sim figures bench test test-python test-cpp clean distclean help

all: build

help:
	@echo "make sim                 run the main job on $(SPEC) (video, figures, metrics in build/sim/)"
	@echo "make test                run the whole test suite (Python and C++)"
	@echo "make synth SPEC=...      compile and synthesize one spec (SLUGS=/path/to/slugs for a real SLUGS)"
	@echo "make figures | bench     paper figures into build/figures/ | benchmarks"
	@echo "make setup | build       virtual environment and packages | the C++ synthesizer"

setup: deb-packages $(STAMP)

# Installs missing Debian packages as root; otherwise names them and stops.
deb-packages:
	@missing=""; for p in $(DEB_PACKAGES); do \
	  dpkg-query -W -f='$${Status}' $$p 2>/dev/null | grep -q "install ok installed" || missing="$$missing $$p"; \
	done; \
	if [ -n "$$missing" ]; then \
	  if [ "$$(id -u)" = 0 ] && command -v apt-get >/dev/null; then \
	    echo "setup: installing Debian packages:$$missing"; \
	    DEBIAN_FRONTEND=noninteractive apt-get install -y -q --no-install-recommends $$missing >/dev/null \
	      || { apt-get update -q >/dev/null && DEBIAN_FRONTEND=noninteractive apt-get install -y -q --no-install-recommends $$missing >/dev/null; } \
	      || { echo "setup: apt-get could not install:$$missing" >&2; exit 1; }; \
	  else \
	    echo "setup: missing Debian packages; install them with: sudo apt-get install$$missing" >&2; exit 1; \
	  fi; \
	fi

$(STAMP): pyproject.toml
	@$(PYTHON) -c 'import sys; sys.exit(sys.version_info < (3, 11))' \
	  || { echo "setup: Python >= 3.11 is required ($(PYTHON) is $$($(PYTHON) --version 2>&1))" >&2; exit 1; }
	@test -x $(PY) || { echo "setup: creating $(VENV)"; $(PYTHON) -m venv $(VENV); }
	@echo "setup: installing gaitkeeper and its Python dependencies into $(VENV)"
	@$(PY) -m pip install -q --disable-pip-version-check -e '.[dev,cluster]' > $(VENV)/pip.log 2>&1 \
	  || { cat $(VENV)/pip.log >&2; echo "setup: pip install failed (log above, also in $(VENV)/pip.log)" >&2; exit 1; }
	@touch $@

build: setup
	@$(MAKE) --no-print-directory -C slugs -j$(BUILD_JOBS)

synth: build
	@$(GK) synth $(SPEC) $(if $(SLUGS),--backend slugs --slugs $(SLUGS))

# The default run also records its figures in docs/results.json (README quotes them).
sim: build
	@$(GK) sim --spec $(SPEC) --seed $(SEED)
	@$(PY) -m bench.results --sim build/sim/metrics.json

figures: setup
	@$(GK) figures --out build/figures

bench: build
	@$(PY) -m bench $(if $(SLUGS),--slugs $(SLUGS))

test: build
	@mkdir -p build
	@$(MAKE) --no-print-directory -C slugs test
	@$(PY) -m pytest -q $(if $(filter 0,$(TEST_JOBS)),,-n $(TEST_JOBS) --dist loadfile --no-loadscope-reorder) \
	  --junitxml=build/test-report.xml $(PYTEST_ARGS)

clean:
	rm -rf build
	@$(MAKE) --no-print-directory -C slugs clean

distclean: clean
	rm -rf $(VENV)
