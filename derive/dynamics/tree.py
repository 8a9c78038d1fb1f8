"""Dynamics of trees on a fixed, free-flyer or planar root, in Pinocchio's conventions.

Frames, the root's coordinates and the generalised velocities v (root first, nv = nv_root + n)
are those of :mod:`derive.kinematics.tree`.  Every algorithm visits each joint a bounded number
of times per output entry it computes, recording its values in a program, so the cost grows with
the joints and the depth of the tree, never with the products of its branches:

* ``inverse_dynamics`` (RNEA): the recursion of the chains (the classical arrangement of
  :mod:`derive.dynamics.newton_euler`) run outward from the root and inward from the leaves, each
  joint's wrench carried to its parent; a moving root is a body of its own.  The first nv_root
  rows of τ are the wrench on the root in the root frame, in Pinocchio's order (force, then
  torque, for the free flyer).  Gravity is the world's, an acceleration −g of the world.
* ``mass_matrix`` (CRBA): composite bodies of each subtree, as ten inertial parameters in the
  joint frame; M_ij only for i on the path from j to the root, so an entry between two branches
  is an exact zero that is never computed.
* ``forward_dynamics``: M q̈ = τ − nle by the L D Lᵀ factorisation that the tree allows without
  fill-in (Featherstone's LTDL, RBDA 6.5, on the dof parents λ: the root's dofs a chain, each
  joint's dof below its parent's), with the pivots checked as on chains.
* ``com``, ``com_jacobian``, ``centroidal_map``: the centre of mass in the world, its 3 × nv
  Jacobian, and Ag (6 × nv): the momentum (linear, then angular about the centre of mass, world
  axes) of v, as Pinocchio's ``computeCentroidalMap``.  The root body counts only when the root
  moves (a fixed root's body is the world's, as in Pinocchio).
* ``regressor``: τ = Y π, linear in ten standard parameters per body (the root body's first when the
  root moves; Khalil's names, as :mod:`derive.dynamics.regressor` on chains): the RNEA's own outward
  pass, then each body's ten unit wrenches carried to its ancestors' rows and the root's, so a row
  of another branch is an exact zero.  Pinocchio's ``computeJointTorqueRegressor``, column by column,
  where the joint frames are the URDF's.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import NamedTuple

import sympy as sp

from derive.algebra.exact import substitute
from derive.algebra.geometry import skew
from derive.algebra.program import Program
from derive.algebra.spatial import screw, wrench_to_parent
from derive.dynamics.chain import JointSteps, joint_steps
from derive.dynamics.forward_dynamics import SINGULAR_PIVOT
from derive.dynamics.friction import columns as friction_columns
from derive.dynamics.friction import joint_friction
from derive.dynamics.newton_euler import CLASSICAL, LinkVectors, body_wrench
from derive.dynamics.regressor import NAMES
from derive.dynamics.regressor import parameter_symbols as chain_parameter_symbols
from derive.kinematics import tree as kt
from derive.models.model import Link, Model, joint_frame_link, tree_parents


class Body(NamedTuple):
    """Ten inertial parameters in one frame: mass, first moment h = m c (3×1), inertia about the origin."""

    m: sp.Expr
    h: sp.Matrix
    I: sp.Matrix

    @classmethod
    def of(cls, link: Link | None) -> "Body":
        if link is None:
            return cls(sp.Integer(0), sp.zeros(3, 1), sp.zeros(3, 3))
        link = joint_frame_link(link)
        return cls(link.mass, sp.Matrix(link.first_moment), sp.Matrix(link.inertia_origin))

    def moved(self, R: sp.Matrix, t: sp.Matrix) -> "Body":
        """The same body in the parent frame of a frame at (R, t): h' = R h + m t,
        I' = R I Rᵀ − [t][R h] − [R h + m t][t]."""
        Rh = R * self.h
        h = Rh + self.m * t if any(x != 0 for x in t) else Rh
        I = R * self.I * R.T
        if any(x != 0 for x in t):
            T = skew(list(t))
            I = I - T * skew(list(Rh)) - skew(list(h)) * T
        return Body(self.m, h, I)

    def __add__(self, other: "Body") -> "Body":
        return Body(self.m + other.m, self.h + other.h, self.I + other.I)

    def kept(self, keep) -> "Body":
        return Body(keep(sp.Matrix([self.m]))[0], keep(self.h), keep(self.I))

    def times(self, S: sp.Matrix) -> sp.Matrix:
        """J S for the spatial inertia J = [[I, [h]], [−[h], m 1]] and twists S (6 × k): momenta (n; f)."""
        H = skew(list(self.h))
        return sp.Matrix.vstack(self.I * S[:3, :] + H * S[3:, :], self.m * S[3:, :] - H * S[:3, :])


