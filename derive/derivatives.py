"""Closed-form derivatives of the dynamics and kinematics: ∂τ/∂q, ∂τ/∂q̇, J̇.

The Newton–Euler recursion is recorded as a straight-line program (one small
assignment per intermediate quantity).  Its derivative along a coordinate is
the same program differentiated assignment by assignment, in order (forward
mode): for ``x = f(a, b, …)``, ``dx = ∂f/∂a · da + ∂f/∂b · db + …``, each
``dx`` recorded as a new assignment.  The result is exact closed form, the
size of the recursion times the number of directions, and CSE-friendly; the
recursion's structure is kept, which is what keeps it far smaller than the
derivative of the expanded τ.  ∂τ/∂q̈ is the mass matrix M (quantity ``M``).
"""

from __future__ import annotations

import sympy as sp

from . import kinematics as kin
from .model import Model
from .program import Program
from .rnea import Chain, newton_euler_classical


def directional(program: Program, outputs, seed: dict) -> list[sp.Expr]:
    """d outputs along ``seed`` (symbol → its derivative), through the program's assignments."""
    outputs = list(outputs)
    tangent = {s: sp.sympify(v) for s, v in seed.items() if v != 0}
    for s, e in program.needed(outputs):
        d = _derivative(e, tangent)
        if d != 0:
            tangent[s] = program.let(d)
    return [_derivative(sp.sympify(e), tangent) for e in outputs]


def _derivative(e: sp.Expr, tangent: dict) -> sp.Expr:
    return sp.Add(*(e.diff(a) * tangent[a] for a in e.free_symbols if a in tangent))


def program_jacobian(program: Program, outputs, variables) -> sp.Matrix:
    """∂ outputs / ∂ variables, column by column (one forward pass per variable)."""
    columns = [directional(program, outputs, {v: 1}) for v in variables]
    return sp.Matrix(len(list(outputs)), len(columns), lambda i, j: program.let(columns[j][i]))


def _tau(model: Model, motors: bool, program: Program | None) -> tuple[Program, sp.Matrix]:
    program = Program() if program is None else program
    return program, newton_euler_classical(Chain.of(model, motors=motors), program=program).tau


def _tau_jacobians(model: Model, motors: bool, program: Program | None, *variables) -> tuple[sp.Matrix, ...]:
    """∂τ/∂v for each group v; with a ``program``, in its named values; without, in closed form."""
    work, tau = _tau(model, motors, program)
    out = tuple(program_jacobian(work, tau, v) for v in variables)
    return out if program is not None else tuple(work.inline(M) for M in out)


def tau_derivatives(model: Model, motors: bool = True, program: Program | None = None) -> tuple[sp.Matrix, sp.Matrix]:
    """(∂τ/∂q, ∂τ/∂q̇), n × n each, of τ(q, q̇, q̈) with gravity, motors and the tool wrench."""
    return _tau_jacobians(model, motors, program, model.q, model.qd)


def dtau_dq(model: Model, motors: bool = True, program: Program | None = None) -> sp.Matrix:
    """∂τ/∂q, entry (i, j) = ∂τ_i/∂q_j."""
    return _tau_jacobians(model, motors, program, model.q)[0]


def dtau_dqd(model: Model, motors: bool = True, program: Program | None = None) -> sp.Matrix:
    """∂τ/∂q̇, entry (i, j) = ∂τ_i/∂q̇_j."""
    return _tau_jacobians(model, motors, program, model.qd)[0]


def jacobian_dot(model: Model, program: Program | None = None) -> sp.Matrix:
    """J̇(q, q̇) = Σ_k ∂J/∂q_k q̇_k of the geometric Jacobian (rows ω, tool-point velocity, base frame).

    So that J̇ q̇ + J q̈ is the tool's angular acceleration and the tool point's
    classical (not spatial) acceleration.
    """
    work = Program() if program is None else program
    J = work.let_matrix(kin.jacobian(model))
    out = sp.Matrix(J.rows, J.cols, directional(work, list(J), dict(zip(model.q, model.qd))))
    return out if program is not None else work.inline(out)
