"""URDF files as models: a serial chain picked from the link tree by base and tip links.

Parsing uses ``defusedxml`` (entity expansion, external entities and DTDs are
refused) on regular files of at most ``MAX_FILE_BYTES`` (see
:func:`derive.models.bounds.read_model_file`).  What is read:

* joints ``revolute``, ``continuous`` (both revolute here) and ``prismatic``, with
  ``origin`` xyz/rpy (the child frame in the parent link frame) and ``axis``;
* ``fixed`` joints, merged: the links they attach ride on the preceding moving
  link (masses, centres of mass and inertias combined exactly), and their
  transforms are folded into the next joint's home pose (or the tool frame);
* link ``inertial``: origin xyz/rpy, mass, inertia (about the centre of mass, in
  the inertial frame).

``floating`` and ``planar`` joints, ``mimic`` joints, links with two parents,
closed loops of joints, and moving joints off the chosen chain are errors naming
the joint.  Every traversal of the tree is iterative and linear in its size, so
a chain of thousands of fixed joints loads; at most ``MAX_ELEMENTS`` links and
as many joints are read.  Numbers are exact (decimal text -> rationals) and
bounded as in :mod:`derive.algebra.expr`; an rpy angle within 1e-12 of a multiple of
pi/2 is taken as that multiple, so that the usual frame rotations stay exact.
Gravity is (0, 0, -9.81) m/s^2 unless given.

Names of links and joints may be any text: they are only quoted (escaped) in
messages and never reach a file name.  The model id is the robot name if that
is an identifier, else one made from it by :func:`derive.models.bounds.identifier_from`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property
from pathlib import Path

import sympy as sp

from derive.algebra import geometry as g
from derive.algebra import quaternion as quat
from derive.algebra.expr import ExpressionError, parse_number, symbol
from derive.algebra.messages import listing, one_line, quoted, shown
from derive.models.bounds import MAX_DOF, MAX_FILE_BYTES, identifier_from, positive_semidefinite, read_model_file
from derive.models.forms import home_frames
from derive.models.model import BaseForm, Joint, Link, LocalForm, Matrix, Model, ModelError

__all__ = ["load_urdf", "UrdfChain"]

MOVING = {"revolute": "revolute", "continuous": "revolute", "prismatic": "prismatic"}
UNSUPPORTED = {"floating", "planar"}
GRAVITY = (0, 0, sp.Rational(-981, 100))
SNAP = 1e-12
IDENTITY = sp.ImmutableMatrix([1, 0, 0, 0])  # the quaternion of no rotation
MAX_ELEMENTS = 10_000  # links, and joints: far beyond any robot, and each costs a little SymPy


@dataclass(frozen=True)
class _Joint:
    name: str
    type: str
    parent: str
    child: str
    xyz: tuple  # origin of the child frame in the parent link frame
    rpy: tuple  # its orientation, Rz(yaw) Ry(pitch) Rx(roll)
    axis: sp.Matrix
    mimic: bool

    # Built only for the joints that are used (a file may hold thousands), once each.
    @cached_property
    def origin(self) -> sp.Matrix:
        """The child frame in the parent link frame, 4x4."""
        x, y, z = self.xyz
        if not any(self.rpy):  # most fixed joints: built directly, item by item assignment is slow
            return sp.Matrix([[1, 0, 0, x], [0, 1, 0, y], [0, 0, 1, z], [0, 0, 0, 1]])
        return g.homogeneous(g.rpy_matrix(*self.rpy), self.xyz)

    @cached_property
    def quaternion(self) -> sp.Matrix:
        """Unit quaternion of the origin's rotation: the product of the three elementary ones.

        Composed rather than recovered from the matrix: recovering it from a product of
        many exact rotations (fixed joints folded together) costs minutes in SymPy."""
        roll, pitch, yaw = self.rpy
        if not any(self.rpy):
            return IDENTITY
        return quat.qmul(quat.qmul(quat.from_axis_angle((0, 0, 1), yaw), quat.from_axis_angle((0, 1, 0), pitch)),
                         quat.from_axis_angle((1, 0, 0), roll))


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

    @property
    def id_was_derived(self) -> bool:
        """Whether the id differs from the robot name (that name is no identifier)."""
        return self.model.id != self.robot_name


class _Reader:
    def __init__(self, path: str):
        self.path = path

    def fail(self, where: str, message: str):
        raise ModelError(self.path, where, message)

    def number(self, text: str, where: str) -> sp.Expr:
        try:
            return parse_number(text)
        except ExpressionError as exc:
            self.fail(where, str(exc))

    def numbers(self, text: str | None, where: str, n: int = 3, default: str = "0 0 0") -> list[sp.Expr]:
        parts = (default if text is None else text).split(maxsplit=n)  # a megabyte of numbers is not split
        if len(parts) != n:
            self.fail(where, f"expected {n} numbers, got {shown(text)}")
        return [self.number(p, f"{where}[{k}]") for k, p in enumerate(parts)]

    def angle(self, value: sp.Expr) -> sp.Expr:
        if value == 0:
            return value
        k = round(float(value) / (math.pi / 2))
        return k * sp.pi / 2 if abs(float(value) - k * math.pi / 2) < SNAP else value

    def pose(self, element, where: str) -> tuple[tuple, tuple]:
        """xyz and rpy of an <origin> element (zeros if there is none)."""
        if element is None:
            return (0, 0, 0), (0, 0, 0)
        xyz = self.numbers(element.get("xyz"), f"{where}.origin.xyz")
        rpy = [self.angle(a) for a in self.numbers(element.get("rpy"), f"{where}.origin.rpy")]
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
                            else None, f"{where}.axis.xyz", default="1 0 0")
        if jtype != "fixed":  # a fixed joint's axis is checked as numbers only, and not used
            axis = sp.Matrix(axis)
            n2 = sum(x**2 for x in axis)
            if n2 == 0:
                self.fail(f"{where}.axis.xyz", "zero-length axis")
            axis = axis / sp.sqrt(n2)
        return _Joint(name, jtype, parent.get("link"), child.get("link"), *self.pose(element.find("origin"), where),
                      axis, element.find("mimic") is not None)

    def inertial(self, element, where: str) -> _Inertial | None:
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
        if not positive_semidefinite(inertia.trace() / 2 * sp.eye(3) - inertia):
            self.fail(f"{where}.inertia", f"principal moments of {inertia.tolist()} violate the triangle "
                      "inequality (a real body has I1 + I2 >= I3)")
        return _Inertial(mass, self.origin(inertial.find("origin"), where), inertia)


def _merge(name: str, parts: list[tuple[sp.Matrix, _Inertial]]) -> Link:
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


def load_urdf(path: str | Path, base: str | None = None, tip: str | None = None,
              model_id: str | None = None) -> UrdfChain:
    """The serial chain from ``base`` (default: the root link) to ``tip`` (default: the only leaf).

    ``model_id`` (an identifier, checked by the caller) replaces the id made from
    the robot name; :attr:`UrdfChain.id_was_derived` says whether that name had to
    be changed to become an id.
    """
    path = Path(path)
    r = _Reader(str(path))
    root = r.root(read_model_file(path, MAX_FILE_BYTES))
    links = r.links(root)
    joints = [r.joint(e) for e in r.elements(root, "joint")]
    by_child, children = _tree(r, links, joints)
    roots = [name for name in links if name not in by_child]
    if len(roots) != 1:
        r.fail("", f"expected one root link, found {len(roots)}: {listing(roots)}")
    base = base or roots[0]
    for name, what in ((base, "base"), (tip, "tip")):
        if name is not None and name not in links:
            r.fail(what, f"no link named {quoted(name)}; links: {listing(links)}")
    if tip is None:
        leaves = _moving_leaves(base, children, by_child)
        if not leaves:
            r.fail("", f"no moving joint below the base link {quoted(base)}")
        if len(leaves) != 1:
            r.fail("tip", f"the tree branches; choose the tip link among: {listing(leaves, 20)}")
        tip = leaves[0]
    chain = []  # joints from base to tip; ends at a root since the tree has no loops
    link = tip
    while link != base:
        if link not in by_child:
            r.fail("tip", f"link {quoted(tip)} is not below the base link {quoted(base)}")
        chain.append(by_child[link])
        link = by_child[link].parent
    chain.reverse()
    on_chain = {j.name for j in chain}
    for j in chain:
        if j.mimic:
            r.fail(f"joint {quoted(j.name, 40)}.mimic", "mimic joints are not supported")
    moving = [j for j in chain if j.type != "fixed"]
    if not moving:
        r.fail("tip", f"no moving joint between {quoted(base)} and {quoted(tip)}")
    if len(moving) > MAX_DOF:
        r.fail("", f"{len(moving)} moving joints, over the limit of {MAX_DOF}")

    # every link carried by each moving joint's frame, with its pose there
    carried: dict[str, tuple[int, sp.Matrix]] = {base: (0, sp.eye(4))}
    _carry_fixed(r, base, 0, sp.eye(4), children, on_chain, carried)
    frame, pose, turn = 0, sp.eye(4), IDENTITY  # turn: the quaternion of pose
    homes = []
    for j in chain:
        if j.type == "fixed":
            pose, turn = _then(pose, turn, j)
        else:
            homes.append(_then(pose, turn, j))
            frame, pose, turn = frame + 1, sp.eye(4), IDENTITY
        carried[j.child] = (frame, pose)
        _carry_fixed(r, j.child, frame, pose, children, on_chain, carried)
    joint_objs = []
    for k, (j, (home, turn)) in enumerate(zip(moving, homes), start=1):
        parts = [(p, r.inertial(links[name], f"link {quoted(name, 40)}"))
                 for name, (f, p) in carried.items() if f == k]
        parts = [(p, i) for p, i in parts if i is not None]
        link = _merge(j.child, parts) if parts else Link.from_com(j.child, 0, sp.zeros(3, 1), sp.zeros(3, 3))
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
    model = Model(id=model_id or identifier_from(robot_name), title=one_line(robot_name, 300),
                  source=one_line(f"URDF {path.name}, {base} -> {tip}", 300), path=str(path), joints=tuple(model_joints),
                  parameters=(), values=(), gravity=Matrix(GRAVITY), tool=Matrix(tool))
    return UrdfChain(model, dict(carried), robot_name)


def _then(pose: sp.Matrix, turn: sp.Matrix | None, joint: _Joint) -> tuple[sp.Matrix, sp.Matrix | None]:
    """``pose * joint.origin`` and its quaternion (``turn`` composed with the joint's; None: not wanted).

    Exact, except where two rotations with irrational entries (rpy angles that are no
    multiple of pi/2) meet: their exact product has entries three times the size of
    the factors', so a row of such fixed joints would grow exponentially.  There the
    product is rounded to the exactly orthonormal rational rotation of a rational
    quaternion within 1e-30 of the exact one (see :func:`_rounded`), and the
    translation to 30 significant digits: far below double precision, and the next
    fold starts from rationals again.
    """
    if any(joint.rpy) and _irrational(joint.origin) and _irrational(pose):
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


def _tree(r: _Reader, links: dict, joints: list[_Joint]) -> tuple[dict[str, _Joint], dict[str, list[_Joint]]]:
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


def _moving_leaves(base: str, children: dict[str, list[_Joint]], by_child: dict[str, _Joint]) -> list[str]:
    """Links below ``base`` at the end of a moving joint with no moving joint below them."""
    order, stack = [], [base]  # the subtree, parents before children
    while stack:
        link = stack.pop()
        order.append(link)
        stack.extend(j.child for j in children.get(link, []))
    moving_below: dict[str, bool] = {}
    for link in reversed(order):  # children before parents
        moving_below[link] = any(j.type != "fixed" or moving_below[j.child] for j in children.get(link, []))
    return sorted(link for link in order[1:] if not moving_below[link] and by_child[link].type != "fixed")


def _carry_fixed(r: _Reader, link: str, frame: int, pose: sp.Matrix, children, on_chain, carried):
    """Links hanging off the chain at ``link`` through fixed joints ride on its frame (depth first,
    in the order of the file)."""
    stack = [(j, pose) for j in reversed(children.get(link, []))]
    while stack:
        j, parent_pose = stack.pop()
        if j.name in on_chain:
            continue
        if j.type != "fixed":
            r.fail(f"joint {quoted(j.name, 40)}", "moves but is not on the chain to the tip; serial chains only "
                   "(choose another tip, or remove the branch)")
        child_pose, _ = _then(parent_pose, None, j)
        carried[j.child] = (frame, child_pose)
        stack.extend((k, child_pose) for k in reversed(children.get(j.child, [])))
