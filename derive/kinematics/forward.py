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

All functions are pure: a model in, SymPy matrices out.  Written out in closed form, a
chain's pose is a tree that triples with every joint; with a ``program``
(:class:`derive.algebra.program.Program`) the products are recorded step by step instead
(the running product named after each joint), so the cost grows polynomially in
the number of joints.  :func:`structured` picks the closed form while it is small.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import reduce
from typing import NamedTuple

import sympy as sp

from derive.algebra import geometry as g
from derive.algebra import quaternion as quat
from derive.algebra.exact import compose, fold_constants, tree_size
from derive.algebra.program import Program
from derive.models.model import Joint, Model, serial
from derive.models.urdf import UrdfChain

__all__ = ["structured", "joint_motion", "local_transforms", "Kl", "fk", "base_transforms", "Ke", "home_pose",
           "joint_quaternion", "KqStep", "Kq_steps", "Kq", "Kq_one_line", "Kq_dual", "dh_transforms",
           "dh_fk", "space_screws", "poe_space", "poe_local", "frames", "jacobian", "link_poses", "entries"]


# Closed forms of at most this many tree nodes (all entries together) are written out;
# beyond it a chain keeps its recorded steps.  The largest printed thesis form, Kq of thesis_puma,
# has 49858 (counted on the recorded steps).
CLOSED_FORM_NODES = 60000


def _keep(program: Program | None):
    return program.let_matrix if program is not None else (lambda M: M)


def _product(matrices, program: Program | None = None) -> sp.Matrix:
    keep = _keep(program)
    return reduce(lambda a, b: keep(a * b), matrices, sp.eye(4))


def entries(value) -> list:
    """The entries of a matrix, or of a tuple of matrices (Kq's point and quaternion), in order."""
    if isinstance(value, sp.MatrixBase):
        return list(value)
    return [e for part in value for e in entries(part)]


def inlined_size(program: Program, exprs) -> int:
    """Tree nodes of ``exprs`` with the program's names replaced by their closed forms
    (counted without forming them: linear in the program's length)."""
    memo: dict = {}
    for s, e in program.assignments:
        memo[s] = tree_size(e, memo)
    return sum(tree_size(e, memo) for e in exprs)


class Structured(NamedTuple):
    """A derived value and the recorded assignments (symbol, expression) it refers to (none: closed form)."""

    value: sp.Matrix | tuple
    steps: tuple[tuple[sp.Symbol, sp.Expr], ...]


def structured(build, model: Model, *args, budget: int = CLOSED_FORM_NODES) -> Structured:
    """``build(model, *args)`` (a matrix or a tuple of them) and the assignments it refers to.

    The exact closed form (no assignments) while it has at most ``budget`` tree nodes, its
    exact constants counted too; else the recorded form: ``build(..., program=Program())`` on
    the model with its irrational constants folded to floats (:func:`derive.models.model.fold_constants`)
    and the assignments its entries need, in dependency order.  Deciding costs one recorded
    build, polynomial in the joints.
    """
    program = Program("k")
    if inlined_size(program, entries(build(model, *args, program=program))) <= budget:
        return Structured(build(model, *args), ())
    program = Program("k")
    value = build(fold_constants(model), *args, program=program)
    return Structured(value, tuple(program.needed(entries(value))))


def joint_motion(joint: Joint) -> sp.Matrix:
    """Motion of the joint in its own frame: rotation about, or slide along, its axis."""
    axis = joint.local.axis
    if joint.revolute:
        return g.homogeneous(g.rot(axis, joint.q))
    return g.translation(axis * joint.q)


def local_transforms(model: Model) -> list[sp.Matrix]:
    """A_j = T_{j−1,j}(q_j) = [R_home, t; 0 1] · motion_j (thesis 3.1.3's A1…A6); serial chains only."""
    return [sp.Matrix(j.local.home) * joint_motion(j) for j in serial(model, "a product along the chain").joints]


def frames(model: Model, program: Program | None = None) -> list[sp.Matrix]:
    """T_0_j for j = 1…n: every joint frame in the base frame."""
    keep = _keep(program)
    out, T = [], sp.eye(4)
    for A in local_transforms(model):
        T = keep(T * A)
        out.append(T)
    return out


def Kl(model: Model, program: Program | None = None) -> sp.Matrix:
    """Pose of the last joint frame in the base frame, by local frames (thesis 3.1.3)."""
    return _product(local_transforms(model), program)


def fk(model: Model, program: Program | None = None) -> sp.Matrix:
    """Pose of the end effector (the model's tool frame) in the base frame."""
    return Kl(model, program) * sp.Matrix(model.tool)


def home_pose(model: Model) -> sp.Matrix:
    """Pose of the last joint frame at q = 0 (a constant: see :func:`derive.models.model.compose`)."""
    return reduce(compose, (j.local.home for j in model.joints), sp.eye(4))


def base_transforms(model: Model) -> list[sp.Matrix]:
    """A_j of thesis 3.1.2: [R(θ, v), (I − R) t; 0 1], or [I, v q; 0 1] for a slider."""
    out = []
    for j in serial(model, "the product of conjugations").joints:
        v, t = sp.Matrix(j.base.axis), sp.Matrix(j.base.point)
        if j.revolute:
            R = g.rot(v, j.q)
            out.append(g.homogeneous(R, (sp.eye(3) - R) * t))
        else:
            out.append(g.translation(v * j.q))
    return out


