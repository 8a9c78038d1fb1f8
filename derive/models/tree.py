"""URDF files as whole trees: every moving joint below the base link, on a fixed, free or planar root.

What a file may hold and how numbers are read is :mod:`derive.models.urdf`'s; this module
keeps every branch instead of one chain.

* **Joint order** is the order Pinocchio's ``buildModelFromUrdf`` gives the same file:
  depth first from the base link, the child joints of each link taken in the order of
  their names (Pinocchio reads the file with urdfdom, which keeps a link's child joints
  in a map sorted by name); fixed joints are walked through like moving ones, so the
  joints below a fixed joint come where it stands in that order.  Joint k of the model
  is ``q{k}``.
* **Bodies**: every link rides on the frame of its nearest moving joint above it (or on
  the root), its inertial data merged there exactly, as on chains.  The links on the
  root form the root body (:class:`~derive.models.model.Root`): it moves with a floating
  root and counts in the centre of mass.
* **Frames** (``frames``): the named links whose pose the kinematics report, each on the
  joint frame that carries it; by default every leaf link (a link with no child joint)
  below the base, in the joint order's walk.
* **Locking and mimic** as on chains (:mod:`derive.models.urdf`): joints asked for are
  locked; no moving joint is locked by default; a mimic joint whose leader is free
  stays a joint that is no input (:attr:`Model.mimic`), one whose leader is locked is
  locked with it.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path

import sympy as sp

from derive.algebra.exact import compose
from derive.algebra.expr import symbol
from derive.algebra.messages import listing, one_line, quoted
from derive.models.bounds import MAX_DOF, identifier_from, positive_semidefinite_numeric
from derive.models.model import BaseForm, Frame, Joint, Link, LocalForm, Matrix, Mimic, Model, root
from derive.models.urdf import GRAVITY, IDENTITY, MOVING, joint_positions, merged_body, pose_after, read_file

__all__ = ["load_urdf_tree", "UrdfTree", "pinocchio_order"]


@dataclass(frozen=True)
class UrdfTree:
    """The tree model and, for every URDF link below the base, the joint frame that carries it."""

    model: Model
    # link name -> (0-based index of the moving joint whose frame carries it, −1 for the root; pose there)
    links: dict[str, tuple[int, sp.Matrix]]
    robot_name: str = ""
    locked: tuple[tuple[str, sp.Expr], ...] = ()  # joints held rigid, (name, value), in file order
    snapped: tuple[tuple[str, str, sp.Expr], ...] = ()
    dynamics: tuple[tuple[sp.Expr, sp.Expr], ...] = ()  # per moving joint, (viscous, Coulomb) of <dynamics>

    @property
    def id_was_derived(self) -> bool:
        return self.model.id != self.robot_name


def pinocchio_order(base: str, children: dict[str, list]) -> list:
    """Every joint below ``base`` (fixed ones too), depth first, a link's child joints by name."""
    out, stack = [], [iter(sorted(children.get(base, []), key=lambda j: j.name))]
    while stack:
        j = next(stack[-1], None)
        if j is None:
            stack.pop()
            continue
        out.append(j)
        stack.append(iter(sorted(children.get(j.child, []), key=lambda k: k.name)))
    return out


def branches(path: str | Path, base: str | None = None) -> bool:
    """Whether the moving joints below ``base`` (default: the root link) of a URDF form a tree rather
    than one chain: some link has two child branches that both hold moving joints.  Malformed files
    are left to the loaders, whose errors name the field."""
    try:
        _, _, links, _, by_child, children = read_file(Path(path))
    except Exception:  # noqa: BLE001 -- the loader that runs next reports it
        return False
    roots = [name for name in links if name not in by_child]
    start = base or (roots[0] if len(roots) == 1 else None)
    if start not in links:
        return False
    order = pinocchio_order(start, children)
    moving_below: dict[str, bool] = {}
    for j in reversed(order):  # children before parents
        moving_below[j.child] = moving_below.get(j.child, False)
        here = j.moving or moving_below[j.child]
        moving_below[j.parent] = moving_below.get(j.parent, False) or here
    for link in [start] + [j.child for j in order]:
        if sum(1 for j in children.get(link, []) if j.moving or moving_below.get(j.child, False)) > 1:
            return True
    return False