@dataclass(frozen=True)
class Tree:
    """One tree model at its symbols, ready for the recursions (what every quantity shares)."""

    model: Model
    parents: tuple[int, ...]
    steps: tuple[JointSteps, ...]
    S: tuple[sp.Matrix, ...]  # joint screws in their own frames, 6×1
    bodies: tuple[Body, ...]
    root_S: sp.Matrix  # 6 × nv_root
    root_body: Body

    @classmethod
    def of(cls, model: Model) -> "Tree":
        if any(j.motor is not None for j in model.joints):
            raise ValueError(f"{model.id}: motors on trees are not supported (serial chains only)")
        steps = []
        for j in model.joints:
            steps.append(joint_steps(j, j.q))
        return cls(model, tree_parents(model), tuple(steps),
                   tuple(screw(j.local.axis, j.revolute) for j in model.joints),
                   tuple(Body.of(j.link) for j in model.joints), kt.root_screws(model),
                   Body.of(model.root.link))

    @property
    def nr(self) -> int:
        return self.root_S.cols

    @property
    def nv(self) -> int:
        return self.nr + self.model.dof

    def children(self) -> list[list[int]]:
        out: list[list[int]] = [[] for _ in self.parents]
        for i, p in enumerate(self.parents):
            if p >= 0:
                out[p].append(i)
        return out

    def dof_parents(self) -> list[int]:
        """λ: the parent of each dof (−1: none); the root's dofs form a chain above the joints'."""
        nr = self.nr
        lam = [k - 1 for k in range(nr)]
        lam += [nr + p if p >= 0 else nr - 1 for p in self.parents]
        return lam


def velocities(model: Model):
    """v and a of the model (root's, then the joints'), its default arguments."""
    return list(model.root.v) + list(model.qd), list(model.root.a) + list(model.qdd)


def _keep(program):
    return program.let_matrix if program is not None else (lambda M: sp.Matrix(M))


def inverse_dynamics(tree: Tree, v=None, a=None, gravity=None, program: Program | None = None,
                     friction: bool = True) -> sp.Matrix:
    """τ (nv × 1) for generalised velocities ``v`` and accelerations ``a`` (default: the model's
    symbols); ``gravity`` (3×1, world, m/s²) defaults to the model's.  Joint friction is added to
    the joint rows where the model has it (``friction=False``: the rigid bodies alone)."""
    model, nr = tree.model, tree.nr
    dv, da = velocities(model)
    v = list(dv if v is None else v)
    a = list(da if a is None else a)
    keep = _keep(program)
    root, motion = outward_pass(tree, v, a, gravity, program)
    carried: list[list[sp.Matrix]] = [[] for _ in model.joints]
    on_root: list[sp.Matrix] = []
    tau = sp.zeros(tree.nv, 1)
    for i in reversed(range(model.dof)):
        F = body_wrench(_spatial(tree.bodies[i]), motion[i].w, motion[i].wd, motion[i].acc, keep)
        for c in carried[i]:
            F += c
        F = keep(F)
        tau[nr + i] = (tree.S[i].T * F)[0]
        up = CLASSICAL.to_parent(tree.steps[i], F, keep)
        (on_root if tree.parents[i] < 0 else carried[tree.parents[i]]).append(up)
    if nr:
        F0 = body_wrench(_spatial(tree.root_body), root.w, root.wd, root.acc, keep)
        for c in on_root:
            F0 += c
        tau[:nr, 0] = tree.root_S.T * keep(F0)
    if friction and model.friction:
        tau[nr:, 0] = tau[nr:, 0] + joint_friction(model, v[nr:])
    return tau


