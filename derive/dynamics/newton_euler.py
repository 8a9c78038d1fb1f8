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
from functools import cached_property

import sympy as sp

from derive.algebra.geometry import rot, skew
from derive.kinematics.forward import local_transforms
from derive.models.model import Joint, Model
from derive.algebra.program import Program
from derive.algebra.spatial import (Ad, Ad_star, ad, ad_star, inverse_transform, link_inertia, screw, twist, twist_to_child,
                      wrench_to_parent)


@dataclass(frozen=True)
class Chain:
    """What every pass of the recursion shares for one model and one q."""

    model: Model
    T: tuple[sp.Matrix, ...]  # T_{i−1,i}(q)
    S: tuple[sp.Matrix, ...]  # joint screws in their own frames
    J: tuple[sp.Matrix, ...]  # link spatial inertias in the joint frames
    rotor: tuple[tuple | None, ...]  # (k_r, home steps, J_rotor, S_rotor) per joint
    # T_{i−1,i} = home · motion as ((R_home, t_home), (R_motion, t_motion)): what the
    # recursion applies, step by step (the same maps as X and X_star)
    steps: tuple[tuple[tuple[sp.Matrix, sp.Matrix], ...], ...] = ()

    @cached_property
    def X(self) -> tuple[sp.Matrix, ...]:
        """Ad(T_{i−1,i}⁻¹): twists of frame i−1 into frame i (as matrices, for the thesis checks)."""
        return tuple(Ad(inverse_transform(Ti)) for Ti in self.T)

    @cached_property
    def X_star(self) -> tuple[sp.Matrix, ...]:
        """Ad*(T_{i−1,i}⁻¹) = Xᵀ: wrenches of frame i into frame i−1."""
        return tuple(x.T for x in self.X)

    @classmethod
    def of(cls, model: Model, q=None, motors: bool = True) -> "Chain":
        q = list(model.q if q is None else q)
        subs = dict(zip(model.q, q))
        T = tuple(A.xreplace(subs) for A in local_transforms(model))
        rotor, steps = [], []
        for j, qj in zip(model.joints, q):
            home = ((sp.Matrix(j.local.rotation), sp.Matrix(j.local.xyz)),)
            if j.revolute:
                motion = (rot(j.local.axis, qj), sp.zeros(3, 1))
            else:
                motion = (sp.eye(3), sp.Matrix(j.local.axis) * qj)
            steps.append(home + (motion,))
            if motors and j.motor is not None:
                rotor.append((j.motor.gear_ratio, home, rotor_inertia(j), rotor_screw(j)))
            else:
                rotor.append(None)
        return cls(model, T,
                   tuple(screw(j.local.axis, j.revolute) for j in model.joints),
                   tuple(link_inertia(j.link) for j in model.joints), tuple(rotor), tuple(steps))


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
    model, S = chain.model, chain.S
    n = model.dof
    qd = list(model.qd if qd is None else qd)
    qdd = list(model.qdd if qdd is None else qdd)
    qd_r = qd if qd_right is None else list(qd_right)
    g = sp.Matrix(model.gravity if gravity is None else gravity)
    keep = program.let_matrix if program is not None else (lambda M: M)

    V_prev, W_prev, Vd_prev = sp.zeros(6, 1), sp.zeros(6, 1), twist((0, 0, 0), -g)
    V, W, acc, Vd, rotor_F = [], [], [], [], []
    for i in range(n):
        steps = chain.steps[i]
        Vi = keep(twist_to_child(steps, V_prev) + S[i] * qd[i])
        Wi = Vi if qd_right is None else keep(twist_to_child(steps, W_prev) + S[i] * qd_r[i])
        ai = -ad(S[i] * qd[i]) * Wi
        Vdi = keep(twist_to_child(steps, Vd_prev) + S[i] * qdd[i] + ai)
        if chain.rotor[i] is not None:
            k, home, Jr, Sr = chain.rotor[i]
            Vr = twist_to_child(home, V_prev) + Sr * k * qd[i]
            Wr = Vr if qd_right is None else twist_to_child(home, W_prev) + Sr * k * qd_r[i]
            Vdr = twist_to_child(home, Vd_prev) + Sr * k * qdd[i] - ad(Sr * k * qd[i]) * Wr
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
            Fi += wrench_to_parent(chain.steps[i + 1], F_next)
            if rotor_F[i + 1] is not None:
                Fi += wrench_to_parent(chain.rotor[i + 1][1], rotor_F[i + 1])
        else:
            Fi += F_next
        F[i] = Fi = keep(Fi)
        tau[i] = (S[i].T * Fi)[0]
        if rotor_F[i] is not None:
            k, Sr = chain.rotor[i][0], chain.rotor[i][3]
            tau[i] += k * (Sr.T * rotor_F[i])[0]
        F_next = Fi
    return NewtonEuler(chain.T, S, tuple(V), tuple(acc), tuple(Vd), tuple(F), tuple(rotor_F), tau)


