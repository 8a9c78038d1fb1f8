"""The Coriolis/centrifugal matrix C(q, q̇) of the Christoffel symbols, by polarisation of the recursion.

C is the matrix of the Christoffel symbols of the first kind of M (thesis 2.3.3 (5),
with the sign of its last term corrected)::

    Γ_ijk = ½ (∂M_kj/∂q_i + ∂M_ki/∂q_j − ∂M_ij/∂q_k),   C_kj = Σ_i Γ_ijk q̇_i,

the one choice of C (among all with C q̇ the same torques) for which Ṁ − 2C is skew.
"""

from __future__ import annotations

import sympy as sp

from derive.algebra.program import Program
from derive.dynamics.chain import Chain, prepared
from derive.dynamics.mass_matrix import unit_vector
from derive.dynamics.newton_euler import LIE_GROUP, newton_euler
from derive.models.model import Model


def coriolis_matrix(model: Model, motors: bool = True, program: Program | None = None, q=None,
                    qd=None, *, chain: Chain | None = None) -> sp.Matrix:
    """The Christoffel C(q, q̇), n×n: C q̇ is the Coriolis/centrifugal torque, Ṁ − 2C is skew.

    The velocity torque h(q̇) = τ(q, q̇, 0) without gravity is a quadratic form,
    h_k = Σ_ij Γ_ijk q̇_i q̇_j with Γ symmetric in i, j, so column j of C is its
    polarisation Γ(q̇, e_j) = ½ (B(q̇, e_j) + B(e_j, q̇)), where B is the
    bilinear Newton–Euler recursion (Lie-group arrangement, the one with a bilinear
    form).  That is the matrix of the Christoffel symbols, obtained without
    differentiating M (see :func:`christoffel_coriolis`).
    ``q``, ``qd`` default to the model's symbols (numbers give C at that state);
    ``chain`` is a :class:`Chain` of ``model`` prepared already (then ``q`` is its own).
    """
    n, zero = model.dof, [0] * model.dof
    chain = prepared(model, chain, q, motors)
    qd = list(model.qd if qd is None else qd)
    columns = []
    for j in range(n):
        e = unit_vector(n, j)
        left = newton_euler(chain, qd=qd, qd_right=e, qdd=zero, gravity=(0, 0, 0), program=program,
                            arrangement=LIE_GROUP)
        right = newton_euler(chain, qd=e, qd_right=qd, qdd=zero, gravity=(0, 0, 0), program=program,
                             arrangement=LIE_GROUP)
        columns.append((left.tau + right.tau) / 2)
    return sp.Matrix.hstack(*columns)


def christoffel(M: sp.Matrix, q) -> list[list[list[sp.Expr]]]:
    """Γ[i][j][k] = ½ (∂M_kj/∂q_i + ∂M_ki/∂q_j − ∂M_ij/∂q_k) of an n×n M(q), q its n coordinates."""
    n = len(q)
    dM = [M.diff(qk) for qk in q]
    return [[[(dM[i][k, j] + dM[j][k, i] - dM[k][i, j]) / 2 for k in range(n)] for j in range(n)]
            for i in range(n)]


def christoffel_coriolis(M: sp.Matrix, q, qd) -> sp.Matrix:
    """C_kj = Σ_i Γ_ijk q̇_i straight from the definition (thesis 2.3.3 (5), corrected), n×n."""
    n = len(q)
    G = christoffel(M, q)
    return sp.Matrix(n, n, lambda k, j: sum((G[i][j][k] * qd[i] for i in range(n)), sp.Integer(0)))
