"""Closed-form derivatives of the inverse dynamics: ∂τ/∂q, ∂τ/∂q̇ (∂τ/∂q̈ is M).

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

from derive.algebra.differentiation import program_jacobian
from derive.algebra.program import Program
from derive.dynamics.chain import Chain
from derive.dynamics.friction import joint_friction
from derive.dynamics.newton_euler import tau
from derive.models.model import Model


def tau_jacobians(model: Model, motors: bool, program: Program | None, *variables,
                  chain: Chain | None = None) -> tuple[sp.Matrix, ...]:
    """∂τ/∂v (n × len(v)) for each group v of symbols; with a ``program``, in its named values (the
    recursion and its derivative are recorded there); without, in closed form."""
    work = Program() if program is None else program
    torques = tau(model, motors, work, chain=chain, friction=False)
    out = tuple(program_jacobian(work, torques, v) for v in variables)
    out = out if program is not None else tuple(work.inline(M) for M in out)
    if not model.friction:
        return out
    # friction, differentiated apart: d sign(x)/dx is 0 away from x = 0 (SymPy would say 2 δ(x))
    f = joint_friction(model)
    return tuple(M + f.jacobian(list(v)).replace(sp.DiracDelta, lambda *a: sp.Integer(0))
                 for M, v in zip(out, variables))


def tau_derivatives(model: Model, motors: bool = True, program: Program | None = None, *,
                    chain: Chain | None = None) -> tuple[sp.Matrix, sp.Matrix]:
    """(∂τ/∂q, ∂τ/∂q̇), n × n each, of τ(q, q̇, q̈) with gravity, motors and the tool wrench."""
    return tau_jacobians(model, motors, program, model.q, model.qd, chain=chain)


def dtau_dq(model: Model, motors: bool = True, program: Program | None = None, *,
            chain: Chain | None = None) -> sp.Matrix:
    """∂τ/∂q, entry (i, j) = ∂τ_i/∂q_j (N·m/rad for revolute pairs)."""
    return tau_jacobians(model, motors, program, model.q, chain=chain)[0]


def dtau_dqd(model: Model, motors: bool = True, program: Program | None = None, *,
             chain: Chain | None = None) -> sp.Matrix:
    """∂τ/∂q̇, entry (i, j) = ∂τ_i/∂q̇_j (N·m·s/rad for revolute pairs)."""
    return tau_jacobians(model, motors, program, model.qd, chain=chain)[0]