def load_urdf_tree(path: str | Path, base: str | None = None, model_id: str | None = None,
                   lock: Mapping[str, sp.Expr] | None = None, root_joint: str = "fixed",
                   frames: tuple[str, ...] | None = None) -> UrdfTree:
    """The tree of every moving joint below ``base`` (default: the root link), on a ``root_joint``
    (``fixed``, ``free`` or ``planar``), reporting the poses of ``frames`` (link names; default: the
    leaves).  ``lock``: joint name -> value of joints to hold rigid."""
    path = Path(path)
    f = read_file(path)
    r, top, links, joints, by_child, children = f
    base = base or f.root_link()
    if base not in links:
        r.fail("base", f"no link named {quoted(base)}; links: {listing(links)}")
    order = pinocchio_order(base, children)
    below = {base} | {j.child for j in order}
    free = {j.name for j in order if j.moving}
    values, coupled = joint_positions(r, {j.name: j for j in joints}, free, below, dict(lock or {}))
    order = [dataclasses.replace(j, value=values[j.name]) if j.name in values else j for j in order]
    moving = [j for j in order if not j.rigid]
    if not moving and root_joint == "fixed":
        r.fail("", f"no free moving joint below the base link {quoted(base)}")
    if len(moving) > MAX_DOF:
        r.fail("", f"{len(moving)} moving joints, over the limit of {MAX_DOF}")

    # link -> (frame: 0 the root, k the k-th moving joint; pose in that frame; its quaternion)
    carried: dict[str, tuple[int, sp.Matrix, sp.Matrix]] = {base: (0, sp.eye(4), IDENTITY)}
    homes, parents = [], []
    for j in order:
        frame, pose, turn = carried[j.parent]
        if j.rigid:
            pose, turn = pose_after(pose, turn, j)
            carried[j.child] = (frame, pose, turn)
        else:
            homes.append(pose_after(pose, turn, j))
            parents.append(frame - 1)
            carried[j.child] = (len(homes), sp.eye(4), IDENTITY)

    def body(frame: int, name: str) -> Link:
        """The links on one frame as one body.  The triangle inequality of the inertia is a property of
        a rigid body, so it is checked on the merged body (a camera link's tensor alone may break it:
        ANYmal C's ``depth_camera_front_camera``, merged into its base, which satisfies it)."""
        on = [link for link, (f, _, _) in carried.items() if f == frame]
        parts = [(carried[link][1], r.inertial(links[link], f"link {quoted(link, 40)}", triangle=False))
                 for link in on]
        parts = [(p, i) for p, i in parts if i is not None]
        if not parts:
            return Link.from_com(name, 0, sp.zeros(3, 1), sp.zeros(3, 3))
        merged = merged_body(name, parts)
        I = sp.Matrix(merged.inertia)
        if not positive_semidefinite_numeric(I.trace() / 2 * sp.eye(3) - I):
            r.fail(f"link {quoted(name, 40)}.inertial.inertia", "the principal moments of the body of links "
                   f"{listing(on, 10, quote=True)} violate the triangle inequality (a real body has I1 + I2 >= I3)")
        return merged

    world = []  # home pose of each joint frame in the root frame
    model_joints = []
    for k, (j, (home, turn), parent) in enumerate(zip(moving, homes, parents), start=1):
        if turn is not None and turn[0].is_Rational and turn[0] < 0:
            turn = -turn
        local = LocalForm(Matrix(j.axis), Matrix(home[:3, 3]), Matrix(home[:3, :3]), Matrix(turn))
        H = compose(world[parent] if parent >= 0 else sp.eye(4), home)  # bounded, as the chain reader's
        world.append(H)
        model_joints.append(Joint(j.name, MOVING[j.type], symbol(f"q{k}"), symbol(f"qd{k}"), symbol(f"qdd{k}"),
                                  local, BaseForm(Matrix(H[:3, :3] * j.axis), Matrix(H[:3, 3])), None,
                                  body(k, j.child), None, ("local",)))
    leaves = [name for name in [base] + [j.child for j in order] if not children.get(name)]
    names = tuple(leaves) if frames is None else tuple(frames)
    for name in names:
        if name not in carried:
            r.fail("--frames", f"no link {quoted(name)} below the base link {quoted(base)}; links: "
                   f"{listing(list(carried))}")
    if len(set(names)) != len(names):
        r.fail("--frames", "a link is named twice")
    frame_objs = tuple(Frame(name, carried[name][0] - 1, Matrix(carried[name][1])) for name in names)
    index = {j.name: k for k, j in enumerate(moving)}
    mimic = tuple(Mimic(index[name], index[leader], multiplier, offset)
                  for name, (leader, multiplier, offset) in coupled.items())
    robot_name = top.get("name") or path.stem
    model = Model(id=model_id or identifier_from(robot_name), title=one_line(robot_name, 300),
                  source=one_line(f"URDF {path.name}, tree below {base}, {root_joint} root", 300), path=str(path),
                  joints=tuple(model_joints), parameters=(), values=(), gravity=Matrix(GRAVITY), mimic=mimic,
                  parents=tuple(parents), root=root(root_joint, body(0, base)), frames=frame_objs)
    locked = tuple((j.name, values[j.name]) for j in joints if j.name in values and j.parent in below)
    return UrdfTree(model, {k: (f - 1, p) for k, (f, p, _) in carried.items()}, robot_name, locked,
                    tuple(r.snapped), tuple((j.damping, j.friction) for j in moving))
