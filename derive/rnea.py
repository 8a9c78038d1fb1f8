"""Recursive Newton–Euler in the Lie-group form of thesis algorithm 2.3.2.

Initialisation: V_0 = 0, V̇_0 = −gravity (the thesis's (0, 0, 0, 0, g, 0) for
gravity g along −y), F_{n+1} = the wrench the end effector exerts on its
environment.

Outward, i = 1 … n::

    T_{i−1,i} = M_i e^{S_i q_i}
    V_i  = Ad(T_{i−1,i}⁻¹) V_{i−1} + S_i q̇_i
    a_i  = −ad(S_i q̇_i) V_i
    V̇_i = Ad(T_{i−1,i}⁻¹) V̇_{i−1} + S_i q̈_i + a_i

Inward, i = n … 1::

    F_i = Ad*(T_{i,i+1}⁻¹) F_{i+1} + J_i V̇_i − ad*(V_i)(J_i V_i)
    τ_i = S_iᵀ F_i

Motors (Siciliano 7.3.2): the rotor of joint i sits on link i − 1 at joint i,
spins at k_r q̇_i relative to it about the joint axis (for a prismatic joint
k_r is in rad/m, as through a ball screw), has axial inertia I_m and mass m_m.  It is a
body of its own in the recursion, in a frame fixed to link i − 1 at joint i
(exact for an axisymmetric rotor); its wrench loads link i − 1 and its axial
moment, times k_r, adds to the joint-side torque τ_i.
"""

from __future__ import annotations

from dataclasses import dataclass

import sympy as sp

from .kinematics import local_transforms
from .model import Joint, Model
from .program import Program
from .spatial import Ad, Ad_star, ad, ad_star, inverse_transform, link_inertia, screw, twist


@dataclass(frozen=True)
class Chain:
    """What every pass of the recursion shares for one model and one q."""

    model: Model
    T: tuple[sp.Matrix, ...]  # T_{i−1,i}(q)
    X: tuple[sp.Matrix, ...]  # Ad(T_{i−1,i}⁻¹): twists of frame i−1 into frame i
    X_star: tuple[sp.Matrix, ...]  # Ad*(T_{i−1,i}⁻¹) = Xᵀ: wrenches of frame i into frame i−1
    S: tuple[sp.Matrix, ...]  # joint screws in their own frames
    J: tuple[sp.Matrix, ...]  # link spatial inertias in the joint frames
    rotor: tuple[tuple | None, ...]  # (k_r, Ad(home⁻¹), its transpose, J_rotor, S_rotor) per joint

    @classmethod
    def of(cls, model: Model, q=None, motors: bool = True) -> "Chain":
        q = list(model.q if q is None else q)
        subs = dict(zip(model.q, q))
        T = tuple(A.xreplace(subs) for A in local_transforms(model))
        X = tuple(Ad(inverse_transform(Ti)) for Ti in T)
        rotor = []
        for j in model.joints:
            if motors and j.motor is not None:
                Xh = Ad(inverse_transform(j.local.home))
                rotor.append((j.motor.gear_ratio, Xh, Xh.T, rotor_inertia(j), rotor_screw(j)))
            else:
                rotor.append(None)
        return cls(model, T, X, tuple(x.T for x in X),
                   tuple(screw(j.local.axis, j.revolute) for j in model.joints),
                   tuple(link_inertia(j.link) for j in model.joints), tuple(rotor))


@dataclass(frozen=True)
class NewtonEuler:
    """Everything the recursion computes; per-link tuples are in joint order."""

    T: tuple[sp.Matrix, ...]  # T_{i−1,i}
    S: tuple[sp.Matrix, ...]  # joint screws in their own frames
    V: tuple[sp.Matrix, ...]
    a: tuple[sp.Matrix, ...]
    Vdot: tuple[sp.Matrix, ...]
    F: tuple[sp.Matrix, ...]  # wrench of link i−1 on link i, in frame i
    rotor_F: tuple[sp.Matrix | None, ...]  # wrench on each rotor (None: no motor)
    tau: sp.Matrix  # n×1 joint-side torques / forces


def rotor_screw(joint: Joint) -> sp.Matrix:
    """The rotor spins about the joint axis for either joint type (a ball screw for sliders)."""
    return screw(joint.local.axis, revolute=True)


