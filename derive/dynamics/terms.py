"""Closed-form dynamics τ = M(q) q̈ + C(q, q̇) q̇ + G(q) from the Newton–Euler recursion.

``M`` column j is the recursion at (q, 0, e_j) without gravity, ``G`` the
recursion at (q, 0, 0) — the τ itself with q̇ = q̈ = 0, not a modified
model — and ``C`` is the matrix of Christoffel symbols of the first kind of M
(thesis 2.3.3 (5), with the sign of its last term corrected):
Γ_ijk = ½ (∂M_kj/∂q_i + ∂M_ki/∂q_j − ∂M_ij/∂q_k), C_kj = Σ_i Γ_ijk q̇_i.
"""

from __future__ import annotations

import sympy as sp

from derive.models.model import Model
from derive.algebra.program import Program
from derive.dynamics.newton_euler import Chain, newton_euler, newton_euler_classical, rnea


def tau(model: Model, motors: bool = True, program: Program | None = None) -> sp.Matrix:
    """Joint-side torques/forces for the model's symbols q, q̇, q̈.

    By the classical arrangement of the recursion (what is emitted; equal to the
    thesis's Ad/ad/ad* form of :func:`derive.dynamics.newton_euler.rnea`, which the tests prove).
    """
    return newton_euler_classical(Chain.of(model, motors=motors), program=program).tau


def forces(model: Model, motors: bool = True) -> tuple[sp.Matrix, ...]:
    """Joint wrenches F_i (moment, force) of link i − 1 on link i, in frame i."""
    return rnea(model, motors=motors).F


def gravity_vector(model: Model, motors: bool = True, program: Program | None = None) -> sp.Matrix:
    """G(q) = τ(q, 0, 0)."""
    zero = [0] * model.dof
    return newton_euler_classical(Chain.of(model, motors=motors), qd=zero, qdd=zero, program=program).tau


def mass_matrix(model: Model, motors: bool = True, program: Program | None = None,
                both_triangles: bool = False, q=None) -> sp.Matrix:
    """M(q), column by column from the recursion with unit accelerations and no gravity.

    Column j gives M_ij for i ≥ j; the upper triangle is its mirror image, so the
    inward pass of column j stops at joint j (half the work).  ``both_triangles``
    takes the upper triangle from the recursion too: the tests prove the two equal.
    ``q`` defaults to the model's symbols (numbers give M at that configuration).
    """
    return _mass_matrix(Chain.of(model, q, motors=motors), program, both_triangles)


def _mass_matrix(chain: Chain, program: Program | None, both_triangles: bool = False) -> sp.Matrix:
    n = chain.model.dof
    zero = [0] * n
    columns = [newton_euler_classical(chain, qd=zero, qdd=_unit(n, j), gravity=(0, 0, 0), program=program).tau
               for j in range(n)]
    M = sp.Matrix.hstack(*columns)
    if not both_triangles:
        for j in range(n):
            for i in range(j):
                M[i, j] = M[j, i]
    return M


def christoffel(M: sp.Matrix, q) -> list[list[list[sp.Expr]]]:
    """Γ[i][j][k] = ½ (∂M_kj/∂q_i + ∂M_ki/∂q_j − ∂M_ij/∂q_k)."""
    n = len(q)
    dM = [M.diff(qk) for qk in q]
    return [[[(dM[i][k, j] + dM[j][k, i] - dM[k][i, j]) / 2 for k in range(n)] for j in range(n)]
            for i in range(n)]


def coriolis_matrix(model: Model, motors: bool = True, program: Program | None = None, q=None,
                    qd=None) -> sp.Matrix:
    """The Christoffel C(q, q̇): C q̇ is the Coriolis/centrifugal torque, Ṁ − 2C is skew.

    The velocity torque h(q̇) = τ(q, q̇, 0) without gravity is a quadratic form,
    h_k = Σ_ij Γ_ijk q̇_i q̇_j with Γ symmetric in i, j, so column j of C is its
    polarisation Γ(q̇, e_j) = ½ (B(q̇, e_j) + B(e_j, q̇)), where B is the
    bilinear Newton–Euler recursion.  That is the matrix of the Christoffel
    symbols, obtained without differentiating M (see ``christoffel_coriolis``).
    ``q``, ``qd`` default to the model's symbols (numbers give C at that state).
    """
    n, zero = model.dof, [0] * model.dof
    chain = Chain.of(model, q, motors=motors)
    qd = list(model.qd if qd is None else qd)
    columns = []
    for j in range(n):
        e = _unit(n, j)
        left = newton_euler(chain, qd=qd, qd_right=e, qdd=zero, gravity=(0, 0, 0), program=program)
        right = newton_euler(chain, qd=e, qd_right=qd, qdd=zero, gravity=(0, 0, 0), program=program)
        columns.append((left.tau + right.tau) / 2)
    return sp.Matrix.hstack(*columns)


