# Two commands do everything on a fresh machine: `make derive` and `make test`.
# Each creates the virtual environment (and installs the project into it) if missing.

PYTHON ?= python3
VENV   := .venv
PY     := $(VENV)/bin/python
STAMP  := $(VENV)/.installed

.PHONY: derive test bench clean venv

venv: $(STAMP)

$(STAMP): pyproject.toml
	test -x $(PY) || $(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip
	$(PY) -m pip install --quiet -e '.[test]'
	touch $(STAMP)

derive: $(STAMP)
	$(PY) -m derive generate --out generated

test: $(STAMP)
	$(PY) -m pytest -q

bench: $(STAMP)
	$(PY) bench/derivation.py

clean:
	rm -rf $(VENV) .pytest_cache .hypothesis *.egg-info
