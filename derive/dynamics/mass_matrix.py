"""The joint-space mass matrix M(q), column by column from the Newton–Euler recursion.

τ = M(q) q̈ + C(q, q̇) q̇ + G(q) is linear in q̈, so column j of M is the recursion at
(q, q̇ = 0, q̈ = e_j) without gravity: the torques that a unit acceleration of joint j
alone needs (Walker–Orin's method 1).  Units: kg·m² (revolute rows and columns), kg
(prismatic), kg·m (mixed).
"""

from __future__ import annotations

import sympy as sp

from derive.algebra.program import Program
from derive.dynamics.chain import Chain, prepared
from derive.dynamics.newton_euler import CLASSICAL, newton_euler
from derive.models.model import Model


def unit_vector(n: int, j: int) -> list[int]:
    """e_j of ℝⁿ (0-based j), as a list: the joint rates or accelerations of joint j alone."""
    return [int(i == j) for i in range(n)]


def mass_matrix(model: Model, motors: bool = True, program: Program | None = None,
                both_triangles: bool = False, q=None, *, chain: Chain | None = None) -> sp.Matrix:
    """M(q), n×n, symmetric positive (semi)definite, motors' rotors included unless ``motors=False``.

    ``both_triangles`` takes the upper triangle from the recursion too (the tests prove
    the two equal).  ``q`` defaults to the model's symbols (numbers give M at that
    configuration); ``chain`` is a :class:`Chain` of ``model`` prepared already.
    """
    return chain_mass_matrix(prepared(model, chain, q, motors), program, both_triangles)


def chain_mass_matrix(chain: Chain, program: Program | None = None, both_triangles: bool = False) -> sp.Matrix:
    """M of a prepared chain, by the classical recursion (what is emitted).

    Column j gives M_ij for i ≥ j; the upper triangle is its mirror image, M being
    symmetric, unless ``both_triangles``.
    """
    n = chain.model.dof
    zero = [0] * n
    columns = [newton_euler(chain, qd=zero, qdd=unit_vector(n, j), gravity=(0, 0, 0), program=program,
                            arrangement=CLASSICAL).tau
               for j in range(n)]
    M = sp.Matrix.hstack(*columns)
    if not both_triangles:
        for j in range(n):
            for i in range(j):
                M[i, j] = M[j, i]
    return M