def _unit(n: int, j: int) -> list[int]:
    return [int(i == j) for i in range(n)]


def christoffel_coriolis(M: sp.Matrix, q, qd) -> sp.Matrix:
    """C_kj = Σ_i Γ_ijk q̇_i straight from the definition (thesis 2.3.3 (5), corrected)."""
    n = len(q)
    G = christoffel(M, q)
    return sp.Matrix(n, n, lambda k, j: sum((G[i][j][k] * qd[i] for i in range(n)), sp.Integer(0)))


# A pivot D_j of L D L^T at or below this fraction of tr M counts as zero.  For an exactly singular
# M, rounding leaves D_j near n·ε·tr M (1.4e-14 for n = 64), while the pivots of a physical robot
# (each at most M_jj, the inertia joint j moves) stay many decades above it.
SINGULAR_PIVOT = sp.Float("1e-12")


def forward_dynamics(model: Model, applied, motors: bool = True, program: Program | None = None,
                     with_checks: bool = False):
    """q̈ = M⁻¹ (τ − C q̇ − G) for the applied joint torques ``applied``.

    M is factored as L D Lᵀ and the system solved by substitution, step by step,
    so a ``program`` records O(n³) small assignments instead of a symbolic
    inverse (which is out of reach beyond a few joints).

    M⁻¹ exists only when every pivot D_j > 0.  A joint whose subtree carries no mass or inertia
    has D_j = 0: where that is so for every q, no division by it is formed (its q̈ would be
    arbitrary).  With ``with_checks`` the result is (q̈, checks), one check per pivot in the
    form of :class:`derive.codegen.ir.Function.checks` (expression ≥ 0 when the pivot is usable):
    D_j / tr M − SINGULAR_PIVOT, or −1 for a pivot that is zero for every q.  (tr M = 0 makes
    every check NaN, which fails too.)
    """
    n, zero = model.dof, [0] * model.dof
    chain = Chain.of(model, motors=motors)
    bias = newton_euler_classical(chain, qdd=zero, program=program).tau  # C q̇ + G
    M = _mass_matrix(chain, program)
    keep = program.let if program is not None else (lambda e: e)
    rhs = [keep(sp.sympify(a) - b) for a, b in zip(applied, bias)]
    L = [[sp.Integer(0)] * n for _ in range(n)]
    D = [sp.Integer(0)] * n
    checks = []
    trace = keep(sum((M[j, j] for j in range(n)), sp.Integer(0)))
    for j in range(n):
        D[j] = keep(M[j, j] - sum((L[j][k] ** 2 * D[k] for k in range(j)), sp.Integer(0)))
        singular = D[j] == 0
        message = f"mass matrix singular: pivot {j + 1} of L D L^T not positive (joint {model.joints[j].name})"
        checks.append((sp.Integer(-1) if singular else D[j] / trace - SINGULAR_PIVOT, message))
        for i in range(j + 1, n):
            if not singular:
                L[i][j] = keep((M[i, j] - sum((L[i][k] * L[j][k] * D[k] for k in range(j)), sp.Integer(0)))
                               / D[j])
    y = [sp.Integer(0)] * n
    for i in range(n):
        y[i] = keep(rhs[i] - sum((L[i][k] * y[k] for k in range(i)), sp.Integer(0)))
    x = [sp.Integer(0)] * n
    for i in reversed(range(n)):
        scaled = sp.Integer(0) if D[i] == 0 else y[i] / D[i]
        x[i] = keep(scaled - sum((L[k][i] * x[k] for k in range(i + 1, n)), sp.Integer(0)))
    qdd = sp.Matrix(x)
    return (qdd, tuple(checks)) if with_checks else qdd
