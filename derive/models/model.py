"""Robot models: frozen data read from TOML model files.

A model is a serial chain of revolute and prismatic joints.  Each joint may be
written in any of the forms the thesis and the field use (docs/model-files.md;
how one form gives another: :mod:`derive.models.forms`):

- ``local``: axis in the joint's own frame and the pose of that frame in the
  previous one at the home pose (thesis table 3.2, "Lie groups"; URDF);
- ``base``: axis direction and a point on the axis, both in the base frame at
  the home pose (thesis table 3.1, conjugation / "Euler");
- ``dh``: Denavit–Hartenberg, standard or modified (thesis 2.1.2 (6)).

Loading converts the file into one canonical local-frame chain and derives
the base-frame form of every joint from it; every form written in the file is
checked against the canonical chain, so a model whose tables disagree never
loads.  Link inertial data are expressed in the joint frame of the local
chain (for standard DH, in DH frame j as written, converted on load).
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field

import sympy as sp

from derive.algebra import geometry as g
from derive.algebra.exact import substitute
from derive.algebra.messages import clipped, one_line

REVOLUTE, PRISMATIC = "revolute", "prismatic"
JOINT_TYPES = (REVOLUTE, PRISMATIC)
DH_CONVENTIONS = ("standard", "modified")

Matrix = sp.ImmutableMatrix


class ModelError(Exception):
    """A model description that cannot be used; names the file and the field."""

    def __init__(self, path: str, fieldname: str, message: str):
        self.path, self.field, self.message = str(path), fieldname, message
        # the path is user text, escaped and cut here; field and message quote their own user
        # text (a joint name is part of the field), and are kept to one line
        where = clipped(self.path, 200) + (f": {one_line(fieldname, 160)}" if fieldname else "")
        super().__init__(f"{where}: {one_line(message)}")


@dataclass(frozen=True)
class LocalForm:
    """Joint in its own frame: axis, and the home pose of the frame in its parent."""

    axis: Matrix  # 3×1, unit, in frame j
    xyz: Matrix  # 3×1, origin of frame j in frame j−1 at home
    rotation: Matrix  # 3×3, orientation of frame j in frame j−1 at home
    quaternion: Matrix  # 4×1 unit quaternion of ``rotation`` (exact)

    @property
    def home(self) -> Matrix:
        return Matrix(g.homogeneous(self.rotation, self.xyz))


@dataclass(frozen=True)
class BaseForm:
    """Joint axis in the base frame at home: direction and one point on it."""

    axis: Matrix
    point: Matrix


@dataclass(frozen=True)
class DHForm:
    """A joint in Denavit–Hartenberg form (thesis 2.1.2 (6)): a, α, d, θ of its row, standard or modified."""

    convention: str  # "standard" or "modified"
    a: sp.Expr
    alpha: sp.Expr
    d: sp.Expr
    theta: sp.Expr  # for a prismatic joint θ is fixed and d is the offset of q


@dataclass(frozen=True)
class Motor:
    """Actuator of a joint, mounted on the preceding link (Siciliano 7.3.2)."""

    gear_ratio: sp.Expr
    rotor_inertia: sp.Expr  # about the rotor axis
    mass: sp.Expr


FRICTION_TERMS = ("viscous", "coulomb", "offset")


@dataclass(frozen=True)
class Friction:
    """Joint friction, in τ as ``viscous·q̇ + coulomb·sign(q̇) + offset`` (sign(0) = 0): N·m·s/rad,
    N·m and N·m (N·s/m, N, N for a slider).  Which terms act is the model's ``friction``."""

    viscous: sp.Expr = sp.Integer(0)
    coulomb: sp.Expr = sp.Integer(0)
    offset: sp.Expr = sp.Integer(0)


@dataclass(frozen=True)
class Link:
    """The body moved by a joint, in the joint frame.

    The dynamics use the ten standard inertial parameters, linear in every
    formula: ``mass``, ``first_moment`` = m·c and ``inertia_origin``, the inertia
    tensor about the origin of the parameter frame (I_c − m[c]²).  All are
    expressed in ``frame``, the pose of the parameter frame in the joint frame:
    the identity, except for standard DH, where the published tables give link
    data in DH frame j.  ``com`` and ``inertia`` (about the centre of mass) are
    kept as written; they are ``None`` for a link whose ten parameters are symbols.
    """

    name: str
    mass: sp.Expr
    first_moment: Matrix  # 3×1, m·c
    inertia_origin: Matrix  # 3×3 about the joint frame origin
    com: Matrix | None = None  # 3×1
    inertia: Matrix | None = None  # 3×3 about the centre of mass
    frame: Matrix = field(default_factory=lambda: Matrix(sp.eye(4)))  # parameter frame in the joint frame

    @classmethod
    def from_com(cls, name: str, mass, com, inertia) -> "Link":
        com, inertia = sp.Matrix(com), sp.Matrix(inertia)
        K = g.skew(com)
        return cls(name, sp.sympify(mass), Matrix(mass * com), Matrix(inertia - mass * K * K),
                   Matrix(com), Matrix(inertia))


