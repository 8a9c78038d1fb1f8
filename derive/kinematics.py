"""Forward kinematics of a serial chain by the thesis's three methods and more.

- :func:`Ke`: every joint as the conjugation ``[R(θ, v), (I − R) t; 0 1]`` of a
  rotation about an axis through ``t``, all in the base frame (thesis 3.1.2);
  a prismatic joint is ``[I, v q; 0 1]``.  ``Ke`` is the displacement of the
  home pose: it maps home base-frame coordinates to current ones.
- :func:`Kl`: every joint as ``[R_home R(θ, v), t; 0 1]`` in its own frame,
  multiplied along the chain (thesis 3.1.3): the pose of frame n in the base.
- :func:`Kq`: the quaternion chain of thesis 3.1.4 in the step-by-step form
  its worked example carries out (rotate by q_j, then add the frame offset t_j);
  :func:`Kq_one_line` is the printed one-line form
  ``q1 * … * qn * V * qn⁻¹ * … * q1⁻¹``, and :func:`Kq_dual` the dual-quaternion
  chain, which also handles prismatic joints.
- :func:`dh_fk` (standard or modified DH) and the products of exponentials
  :func:`poe_space` (Murray–Li–Sastry) and :func:`poe_local` (thesis 2.3.1 (9)).

All functions are pure: a model in, SymPy matrices out.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import reduce

import sympy as sp

from . import geometry as g
from . import quaternion as quat
from .model import Joint, Model

__all__ = ["joint_motion", "local_transforms", "Kl", "fk", "base_transforms", "Ke", "home_pose",
           "joint_quaternion", "KqStep", "Kq_steps", "Kq", "Kq_one_line", "Kq_dual", "dh_transforms",
           "dh_fk", "space_screws", "poe_space", "poe_local", "frames", "jacobian"]


def _product(matrices) -> sp.Matrix:
    return reduce(lambda a, b: a * b, matrices, sp.eye(4))


def joint_motion(joint: Joint) -> sp.Matrix:
    """Motion of the joint in its own frame: rotation about, or slide along, its axis."""
    axis = joint.local.axis
    if joint.revolute:
        return g.homogeneous(g.rot(axis, joint.q))
    return g.translation(axis * joint.q)


def local_transforms(model: Model) -> list[sp.Matrix]:
    """A_j = T_{j−1,j}(q_j) = [R_home, t; 0 1] · motion_j (thesis 3.1.3's A1…A6)."""
    return [sp.Matrix(j.local.home) * joint_motion(j) for j in model.joints]


def frames(model: Model) -> list[sp.Matrix]:
    """T_0_j for j = 1…n: every joint frame in the base frame."""
    out, T = [], sp.eye(4)
    for A in local_transforms(model):
        T = T * A
        out.append(T)
    return out


def Kl(model: Model) -> sp.Matrix:
    """Pose of the last joint frame in the base frame, by local frames (thesis 3.1.3)."""
    return _product(local_transforms(model))


def fk(model: Model) -> sp.Matrix:
    """Pose of the end effector (the model's tool frame) in the base frame."""
    return Kl(model) * sp.Matrix(model.tool)


def home_pose(model: Model) -> sp.Matrix:
    """Pose of the last joint frame at q = 0."""
    return _product(sp.Matrix(j.local.home) for j in model.joints)


def base_transforms(model: Model) -> list[sp.Matrix]:
    """A_j of thesis 3.1.2: [R(θ, v), (I − R) t; 0 1], or [I, v q; 0 1] for a slider."""
    out = []
    for j in model.joints:
        v, t = sp.Matrix(j.base.axis), sp.Matrix(j.base.point)
        if j.revolute:
            R = g.rot(v, j.q)
            out.append(g.homogeneous(R, (sp.eye(3) - R) * t))
        else:
            out.append(g.translation(v * j.q))
    return out


def Ke(model: Model) -> sp.Matrix:
    """A_1 ⋯ A_n of thesis 3.1.2: displacement of the home pose, in the base frame."""
    return _product(base_transforms(model))


def joint_quaternion(joint: Joint) -> sp.Matrix:
    """Rotation quaternion of T_{j−1,j}: home orientation times the joint rotation."""
    q_home = sp.Matrix(joint.local.quaternion)
    if not joint.revolute:
        return q_home
    return quat.qmul(q_home, quat.from_axis_angle(joint.local.axis, joint.q))


@dataclass(frozen=True)
class KqStep:
    """One step of the worked example of 3.1.4: V′ = q V q⁻¹, passed on as V′ + t."""

    joint: int  # 1-based joint number
    q: sp.Matrix  # the step's rotation quaternion
    V: sp.Matrix  # vector to rotate, in frame j (after the joint's own slide)
    V_rotated: sp.Matrix  # q * V * q⁻¹, in frame j − 1 axes
    passed_on: sp.Matrix  # V′ + t_j: the point in frame j − 1


def Kq_steps(model: Model, point) -> list[KqStep]:
    """The step-by-step quaternion chain, last joint first (thesis 3.1.4 example)."""
    V = sp.Matrix(list(point))
    steps = []
    for n, joint in reversed(list(enumerate(model.joints, start=1))):
        if not joint.revolute:
            V = V + sp.Matrix(joint.local.axis) * joint.q
        q = joint_quaternion(joint)
        rotated = quat.rotate(q, V)
        passed = rotated + sp.Matrix(joint.local.xyz)
        steps.append(KqStep(n, q, V, rotated, passed))
        V = passed
    return steps


def Kq(model: Model, point) -> tuple[sp.Matrix, sp.Matrix]:
    """Tool point (given in frame n) in the base frame, and the total rotation quaternion."""
    steps = Kq_steps(model, point)
    total = reduce(quat.qmul, (joint_quaternion(j) for j in model.joints), sp.Matrix([1, 0, 0, 0]))
    return steps[-1].passed_on, total


def Kq_one_line(model: Model, V) -> sp.Matrix:
    """The printed one-line form q1 * … * qn * V * qn⁻¹ * … * q1⁻¹ (vector part).

    It rotates ``V`` but never adds the frame offsets t_j, so it transforms
    directions, not points: it equals the rotation part of Kl applied to V.
    """
    qs = [joint_quaternion(j) for j in model.joints]
    x = quat.pure(V)
    for q in reversed(qs):
        x = quat.qmul(quat.qmul(q, x), quat.conj(q))
    return quat.vector(x)


def Kq_dual(model: Model) -> quat.DualQuaternion:
    """The chain as a product of unit dual quaternions (revolute and prismatic joints)."""
    total = quat.DualQuaternion.from_rotation(sp.Matrix([1, 0, 0, 0]))
    for j in model.joints:
        home = quat.DualQuaternion.from_rotation_translation(j.local.quaternion, j.local.xyz)
        if j.revolute:
            motion = quat.DualQuaternion.from_rotation(quat.from_axis_angle(j.local.axis, j.q))
        else:
            motion = quat.DualQuaternion.from_translation(sp.Matrix(j.local.axis) * j.q)
        total = total * home * motion
    return total


def dh_transforms(model: Model) -> list[sp.Matrix]:
    """The DH matrices of the model's table with the joint variables added."""
    out = []
    for j in model.joints:
        if j.dh is None:
            raise ValueError(f"model {model.id}: joint {j.name} has no DH parameters")
        theta = j.dh.theta + (j.q if j.revolute else 0)
        d = j.dh.d + (0 if j.revolute else j.q)
        if j.dh.convention == "standard":
            out.append(g.dh_standard(theta, d, j.dh.a, j.dh.alpha))
        else:
            out.append(g.dh_modified(j.dh.alpha, j.dh.a, theta, d))
    return out


def dh_fk(model: Model) -> sp.Matrix:
    """Product of the DH matrices: pose of DH frame n in the base frame."""
    return _product(dh_transforms(model))


def space_screws(model: Model) -> list[tuple[sp.Matrix, sp.Matrix]]:
    """Joint screws (ω, v) in the base frame at home: (v̂, −v̂ × p) or (0, v̂)."""
    out = []
    for j in model.joints:
        axis, point = sp.Matrix(j.base.axis), sp.Matrix(j.base.point)
        if j.revolute:
            out.append((axis, -axis.cross(point)))
        else:
            out.append((sp.zeros(3, 1), axis))
    return out


def poe_space(model: Model) -> sp.Matrix:
    """e^{ξ1 q1} ⋯ e^{ξn qn} M: space-frame product of exponentials, M = home pose."""
    exps = [g.exp_twist(w, v, j.q) for (w, v), j in zip(space_screws(model), model.joints)]
    return _product(exps) * home_pose(model)


def poe_local(model: Model) -> sp.Matrix:
    """T_{i−1,i} = M_i e^{S_i q_i} multiplied along the chain (thesis 2.3.1 (9))."""
    out = []
    for j in model.joints:
        axis = sp.Matrix(j.local.axis)
        w, v = (axis, sp.zeros(3, 1)) if j.revolute else (sp.zeros(3, 1), axis)
        out.append(sp.Matrix(j.local.home) * g.exp_twist(w, v, j.q))
    return _product(out)


def jacobian(model: Model) -> sp.Matrix:
    """Geometric Jacobian of the end effector, 6×n, rows in the thesis's twist order:
    angular velocity (ωx, ωy, ωz) and linear velocity of the tool point (vx, vy, vz),
    both in the base frame.  Linear rows by differentiating the tool position;
    angular columns are the joint axes in the base frame (zero for sliders)."""
    p = fk(model)[:3, 3]
    linear = p.jacobian(list(model.q))
    angular = sp.zeros(3, model.dof)
    for k, (joint, T) in enumerate(zip(model.joints, frames(model))):
        if joint.revolute:
            angular[:, k] = T[:3, :3] * sp.Matrix(joint.local.axis)
    return angular.col_join(linear)
