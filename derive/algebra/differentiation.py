"""Forward-mode differentiation of a straight-line program, assignment by assignment.

For ``x = f(a, b, …)`` the derivative along a direction is
``dx = ∂f/∂a · da + ∂f/∂b · db + …``, each ``dx`` recorded as a new
assignment of the same :class:`~derive.algebra.program.Program`.  The result
is exact closed form, the size of the program times the number of
directions, and keeps the program's sharing (what keeps the derivative of a
recursion far smaller than the derivative of its expanded outputs).
"""

from __future__ import annotations

import sympy as sp

from derive.algebra.program import Program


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
