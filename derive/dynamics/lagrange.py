"""Lagrange's equations (thesis 2.3.3), derived from energies, independently of Newton–Euler.

Link velocities come from differentiating the forward kinematics (body twist
V_i = (T_0i⁻¹ Ṫ_0i)^∨, no recursion); kinetic energy T = ½ Σ V_iᵀ J_i V_i (plus
the rotors of Siciliano 7.3.2), potential energy U = −Σ m_i gᵀ p_Gi.  Then
M = ∂²T/∂q̇², G = ∂U/∂q, C from the Christoffel symbols of M, and
τ = M q̈ + C q̇ + G.
"""

from __future__ import annotations

from dataclasses import dataclass

import sympy as sp

from derive.algebra.spatial import Ad, inverse_transform, link_inertia
from derive.dynamics.chain import rotor_inertia, rotor_screw
from derive.dynamics.coriolis import christoffel_coriolis
from derive.kinematics.forward import frames
from derive.models.model import Model


@dataclass(frozen=True)
class Lagrangian:
    """The energies and the terms of τ = M q̈ + C q̇ + G they give, for the model's symbols."""

    T: sp.Expr  # kinetic energy, J
    U: sp.Expr  # potential energy, J (zero at the base frame's origin)
    M: sp.Matrix  # n×n mass matrix ∂²T/∂q̇²
    C: sp.Matrix  # n×n Christoffel Coriolis matrix of M
    G: sp.Matrix  # n×1 gravity torques ∂U/∂q
    tau: sp.Matrix  # n×1 joint torques / forces


def body_jacobians(model: Model) -> list[sp.Matrix]:
    """6×n body Jacobian of every link, in its joint frame: column k is (T_0i⁻¹ ∂T_0i/∂q_k)^∨, V_i = J_i q̇."""
    out = []
    for T in frames(model):
        Tinv = inverse_transform(T)
        cols = []
        for qk in model.q:
            X = Tinv * T.diff(qk)
            cols.append(sp.Matrix([X[2, 1], X[0, 2], X[1, 0], X[0, 3], X[1, 3], X[2, 3]]))
        out.append(sp.Matrix.hstack(*cols))
    return out


def lagrange(model: Model, motors: bool = True) -> Lagrangian:
    """Lagrange's equations of ``model`` (rotors included unless ``motors=False``; the rigid bodies, no
    joint friction); see the module docstring.  Chains with mimic joints are refused: their
    coordinates are not the joints' (:func:`derive.models.model.coupling`)."""
    if model.mimic:
        raise ValueError(f"{model.id}: Lagrange's equations take independent joints; the chain has mimic joints")
    n, q, qd, qdd = model.dof, model.q, sp.Matrix(model.qd), sp.Matrix(model.qdd)
    g = sp.Matrix(model.gravity)
    Js = body_jacobians(model)
    Ts = frames(model)
    M = sp.zeros(n, n)
    U = sp.Integer(0)
    for i, (joint, Jb, T) in enumerate(zip(model.joints, Js, Ts)):
        link = joint.link
        M += Jb.T * link_inertia(link) * Jb
        # m p_G = m (R c + p) = R h + m p, in the link's parameter frame
        P = T * sp.Matrix(link.frame)
        U -= (g.T * (P[:3, :3] * sp.Matrix(link.first_moment) + link.mass * P[:3, 3]))[0]
        if motors and joint.motor is not None:
            parent_J = Js[i - 1] if i > 0 else sp.zeros(6, n)
            parent_T = Ts[i - 1] if i > 0 else sp.eye(4)
            e = sp.zeros(1, n)
            e[i] = joint.motor.gear_ratio
            Jr = Ad(inverse_transform(joint.local.home)) * parent_J + rotor_screw(joint) * e
            M += Jr.T * rotor_inertia(joint) * Jr
            U -= joint.motor.mass * (g.T * (parent_T * sp.Matrix(joint.local.home))[:3, 3])[0]
    T_kin = ((qd.T * M * qd)[0]) / 2
    G = sp.Matrix([sp.diff(U, qi) for qi in q])
    C = christoffel_coriolis(M, q, model.qd)
    tau = M * qdd + C * qd + G
    return Lagrangian(T_kin, U, M, C, G, tau)
