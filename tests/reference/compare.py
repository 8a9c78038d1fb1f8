"""How far apart two arrays are, the measure every reference comparison reports."""

from __future__ import annotations

import numpy as np


def rel_err(a, b) -> float:
    """max|a − b| / max(1, max|b|): relative to the reference ``b``, absolute below 1.

    Inputs: arrays (or nested lists, or scalars) of the same shape, ``b`` the reference.
    Output: a float ≥ 0.  Below 1 the error is absolute, so that entries that are zero in
    the reference (a torque at rest, an off-diagonal of M) do not divide by zero.
    """
    a, b = np.asarray(a, float), np.asarray(b, float)
    return float(np.max(np.abs(a - b)) / max(1.0, float(np.max(np.abs(b)))))