def _spatial(body: Body) -> sp.Matrix:
    """J = [[I, [h]], [−[h], m 1]] of a :class:`Body` (what :func:`body_wrench` reads)."""
    H = skew(list(body.h))
    return sp.Matrix.vstack(sp.Matrix.hstack(body.I, H), sp.Matrix.hstack(-H, body.m * sp.eye(3)))


def nonlinear_effects(tree: Tree, program: Program | None = None) -> sp.Matrix:
    """nle = C(q, v) v + g(q) = τ(q, v, 0) (Pinocchio's ``nonLinearEffects``), friction excluded."""
    v, _ = velocities(tree.model)
    return inverse_dynamics(tree, v, [0] * tree.nv, program=program, friction=False)


def generalized_gravity(tree: Tree, program: Program | None = None) -> sp.Matrix:
    """g(q) = τ(q, 0, 0) (Pinocchio's ``computeGeneralizedGravity``)."""
    zero = [0] * tree.nv
    return inverse_dynamics(tree, zero, zero, program=program, friction=False)


def composites(tree: Tree, program: Program | None = None) -> tuple[Body, list[Body]]:
    """(the whole tree as one body in the root frame, the composite body of each joint's subtree in
    its joint frame), recorded."""
    keep = _keep(program)
    composite = list(tree.bodies)
    children = tree.children()
    root = tree.root_body
    for i in reversed(range(tree.model.dof)):
        body = composite[i]
        for c in children[i]:
            body = body + _to_parent(composite[c], tree.steps[c])
        composite[i] = body.kept(keep)
    for i in range(tree.model.dof):
        if tree.parents[i] < 0:
            root = root + _to_parent(composite[i], tree.steps[i])
    return (root.kept(keep) if tree.nr else root), composite


def _to_parent(body: Body, steps: JointSteps) -> Body:
    return body.moved(*steps.motion).moved(*steps.home)


def mass_matrix(tree: Tree, program: Program | None = None, composite=None) -> sp.Matrix:
    """M(q), nv × nv, by the composite-rigid-body algorithm (see the module docstring)."""
    keep = _keep(program)
    nr, n = tree.nr, tree.model.dof
    root, bodies = composite or composites(tree, program)
    M = sp.zeros(tree.nv, tree.nv)
    if nr:
        F0 = root.times(tree.root_S)
        M[:nr, :nr] = tree.root_S.T * F0
    for j in range(n):
        F = keep(bodies[j].times(tree.S[j]))
        M[nr + j, nr + j] = (tree.S[j].T * F)[0]
        i = j
        while True:
            F = keep(wrench_to_parent(tree.steps[i], F))
            i = tree.parents[i]
            if i < 0:
                break
            M[nr + i, nr + j] = M[nr + j, nr + i] = (tree.S[i].T * F)[0]
        if nr:
            column = tree.root_S.T * F
            M[:nr, nr + j] = column
            M[nr + j, :nr] = column.T
    return M


