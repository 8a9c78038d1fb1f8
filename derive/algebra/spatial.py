"""Spatial (Lie-group) algebra of thesis 2.3.1, after Murray–Li–Sastry and Park.

Twists and wrenches are 6×1 columns in the thesis's order: angular part
first, ``V = (ω, v)``, ``F = (moment, force)``.  A transform ``G = [R, b; 0 1]``
maps child to parent coordinates, and

- ``Ad(G) = [[R, 0], [[b] R, R]]`` carries twists from the child frame to the
  parent (thesis (2)): ``V_parent = Ad(G) V_child``;
- ``Ad_star(G) = Ad(G)ᵀ = [[Rᵀ, Rᵀ [b]ᵀ], [0, Rᵀ]]`` (thesis (4)); wrenches go
  the other way, ``F_child = Ad_star(G) F_parent``, and
  ``F_parent = Ad_star(G⁻¹) F_child`` (the map the recursion of 2.3.2 uses);
- ``ad(V) = [[[ω], 0], [[v], [ω]]]`` (thesis (6)), ``ad_star(V) = ad(V)ᵀ`` (8);
- ``spatial_inertia(m, r, I) = [[I − m[r]², m[r]], [−m[r], m 1]]`` (2.3.2 (2))
  about a frame whose origin is at −r from the centre of mass, i.e. the centre
  of mass is at ``r`` in that frame, ``I`` about the centre of mass.
"""

from __future__ import annotations

import sympy as sp

from derive.algebra.geometry import exp_twist, inverse_transform, skew

__all__ = ["skew", "twist", "exp_twist", "Ad", "Ad_star", "ad", "ad_star", "spatial_inertia",
           "inverse_transform", "screw", "link_inertia", "twist_to_child", "wrench_to_parent"]


def twist(w, v) -> sp.Matrix:
    """(ω, v) as one 6×1 column."""
    return sp.Matrix(list(w) + list(v))


def screw(axis, revolute: bool) -> sp.Matrix:
    """Joint screw S in the joint's own frame: (a, 0) for revolute, (0, a) for prismatic."""
    zero = [0, 0, 0]
    return twist(axis, zero) if revolute else twist(zero, axis)


def Ad(G) -> sp.Matrix:
    """Adjoint of G = [R, b; 0 1] acting on twists (thesis 2.3.1 (2))."""
    G = sp.Matrix(G)
    R, b = G[:3, :3], G[:3, 3]
    return _blocks(R, sp.zeros(3), skew(b) * R, R)


def Ad_star(G) -> sp.Matrix:
    """Dual adjoint, the transpose of Ad(G) (thesis 2.3.1 (4))."""
    return Ad(G).T


def twist_to_child(steps, V) -> sp.Matrix:
    """Ad(T⁻¹) V for T = G_1 G_2 … given as ``steps`` ((R_1, t_1), (R_2, t_2), …).

    The same map as ``Ad(inverse_transform(T)) * V``, applied step by step:
    ω' = Rᵀ ω, v' = Rᵀ (v + ω × t).  With the constant home pose and the joint
    motion as separate steps, exact zeros and ±1 of the geometry stay visible
    and no products of two rotations (sin² + cos²) are formed.
    """
    V = sp.Matrix(V)
    w, v = V[:3, 0], V[3:, 0]
    for R, t in steps:
        if any(x != 0 for x in t):
            v = v + w.cross(t)
        w, v = R.T * w, R.T * v
    return sp.Matrix.vstack(w, v)


def wrench_to_parent(steps, F) -> sp.Matrix:
    """Ad*(T⁻¹) F = Ad(T⁻¹)ᵀ F step by step: f' = R f, m' = R m + t × f' (last step first)."""
    F = sp.Matrix(F)
    m, f = F[:3, 0], F[3:, 0]
    for R, t in reversed(steps):
        f = R * f
        m = R * m
        if any(x != 0 for x in t):
            m = m + sp.Matrix(t).cross(f)
    return sp.Matrix.vstack(m, f)


def ad(V) -> sp.Matrix:
    """Lie bracket matrix: ad(V) h = [V, h] (thesis 2.3.1 (6))."""
    V = sp.Matrix(V)
    W = skew(V[:3, 0])
    return _blocks(W, sp.zeros(3), skew(V[3:, 0]), W)


def ad_star(V) -> sp.Matrix:
    """Dual of ad: ad(V)ᵀ (thesis 2.3.1 (8))."""
    return ad(V).T


def spatial_inertia(m, r, I) -> sp.Matrix:
    """J = [[I − m[r]², m[r]], [−m[r], m 1]] (thesis 2.3.2 (2))."""
    K = skew(list(r))
    return _blocks(sp.Matrix(I) - m * K * K, m * K, -m * K, m * sp.eye(3))


def link_inertia(link) -> sp.Matrix:
    """J of a link from its ten standard parameters: [[I_o, [h]], [−[h], m 1]].

    Equal to ``spatial_inertia(m, c, I_c)`` with h = m c and I_o = I_c − m[c]²,
    but linear in the parameters, so it also serves symbolic (regressor) models;
    moved from the link's parameter frame into its joint frame.
    """
    K = skew(list(link.first_moment))
    J = _blocks(sp.Matrix(link.inertia_origin), K, -K, link.mass * sp.eye(3))
    if link.frame == sp.eye(4):
        return J
    X = Ad(inverse_transform(link.frame))  # joint-frame twists into the parameter frame
    return X.T * J * X


def _blocks(A, B, C, D) -> sp.Matrix:
    """[[A, B], [C, D]] for 3×3 blocks (BlockMatrix is far slower to build)."""
    return sp.Matrix.vstack(sp.Matrix.hstack(A, B), sp.Matrix.hstack(C, D))
