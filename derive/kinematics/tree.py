"""Kinematics of trees on a fixed, free-flyer or planar root, in Pinocchio's conventions.

The root frame moves in the world by the model's :class:`~derive.models.model.Root`:

* ``fixed``: it is the world frame;
* ``free`` (Pinocchio's ``JointModelFreeFlyer``): q = (x, y, z, qx, qy, qz, qw), the position of
  the root origin in the world and the unit quaternion of its orientation; v = (vx, vy, vz, wx,
  wy, wz), the velocity of its origin and its angular velocity, both in the root frame;
* ``planar`` (``JointModelPlanar``): q = (x, y, cos θ, sin θ), v = (vx, vy, wz) in the root frame.

Joint i's frame sits on its parent's (``Model.parents``; −1 the root) at T = home · motion, as
on chains.  Generalised velocities are the root's v, then the joint rates: nv = nv_root + n.
World poses are recorded one joint at a time (R_i = R_p R_home R_motion, p_i = p_p + R_p t_i),
so the cost is linear in the joints.
"""

from __future__ import annotations

from typing import NamedTuple

import sympy as sp

from derive.algebra import geometry as g
from derive.algebra.program import Program
from derive.models.model import Model, tree_parents


class Pose(NamedTuple):
    """A frame in the world: rotation R (3×3) and origin p (3×1)."""

    R: sp.Matrix
    p: sp.Matrix


def _keep(program: Program | None):
    return program.let_matrix if program is not None else (lambda M: sp.Matrix(M))


def quaternion_rotation(qx, qy, qz, qw) -> sp.Matrix:
    """The rotation of a unit quaternion (x, y, z, w), as Pinocchio forms it (unit norm assumed)."""
    return sp.Matrix([
        [1 - 2 * (qy**2 + qz**2), 2 * (qx * qy - qz * qw), 2 * (qx * qz + qy * qw)],
        [2 * (qx * qy + qz * qw), 1 - 2 * (qx**2 + qz**2), 2 * (qy * qz - qx * qw)],
        [2 * (qx * qz - qy * qw), 2 * (qy * qz + qx * qw), 1 - 2 * (qx**2 + qy**2)]])


def root_pose(model: Model, program: Program | None = None) -> Pose:
    """The root frame in the world, from the root's q."""
    keep = _keep(program)
    kind, q = model.root.kind, model.root.q
    if kind == "fixed":
        return Pose(sp.eye(3), sp.zeros(3, 1))
    if kind == "free":
        x, y, z, qx, qy, qz, qw = q
        return Pose(keep(quaternion_rotation(qx, qy, qz, qw)), sp.Matrix([x, y, z]))
    x, y, c, s = q
    return Pose(sp.Matrix([[c, -s, 0], [s, c, 0], [0, 0, 1]]), sp.Matrix([x, y, 0]))


def root_screws(model: Model) -> sp.Matrix:
    """S_0, 6 × nv_root: the root's twist (ω, v) in its own frame is S_0 v_root (Pinocchio's v puts
    the linear part first; ours, angular first)."""
    kind = model.root.kind
    if kind == "fixed":
        return sp.zeros(6, 0)
    if kind == "free":
        S = sp.zeros(6, 6)
        for k in range(3):
            S[3 + k, k] = 1  # vx, vy, vz
            S[k, 3 + k] = 1  # wx, wy, wz
        return S
    S = sp.zeros(6, 3)
    S[3, 0], S[4, 1], S[2, 2] = 1, 1, 1  # vx, vy, wz
    return S


def joint_step(joint, q=None) -> tuple[sp.Matrix, sp.Matrix]:
    """(R, t) of T = home · motion: joint i's frame in its parent's at q."""
    q = joint.q if q is None else q
    R_home, t_home = sp.Matrix(joint.local.rotation), sp.Matrix(joint.local.xyz)
    if joint.revolute:
        return R_home * g.rot(joint.local.axis, q), t_home
    return R_home, t_home + R_home * sp.Matrix(joint.local.axis) * q


def world_poses(model: Model, program: Program | None = None) -> tuple[Pose, tuple[Pose, ...]]:
    """(root pose, pose of every joint frame in the world), each entry recorded once."""
    keep = _keep(program)
    base = root_pose(model, program)
    parents = tree_parents(model)
    out: list[Pose] = []
    for i, joint in enumerate(model.joints):
        R_p, p_p = base if parents[i] < 0 else out[parents[i]]
        R, t = joint_step(joint)
        out.append(Pose(keep(R_p * R), keep(p_p + R_p * t)))
    return base, tuple(out)


def frame_pose(model: Model, k: int, base: Pose, poses, program: Program | None = None) -> Pose:
    """The world pose of the model's frame k."""
    keep = _keep(program)
    frame = model.frames[k]
    R_b, p_b = base if frame.joint < 0 else poses[frame.joint]
    T = sp.Matrix(frame.pose)
    return Pose(keep(R_b * T[:3, :3]), keep(p_b + R_b * T[:3, 3]))


def homogeneous(pose: Pose) -> sp.Matrix:
    return g.homogeneous(pose.R, pose.p)


def frame_transforms(model: Model, program: Program | None = None) -> list[sp.Matrix]:
    """T (4×4, world) of every frame of the model, in its order."""
    base, poses = world_poses(model, program)
    return [homogeneous(frame_pose(model, k, base, poses, program)) for k in range(len(model.frames))]


def ancestors(model: Model, joint: int) -> list[int]:
    """``joint`` and every joint above it, from it up to the root's child (0-based; none for −1)."""
    parents, out = tree_parents(model), []
    while joint >= 0:
        out.append(joint)
        joint = parents[joint]
    return out


def axes(model: Model, poses, program: Program | None = None) -> list[sp.Matrix]:
    """Each joint's axis in world axes."""
    keep = _keep(program)
    return [keep(pose.R * sp.Matrix(j.local.axis)) for j, pose in zip(model.joints, poses)]


def point_jacobian(model: Model, joint: int, point: sp.Matrix, base: Pose, poses, z, program=None) -> sp.Matrix:
    """6 × nv: (ω; velocity of ``point``) in world axes (Pinocchio's LOCAL_WORLD_ALIGNED) for a
    point (world coordinates) fixed to joint ``joint``'s body (−1: the root); angular rows first."""
    keep = _keep(program)
    nr = model.root.nv
    J = sp.zeros(6, nr + model.dof)
    S0 = root_screws(model)
    r0 = keep(point - base.p) if nr else None
    for c in range(nr):
        w = base.R * S0[:3, c]
        v = base.R * S0[3:, c] + w.cross(r0)
        J[:3, c], J[3:, c] = w, v
    for i in ancestors(model, joint):
        if model.joints[i].revolute:
            J[:3, nr + i] = z[i]
            J[3:, nr + i] = z[i].cross(keep(point - poses[i].p))
        else:
            J[3:, nr + i] = z[i]
    return J


def frame_jacobians(model: Model, program: Program | None = None) -> list[sp.Matrix]:
    """J (6 × nv) of every frame of the model: the frame's angular velocity and the velocity of its
    origin, in world axes, for the generalised velocities v (root first); angular rows first."""
    base, poses = world_poses(model, program)
    z = axes(model, poses, program)
    out = []
    for k, frame in enumerate(model.frames):
        pose = frame_pose(model, k, base, poses, program)
        out.append(point_jacobian(model, frame.joint, pose.p, base, poses, z, program))
    return out