def ltdl_solve(M: sp.Matrix, rhs, parents: list[int], names: list[str], program: Program | None = None):
    """(x, checks): the solution of M x = rhs by M = Lᵀ D L on the dof parents (Featherstone's LTDL,
    no fill-in when M_ij = 0 for every i, j not on one path to the root), and one check per pivot
    as :func:`derive.dynamics.forward_dynamics.forward_dynamics` makes them (``names``: each dof's)."""
    keep = program.let if program is not None else (lambda e: e)
    n = M.rows
    H = {(i, j): M[i, j] for i in range(n) for j in range(n)}
    trace = keep(sum((M[k, k] for k in range(n)), sp.Integer(0)))
    D = [sp.Integer(0)] * n
    L: dict[tuple[int, int], sp.Expr] = {}
    checks = [None] * n
    for k in reversed(range(n)):
        D[k] = keep(H[k, k])
        singular = D[k] == 0
        checks[k] = (sp.Integer(-1) if singular else D[k] / trace - SINGULAR_PIVOT,
                     f"mass matrix singular: pivot {k + 1} of L^T D L not positive ({names[k]})")
        i = parents[k]
        while i >= 0:
            a = sp.Integer(0) if singular else keep(H[k, i] / D[k])
            j = i
            while j >= 0:
                H[i, j] = keep(H[i, j] - H[k, j] * a)
                j = parents[j]
            L[k, i] = a
            i = parents[i]
    x = [sp.sympify(e) for e in rhs]
    for k in reversed(range(n)):  # Lᵀ y = b
        j = parents[k]
        while j >= 0:
            x[j] = keep(x[j] - L[k, j] * x[k])
            j = parents[j]
    x = [sp.Integer(0) if D[k] == 0 else keep(x[k] / D[k]) for k in range(n)]
    for k in range(n):  # L z = y
        j = parents[k]
        while j >= 0:
            x[k] = keep(x[k] - L[k, j] * x[j])
            j = parents[j]
    return sp.Matrix(x), tuple(checks)


def dof_names(model: Model) -> list[str]:
    """A name for each dof: the root's coordinates, then the joints."""
    root = [s.name.removeprefix("base_") for s in model.root.v]
    return [f"root {r}" for r in root] + [f"joint {j.name}" for j in model.joints]


def forward_dynamics(tree: Tree, applied, program: Program | None = None):
    """(q̈ as nv × 1, checks) for the applied generalised forces ``applied`` (nv of them) at the
    model's q and v: M q̈ = τ − nle − τ_friction, by :func:`ltdl_solve`."""
    model = tree.model
    v, _ = velocities(model)
    bias = inverse_dynamics(tree, v, [0] * tree.nv, program=program)
    M = mass_matrix(tree, program)
    keep = program.let if program is not None else (lambda e: e)
    rhs = [keep(sp.sympify(t) - b) for t, b in zip(applied, bias)]
    return ltdl_solve(M, rhs, tree.dof_parents(), dof_names(model), program)


def _world_first_moments(tree: Tree, program):
    """Per joint body, m p + R h (world), and the root body's; and the world poses."""
    keep = _keep(program)
    base, poses = kt.world_poses(tree.model, program)
    moments = [keep(b.m * pose.p + pose.R * b.h) for b, pose in zip(tree.bodies, poses)]
    root = keep(tree.root_body.m * base.p + base.R * tree.root_body.h) if tree.nr else sp.zeros(3, 1)
    return base, poses, moments, root


def total_mass(tree: Tree) -> sp.Expr:
    return sum((b.m for b in tree.bodies), tree.root_body.m if tree.nr else sp.Integer(0))


def _centre(tree: Tree, program):
    """(root pose, joint poses, first moments of :func:`_world_first_moments`, total mass, the centre of
    mass in the world, recorded); a tree without mass has no centre of mass."""
    base, poses, moments, root = _world_first_moments(tree, program)
    mass = total_mass(tree)
    if mass == 0:
        raise ValueError(f"{tree.model.id}: the tree has no mass; no centre of mass")
    return base, poses, moments, mass, _keep(program)(sum(moments, root) / mass)


def com(tree: Tree, program: Program | None = None) -> sp.Matrix:
    """The centre of mass in the world, 3×1 (Pinocchio's ``centerOfMass``)."""
    return _centre(tree, program)[-1]


