"""Central differences of any function: the numeric derivative every closed form is checked by.

Second-order accurate: the error of a first derivative is O(h²) (h³ f‴/6 over 2h), against a
rounding error of O(ε/h); h = 1e-6 balances them to about 1e-10 relative for functions of
order one and smooth at the scale of h.  Used for ∂τ/∂q, ∂τ/∂q̇, J̇ = Σ ∂J/∂q_k q̇_k,
Ṁ = Σ ∂M/∂q_k q̇_k and the rates of sampled trajectories.
"""

from __future__ import annotations

import numpy as np


def derivative(f, t: float, h: float = 1e-6):
    """df/dt at t ≈ (f(t + h) − f(t − h)) / 2h; f returns a scalar or an array."""
    return (np.asarray(f(t + h)) - np.asarray(f(t - h))) / (2 * h)


def second_derivative(f, t: float, h: float = 1e-4):
    """d²f/dt² at t ≈ (f(t + h) − 2 f(t) + f(t − h)) / h² (error O(h²), rounding O(ε/h²))."""
    return (np.asarray(f(t + h)) - 2 * np.asarray(f(t)) + np.asarray(f(t - h))) / h**2


def directional_derivative(f, x, v, h: float = 1e-6):
    """d/ds f(x + s v) at s = 0, i.e. Σ_k ∂f/∂x_k v_k, for arrays x and v: with v = q̇ the time
    derivative of f(q(t)) (J̇, Ṁ)."""
    x, v = np.asarray(x, float), np.asarray(v, float)
    return (np.asarray(f(x + h * v), float) - np.asarray(f(x - h * v), float)) / (2 * h)


def jacobian(f, x, h: float = 1e-6) -> np.ndarray:
    """∂f/∂x at x for a vector function f: column k is the central difference along x_k."""
    x = np.asarray(x, float)
    cols = []
    for k in range(len(x)):
        e = np.zeros(len(x))
        e[k] = h
        cols.append((np.asarray(f(x + e), float) - np.asarray(f(x - e), float)) / (2 * h))
    return np.array(cols).T
