"""Robot models: frozen data read from TOML model files.

A model is a serial chain of revolute and prismatic joints.  Each joint may be
written in any of the forms the thesis and the field use (see README):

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
from derive.algebra import quaternion as quat
from derive.algebra.messages import clipped, one_line
from derive.algebra.trig import trig_is_zero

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

    @property
    def revolute(self) -> bool:
        return self.type == REVOLUTE


@dataclass(frozen=True)
class Model:
    id: str
    title: str
    source: str
    path: str
    joints: tuple[Joint, ...]
    parameters: tuple[sp.Symbol, ...]  # free symbols, in input order
    values: tuple[tuple[sp.Symbol, sp.Expr], ...]  # named numeric parameters
    gravity: Matrix  # 3×1 gravitational acceleration in the base frame
    tool: Matrix = field(default_factory=lambda: Matrix(sp.eye(4)))  # end effector in frame n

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


# Exact constants that no longer simplify (cos(3/10), radicals of normalised axes) grow with
# every product along a chain: a tree of 3^n nodes after n joints, and every SymPy operation
# on a number that large evaluates it numerically.  A product whose entries pass this many
# nodes continues in floating point of FLOAT_DIGITS digits, far beyond double precision.
EXACT_NODES = 200
FLOAT_DIGITS = 30
# Two floating-point results agree when they differ by less than this (30-digit arithmetic on
# metre-scale data leaves differences near 1e-28; a real disagreement is at least 1e-16).
FLOAT_TOLERANCE = sp.Float("1e-20")


def tree_size(expr, memo: dict | None = None) -> int:
    """Number of nodes of ``expr`` written out as a tree, counted over its shared subtrees
    (time linear in the number of distinct subexpressions, however large the tree)."""
    memo = {} if memo is None else memo
    stack = [sp.sympify(expr)]
    while stack:
        e = stack[-1]
        if e in memo:
            stack.pop()
            continue
        pending = [a for a in e.args if a not in memo]
        if pending:
            stack.extend(pending)
            continue
        memo[e] = 1 + sum(memo[a] for a in e.args)
        stack.pop()
    return memo[sp.sympify(expr)]


def _floating(M: sp.Matrix) -> sp.Matrix:
    return M.applyfunc(lambda e: sp.expand(sp.sympify(e).evalf(FLOAT_DIGITS)))


def compose(A, B) -> sp.Matrix:
    """A·B of two constant transforms (home poses): exact while the entries stay small, else
    (and from then on, once A holds floating-point numbers) in FLOAT_DIGITS-digit floating point."""
    A, B = sp.Matrix(A), sp.Matrix(B)
    if A.has(sp.Float):
        return _floating(A * _floating(B))
    P = A * B
    memo: dict = {}
    if all(tree_size(e, memo) <= EXACT_NODES for e in P):
        return P
    return _floating(P)


def vanishes(expr) -> bool:
    """Test that an expression (or matrix) is zero for all parameter values.

    Exact for exact expressions; one that holds floating-point numbers (see :func:`compose`)
    vanishes when every coefficient, in every monomial of its symbols, is below FLOAT_TOLERANCE.
    """
    entries = list(expr) if isinstance(expr, sp.MatrixBase) else [expr]
    if all(sp.expand(e) == 0 for e in entries):
        return True
    if any(sp.sympify(e).has(sp.Float) for e in entries):
        return all(_negligible(e) for e in entries)
    try:
        return trig_is_zero(sp.Matrix(entries))
    except (ValueError, sp.PolynomialError):
        return False


def _negligible(e) -> bool:
    e = sp.expand(sp.sympify(e).evalf(FLOAT_DIGITS))
    for coeff in e.as_coefficients_dict().values():
        if not coeff.is_number or abs(coeff) >= FLOAT_TOLERANCE:
            return False
    return True


def home_frames(locals_: tuple[LocalForm, ...]) -> list[sp.Matrix]:
    """Pose of every joint frame in the base frame at the home pose (H_1 … H_n)."""
    frames, H = [], sp.eye(4)
    for lf in locals_:
        H = compose(H, lf.home)
        frames.append(H)
    return frames


def local_from_base(axis, point, previous_point) -> LocalForm:
    """Frame j at home: base orientation, origin at the given point on the axis."""
    return LocalForm(Matrix(axis), Matrix(sp.Matrix(point) - sp.Matrix(previous_point)),
                     Matrix(sp.eye(3)), Matrix([1, 0, 0, 0]))


def dh_home(dh: DHForm) -> tuple[sp.Matrix, sp.Matrix]:
    """Fixed part of one DH transform and its exact quaternion.

    Modified: T = [Rx(α) Tx(a) Rz(θ0) Tz(d0)] · motion(q) about/along z_j.
    Standard: T = motion(q) · [Rz(θ0) Tz(d0) Tx(a) Rx(α)] about/along z_{j−1}.
    """
    zq = quat.from_axis_angle((0, 0, 1), dh.theta)
    xq = quat.from_axis_angle((1, 0, 0), dh.alpha)
    if dh.convention == "modified":
        return g.dh_modified(dh.alpha, dh.a, dh.theta, dh.d), quat.qmul(xq, zq)
    return g.dh_standard(dh.theta, dh.d, dh.a, dh.alpha), quat.qmul(zq, xq)


def axis_lines_agree(axis_a, point_a, axis_b, point_b, revolute: bool) -> bool:
    """Same directed axis, and for a revolute joint the same line."""
    if axis_a is axis_b and point_a is point_b:  # a form derived from the other one
        return True
    axis_a, axis_b = sp.Matrix(axis_a), sp.Matrix(axis_b)
    if not vanishes(axis_a - axis_b):
        return False
    if not revolute:
        return True
    return vanishes((sp.Matrix(point_a) - sp.Matrix(point_b)).cross(axis_b))


def substitute(obj, mapping: dict, digits: int | None = None):
    """``obj`` (a Model or any part of it) with symbols replaced, e.g. numeric values.

    With ``digits``, every constant also becomes a Float of that many digits
    (exact irrationals such as √3 would otherwise pile up in numeric evaluation).
    """
    if isinstance(obj, (sp.Basic, sp.MatrixBase)):
        out = obj.xreplace(mapping)
        if digits is not None:
            out = out.evalf(digits)
        return Matrix(out) if isinstance(obj, sp.MatrixBase) else out
    if isinstance(obj, tuple):
        return tuple(substitute(x, mapping, digits) for x in obj)
    if dataclasses.is_dataclass(obj):
        return dataclasses.replace(obj, **{f.name: substitute(getattr(obj, f.name), mapping, digits)
                                           for f in dataclasses.fields(obj)})
    return obj


def fold_constants(obj):
    """``obj`` (a Model or any part of it) with every irrational constant, such as cos(3/10) or
    √5/5, evaluated to a Float of FLOAT_DIGITS digits; rationals and symbols stay exact.
    For chains too long for closed forms, whose recorded steps would otherwise carry
    (and print, and sort by numeric value) the same exact constants over and over."""
    if isinstance(obj, sp.MatrixBase):
        return Matrix(obj.applyfunc(fold_constants))
    if isinstance(obj, sp.Basic):
        return obj.replace(lambda e: not e.is_Atom and e.is_number and not e.is_Rational,
                           lambda e: e.evalf(FLOAT_DIGITS))
    if isinstance(obj, tuple):
        return tuple(fold_constants(x) for x in obj)
    if dataclasses.is_dataclass(obj):
        return dataclasses.replace(obj, **{f.name: fold_constants(getattr(obj, f.name))
                                           for f in dataclasses.fields(obj)})
    return obj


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