@dataclass(frozen=True)
class Classical:
    """What the classical recursion computes, per link in joint order (frame i coordinates)."""

    w: tuple[sp.Matrix, ...]  # angular velocity ω_i
    wd: tuple[sp.Matrix, ...]  # angular acceleration ω̇_i
    acc: tuple[sp.Matrix, ...]  # classical acceleration of the origin of frame i (gravity included)
    F: tuple[sp.Matrix, ...]  # wrench (moment, force) of link i−1 on link i, as in NewtonEuler
    tau: sp.Matrix


def velocity_matrix(w, wd) -> sp.Matrix:
    """U = [ω̇] + [ω]²: U r is the acceleration of a point at r relative to a moving origin."""
    W = skew(list(w))
    return skew(list(wd)) + W * W


def newton_euler_classical(chain: Chain, qd=None, qdd=None, gravity=None, f_ext=None,
                           program: Program | None = None) -> Classical:
    """The recursion of :func:`newton_euler` in classical vectors: what is emitted.

    Same physics, same frames, same results as the thesis's Ad/ad/ad* form
    (proven equal in the tests); it carries ω, ω̇ and the classical
    acceleration a of each frame origin instead of the twist and its
    derivative, so the linear velocity is never formed (Luh–Walker–Paul, in
    the "customised" arrangement of Khalil–Kleinfinger):

        outward   a_i = Rᵀ (a_{i−1} + U_{i−1} t_i),  U = [ω̇] + [ω]²,
                  ω_i = Rᵀ ω_{i−1} + z q̇_i,  ω̇_i = Rᵀ ω̇_{i−1} + z q̈_i + (Rᵀ ω_{i−1}) × z q̇_i
                  (a prismatic joint adds U z q + 2 ω × z q̇ + z q̈ to a instead);
        link i    f = m a + U h,  n = I_o ω̇ + ω × (I_o ω) + h × a   (h = m c, I_o about the origin);
        inward    F_i = (n, f) + the child's wrench moved by wrench_to_parent,  τ_i = Sᵀ F_i.

    Gravity enters as a_0 = −g.  Rotors (see the module docstring) are bodies in a
    frame fixed to link i − 1 at joint i, spinning at k_r q̇_i about the joint axis.
    """
    model = chain.model
    n = model.dof
    qd = list(model.qd if qd is None else qd)
    qdd = list(model.qdd if qdd is None else qdd)
    g = sp.Matrix(model.gravity if gravity is None else gravity)
    keep = program.let_matrix if program is not None else (lambda M: M)

    w, wd, acc = sp.zeros(3, 1), sp.zeros(3, 1), -g
    W, WD, A, rotor_F = [], [], [], []
    for i, joint in enumerate(model.joints):
        (Rh, th), (Rm, tm) = chain.steps[i]
        z = sp.Matrix(joint.local.axis)
        U = keep(velocity_matrix(w, wd))
        a_h = acc + U * th if any(x != 0 for x in th) else acc
        w_h, wd_h, a_h = Rh.T * w, Rh.T * wd, Rh.T * a_h
        if chain.rotor[i] is not None:
            k, _, Jr, _ = chain.rotor[i]
            w_r = w_h + z * k * qd[i]
            wd_r = wd_h + z * k * qdd[i] + w_h.cross(z * k * qd[i])
            rotor_F.append(keep(_body_wrench(Jr, w_r, wd_r, a_h, keep)))
        else:
            rotor_F.append(None)
        if joint.revolute:
            w0 = Rm.T * w_h
            w = keep(w0 + z * qd[i])
            wd = keep(Rm.T * wd_h + z * qdd[i] + w0.cross(z * qd[i]))
            acc = keep(Rm.T * a_h)
        else:
            U_h = velocity_matrix(w_h, wd_h)
            w, wd = w_h, wd_h
            acc = keep(a_h + U_h * tm + 2 * w_h.cross(z * qd[i]) + z * qdd[i])
        W.append(w), WD.append(wd), A.append(acc)

    F = [None] * n
    tau = sp.zeros(n, 1)
    F_next = None if f_ext is None else _tool_wrench(model, f_ext)
    for i in reversed(range(n)):
        Fi = _body_wrench(chain.J[i], W[i], WD[i], A[i], keep)
        if i + 1 < n:
            moved = wrench_to_parent(chain.steps[i + 1], F_next)
            Fi += sp.Matrix.vstack(moved[:3, :], keep(moved[3:, :]))
            if rotor_F[i + 1] is not None:
                Fi += wrench_to_parent(chain.rotor[i + 1][1], rotor_F[i + 1])
        elif F_next is not None:
            Fi += F_next
        F[i] = Fi = keep(Fi)
        tau[i] = (chain.S[i].T * Fi)[0]
        if rotor_F[i] is not None:
            k, Sr = chain.rotor[i][0], chain.rotor[i][3]
            tau[i] += k * (Sr.T * rotor_F[i])[0]
        F_next = Fi
    return Classical(tuple(W), tuple(WD), tuple(A), tuple(F), tau)