def rotor_inertia(joint: Joint) -> sp.Matrix:
    """Spatial inertia of a joint's rotor: axial inertia I_m a aᵀ and mass m_m at the joint."""
    a = sp.Matrix(joint.local.axis)
    m = joint.motor
    return sp.diag(m.rotor_inertia * a * a.T, m.mass * sp.eye(3))


def rnea(model: Model, q=None, qd=None, qdd=None, gravity=None, f_ext=None,
         motors: bool = True, qd_right=None, program: Program | None = None) -> NewtonEuler:
    """Inverse dynamics of thesis 2.3.2 for any chain of revolute and prismatic joints.

    ``q, qd, qdd`` default to the model's symbols; ``gravity`` to the model's;
    ``f_ext`` is the 6×1 wrench (moment, force) the end effector exerts on its
    environment, in the tool frame.  ``motors=False`` ignores the motors.
    See :func:`newton_euler` for ``qd_right`` and ``program``.
    """
    return newton_euler(Chain.of(model, q, motors), qd, qdd, gravity, f_ext, qd_right, program)


def newton_euler(chain: Chain, qd=None, qdd=None, gravity=None, f_ext=None, qd_right=None,
                 program: Program | None = None) -> NewtonEuler:
    """The two recursions on a prepared :class:`Chain`.

    The velocity terms are a quadratic form in q̇.  ``qd_right`` makes them the
    bilinear form B(qd, qd_right): the right factor of every velocity product
    (``a_i = −ad(S_i q̇_i) V_i`` and ``ad*(V_i)(J_i V_i)``) then uses the twists
    of ``qd_right``.  Symmetrised, B gives the Christoffel Coriolis matrix.

    With a ``program``, every V_i, V̇_i, F_i is recorded as named intermediate
    values and the results refer to those names (``program.inline`` expands).
    """
    model, S, X = chain.model, chain.S, chain.X
    n = model.dof
    qd = list(model.qd if qd is None else qd)
    qdd = list(model.qdd if qdd is None else qdd)
    qd_r = qd if qd_right is None else list(qd_right)
    g = sp.Matrix(model.gravity if gravity is None else gravity)
    keep = program.let_matrix if program is not None else (lambda M: M)

    V_prev, W_prev, Vd_prev = sp.zeros(6, 1), sp.zeros(6, 1), twist((0, 0, 0), -g)
    V, W, acc, Vd, rotor_F = [], [], [], [], []
    for i in range(n):
        Vi = keep(X[i] * V_prev + S[i] * qd[i])
        Wi = Vi if qd_right is None else keep(X[i] * W_prev + S[i] * qd_r[i])
        ai = -ad(S[i] * qd[i]) * Wi
        Vdi = keep(X[i] * Vd_prev + S[i] * qdd[i] + ai)
        if chain.rotor[i] is not None:
            k, Xh, _, Jr, Sr = chain.rotor[i]
            Vr = Xh * V_prev + Sr * k * qd[i]
            Wr = Vr if qd_right is None else Xh * W_prev + Sr * k * qd_r[i]
            Vdr = Xh * Vd_prev + Sr * k * qdd[i] - ad(Sr * k * qd[i]) * Wr
            rotor_F.append(keep(Jr * Vdr - ad_star(Vr) * (Jr * Wr)))
        else:
            rotor_F.append(None)
        V.append(Vi), W.append(Wi), acc.append(ai), Vd.append(Vdi)
        V_prev, W_prev, Vd_prev = Vi, Wi, Vdi

    F = [None] * n
    if f_ext is None:
        F_next = sp.zeros(6, 1)
    else:
        F_next = Ad_star(inverse_transform(model.tool)) * sp.Matrix(f_ext)
    tau = sp.zeros(n, 1)
    for i in reversed(range(n)):
        J = chain.J[i]
        Fi = J * Vd[i] - ad_star(V[i]) * (J * W[i])
        if i + 1 < n:
            Fi += chain.X_star[i + 1] * F_next
            if rotor_F[i + 1] is not None:
                Fi += chain.rotor[i + 1][2] * rotor_F[i + 1]
        else:
            Fi += F_next
        F[i] = Fi = keep(Fi)
        tau[i] = (S[i].T * Fi)[0]
        if rotor_F[i] is not None:
            k, Sr = chain.rotor[i][0], chain.rotor[i][4]
            tau[i] += k * (Sr.T * rotor_F[i])[0]
        F_next = Fi
    return NewtonEuler(chain.T, S, tuple(V), tuple(acc), tuple(Vd), tuple(F), tuple(rotor_F), tau)
