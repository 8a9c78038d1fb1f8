"""URDF files as models: a serial chain picked from the link tree by base and tip links.

Parsing uses ``defusedxml`` (entity expansion, external entities and DTDs are
refused) on files of at most ``MAX_FILE_BYTES``.  What is read:

* joints ``revolute``, ``continuous`` (both revolute here) and ``prismatic``, with
  ``origin`` xyz/rpy (the child frame in the parent link frame) and ``axis``;
* ``fixed`` joints, merged: the links they attach ride on the preceding moving
  link (masses, centres of mass and inertias combined exactly), and their
  transforms are folded into the next joint's home pose (or the tool frame);
* link ``inertial``: origin xyz/rpy, mass, inertia (about the centre of mass, in
  the inertial frame).

``floating`` and ``planar`` joints, ``mimic`` joints, links with two parents
(closed loops) and moving joints off the chosen chain are errors naming the
joint.  Numbers are exact (decimal text -> rationals); an rpy angle within 1e-12
of a multiple of pi/2 is taken as that multiple, so that the usual frame
rotations stay exact.  Gravity is (0, 0, -9.81) m/s^2 unless given.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from decimal import Decimal, InvalidOperation
from pathlib import Path

import sympy as sp

from . import geometry as g
from . import quaternion as quat
from .expr import symbol
from .loader import MAX_DOF, MAX_FILE_BYTES, _psd
from .model import BaseForm, Joint, Link, LocalForm, Matrix, Model, ModelError, home_frames

__all__ = ["load_urdf", "UrdfChain", "link_poses"]

MOVING = {"revolute": "revolute", "continuous": "revolute", "prismatic": "prismatic"}
UNSUPPORTED = {"floating", "planar"}
GRAVITY = (0, 0, sp.Rational(-981, 100))
SNAP = 1e-12


@dataclass(frozen=True)
class _Joint:
    name: str
    type: str
    parent: str
    child: str
    origin: sp.Matrix  # 4x4
    axis: sp.Matrix
    mimic: bool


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


class _Reader:
    def __init__(self, path: str):
        self.path = path

    def fail(self, where: str, message: str):
        raise ModelError(self.path, where, message)

    def number(self, text: str, where: str) -> sp.Expr:
        try:
            value = Decimal(text.strip())
        except (InvalidOperation, AttributeError):
            self.fail(where, f"expected a number, got {text!r}")
        if not value.is_finite():
            self.fail(where, f"expected a finite number, got {text!r}")
        return sp.Rational(str(value))

    def numbers(self, text: str | None, where: str, n: int = 3, default: str = "0 0 0") -> list[sp.Expr]:
        parts = (default if text is None else text).split()
        if len(parts) != n:
            self.fail(where, f"expected {n} numbers, got {text!r}")
        return [self.number(p, f"{where}[{k}]") for k, p in enumerate(parts)]

    def angle(self, value: sp.Expr) -> sp.Expr:
        k = round(float(value) / (math.pi / 2))
        return k * sp.pi / 2 if abs(float(value) - k * math.pi / 2) < SNAP else value

    def origin(self, element, where: str) -> sp.Matrix:
        if element is None:
            return sp.eye(4)
        xyz = self.numbers(element.get("xyz"), f"{where}.origin.xyz")
        rpy = [self.angle(a) for a in self.numbers(element.get("rpy"), f"{where}.origin.rpy")]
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

    def joint(self, element) -> _Joint | None:
        name = element.get("name")
        if not name:
            self.fail("joint", "a <joint> without a name")
        where = f"joint {name!r}"
        jtype = element.get("type")
        if jtype in UNSUPPORTED:
            self.fail(where, f"type {jtype!r} is not supported; serial chains of revolute, continuous, "
                      "prismatic and fixed joints only")
        if jtype not in MOVING and jtype != "fixed":
            self.fail(f"{where}.type", f"unknown joint type {jtype!r}")
        parent, child = element.find("parent"), element.find("child")
        if parent is None or child is None or not parent.get("link") or not child.get("link"):
            self.fail(where, "needs <parent link=...> and <child link=...>")
        axis = sp.Matrix(self.numbers(element.find("axis").get("xyz") if element.find("axis") is not None
                                      else None, f"{where}.axis.xyz", default="1 0 0"))
        if jtype != "fixed":
            n2 = sum(x**2 for x in axis)
            if n2 == 0:
                self.fail(f"{where}.axis.xyz", "zero-length axis")
            axis = axis / sp.sqrt(n2)
        return _Joint(name, jtype, parent.get("link"), child.get("link"), self.origin(element.find("origin"), where),
                      axis, element.find("mimic") is not None)

    def inertial(self, element, where: str) -> _Inertial | None:
        inertial = element.find("inertial")
        if inertial is None:
            return None
        where = f"{where}.inertial"
        mass_el = inertial.find("mass")
        mass = self.number(mass_el.get("value") if mass_el is not None else "0", f"{where}.mass")
        if mass < 0:
            self.fail(f"{where}.mass", f"negative mass {mass}")
        I_el = inertial.find("inertia")
        keys = ("ixx", "ixy", "ixz", "iyy", "iyz", "izz")
        v = {k: self.number(I_el.get(k, "0") if I_el is not None else "0", f"{where}.inertia.{k}") for k in keys}
        inertia = sp.Matrix([[v["ixx"], v["ixy"], v["ixz"]], [v["ixy"], v["iyy"], v["iyz"]],
                             [v["ixz"], v["iyz"], v["izz"]]])
        if not _psd(inertia):
            self.fail(f"{where}.inertia", f"inertia tensor {inertia.tolist()} is not positive semi-definite")
        if not _psd(inertia.trace() / 2 * sp.eye(3) - inertia):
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
    """The serial chain from ``base`` (default: the root link) to ``tip`` (default: the only leaf)."""
    path = Path(path)
    r = _Reader(str(path))
    try:
        size = path.stat().st_size
        if size > MAX_FILE_BYTES:
            r.fail("", f"file is {size} bytes, over the {MAX_FILE_BYTES}-byte limit")
        text = path.read_bytes()
    except OSError as exc:
        r.fail("", f"cannot read file: {exc.strerror or exc}")
    root = r.root(text)
    links = {}
    for element in root.findall("link"):
        name = element.get("name")
        if not name:
            r.fail("link", "a <link> without a name")
        if name in links:
            r.fail(f"link {name!r}", "defined twice")
        links[name] = element
    joints = [r.joint(e) for e in root.findall("joint")]
    seen: set[str] = set()
    for j in joints:
        if j.name in seen:
            r.fail(f"joint {j.name!r}", "defined twice")
        seen.add(j.name)
    by_child: dict[str, _Joint] = {}
    children: dict[str, list[_Joint]] = {}
    for j in joints:
        for end in (j.parent, j.child):
            if end not in links:
                r.fail(f"joint {j.name!r}", f"refers to link {end!r}, which is not defined")
        if j.child in by_child:
            r.fail(f"joint {j.name!r}", f"link {j.child!r} already has parent joint {by_child[j.child].name!r}: "
                   "a closed loop; serial chains only")
        by_child[j.child] = j
        children.setdefault(j.parent, []).append(j)
    roots = [name for name in links if name not in by_child]
    if len(roots) != 1:
        r.fail("", f"expected one root link, found {roots}")
    base = base or roots[0]
    for name, what in ((base, "base"), (tip, "tip")):
        if name is not None and name not in links:
            r.fail(what, f"no link named {name!r}; links: {', '.join(links)}")
    if tip is None:
        leaves = _moving_leaves(base, children)
        if not leaves:
            r.fail("", f"no moving joint below the base link {base!r}")
        if len(leaves) != 1:
            r.fail("tip", f"the tree branches; choose the tip link among: {', '.join(leaves)}")
        tip = leaves[0]
    chain = []  # joints from base to tip
    link = tip
    while link != base:
        if link not in by_child:
            r.fail("tip", f"link {tip!r} is not below the base link {base!r}")
        chain.append(by_child[link])
        link = by_child[link].parent
    chain.reverse()
    on_chain = {j.name for j in chain}
    for j in chain:
        if j.mimic:
            r.fail(f"joint {j.name!r}.mimic", "mimic joints are not supported")
    moving = [j for j in chain if j.type != "fixed"]
    if not moving:
        r.fail("tip", f"no moving joint between {base!r} and {tip!r}")
    if len(moving) > MAX_DOF:
        r.fail("", f"{len(moving)} moving joints, over the limit of {MAX_DOF}")

    # every link carried by each moving joint's frame, with its pose there
    carried: dict[str, tuple[int, sp.Matrix]] = {base: (0, sp.eye(4))}
    _carry_fixed(r, base, 0, sp.eye(4), children, on_chain, carried)
    frame, pose = 0, sp.eye(4)
    homes = []
    for j in chain:
        if j.type == "fixed":
            pose = pose * j.origin
        else:
            homes.append(pose * j.origin)
            frame, pose = frame + 1, sp.eye(4)
        carried[j.child] = (frame, pose)
        _carry_fixed(r, j.child, frame, pose, children, on_chain, carried)
    joint_objs = []
    for k, (j, home) in enumerate(zip(moving, homes), start=1):
        parts = [(p, r.inertial(links[name], f"link {name!r}")) for name, (f, p) in carried.items() if f == k]
        parts = [(p, i) for p, i in parts if i is not None]
        link = _merge(j.child, parts) if parts else Link.from_com(j.child, 0, sp.zeros(3, 1), sp.zeros(3, 3))
        R = home[:3, :3]
        local = LocalForm(Matrix(j.axis), Matrix(home[:3, 3]), Matrix(R), Matrix(quat.from_matrix(R)))
        joint_objs.append((j, local, link))
    frames = home_frames(tuple(lf for _, lf, _ in joint_objs))
    model_joints = []
    for k, ((j, lf, link), H) in enumerate(zip(joint_objs, frames), start=1):
        base_form = BaseForm(Matrix(H[:3, :3] * lf.axis), Matrix(H[:3, 3]))
        model_joints.append(Joint(j.name, MOVING[j.type], symbol(f"q{k}"), symbol(f"qd{k}"), symbol(f"qdd{k}"),
                                  lf, base_form, None, link, None, ("local",)))
    robot = (root.get("name") or path.stem).lower()
    mid = model_id or "".join(c if c.isalnum() else "_" for c in robot).strip("_") or "robot"
    if not mid[0].isalpha():
        mid = f"robot_{mid}"
    tool = carried[tip][1]
    model = Model(id=mid, title=root.get("name") or path.stem, source=f"URDF {path.name}, {base} -> {tip}",
                  path=str(path), joints=tuple(model_joints), parameters=(), values=(),
                  gravity=Matrix(GRAVITY), tool=Matrix(tool))
    return UrdfChain(model, dict(carried))


def _moving_leaves(base: str, children: dict[str, list[_Joint]]) -> list[str]:
    """Links below ``base`` with no moving joint below them, at the end of a moving joint path."""
    out = []
    stack = [(base, False)]
    while stack:
        link, moved = stack.pop()
        below = children.get(link, [])
        if not any(_has_moving(j, children) for j in below):
            if moved:
                out.append(link)
            continue
        for j in below:
            if _has_moving(j, children):
                stack.append((j.child, True))
    return sorted(out)


def _has_moving(j: _Joint, children) -> bool:
    if j.type != "fixed":
        return True
    return any(_has_moving(k, children) for k in children.get(j.child, []))


def _carry_fixed(r: _Reader, link: str, frame: int, pose: sp.Matrix, children, on_chain, carried):
    """Links hanging off the chain at ``link`` through fixed joints ride on its frame."""
    for j in children.get(link, []):
        if j.name in on_chain:
            continue
        if j.type != "fixed":
            r.fail(f"joint {j.name!r}", "moves but is not on the chain to the tip; serial chains only "
                   "(choose another tip, or remove the branch)")
        carried[j.child] = (frame, pose * j.origin)
        _carry_fixed(r, j.child, frame, pose * j.origin, children, on_chain, carried)


def link_poses(chain: UrdfChain) -> dict[str, sp.Matrix]:
    """Pose in the base frame of every URDF link on the chain (or carried by it), symbolic in q."""
    from .kinematics import frames

    T = [sp.eye(4)] + frames(chain.model)
    return {name: T[k] * pose for name, (k, pose) in chain.links.items()}