def com_jacobian(tree: Tree, program: Program | None = None) -> sp.Matrix:
    """∂com/∂q in v's terms, 3 × nv, world axes (Pinocchio's ``jacobianCenterOfMass``)."""
    keep = _keep(program)
    model, nr = tree.model, tree.nr
    base, poses, moments, mass, c = _centre(tree, program)
    z = kt.axes(model, poses, program)
    children = tree.children()
    sub_m = [b.m for b in tree.bodies]
    sub_h = list(moments)
    for i in reversed(range(model.dof)):
        for child in children[i]:
            sub_m[i] = sub_m[i] + sub_m[child]
            sub_h[i] = sub_h[i] + sub_h[child]
        sub_h[i] = keep(sub_h[i])
    J = sp.zeros(3, tree.nv)
    for i, joint in enumerate(model.joints):
        if joint.revolute:
            J[:, nr + i] = z[i].cross(keep(sub_h[i] - sub_m[i] * poses[i].p)) / mass
        else:
            J[:, nr + i] = z[i] * (sub_m[i] / mass)
    if nr:
        r = keep(c - base.p)
        for k in range(nr):
            w = base.R * tree.root_S[:3, k]
            J[:, k] = base.R * tree.root_S[3:, k] + w.cross(r)
    return J


def centroidal_map(tree: Tree, program: Program | None = None) -> sp.Matrix:
    """Ag, 6 × nv: h_G = Ag v, the linear momentum and the angular momentum about the centre of
    mass, world axes (Pinocchio's ``computeCentroidalMap``)."""
    keep = _keep(program)
    model, nr = tree.model, tree.nr
    base, poses, _, _, c = _centre(tree, program)
    root, bodies = composites(tree, program)
    A = sp.zeros(6, tree.nv)

    def column(R, p, F):
        lin = keep(R * F[3:, :])
        return sp.Matrix.vstack(lin, R * F[:3, :] + keep(p - c).cross(lin))

    for j in range(model.dof):
        A[:, nr + j] = column(poses[j].R, poses[j].p, keep(bodies[j].times(tree.S[j])))
    if nr:
        F0 = root.times(tree.root_S)
        for k in range(nr):
            A[:, k] = column(base.R, base.p, keep(F0[:, k]))
    return A


def outward_pass(tree: Tree, v, a, gravity=None, program: Program | None = None):
    """The outward pass of :func:`inverse_dynamics` and :func:`regressor`: (the root's motion, or the
    fixed base's at −g; each joint body's), :class:`LinkVectors` in their own frames, recorded in that
    order, for the generalised velocities ``v`` and accelerations ``a`` (nv each)."""
    model, nr = tree.model, tree.nr
    g = sp.Matrix(model.gravity if gravity is None else gravity)
    keep = _keep(program)
    base, _ = kt.world_poses(model, program) if nr else (None, None)
    if nr:
        V0 = tree.root_S * sp.Matrix(v[:nr])
        A0 = tree.root_S * sp.Matrix(a[:nr])
        w0, vl0 = keep(V0[:3, :]), V0[3:, :]
        root = LinkVectors(w0, keep(A0[:3, :]), keep(A0[3:, :] + w0.cross(vl0) - base.R.T * g))
    else:
        root = CLASSICAL.base(g)
    motion = []
    for i, joint in enumerate(model.joints):
        parent = root if tree.parents[i] < 0 else motion[tree.parents[i]]
        rates = (v[nr + i], None, a[nr + i])
        at_home = CLASSICAL.at_home(parent, tree.steps[i].home, False, keep)
        motion.append(CLASSICAL.across_joint(at_home, tree.steps[i].motion, joint, tree.S[i], rates, keep))
    return root, motion


# --- the regressor: τ = Y π ----------------------------------------------------------------------


def parameter_symbols(tree: Tree) -> tuple[sp.Symbol, ...]:
    """π of a tree, in the order of Y's columns: with a moving root, its body's ten parameters first
    (XX0 … M0, in the root frame), then each joint body's (XXj … Mj, j = 1 … n, in joint j's frame),
    then the friction terms that act (FVj, FCj, OFFj), as :func:`derive.dynamics.regressor.
    parameter_symbols` names them: a name the model already uses takes the suffix ``_pi``."""
    model = tree.model
    joints = chain_parameter_symbols(model)
    if not tree.nr:
        return joints
    taken = {s.name for s in model.parameters + model.q + model.qd + model.qdd} | {s.name for s, _ in model.values}
    root = []
    for stem in NAMES:
        name = f"{stem}0"
        while name in taken:
            name += "_pi"
        root.append(sp.Symbol(name, real=True))
    return tuple(root) + joints


