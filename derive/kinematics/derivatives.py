"""J̇(q, q̇): the time derivative of the geometric Jacobian, in closed form.

The Jacobian's construction is recorded as a straight-line program and
differentiated along q̇ assignment by assignment
(:mod:`derive.algebra.differentiation`).
"""

from __future__ import annotations

import sympy as sp

from derive.algebra.differentiation import directional
from derive.algebra.program import Program
from derive.kinematics.forward import jacobian
from derive.models.model import Model


def jacobian_dot(model: Model, program: Program | None = None) -> sp.Matrix:
    """J̇(q, q̇) = Σ_k ∂J/∂q_k q̇_k of the geometric Jacobian (rows ω, tool-point velocity, base frame).

    So that J̇ q̇ + J q̈ is the tool's angular acceleration and the tool point's
    classical (not spatial) acceleration.
    """
    work = Program() if program is None else program
    J = work.let_matrix(jacobian(model))
    out = sp.Matrix(J.rows, J.cols, directional(work, list(J), dict(zip(model.q, model.qd))))
    return out if program is not None else work.inline(out)