@dataclass(frozen=True)
class Joint:
    """One joint of the chain: its variables q, q̇, q̈, every form it was given in, its link and its motor."""

    name: str
    type: str
    q: sp.Symbol
    qd: sp.Symbol
    qdd: sp.Symbol
    local: LocalForm  # canonical (written, or converted from dh/base)
    base: BaseForm  # written, or derived from the local chain
    dh: DHForm | None
    link: Link
    motor: Motor | None
    given: tuple[str, ...]  # forms written in the file, in file order
    friction: Friction = field(default_factory=Friction)  # its coefficients; the model says which terms act

    @property
    def revolute(self) -> bool:
        return self.type == REVOLUTE


@dataclass(frozen=True)
class Mimic:
    """A joint of the chain that follows another (URDF ``<mimic>``): q_follower = multiplier·q_leader +
    offset, so q̇ and q̈ follow with the multiplier.  ``follower`` and ``leader`` are 0-based joint
    indices; the leader follows no joint."""

    follower: int
    leader: int
    multiplier: sp.Expr
    offset: sp.Expr


ROOT_JOINTS = ("fixed", "free", "planar")


@dataclass(frozen=True)
class Frame:
    """A named frame of a tree (a URDF link): fixed to the body of joint ``joint`` (0-based; −1: the root
    link's body) at ``pose``, its pose in that joint's frame (4×4)."""

    name: str
    joint: int
    pose: Matrix


@dataclass(frozen=True)
class Root:
    """How the root link of a tree moves in the world (Pinocchio's layout, docs/trees.md).

    ``kind``: ``fixed`` (the root link is the world frame), ``free`` (``JointModelFreeFlyer``:
    q = (x, y, z, qx, qy, qz, qw), v = (vx, vy, vz, wx, wy, wz) in the root frame) or ``planar``
    (``JointModelPlanar``: q = (x, y, cos θ, sin θ), v = (vx, vy, wz)); ``q``, ``v``, ``a``: its
    symbols (Dummies: no model symbol is ever one of them); ``link``: the body of the root link
    (its inertia moves with a floating root, and counts in the centre of mass)."""

    kind: str = "fixed"
    q: tuple[sp.Symbol, ...] = ()
    v: tuple[sp.Symbol, ...] = ()
    a: tuple[sp.Symbol, ...] = ()
    link: "Link | None" = None

    @property
    def nq(self) -> int:
        return len(self.q)

    @property
    def nv(self) -> int:
        return len(self.v)


ROOT_NAMES = {
    "fixed": ((), (), ()),
    "free": (("x", "y", "z", "qx", "qy", "qz", "qw"), ("vx", "vy", "vz", "wx", "wy", "wz"),
             ("ax", "ay", "az", "dwx", "dwy", "dwz")),
    "planar": (("x", "y", "c", "s"), ("vx", "vy", "wz"), ("ax", "ay", "dwz")),
}


def root(kind: str, link: "Link | None" = None) -> Root:
    """A :class:`Root` of ``kind`` with fresh symbols ``base_x`` … (Dummies)."""
    if kind not in ROOT_JOINTS:
        raise ValueError(f"root joint {kind!r}: expected one of {', '.join(ROOT_JOINTS)}")
    q, v, a = (tuple(sp.Dummy(f"base_{n}", real=True) for n in names) for names in ROOT_NAMES[kind])
    return Root(kind, q, v, a, link)


@dataclass(frozen=True)
class Model:
    """A serial chain, frozen: joints in order from the base, the symbolic parameters and their named
    values, gravity in the base frame (m/s²) and the tool frame in the last joint frame.

    ``friction``: the terms of the joints' :class:`Friction` that act (a subset of
    ``FRICTION_TERMS``; none by default).  ``inputs``: named argument arrays besides q, q̇, q̈
    and the parameters, such as ``g0`` (symbolic gravity) or ``payload``: (name, symbols).
    ``mimic``: joints that follow others (:func:`coupling`); every derivation treats them as
    joints of their own, and the functions of the model take the others' coordinates only.
    """

    id: str
    title: str
    source: str
    path: str
    joints: tuple[Joint, ...]
    parameters: tuple[sp.Symbol, ...]  # free symbols, in input order
    values: tuple[tuple[sp.Symbol, sp.Expr], ...]  # named numeric parameters
    gravity: Matrix  # 3×1 gravitational acceleration in the base frame
    tool: Matrix = field(default_factory=lambda: Matrix(sp.eye(4)))  # end effector in frame n
    friction: tuple[str, ...] = ()
    inputs: tuple[tuple[str, tuple[sp.Symbol, ...]], ...] = ()
    mimic: tuple[Mimic, ...] = ()
    parents: tuple[int, ...] = ()  # empty for a serial chain
    root: Root = field(default_factory=Root)
    frames: tuple[Frame, ...] = ()

    @property
    def is_tree(self) -> bool:
        """Whether the model is a tree or has a moving root (the tree derivations, :mod:`derive.dynamics.tree`)."""
        return bool(self.parents) or self.root.kind != "fixed"

    @property
    def dof(self) -> int:
        return len(self.joints)

    @property
    def q(self) -> tuple[sp.Symbol, ...]:
        return tuple(j.q for j in self.joints)

    @property
    def qd(self) -> tuple[sp.Symbol, ...]:
        return tuple(j.qd for j in self.joints)

    @property
    def qdd(self) -> tuple[sp.Symbol, ...]:
        return tuple(j.qdd for j in self.joints)

    def value_map(self) -> dict[sp.Symbol, sp.Expr]:
        return dict(self.values)


