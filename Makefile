# Two commands do everything on a fresh machine: `make derive` and `make test`.
# Each creates the virtual environment (and installs the project into it) if missing.

PYTHON ?= python3
VENV   := .venv
PY     := $(VENV)/bin/python
STAMP  := $(VENV)/.installed

.PHONY: derive test bench clean venv octave

venv: $(STAMP)

$(STAMP): pyproject.toml
	test -x $(PY) || $(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip
	$(PY) -m pip install --quiet -e '.[test]'
	touch $(STAMP)

derive: $(STAMP)
	$(PY) -m derive generate --out generated

# The emitted .m files are run in GNU Octave by the tests.
octave:
	@command -v octave-cli >/dev/null || { \
	  SUDO=$$( [ "$$(id -u)" = 0 ] || echo sudo ); \
	  $$SUDO apt-get update -qq && \
	  DEBIAN_FRONTEND=noninteractive $$SUDO apt-get install -y -qq --no-install-recommends octave >/dev/null; }

test: $(STAMP) octave
	$(PY) -m pytest -q

bench: $(STAMP)
	$(PY) bench/derivation.py

clean:
	rm -rf $(VENV) .pytest_cache .hypothesis *.egg-info