def _body_wrench(J: sp.Matrix, w, wd, a, keep=lambda M: M) -> sp.Matrix:
    """(n, f) = (I_o ω̇ + ω × (I_o ω) + h × a, m a + U h) from J = [[I_o, [h]], [−[h], m 1]].

    I_o ω̇ + ω × (I_o ω) is linear in the six inertia entries, with coefficients
    that are entries of U = [ω̇] + [ω]² (Khalil–Kleinfinger): for x,
    XX ω̇x − XY U₃₁ + XZ U₂₁ + YZ (U₂₂ − U₃₃) + (ZZ − YY) ωy ωz, and cyclically —
    U is formed for the force anyway, so I_o ω never is.
    """
    I, m = J[:3, :3], J[3, 3]
    h = sp.Matrix([J[2, 4], J[0, 5], J[1, 3]])
    U = keep(velocity_matrix(w, wd))
    f = m * a + U * h
    gyro = []
    for x, y, z in ((0, 1, 2), (1, 2, 0), (2, 0, 1)):
        gyro.append(I[x, x] * wd[x] - I[x, y] * U[z, x] + I[x, z] * U[y, x] + I[y, z] * (U[y, y] - U[z, z])
                    + (I[z, z] - I[y, y]) * w[y] * w[z])
    moment = sp.Matrix(gyro) + h.cross(a)
    return sp.Matrix.vstack(moment, f)


def _tool_wrench(model: Model, f_ext) -> sp.Matrix:
    """The end-effector wrench, given in the tool frame, on the last link in frame n."""
    tool = sp.Matrix(model.tool)
    return wrench_to_parent(((tool[:3, :3], tool[:3, 3]),), sp.Matrix(f_ext))
