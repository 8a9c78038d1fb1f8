"""Shared set-up of the test suite.

- ``tests/`` on ``sys.path``, so that every test module imports the independent references as
  ``from reference.rnea import rnea_np`` (tests/reference/, one module per concept), whatever
  the rootdir or import mode.  Test modules never import each other.
- Fixtures: ``repo_root`` (the checkout), ``shipped`` (the shipped models, each loaded once per
  session), ``rng`` (a numpy generator with a fixed seed: reruns draw the same samples).
- The ``slow`` marker (declared in pyproject.toml): long variants of behaviours that a fast case
  covers too; ``make test-fast`` leaves them out, ``make test`` runs everything.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest

TESTS = Path(__file__).resolve().parent
ROOT = TESTS.parent
if str(TESTS) not in sys.path:
    sys.path.insert(0, str(TESTS))

from derive.models.loader import load  # noqa: E402
from derive.models.model import numeric  # noqa: E402


@pytest.fixture(scope="session")
def repo_root() -> Path:
    """The repository checkout (holds generated/, examples/, the Makefile)."""
    return ROOT


@pytest.fixture(scope="session")
def shipped():
    """``shipped(model_id, numbers=False)``: a shipped model, loaded once per session (models are
    frozen, so sharing them is safe); with ``numbers=True`` its parameter values put in."""
    cache: dict[tuple[str, bool], object] = {}

    def get(model_id: str, numbers: bool = False):
        key = (model_id, numbers)
        if key not in cache:
            cache[key] = numeric(load(model_id)) if numbers else load(model_id)
        return cache[key]

    return get


@pytest.fixture
def rng() -> np.random.Generator:
    """A numpy generator with a fixed seed, fresh for every test."""
    return np.random.default_rng(2026)