class NotSerial(ValueError):
    """A serial-chain derivation asked of a tree (the command line reports it as bad input)."""


def serial(model: Model, what: str = "this derivation") -> Model:
    """``model``, refused when it is a tree (see :attr:`Model.is_tree`): for the serial-chain derivations."""
    if model.is_tree:
        raise NotSerial(f"{model.id}: {what} is for serial chains on a fixed base; this model is a tree "
                         f"(root joint {model.root.kind})")
    return model


def tree_parents(model: Model) -> tuple[int, ...]:
    """The parent joint of each joint (−1: the root), for a tree or a serial chain alike."""
    return model.parents or tuple(range(-1, model.dof - 1))


def free_joints(model: Model) -> tuple[int, ...]:
    """Indices of the joints that follow no other (all of them without mimic joints)."""
    followers = {m.follower for m in model.mimic}
    return tuple(k for k in range(model.dof) if k not in followers)


def coupling(model: Model) -> tuple[sp.Matrix, dict]:
    """(G, follow) of a chain with mimic joints: q = G q_c + offsets for the independent coordinates
    q_c (:func:`coordinates`), G n × r; ``follow`` maps each follower's q, q̇, q̈ to its leader's
    (m q + o, m q̇, m q̈).  Torques map back as τ_c = Gᵀ τ (virtual work), the mass matrix as Gᵀ M G,
    a Jacobian as J G.  Without mimic joints G is the identity and ``follow`` empty."""
    free = free_joints(model)
    G = sp.zeros(model.dof, len(free))
    for c, k in enumerate(free):
        G[k, c] = 1
    follow = {}
    for m in model.mimic:
        G[m.follower, free.index(m.leader)] = m.multiplier
        f, leader = model.joints[m.follower], model.joints[m.leader]
        follow.update({f.q: m.multiplier * leader.q + m.offset, f.qd: m.multiplier * leader.qd,
                       f.qdd: m.multiplier * leader.qdd})
    return G, follow


def tree_coupling(model: Model) -> tuple[sp.Matrix, dict]:
    """(G, follow) of :func:`coupling` over all nv generalised velocities: the root's, unchanged,
    then the joints' (G is nv × nv_c)."""
    G, follow = coupling(model)
    return sp.diag(sp.eye(model.root.nv), G) if model.root.nv else G, follow


def coordinates(model: Model) -> tuple[tuple[sp.Symbol, ...], tuple[sp.Symbol, ...], tuple[sp.Symbol, ...]]:
    """q, q̇, q̈ of the joints that follow no other: the inputs of the model's functions."""
    joints = [model.joints[k] for k in free_joints(model)]
    return tuple(j.q for j in joints), tuple(j.qd for j in joints), tuple(j.qdd for j in joints)


def numeric(model: Model, keep=()) -> Model:
    """The model with its named values substituted (constants folded before derivation).

    Values of the symbols in ``keep`` stay symbolic and become parameters.
    """
    keep = set(keep)
    values = {s: v for s, v in model.values if s not in keep}
    kept = tuple((s, _closed(v, values)) for s, v in model.values if s in keep)
    return dataclasses.replace(substitute(model, values), values=kept)


def _closed(value, values: dict) -> sp.Expr:
    """``value`` with the named values substituted until none is left (they may refer to each other)."""
    value = sp.sympify(value)
    for _ in range(len(values) + 1):
        nxt = value.xreplace(values)
        if nxt == value:
            return value
        value = nxt
    return value


INERTIAL_NAMES = ("Ixx", "Ixy", "Ixz", "Iyy", "Iyz", "Izz", "mx", "my", "mz", "m")