def _ten(body: Body) -> list[sp.Expr]:
    """A body's ten standard parameters in Khalil's order (XX, XY, XZ, YY, YZ, ZZ, MX, MY, MZ, M)."""
    I, h = body.I, body.h
    return [I[0, 0], I[0, 1], I[0, 2], I[1, 1], I[1, 2], I[2, 2], h[0], h[1], h[2], body.m]


def parameter_values(tree: Tree) -> dict[sp.Symbol, sp.Expr]:
    """π of :func:`parameter_symbols` for this model: its bodies' parameters and friction coefficients
    (the model's named values put in)."""
    model = tree.model
    bodies = ((tree.root_body,) if tree.nr else ()) + tree.bodies
    values = [e for body in bodies for e in _ten(body)]
    values += [getattr(model.joints[k - 1].friction, term) for _, k, term, _ in friction_columns(model)]
    named = dict(model.values)
    return {s: substitute(sp.sympify(e), named) for s, e in zip(parameter_symbols(tree), values)}


def _unit(k: int) -> Body:
    """The body whose k-th parameter (Khalil's order) is one and every other zero."""
    e = [sp.Integer(int(j == k)) for j in range(10)]
    xx, xy, xz, yy, yz, zz, mx, my, mz, m = e
    return Body(m, sp.Matrix([mx, my, mz]), sp.Matrix([[xx, xy, xz], [xy, yy, yz], [xz, yz, zz]]))


UNIT_BODIES = tuple(_unit(k) for k in range(10))


def unit_wrenches(motion: LinkVectors, keep=lambda M: sp.Matrix(M)) -> sp.Matrix:
    """6 × 10: the body wrench of :func:`derive.dynamics.newton_euler.body_wrench` for each of the ten
    standard parameters alone (it is linear in them), so a body's wrench is this times its ten."""
    return keep(sp.Matrix.hstack(*(body_wrench(_spatial(u), motion.w, motion.wd, motion.acc, keep)
                                   for u in UNIT_BODIES)))


def _carried(steps: JointSteps, K: sp.Matrix) -> sp.Matrix:
    """Each column of K (wrenches in a joint's frame) in its parent's frame."""
    return sp.Matrix.hstack(*(wrench_to_parent(steps, K[:, c]) for c in range(K.cols)))


def regressor(tree: Tree, program: Program | None = None) -> tuple[sp.Matrix, tuple[sp.Symbol, ...]]:
    """(Y, π): τ = Y π exactly, Y nv × len(π), for the model's q, v, a and gravity (π:
    :func:`parameter_symbols`; friction columns where the model's friction acts, as on chains).

    The motion is :func:`inverse_dynamics`' own (recorded alike).  Each body's ten unit wrenches are
    carried to every joint above it, τ_j = S_jᵀ F, and to the root rows, S_0ᵀ F: the cost grows
    with the joints times the depth of the tree.  A body adds to the rows of its ancestors only, so
    the entries of a joint off its path are exact zeros.
    """
    model, nr, n = tree.model, tree.nr, tree.model.dof
    keep = _keep(program)
    v, a = velocities(model)
    root, motion = outward_pass(tree, v, a, None, program)
    friction = friction_columns(model)
    first = 10 if nr else 0  # the root body's columns
    Y = sp.zeros(tree.nv, first + 10 * n + len(friction))
    for i in range(n):
        cols = slice(first + 10 * i, first + 10 * i + 10)
        K = unit_wrenches(motion[i], keep)
        j = i
        while True:
            Y[nr + j, cols] = tree.S[j].T * K
            if tree.parents[j] < 0 and not nr:
                break
            K = keep(_carried(tree.steps[j], K))
            if tree.parents[j] < 0:
                Y[:nr, cols] = tree.root_S.T * K
                break
            j = tree.parents[j]
    if nr:
        Y[:nr, :10] = tree.root_S.T * unit_wrenches(root, keep)
    for c, (_, _, _, column) in enumerate(friction):
        Y[nr:, first + 10 * n + c] = column
    return Y, parameter_symbols(tree)
