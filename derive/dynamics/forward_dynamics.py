"""Forward dynamics q̈ = M⁻¹ (τ − C q̇ − G − τ_f) (τ_f: joint friction), by an L D Lᵀ factorisation of M and substitution.

M is factored as L D Lᵀ (L unit lower triangular, D diagonal: the pivots) and the system
solved by forward and back substitution, step by step, so a program records O(n³) small
assignments instead of a symbolic inverse (out of reach beyond a few joints).
"""

from __future__ import annotations

import sympy as sp

from derive.algebra.program import Program
from derive.dynamics.chain import Chain, prepared
from derive.dynamics.friction import joint_friction
from derive.dynamics.mass_matrix import chain_mass_matrix
from derive.dynamics.newton_euler import CLASSICAL, newton_euler
from derive.models.model import Model, coupling, free_joints

# A pivot D_j of L D L^T at or below this fraction of tr M counts as zero.  For an exactly singular
# M, rounding leaves D_j near n·ε·tr M (1.4e-14 for n = 64), while the pivots of a physical robot
# (each at most M_jj, the inertia joint j moves) stay many decades above it.
SINGULAR_PIVOT = sp.Float("1e-12")


def forward_dynamics(model: Model, applied, motors: bool = True, program: Program | None = None,
                     with_checks: bool = False, *, chain: Chain | None = None):
    """q̈ (n×1) for the applied joint torques/forces ``applied`` (n of them) at the model's q, q̇.

    M⁻¹ exists only when every pivot D_j > 0.  A joint whose subtree carries no mass or inertia
    has D_j = 0: where that is so for every q, no division by it is formed (its q̈ would be
    arbitrary).  With ``with_checks`` the result is (q̈, checks), one check per pivot in the
    form of :class:`derive.codegen.ir.Function.checks` (expression ≥ 0 when the pivot is usable):
    D_j / tr M − SINGULAR_PIVOT, or −1 for a pivot that is zero for every q.  (tr M = 0 makes
    every check NaN, which fails too.)  ``chain``: a prepared :class:`Chain` of ``model``.
    For a chain with mimic joints (``model.mimic``), q̈ and ``applied`` are those of its independent
    coordinates: M_c = Gᵀ M G and the bias Gᵀ h at the followers' values (virtual work).
    """
    zero = [0] * model.dof
    G, follow = coupling(model)
    if follow:  # mimic joints: the recursion at the followers' values, then M_c = Gᵀ M G, h_c = Gᵀ h
        if chain is not None:
            raise ValueError(f"{model.id}: a chain with mimic joints prepares its own recursion")
        chain = Chain.of(model, [j.q.xreplace(follow) for j in model.joints], motors)
        rates = [j.qd.xreplace(follow) for j in model.joints]
    else:
        chain = prepared(model, chain, motors=motors)
        rates = list(model.qd)
    bias = newton_euler(chain, qd=rates, qdd=zero, program=program, arrangement=CLASSICAL).tau  # C q̇ + G
    if model.friction:
        bias += joint_friction(model, rates)
    M = chain_mass_matrix(chain, program)
    if follow:
        M, bias = G.T * M * G, G.T * bias
    names = [model.joints[k].name for k in free_joints(model)]
    n = len(names)
    keep = program.let if program is not None else (lambda e: e)
    rhs = [keep(sp.sympify(a) - b) for a, b in zip(applied, bias)]
    L = [[sp.Integer(0)] * n for _ in range(n)]
    D = [sp.Integer(0)] * n
    checks = []
    trace = keep(sum((M[j, j] for j in range(n)), sp.Integer(0)))
    for j in range(n):
        D[j] = keep(M[j, j] - sum((L[j][k] ** 2 * D[k] for k in range(j)), sp.Integer(0)))
        singular = D[j] == 0
        message = f"mass matrix singular: pivot {j + 1} of L D L^T not positive (joint {names[j]})"
        checks.append((sp.Integer(-1) if singular else D[j] / trace - SINGULAR_PIVOT, message))
        for i in range(j + 1, n):
            if not singular:
                L[i][j] = keep((M[i, j] - sum((L[i][k] * L[j][k] * D[k] for k in range(j)), sp.Integer(0)))
                               / D[j])
    # L y = τ − C q̇ − G, then D Lᵀ x = y
    y = [sp.Integer(0)] * n
    for i in range(n):
        y[i] = keep(rhs[i] - sum((L[i][k] * y[k] for k in range(i)), sp.Integer(0)))
    x = [sp.Integer(0)] * n
    for i in reversed(range(n)):
        scaled = sp.Integer(0) if D[i] == 0 else y[i] / D[i]
        x[i] = keep(scaled - sum((L[k][i] * x[k] for k in range(i + 1, n)), sp.Integer(0)))
    qdd = sp.Matrix(x)
    return (qdd, tuple(checks)) if with_checks else qdd
