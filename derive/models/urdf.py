"""URDF files as models: a serial chain picked from the link tree by base and tip links.

Parsing uses ``defusedxml`` (entity expansion, external entities and DTDs are
refused) on regular files of at most ``MAX_FILE_BYTES`` (see
:func:`derive.models.bounds.read_model_file`).  What is read:

* joints ``revolute``, ``continuous`` (both revolute here) and ``prismatic``, with
  ``origin`` xyz/rpy (the child frame in the parent link frame), ``axis``,
  ``limit`` lower/upper, ``dynamics`` damping/friction (viscous and Coulomb
  friction, used only when asked for) and ``mimic`` joint/multiplier/offset;
* ``fixed`` joints, merged: the links they attach ride on the preceding moving
  link (masses, centres of mass and inertias combined exactly), and their
  transforms are folded into the next joint's home pose (or the tool frame);
* link ``inertial``: origin xyz/rpy, mass, inertia (about the centre of mass, in
  the inertial frame).

The chain runs from ``base`` (default: the root link) to ``tip``.  The default
tip is the leaf that fixed joints lead to from the last moving link: walking
down from the base while exactly one branch holds moving joints, the last
moving joint met gives that link, and the links below it through fixed joints
alone must end in one leaf (Panda: ``panda_hand_tcp``); otherwise the tip must
be named, and the message lists the candidates.

Locked joints are rigid at a value: those asked for (``lock``), and every moving
joint off the chain, at 0 or at the limit closest to 0.  The links of a locked
branch ride on the chain link it hangs from, like those of fixed joints.  A
mimic joint follows ``multiplier * q + offset`` of its leader: it is locked
where its leader is; a follower on the chain whose leader is a free joint of
the chain stays a joint of the chain that is no input (:attr:`Model.mimic`,
:func:`derive.models.model.coupling`: the chain rule); a moving branch off the
chain that would follow a free joint is refused, and so are cycles of mimic joints.

Numbers are exact (decimal text -> rationals) and bounded as in
:mod:`derive.algebra.expr`.  One snapping rule (:func:`snapped`): a number of an
origin (xyz, rpy) or an axis within ``SNAP`` (1e-15) times max(1, |value|) of
k pi / n (n <= 12) or of +-sqrt(2)/2, +-sqrt(3)/2 is taken as that value, so that
the usual frame rotations stay exact; :attr:`UrdfChain.snapped` lists each such
number.  That is the double of the exact value (as a program writes pi/2), so
the file still reads as a double-precision reader reads it; a rounded text
(1.5708, 3.14159265359) is a different number and stays as written.  Gravity is (0, 0, -9.81) m/s^2 in the base frame unless given.

``floating`` and ``planar`` joints, links with two parents and closed loops of
joints are errors naming the joint.  Every traversal of the tree is iterative
and linear in its size, so a chain of thousands of fixed joints loads; at most
``MAX_ELEMENTS`` links and as many joints are read.

Names of links and joints may be any text: they are only quoted (escaped) in
messages and never reach a file name.  The model id is the robot name if that
is an identifier, else one made from it by :func:`derive.models.bounds.identifier_from`.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import NamedTuple
from functools import cached_property
from pathlib import Path

import sympy as sp

from derive.algebra import geometry as g
from derive.algebra import quaternion as quat
from derive.algebra.expr import ExpressionError, parse_number, symbol
from derive.algebra.messages import listing, one_line, quoted, shown
from derive.models.bounds import MAX_DOF, MAX_FILE_BYTES, identifier_from, positive_semidefinite, read_model_file
from derive.models.forms import home_frames
from derive.models.model import BaseForm, Joint, Link, LocalForm, Matrix, Mimic, Model, ModelError

__all__ = ["load_urdf", "UrdfChain", "snapped", "SNAP"]

MOVING = {"revolute": "revolute", "continuous": "revolute", "prismatic": "prismatic"}
UNSUPPORTED = {"floating", "planar"}
GRAVITY = (0, 0, sp.Rational(-981, 100))
# how close a number must be to k pi / n or +-sqrt(2)/2, +-sqrt(3)/2 to be taken as it, relative to max(1, |it|):
# two units in the last place of a double, so that only the double of the exact value (what a program writes
# for pi/2) is snapped, and a snapped file still reads as a double-precision reader (Pinocchio) reads it
SNAP = 1e-15
SNAP_DENOMINATORS = range(1, 13)
SNAP_ROOTS = (sp.sqrt(2) / 2, sp.sqrt(3) / 2)
IDENTITY = sp.ImmutableMatrix([1, 0, 0, 0])  # the quaternion of no rotation
MAX_ELEMENTS = 10_000  # links, and joints: far beyond any robot, and each costs a little SymPy
MAX_MIMIC_DEPTH = 16  # mimic joints that follow mimic joints: a gripper's linkage has two or three


def snapped(value: sp.Rational) -> sp.Expr:
    """The one snapping rule: ``value`` if no exact value lies within ``SNAP`` · max(1, |exact value|)
    of it, else that value: k pi / n for the smallest n <= 12 (0 for a number within SNAP of 0), or
    +-sqrt(2)/2, +-sqrt(3)/2."""
    if value == 0:
        return value
    x = float(value)
    for n in SNAP_DENOMINATORS:
        k = round(x * n / math.pi)
        exact = k * math.pi / n
        if abs(x - exact) <= SNAP * max(1.0, abs(exact)):
            return sp.Rational(k, n) * sp.pi
    for root in SNAP_ROOTS:
        for sign in (1, -1):
            if abs(x - sign * float(root)) <= SNAP:
                return sign * root
    return value


@dataclass(frozen=True)
class _Mimic:
    leader: str
    multiplier: sp.Expr
    offset: sp.Expr


@dataclass(frozen=True)
class _Joint:
    name: str
    type: str
    parent: str
    child: str
    xyz: tuple  # origin of the child frame in the parent link frame
    rpy: tuple  # its orientation, Rz(yaw) Ry(pitch) Rx(roll)
    axis: sp.Matrix
    mimic: _Mimic | None = None
    limits: tuple | None = None  # (lower, upper) of a revolute or prismatic joint
    damping: sp.Expr = sp.Integer(0)  # <dynamics damping=>: viscous friction, N m s/rad or N s/m
    friction: sp.Expr = sp.Integer(0)  # <dynamics friction=>: Coulomb friction, N m or N
    value: sp.Expr | None = None  # locked at this value: rigid, origin * motion(value)

    @property
    def moving(self) -> bool:
        return self.type != "fixed"

    @property
    def rigid(self) -> bool:
        """Fixed, or locked."""
        return self.type == "fixed" or self.value is not None

    @property
    def spun(self) -> bool:
        """Locked at a turn: a revolute joint held at a value other than 0."""
        return self.value is not None and self.value != 0 and MOVING[self.type] == "revolute"

    @property
    def turns(self) -> bool:
        """Whether its rigid transform rotates."""
        return any(self.rpy) or self.spun

    # Built only for the joints that are used (a file may hold thousands), once each.
    @cached_property
    def origin(self) -> sp.Matrix:
        """The child frame in the parent link frame, 4x4 (for a locked joint: at its value)."""
        x, y, z = self.xyz
        if not any(self.rpy):  # most fixed joints: built directly, item by item assignment is slow
            T = sp.Matrix([[1, 0, 0, x], [0, 1, 0, y], [0, 0, 1, z], [0, 0, 0, 1]])
        else:
            T = g.homogeneous(g.rpy_matrix(*self.rpy), self.xyz)
        if self.value is None or self.value == 0:
            return T
        if MOVING[self.type] == "revolute":
            return T * g.homogeneous(g.rot(self.axis, self.value), (0, 0, 0))
        return T * g.homogeneous(sp.eye(3), self.axis * self.value)

    @cached_property
    def quaternion(self) -> sp.Matrix:
        """Unit quaternion of the origin's rotation: the product of the three elementary ones
        (and of the locked joint's turn).

        Composed rather than recovered from the matrix: recovering it from a product of
        many exact rotations (fixed joints folded together) costs minutes in SymPy."""
        roll, pitch, yaw = self.rpy
        q = IDENTITY if not any(self.rpy) else \
            quat.qmul(quat.qmul(quat.from_axis_angle((0, 0, 1), yaw), quat.from_axis_angle((0, 1, 0), pitch)),
                      quat.from_axis_angle((1, 0, 0), roll))
        if self.spun:
            turn = quat.from_axis_angle(list(self.axis), self.value)
            q = turn if q is IDENTITY else quat.qmul(q, turn)
        return q


@dataclass(frozen=True)
class _Inertial:
    mass: sp.Expr
    pose: sp.Matrix  # inertial frame in the link frame
    inertia: sp.Matrix  # about the centre of mass, inertial-frame axes


@dataclass(frozen=True)
class UrdfChain:
    """The model and, for every URDF link on the chain, its pose in the frame of its moving joint."""

    model: Model
    # link name -> (index of the moving joint whose frame carries it, 0 for the base; pose in that frame)
    links: dict[str, tuple[int, sp.Matrix]]
    # the text the model id was made from: <robot name>, else the file name without .urdf
    robot_name: str = ""
    # joints held rigid, (name, value), in file order: asked for, off the chain, or following a locked leader
    locked: tuple[tuple[str, sp.Expr], ...] = ()
    # numbers taken as exact values by the snapping rule: (where, text in the file, value)
    snapped: tuple[tuple[str, str, sp.Expr], ...] = ()
    tip: str = ""  # the tip link (given, or the default)
    # per moving joint of the chain, (viscous, Coulomb) friction of its <dynamics>
    dynamics: tuple[tuple[sp.Expr, sp.Expr], ...] = ()

    @property
    def id_was_derived(self) -> bool:
        """Whether the id differs from the robot name (that name is no identifier)."""
        return self.model.id != self.robot_name


class Reader:
    def __init__(self, path: str):
        self.path = path
        self.snapped: list[tuple[str, str, sp.Expr]] = []

    def fail(self, where: str, message: str):
        raise ModelError(self.path, where, message)

    def number(self, text: str, where: str) -> sp.Expr:
        try:
            return parse_number(text)
        except ExpressionError as exc:
            self.fail(where, str(exc))

    def numbers(self, text: str | None, where: str, n: int = 3, default: str = "0 0 0",
                snap: bool = False) -> list[sp.Expr]:
        parts = (default if text is None else text).split(maxsplit=n)  # a megabyte of numbers is not split
        if len(parts) != n:
            self.fail(where, f"expected {n} numbers, got {shown(text)}")
        out = [self.number(p, f"{where}[{k}]") for k, p in enumerate(parts)]
        if snap:
            for k, (p, value) in enumerate(zip(parts, out)):
                exact = snapped(value)
                if exact is not value:
                    self.snapped.append((f"{where}[{k}]", one_line(p, 40), exact))
                    out[k] = exact
        return out

    def pose(self, element, where: str) -> tuple[tuple, tuple]:
        """xyz and rpy of an <origin> element (zeros if there is none)."""
        if element is None:
            return (0, 0, 0), (0, 0, 0)
        xyz = self.numbers(element.get("xyz"), f"{where}.origin.xyz", snap=True)
        rpy = self.numbers(element.get("rpy"), f"{where}.origin.rpy", snap=True)
        return tuple(xyz), tuple(rpy)

    def origin(self, element, where: str) -> sp.Matrix:
        xyz, rpy = self.pose(element, where)
        return g.homogeneous(g.rpy_matrix(*rpy), xyz)

    # -- the file ----------------------------------------------------------
    def root(self, text: bytes):
        from defusedxml import DefusedXmlException
        from defusedxml.ElementTree import ParseError, fromstring

        try:
            root = fromstring(text)
        except ParseError as exc:
            self.fail("", f"malformed XML: {exc}")
        except DefusedXmlException as exc:
            self.fail("", f"refused XML construct ({type(exc).__name__}): entities and DTDs are not allowed")
        if root.tag != "robot":
            self.fail("", f"root element is <{root.tag}>, expected <robot>")
        return root

    def elements(self, root, tag: str) -> list:
        found = root.findall(tag)
        if len(found) > MAX_ELEMENTS:
            self.fail("", f"{len(found)} <{tag}> elements, over the limit of {MAX_ELEMENTS}")
        return found

    def links(self, root) -> dict:
        """Link elements by name, each name once."""
        links = {}
        for element in self.elements(root, "link"):
            name = element.get("name")
            if not name:
                self.fail("link", "a <link> without a name")
            if name in links:
                self.fail(f"link {quoted(name, 40)}", "defined twice")
            links[name] = element
        return links

    def attribute(self, element, key: str, where: str, default: str) -> sp.Expr:
        return self.number(element.get(key, default) if element is not None else default, f"{where}.{key}")

    def joint(self, element) -> _Joint | None:
        name = element.get("name")
        if not name:
            self.fail("joint", "a <joint> without a name")
        where = f"joint {quoted(name, 40)}"
        jtype = element.get("type")
        if jtype in UNSUPPORTED:
            self.fail(where, f"type {shown(jtype)} is not supported; serial chains of revolute, continuous, "
                      "prismatic and fixed joints only")
        if jtype not in MOVING and jtype != "fixed":
            self.fail(f"{where}.type", f"unknown joint type {shown(jtype)}")
        parent, child = element.find("parent"), element.find("child")
        if parent is None or child is None or not parent.get("link") or not child.get("link"):
            self.fail(where, "needs <parent link=...> and <child link=...>")
        axis = self.numbers(element.find("axis").get("xyz") if element.find("axis") is not None
                            else None, f"{where}.axis.xyz", default="1 0 0", snap=True)
        extra = {}
        if jtype != "fixed":  # a fixed joint's axis is checked as numbers only, and not used
            axis = sp.Matrix(axis)
            n2 = sum(x**2 for x in axis)
            if n2 == 0:
                self.fail(f"{where}.axis.xyz", "zero-length axis")
            axis = axis / sp.sqrt(n2)
            mimic = element.find("mimic")
            if mimic is not None:
                if not mimic.get("joint"):
                    self.fail(f"{where}.mimic", "needs joint=...")
                extra["mimic"] = _Mimic(mimic.get("joint"), self.attribute(mimic, "multiplier", f"{where}.mimic", "1"),
                                        self.attribute(mimic, "offset", f"{where}.mimic", "0"))
            limit = element.find("limit")
            if jtype != "continuous" and limit is not None and ("lower" in limit.keys() or "upper" in limit.keys()):
                lower = self.attribute(limit, "lower", f"{where}.limit", "0")
                upper = self.attribute(limit, "upper", f"{where}.limit", "0")
                if lower > upper:
                    self.fail(f"{where}.limit", f"lower {shown(lower)} is above upper {shown(upper)}")
                extra["limits"] = (lower, upper)
            dynamics = element.find("dynamics")
            if dynamics is not None:
                for key, attr in (("damping", "damping"), ("friction", "friction")):
                    value = self.attribute(dynamics, attr, f"{where}.dynamics", "0")
                    if value < 0:
                        self.fail(f"{where}.dynamics.{attr}", f"negative {attr} {shown(value)}")
                    extra[key] = value
        return _Joint(name, jtype, parent.get("link"), child.get("link"), *self.pose(element.find("origin"), where),
                      axis, **extra)

    def inertial(self, element, where: str, triangle: bool = True) -> _Inertial | None:
        """The <inertial> of a link (None without one); ``triangle=False`` leaves the triangle
        inequality to the caller, who checks the body the link is merged into."""
        inertial = element.find("inertial")
        if inertial is None:
            return None
        where = f"{where}.inertial"
        mass_el = inertial.find("mass")
        mass = self.number(mass_el.get("value") if mass_el is not None else "0", f"{where}.mass")
        if mass < 0:
            self.fail(f"{where}.mass", f"negative mass {shown(mass)}")
        I_el = inertial.find("inertia")
        keys = ("ixx", "ixy", "ixz", "iyy", "iyz", "izz")
        v = {k: self.number(I_el.get(k, "0") if I_el is not None else "0", f"{where}.inertia.{k}") for k in keys}
        inertia = sp.Matrix([[v["ixx"], v["ixy"], v["ixz"]], [v["ixy"], v["iyy"], v["iyz"]],
                             [v["ixz"], v["iyz"], v["izz"]]])
        if not positive_semidefinite(inertia):
            self.fail(f"{where}.inertia", f"inertia tensor {inertia.tolist()} is not positive semi-definite")
        if triangle and not positive_semidefinite(inertia.trace() / 2 * sp.eye(3) - inertia):
            self.fail(f"{where}.inertia", f"principal moments of {inertia.tolist()} violate the triangle "
                      "inequality (a real body has I1 + I2 >= I3)")
        return _Inertial(mass, self.origin(inertial.find("origin"), where), inertia)


def merged_body(name: str, parts: list[tuple[sp.Matrix, _Inertial]]) -> Link:
    """One rigid body from inertials at poses in the joint frame: the ten parameters add up."""
    mass, first, inertia = sp.Integer(0), sp.zeros(3, 1), sp.zeros(3, 3)
    for pose, inertial in parts:
        T = pose * inertial.pose
        R, c = T[:3, :3], T[:3, 3]
        K = g.skew(c)
        mass += inertial.mass
        first += inertial.mass * c
        inertia += R * inertial.inertia * R.T - inertial.mass * K * K
    com = first / mass if mass != 0 else sp.zeros(3, 1)
    Kc = g.skew(com)
    return Link(name, mass, Matrix(first), Matrix(inertia), Matrix(com), Matrix(inertia + mass * Kc * Kc))


class UrdfFile(NamedTuple):
    """A URDF file read as its link tree: the reader (for messages), the <robot> element, links by
    name, joints in file order, the parent joint of each link and the child joints of each link."""

    reader: "Reader"
    robot: object
    links: dict
    joints: list
    by_child: dict
    children: dict

    def root_link(self) -> str:
        """The one link without a parent joint (else an error naming them)."""
        roots = [name for name in self.links if name not in self.by_child]
        if len(roots) != 1:
            self.reader.fail("", f"expected one root link, found {len(roots)}: {listing(roots)}")
        return roots[0]


def read_file(path: Path) -> UrdfFile:
    """Parse a URDF file (bounded, defused) and check that its joints form a tree of links."""
    r = Reader(str(path))
    robot = r.root(read_model_file(path, MAX_FILE_BYTES))
    links = r.links(robot)
    joints = [r.joint(e) for e in r.elements(robot, "joint")]
    return UrdfFile(r, robot, links, joints, *link_tree(r, links, joints))


def load_urdf(path: str | Path, base: str | None = None, tip: str | None = None,
              model_id: str | None = None, lock: Mapping[str, sp.Expr] | None = None) -> UrdfChain:
    """The serial chain from ``base`` (default: the root link) to ``tip`` (default: see the module docstring).

    ``lock``: joint name -> value (rad or m, exact) of joints to hold rigid, on
    the chain or off it; the other moving joints off the chain are locked at 0,
    or at the limit closest to 0.  ``model_id`` (an identifier, checked by the
    caller) replaces the id made from the robot name;
    :attr:`UrdfChain.id_was_derived` says whether that name had to be changed to become an id.
    """
    path = Path(path)
    f = read_file(path)
    r, root, links, joints, by_child, children = f
    base = base or f.root_link()
    for name, what in ((base, "base"), (tip, "tip")):
        if name is not None and name not in links:
            r.fail(what, f"no link named {quoted(name)}; links: {listing(links)}")
    if tip is None:
        tip = _default_tip(r, base, children)
    chain = []  # joints from base to tip; ends at a root since the tree has no loops
    link = tip
    while link != base:
        if link not in by_child:
            r.fail("tip", f"link {quoted(tip)} is not below the base link {quoted(base)}")
        chain.append(by_child[link])
        link = by_child[link].parent
    chain.reverse()
    on_chain = {j.name for j in chain}
    below = set(_subtree(base, children))
    values, coupled = joint_positions(r, {j.name: j for j in joints}, on_chain, below, dict(lock or {}))
    rigid = {name: dataclasses.replace(j, value=values[name]) if name in values else j
             for name, j in ((j.name, j) for j in joints)}
    chain = [rigid[j.name] for j in chain]
    moving = [j for j in chain if not j.rigid]
    if not moving:
        r.fail("tip", f"no free moving joint between {quoted(base)} and {quoted(tip)}")
    if len(moving) > MAX_DOF:
        r.fail("", f"{len(moving)} moving joints, over the limit of {MAX_DOF}")
    children = {k: [rigid[j.name] for j in v] for k, v in children.items()}

    # every link carried by each moving joint's frame, with its pose there
    carried: dict[str, tuple[int, sp.Matrix]] = {base: (0, sp.eye(4))}
    _carry_rigid(base, 0, sp.eye(4), children, on_chain, carried)
    frame, pose, turn = 0, sp.eye(4), IDENTITY  # turn: the quaternion of pose
    homes = []
    for j in chain:
        if j.rigid:
            pose, turn = pose_after(pose, turn, j)
        else:
            homes.append(pose_after(pose, turn, j))
            frame, pose, turn = frame + 1, sp.eye(4), IDENTITY
        carried[j.child] = (frame, pose)
        _carry_rigid(j.child, frame, pose, children, on_chain, carried)
    joint_objs = []
    for k, (j, (home, turn)) in enumerate(zip(moving, homes), start=1):
        parts = [(p, r.inertial(links[name], f"link {quoted(name, 40)}"))
                 for name, (f, p) in carried.items() if f == k]
        parts = [(p, i) for p, i in parts if i is not None]
        link = merged_body(j.child, parts) if parts else Link.from_com(j.child, 0, sp.zeros(3, 1), sp.zeros(3, 3))
        R = home[:3, :3]
        if turn[0].is_Rational and turn[0] < 0:  # the sign with q0 >= 0, as quat.from_matrix gives
            turn = -turn
        local = LocalForm(Matrix(j.axis), Matrix(home[:3, 3]), Matrix(R), Matrix(turn))
        joint_objs.append((j, local, link))
    frames = home_frames(tuple(lf for _, lf, _ in joint_objs))
    model_joints = []
    for k, ((j, lf, link), H) in enumerate(zip(joint_objs, frames), start=1):
        base_form = BaseForm(Matrix(H[:3, :3] * lf.axis), Matrix(H[:3, 3]))
        model_joints.append(Joint(j.name, MOVING[j.type], symbol(f"q{k}"), symbol(f"qd{k}"), symbol(f"qdd{k}"),
                                  lf, base_form, None, link, None, ("local",)))
    robot_name = root.get("name") or path.stem
    tool = carried[tip][1]
    # title and source are shown in summaries and written into reports: one printable line each
    index = {j.name: k for k, j in enumerate(moving)}
    mimic = tuple(Mimic(index[name], index[leader], multiplier, offset)
                  for name, (leader, multiplier, offset) in coupled.items())
    model = Model(id=model_id or identifier_from(robot_name), title=one_line(robot_name, 300),
                  source=one_line(f"URDF {path.name}, {base} -> {tip}", 300), path=str(path), joints=tuple(model_joints),
                  parameters=(), values=(), gravity=Matrix(GRAVITY), tool=Matrix(tool), mimic=mimic)
    locked = tuple((j.name, values[j.name]) for j in joints if j.name in values and j.parent in below)
    return UrdfChain(model, dict(carried), robot_name, locked, tuple(r.snapped), tip,
                     tuple((j.damping, j.friction) for j in moving))


def joint_positions(r: Reader, joints: dict[str, _Joint], on_chain: set[str], below: set[str],
               asked: dict) -> tuple[dict[str, sp.Expr], dict[str, tuple[str, sp.Expr, sp.Expr]]]:
    """The value of every locked joint: asked for, off the chain (0, or the limit closest to 0), or
    a mimic joint whose leader is locked (multiplier * value + offset); and the mimic joints of the
    chain that follow a free joint of it: name -> (leader, multiplier, offset), the leader followed
    through chains of mimic joints.  Refuses asked joints that are not moving joints, values out of
    the limits, mimic cycles, and mimic joints off the chain that would follow a free joint of it."""
    for name, value in asked.items():
        where = f"--lock {quoted(name, 40)}"
        j = joints.get(name)
        if j is None or not j.moving:
            r.fail(where, "no moving joint of that name" + (" (it is fixed)" if j is not None else "") +
                   f"; moving joints: {listing([k for k, v in joints.items() if v.moving])}")
        if j.mimic is not None:
            r.fail(where, f"the joint follows {quoted(j.mimic.leader, 40)} (mimic); lock that joint instead")
        if j.limits is not None and not j.limits[0] <= value <= j.limits[1]:
            r.fail(where, f"{shown(value)} is outside the joint's limits [{shown(j.limits[0])}, {shown(j.limits[1])}]")
    values: dict[str, sp.Expr] = {}
    coupled: dict[str, tuple[str, sp.Expr, sp.Expr]] = {}
    for name, j in joints.items():
        if not j.moving or j.mimic is not None:
            continue
        if name in asked:
            values[name] = sp.sympify(asked[name])
        elif name not in on_chain:
            lower, upper = j.limits or (0, 0)
            values[name] = sp.Integer(0) if j.limits is None or lower <= 0 <= upper else \
                (lower if lower > 0 else upper)
    for name, j in joints.items():
        if j.mimic is None:
            continue
        # the leaders of a mimic joint, followed to the first joint that is no mimic joint
        seen, k, multiplier, offset = [name], j, sp.Integer(1), sp.Integer(0)
        while k.mimic is not None:
            where = f"joint {quoted(k.name, 40)}.mimic"
            leader = joints.get(k.mimic.leader)
            if leader is None or not leader.moving:
                r.fail(where, f"joint={quoted(k.mimic.leader, 40)} is no moving joint of the file")
            multiplier, offset = multiplier * k.mimic.multiplier, multiplier * k.mimic.offset + offset
            if leader.name in seen:
                cycle = seen[seen.index(leader.name):]
                r.fail(where, "the joint follows itself" if len(cycle) == 1 else
                       f"the mimic joints {listing(cycle, quote=True)} follow each other in a cycle")
            seen.append(leader.name)
            if len(seen) > MAX_MIMIC_DEPTH:  # each joint walks a bounded way: linear in the file
                r.fail(where, f"a chain of more than {MAX_MIMIC_DEPTH} mimic joints, each following the next")
            k = leader
        if k.name in values:
            values[name] = multiplier * values[k.name] + offset
        elif j.parent not in below:
            continue  # above the base: part of what the chain stands on, never moving with it
        elif name in on_chain:
            coupled[name] = (k.name, multiplier, offset)
        else:
            r.fail(f"joint {quoted(name, 40)}.mimic", f"off the chain, it follows the free joint "
                   f"{quoted(k.name, 40)} of the chain, so its branch would move with the chain: serial chains "
                   "only; lock that joint with --lock, or choose another tip")
    return values, coupled


def _subtree(link: str, children: dict[str, list[_Joint]]) -> list[str]:
    """``link`` and the links below it, parents before children."""
    out, stack = [], [link]
    while stack:
        name = stack.pop()
        out.append(name)
        stack.extend(j.child for j in children.get(name, []))
    return out


def _default_tip(r: Reader, base: str, children: dict[str, list[_Joint]]) -> str:
    """The leaf that fixed joints lead to from the last moving link (see the module docstring)."""
    order = _subtree(base, children)
    moving_below: dict[str, bool] = {}
    for link in reversed(order):  # children before parents
        moving_below[link] = any(j.moving or moving_below[j.child] for j in children.get(link, []))
    link, last = base, None
    while True:
        branches = [j for j in children.get(link, []) if j.moving or moving_below[j.child]]
        if len(branches) != 1:
            break
        if branches[0].moving:
            last = branches[0].child
        link = branches[0].child
    leaves = sorted(name for name in order if not children.get(name))
    if last is None:
        what = f"no moving joint below the base link {quoted(base)}" if not moving_below[base] else \
            f"the tree branches at {quoted(link)} before any moving joint"
        r.fail("tip", f"{what}; choose the tip link (--tip) among the leaves: {listing(leaves, 20)}")
    tips, stack = [], [last]
    while stack:
        name = stack.pop()
        fixed = [j for j in children.get(name, []) if not j.moving]
        if not fixed:
            tips.append(name)
        stack.extend(j.child for j in fixed)
    if len(tips) != 1:
        r.fail("tip", f"fixed joints below the last moving link {quoted(last)} lead to several links; choose the "
                      f"tip link (--tip) among: {listing(sorted(tips), 20)}")
    return tips[0]


def pose_after(pose: sp.Matrix, turn: sp.Matrix | None, joint: _Joint) -> tuple[sp.Matrix, sp.Matrix | None]:
    """``pose * joint.origin`` and its quaternion (``turn`` composed with the joint's; None: not wanted).

    Exact, except where two rotations with irrational entries (rpy angles that are no
    multiple of pi/2) meet: their exact product has entries three times the size of
    the factors', so a row of such fixed joints would grow exponentially.  There the
    product is rounded to the exactly orthonormal rational rotation of a rational
    quaternion within 1e-30 of the exact one (see :func:`_rounded`), and the
    translation to 30 significant digits: far below double precision, and the next
    fold starts from rationals again.
    """
    if joint.turns and _irrational(joint.origin) and _irrational(pose):
        # the exact product is never built: multiplied in 40-digit floats, then rounded
        out, rounded = _rounded(pose.evalf(40) * joint.origin.evalf(40))
        return out, None if turn is None else rounded
    q = None if turn is None else turn if joint.quaternion is IDENTITY else \
        joint.quaternion if turn is IDENTITY else sp.ImmutableMatrix(quat.qmul(turn, joint.quaternion))
    return pose * joint.origin, q


def _irrational(T: sp.Matrix) -> bool:
    return not all(T[i, k].is_Rational for i in range(3) for k in range(3))


ROUND_DIGITS = 30


def _rounded(T: sp.Matrix) -> tuple[sp.Matrix, sp.Matrix]:
    """A rational transform within 1e-30 of ``T``, whose rotation is exactly orthonormal, and the
    unit quaternion of that rotation.

    The quaternion of T's rotation is computed to 40 digits (Shepperd: the branch
    of the largest diagonal key), each component rounded to a decimal of 30
    significant digits, giving a rational q; then R = to_matrix(q) / |q|^2 is a
    rational rotation exactly, and q / |q| its unit quaternion.
    """
    R = [[sp.N(T[i, k], 40) for k in range(3)] for i in range(3)]
    tr = R[0][0] + R[1][1] + R[2][2]
    keys = [tr, R[0][0], R[1][1], R[2][2]]
    branch = max(range(4), key=lambda b: keys[b])
    anti = [R[2][1] - R[1][2], R[0][2] - R[2][0], R[1][0] - R[0][1]]
    if branch == 0:
        big = sp.sqrt(1 + tr) / 2
        q = [big] + [a / (4 * big) for a in anti]
    else:
        i = branch - 1
        big = sp.sqrt(1 + 2 * R[i][i] - tr) / 2
        q = [anti[i] / (4 * big)] + [big if k == i else (R[i][k] + R[k][i]) / (4 * big) for k in range(3)]
    if q[0] < 0:
        q = [-c for c in q]
    exact = [_decimal(c) for c in q]
    n = sum(c**2 for c in exact)
    out = sp.eye(4)
    out[:3, :3] = quat.to_matrix(exact) / n
    out[:3, 3] = sp.Matrix([_decimal(sp.N(T[i, 3], 40)) for i in range(3)])
    return out, sp.ImmutableMatrix(exact) / sp.sqrt(n)


def _decimal(x: sp.Float) -> sp.Rational:
    """x rounded to ROUND_DIGITS significant digits, as an exact rational (0 stays 0)."""
    return sp.Integer(0) if x == 0 else sp.Rational(sp.Float(x, ROUND_DIGITS).__format__(f".{ROUND_DIGITS - 1}e"))


def link_tree(r: Reader, links: dict, joints: list[_Joint]) -> tuple[dict[str, _Joint], dict[str, list[_Joint]]]:
    """Parent joint of every link, and child joints of every link, of a tree: every joint's links
    exist, no link has two parents, and no joints form a loop (else an error naming a joint)."""
    seen: set[str] = set()
    for j in joints:
        if j.name in seen:
            r.fail(f"joint {quoted(j.name, 40)}", "defined twice")
        seen.add(j.name)
    by_child: dict[str, _Joint] = {}
    children: dict[str, list[_Joint]] = {}
    for j in joints:
        where = f"joint {quoted(j.name, 40)}"
        for end in (j.parent, j.child):
            if end not in links:
                r.fail(where, f"refers to link {quoted(end)}, which is not defined")
        if j.child in by_child:
            r.fail(where, f"link {quoted(j.child)} already has parent joint {quoted(by_child[j.child].name)}: "
                   "a closed loop; serial chains only")
        by_child[j.child] = j
        children.setdefault(j.parent, []).append(j)
    # With one parent per link, walking up from any link ends at a root or runs in a circle.
    # Each link is walked once: links known to reach a root are not walked again.
    reaches_root: set[str] = set()
    for start in links:
        walk, on_walk, link = [], set(), start
        while link in by_child and link not in reaches_root:
            if link in on_walk:
                loop = [by_child[k].name for k in walk[walk.index(link):]]
                r.fail(f"joint {quoted(loop[0], 40)}", f"the joints {listing(loop, quote=True)} form a closed loop; "
                       "serial chains only")
            walk.append(link)
            on_walk.add(link)
            link = by_child[link].parent
        reaches_root.update(walk)
    return by_child, children


def _carry_rigid(link: str, frame: int, pose: sp.Matrix, children, on_chain, carried):
    """Links hanging off the chain at ``link`` through fixed and locked joints ride on its frame
    (depth first, in the order of the file)."""
    stack = [(j, pose) for j in reversed(children.get(link, []))]
    while stack:
        j, parent_pose = stack.pop()
        if j.name in on_chain:
            continue
        child_pose, _ = pose_after(parent_pose, None, j)
        carried[j.child] = (frame, child_pose)
        stack.extend((k, child_pose) for k in reversed(children.get(j.child, [])))
