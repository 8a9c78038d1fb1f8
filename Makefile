# Two commands do everything on a fresh machine: `make derive` and `make test`.
# Each creates the virtual environment (and installs the project into it) if missing.

PYTHON ?= python3
VENV   := .venv
PY     := $(VENV)/bin/python
STAMP  := $(VENV)/.installed

.PHONY: derive test test-fast bench clean venv octave controller

venv: $(STAMP)

$(STAMP): pyproject.toml
	test -x $(PY) || $(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip
	$(PY) -m pip install --quiet -e '.[test]'
	touch $(STAMP)

derive: $(STAMP)
	$(PY) -m derive generate --out generated

# The emitted .m files are run in GNU Octave by the tests, and the emitted C once under valgrind.
octave:
	@command -v octave-cli >/dev/null && command -v valgrind >/dev/null || { \
	  SUDO=$$( [ "$$(id -u)" = 0 ] || echo sudo ); \
	  $$SUDO apt-get update -qq && \
	  DEBIAN_FRONTEND=noninteractive $$SUDO apt-get install -y -qq --no-install-recommends octave valgrind >/dev/null; }

# On every core, a test file per worker: module fixtures (the C library, the controller build) run once.
test: $(STAMP) octave
	$(PY) -m pytest -q -n auto --dist loadfile

# Everything but the cases marked @pytest.mark.slow (long variants of behaviours a fast case covers too:
# 7-joint chains, the PUMA's exact rank, the wheel build, the kill test): the edit loop, under 2 min on 2 cores.
test-fast: $(STAMP) octave
	$(PY) -m pytest -q -n auto --dist loadfile -m "not slow"

# Computed-torque control of Siciliano's arm built from the generated C only (examples/controller/).
CONTROLLER_C := examples/controller/controller.c \
	generated/siciliano_planar2/c/siciliano_planar2_qdd.c generated/siciliano_planar2/c/siciliano_planar2_tau.c \
	generated/thesis_planar2/c/thesis_planar2_tau.c \
	generated/thesis_planar2/c/thesis_planar2_ik_motion_elbow_down.c \
	generated/thesis_planar2/c/thesis_planar2_ik_motion_elbow_up.c
CFLAGS ?= -std=c99 -O2 -Wall -Wextra -Werror -pedantic

build/controller: $(CONTROLLER_C)
	mkdir -p build
	$(CC) $(CFLAGS) -Igenerated/siciliano_planar2/c -Igenerated/thesis_planar2/c $(CONTROLLER_C) -o $@ -lm

controller: build/controller
	build/controller --model motors
	build/controller --model links

bench: $(STAMP)
	$(PY) bench/derivation.py
	$(PY) bench/speed.py
	$(PY) bench/scaling.py
	$(PY) bench/cost.py
	$(PY) bench/trees.py

clean:
	rm -rf $(VENV) .pytest_cache .hypothesis *.egg-info build