def inertial_symbols(model: Model, names: tuple[str, ...] = INERTIAL_NAMES) -> tuple[sp.Symbol, ...]:
    """The 10 n standard inertial parameters, link by link: Ixx1 … Izz1, mx1, my1, mz1, m1, …

    Inertia about the origin of the joint frame, first moment m·c in the joint
    frame (Khalil's standard parameters; for a standard-DH table, whose link data
    are given in DH frame j, they are the same data moved into the joint frame).
    """
    return tuple(sp.Symbol(f"{name}{j}", real=True) for j in range(1, model.dof + 1) for name in names)


def joint_frame_link(link: Link) -> Link:
    """The same link with its ten parameters expressed in the joint frame (``frame`` = identity).

    With the parameter frame F = [R, p] in the joint frame: h_j = R h + m p and
    I_j = R I Rᵀ − [p][R h] − [R h + m p][p]  (parallel axes for the first moment),
    i.e. J_j = Ad(F⁻¹)ᵀ J Ad(F⁻¹).
    """
    F = sp.Matrix(link.frame)
    if F == sp.eye(4):
        return link
    R, p = F[:3, :3], F[:3, 3]
    m, h, I = link.mass, R * sp.Matrix(link.first_moment), R * sp.Matrix(link.inertia_origin) * R.T
    P = g.skew(p)
    h_j = h + m * p
    I_j = sp.expand(I - P * g.skew(h) - g.skew(h) * P - m * P * P)
    com = None if link.com is None else Matrix(R * sp.Matrix(link.com) + p)
    inertia = None if link.inertia is None else Matrix(sp.expand(R * sp.Matrix(link.inertia) * R.T))
    return dataclasses.replace(link, first_moment=Matrix(h_j), inertia_origin=Matrix(I_j), com=com,
                               inertia=inertia, frame=Matrix(sp.eye(4)))


def attached(link: Link, pose, body: Link) -> Link:
    """``link`` with ``body`` fixed to it at ``pose`` (the body's frame in the link's joint frame): one
    rigid body, whose ten parameters (about the joint-frame origin) are the sums of the two's."""
    a = joint_frame_link(link)
    b = joint_frame_link(dataclasses.replace(body, frame=Matrix(sp.Matrix(pose) * sp.Matrix(body.frame))))
    mass = a.mass + b.mass
    first = sp.Matrix(a.first_moment) + sp.Matrix(b.first_moment)
    inertia = sp.Matrix(a.inertia_origin) + sp.Matrix(b.inertia_origin)
    com = centre = None
    if not (mass.free_symbols or first.free_symbols or inertia.free_symbols):
        com = first / mass if mass != 0 else sp.zeros(3, 1)
        K = g.skew(com)
        centre = Matrix(inertia + mass * K * K)
        com = Matrix(com)
    return dataclasses.replace(a, mass=mass, first_moment=Matrix(first), inertia_origin=Matrix(inertia), com=com,
                               inertia=centre)


def symbolic_inertia(model: Model, names: tuple[str, ...] = INERTIAL_NAMES, symbols=None) -> Model:
    """The same robot with every link's ten inertial parameters as symbols.

    The symbols (see :func:`inertial_symbols`: about the joint frame) are appended to the parameters;
    their numeric values, computed from the model's links, join the named
    values, so ``numeric`` of the result is the original robot again.
    ``symbols``: 10 n symbols to use instead, e.g. Dummies of a derivation
    that must stay apart from the model's own names whatever they are.
    """
    syms = inertial_symbols(model, names) if symbols is None else tuple(symbols)
    taken = {s.name for s in model.parameters} | {s.name for s, _ in model.values}
    clash = sorted(taken & {s.name for s in syms}) if symbols is None else []
    if clash:
        raise ValueError(f"model {model.id}: names {clash} are taken; cannot add inertial parameters")
    joints, values = [], []
    for j, joint in enumerate(model.joints):
        Ixx, Ixy, Ixz, Iyy, Iyz, Izz, mx, my, mz, m = syms[10 * j:10 * j + 10]
        link = joint_frame_link(joint.link)
        I, h = link.inertia_origin, link.first_moment
        values += [(Ixx, I[0, 0]), (Ixy, I[0, 1]), (Ixz, I[0, 2]), (Iyy, I[1, 1]), (Iyz, I[1, 2]),
                   (Izz, I[2, 2]), (mx, h[0]), (my, h[1]), (mz, h[2]), (m, link.mass)]
        new_link = dataclasses.replace(
            link, mass=m, first_moment=Matrix([mx, my, mz]),
            inertia_origin=Matrix([[Ixx, Ixy, Ixz], [Ixy, Iyy, Iyz], [Ixz, Iyz, Izz]]), com=None, inertia=None)
        joints.append(dataclasses.replace(joint, link=new_link))
    return dataclasses.replace(model, joints=tuple(joints), parameters=model.parameters + syms,
                               values=model.values + tuple(values))