def Ke(model: Model, program: Program | None = None) -> sp.Matrix:
    """A_1 ⋯ A_n of thesis 3.1.2: displacement of the home pose, in the base frame."""
    return _product(base_transforms(model), program)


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


def Kq_steps(model: Model, point, program: Program | None = None) -> list[KqStep]:
    """The step-by-step quaternion chain, last joint first (thesis 3.1.4 example)."""
    keep = _keep(program)
    V = sp.Matrix(list(point))
    steps = []
    for n, joint in reversed(list(enumerate(model.joints, start=1))):
        if not joint.revolute:
            V = V + sp.Matrix(joint.local.axis) * joint.q
        q = joint_quaternion(joint)
        rotated = quat.rotate(q, V)
        passed = keep(rotated + sp.Matrix(joint.local.xyz))
        steps.append(KqStep(n, q, V, rotated, passed))
        V = passed
    return steps


def Kq(model: Model, point, program: Program | None = None) -> tuple[sp.Matrix, sp.Matrix]:
    """Tool point (given in frame n) in the base frame, and the total rotation quaternion."""
    keep = _keep(program)
    steps = Kq_steps(model, point, program)
    total = reduce(lambda a, b: keep(quat.qmul(a, b)), (joint_quaternion(j) for j in model.joints),
                   sp.Matrix([1, 0, 0, 0]))
    return steps[-1].passed_on, total


def Kq_one_line(model: Model, V, program: Program | None = None) -> sp.Matrix:
    """The printed one-line form q1 * … * qn * V * qn⁻¹ * … * q1⁻¹ (vector part).

    It rotates ``V`` but never adds the frame offsets t_j, so it transforms
    directions, not points: it equals the rotation part of Kl applied to V.
    """
    keep = _keep(program)
    qs = [joint_quaternion(j) for j in model.joints]
    x = quat.pure(V)
    for q in reversed(qs):
        x = keep(quat.qmul(quat.qmul(q, x), quat.conj(q)))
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


def dh_fk(model: Model, program: Program | None = None) -> sp.Matrix:
    """Product of the DH matrices: pose of DH frame n in the base frame."""
    return _product(dh_transforms(model), program)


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


def poe_space(model: Model, program: Program | None = None) -> sp.Matrix:
    """e^{ξ1 q1} ⋯ e^{ξn qn} M: space-frame product of exponentials, M = home pose."""
    exps = [g.exp_twist(w, v, j.q) for (w, v), j in zip(space_screws(model), model.joints)]
    return _product(exps, program) * home_pose(model)


def poe_local(model: Model, program: Program | None = None) -> sp.Matrix:
    """T_{i−1,i} = M_i e^{S_i q_i} multiplied along the chain (thesis 2.3.1 (9))."""
    out = []
    for j in model.joints:
        axis = sp.Matrix(j.local.axis)
        w, v = (axis, sp.zeros(3, 1)) if j.revolute else (sp.zeros(3, 1), axis)
        out.append(sp.Matrix(j.local.home) * g.exp_twist(w, v, j.q))
    return _product(out, program)


def jacobian(model: Model, program: Program | None = None) -> sp.Matrix:
    """Geometric Jacobian of the end effector, 6×n, rows in the thesis's twist order:
    angular velocity (ωx, ωy, ωz) and linear velocity of the tool point (vx, vy, vz),
    both in the base frame.  Linear rows by differentiating the tool position;
    angular columns are the joint axes in the base frame (zero for sliders).

    With a ``program``, from the recorded frames instead (no closed form to differentiate):
    column k is (z_k, z_k × (p − o_k)) for a revolute joint, (0, z_k) for a slider, with
    z_k the joint axis and o_k the joint frame origin in the base frame, p the tool point."""
    if program is not None:
        return _jacobian_from_frames(model, program)
    p = fk(model)[:3, 3]
    linear = p.jacobian(list(model.q))
    angular = sp.zeros(3, model.dof)
    for k, (joint, T) in enumerate(zip(model.joints, frames(model))):
        if joint.revolute:
            angular[:, k] = T[:3, :3] * sp.Matrix(joint.local.axis)
    return angular.col_join(linear)


def _jacobian_from_frames(model: Model, program: Program) -> sp.Matrix:
    Ts = frames(model, program)
    p = (Ts[-1] * sp.Matrix(model.tool))[:3, 3]
    J = sp.zeros(6, model.dof)
    for k, (joint, T) in enumerate(zip(model.joints, Ts)):
        z = program.let_matrix(T[:3, :3] * sp.Matrix(joint.local.axis))
        if joint.revolute:
            J[:3, k] = z
            J[3:, k] = z.cross(p - T[:3, 3])
        else:
            J[3:, k] = z
    return J


def link_poses(chain: UrdfChain) -> dict[str, sp.Matrix]:
    """Pose in the base frame of every URDF link on the chain (or carried by it), symbolic in q."""
    T = [sp.eye(4)] + frames(chain.model)
    return {name: T[k] * pose for name, (k, pose) in chain.links.items()}
