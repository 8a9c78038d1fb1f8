"""The chain a command works on: which part of a robot, and what acts on it.

One :class:`Selection` holds what every command takes (``derive show``, ``fk``,
``dynamics``, ``base-parameters`` and ``emit`` read it from the same options):

* ``base``, ``tip`` (URDF links) and ``lock``: joints held rigid at a value,
  on the chain or, for a URDF, off it (see :mod:`derive.models.urdf` for the
  joints locked by default);
* ``gravity``: three numbers in the base frame (m/s²), or ``"symbolic"``: then
  g0 = (gx, gy, gz) is an argument array ``g0`` of the functions gravity acts in;
* ``friction``: which joint friction terms act, ``none``, ``viscous`` (Fv q̇),
  ``coulomb`` (Fc sign(q̇)) or ``full`` (both, and the offset τoff); the default
  is what a model file declares, and none for a URDF (as Pinocchio's ``rnea``,
  which leaves ``<dynamics>`` out);
* ``payload``: a rigid body fixed to the tool frame, as numbers (mass, centre of
  mass and inertia about it in the tool frame), or ``"symbolic"``: its ten
  inertial parameters (``PAYLOAD_NAMES``: XX … ZZ about the tool-frame origin,
  MX, MY, MZ = m c, M, tool axes) are an argument array ``payload``;
* ``base_joint`` and ``frames``: a tree (:mod:`derive.models.tree`) on a ``fixed``, ``free``
  (free-flyer) or ``planar`` root, reporting the poses of ``frames``.  A URDF is taken as its
  whole tree when either is given, or when no tip is given and there is no default tip because
  its moving joints branch (a quadruped, a humanoid, Baxter); a model file's chain becomes a
  tree on that root, reporting its ``tool`` frame.

:func:`select` applies it to a model reference; :func:`lock_joints`,
:func:`with_gravity`, :func:`with_friction` and :func:`with_payload` are the
steps, each a pure function of a frozen :class:`~derive.models.model.Model`.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from pathlib import Path

import sympy as sp

from derive.algebra import geometry as g
from derive.algebra import quaternion as quat
from derive.algebra.expr import ExpressionError, parse_expression
from derive.algebra.messages import clipped, listing, quoted, shown
from derive.models.bounds import positive_semidefinite
from derive.models.forms import home_frames
from derive.models.loader import load
from derive.models.model import (FRICTION_TERMS, ROOT_JOINTS, BaseForm, Frame, Friction, Link, LocalForm, Matrix, Model,
                                 ModelError, attached, root)

__all__ = ["Selection", "Selected", "SelectionError", "select", "lock_joints", "with_gravity", "with_friction",
           "with_payload", "Payload", "FRICTION_CHOICES", "GRAVITY_NAMES", "PAYLOAD_NAMES", "split_top_level"]

FRICTION_CHOICES = {"none": (), "viscous": ("viscous",), "coulomb": ("coulomb",), "full": FRICTION_TERMS}
GRAVITY_NAMES = ("gx", "gy", "gz")
PAYLOAD_NAMES = ("XXP", "XYP", "XZP", "YYP", "YZP", "ZZP", "MXP", "MYP", "MZP", "MP")


class SelectionError(ValueError):
    """An option of the selection that cannot be used; the message names the option."""


@dataclass(frozen=True)
class Payload:
    """A rigid body fixed to the tool frame: mass (kg), centre of mass (m) and inertia about it
    (kg m²), both in tool-frame axes."""

    mass: sp.Expr
    com: Matrix
    inertia: Matrix


@dataclass(frozen=True)
class Selection:
    """What part of a robot a command works on, and what acts on it (see the module docstring)."""

    base: str | None = None
    tip: str | None = None
    lock: tuple[tuple[str, sp.Expr], ...] = ()
    gravity: tuple[sp.Expr, sp.Expr, sp.Expr] | str | None = None  # None: the model's
    friction: str | None = None  # a key of FRICTION_CHOICES; None: the model's default
    payload: Payload | str | None = None
    base_joint: str = "fixed"  # the root joint of a tree: fixed, free or planar (ROOT_JOINTS)
    frames: tuple[str, ...] | None = None  # the frames a tree's kinematics report (None: the leaves)


@dataclass(frozen=True)
class Selected:
    """The model a selection gives, what was locked and snapped on the way, and lines to tell the user."""

    model: Model
    locked: tuple[tuple[str, sp.Expr], ...] = ()
    snapped: tuple[tuple[str, str, sp.Expr], ...] = ()
    notes: tuple[str, ...] = ()


def select(ref: str | Path, selection: Selection = Selection(), model_id: str | None = None) -> Selected:
    """The model of ``ref`` (a URDF file, a model file or a shipped id) under ``selection``.

    ``model_id`` (an identifier, checked by the caller) replaces the model's id.
    """
    notes = []
    if selection.base_joint not in ROOT_JOINTS:
        raise SelectionError(f"--base-joint {quoted(selection.base_joint)}: expected one of {', '.join(ROOT_JOINTS)}")
    as_tree = selection.base_joint != "fixed" or selection.frames is not None
    if as_tree and selection.tip is not None:
        raise SelectionError("--tip picks a serial chain; a tree (--base-joint free or planar, --frames) takes "
                             "every joint below the base, and --frames names the links to report")
    if str(ref).lower().endswith(".urdf"):
        from derive.models.tree import branches, load_urdf_tree
        from derive.models.urdf import load_urdf

        loaded = None
        if not as_tree:
            try:
                loaded = load_urdf(ref, base=selection.base, tip=selection.tip, model_id=model_id,
                                   lock=dict(selection.lock))
            except ModelError as exc:
                # no tip given, and no default tip because the moving joints branch: the whole tree
                if not (selection.tip is None and exc.field == "tip" and branches(ref, selection.base)):
                    raise
        if loaded is None:
            loaded = load_urdf_tree(ref, base=selection.base, model_id=model_id, lock=dict(selection.lock),
                                    root_joint=selection.base_joint, frames=selection.frames)
        if model_id is None and loaded.id_was_derived:
            notes.append(f"robot name {quoted(loaded.robot_name)} is not an identifier; using id {quoted(loaded.model.id)}")
        model = loaded.model
        joints = tuple(dataclasses.replace(j, friction=Friction(viscous=damping, coulomb=coulomb))
                       for j, (damping, coulomb) in zip(model.joints, loaded.dynamics))
        model = dataclasses.replace(model, joints=joints)
        locked, snapped = loaded.locked, loaded.snapped
    else:
        if selection.base or selection.tip:
            raise SelectionError("--base and --tip apply to URDF files only")
        model = load(ref)
        if model_id:
            model = dataclasses.replace(model, id=model_id)
        locked, snapped = selection.lock, ()
        if model.is_tree and selection.lock:
            raise SelectionError("--lock folds a joint into the next one of a chain; a model file's tree takes no "
                                 "--lock (write the joint as a fixed pose instead)")
        model = lock_joints(model, dict(selection.lock))
        if model.is_tree:  # a tree of the file (joints with a parent): its root and frames as asked
            model = tree_frames(dataclasses.replace(model, root=root(selection.base_joint, model.root.link)),
                                selection.frames)
        elif as_tree:
            model = chain_as_tree(model, selection.base_joint, selection.frames)
    if model.is_tree and selection.payload is not None:
        raise SelectionError("--payload rides on a chain's tool frame; trees have no tool (serial chains only)")
    if locked:
        notes.append(f"locked {len(locked)} joint{'s' * (len(locked) > 1)}: "
                     + listing([f"{name}={value}" for name, value in locked], 20))
    if selection.gravity is not None:
        model = with_gravity(model, selection.gravity)
    if selection.friction is not None:
        model = with_friction(model, selection.friction)
    if selection.payload is not None:
        model = with_payload(model, selection.payload)
    return Selected(model, tuple(locked), tuple(snapped), tuple(notes))


# --- the steps -------------------------------------------------------------------------------


def chain_as_tree(model: Model, kind: str, frames: tuple[str, ...] | None = None) -> Model:
    """A serial chain of a model file as a tree on a ``kind`` root, reporting the frame ``tool`` (its
    tool frame), or ``frames`` among ``tool`` and the joints' link names (each link's joint frame)."""
    if any(j.motor is not None for j in model.joints):
        raise SelectionError(f"{model.id}: the chain has motors; motors on trees are not supported")
    n = model.dof
    known = {"tool": (n - 1, model.tool)}
    known.update({j.link.name: (k, Matrix(sp.eye(4))) for k, j in enumerate(model.joints) if j.link.name != "tool"})
    names = ("tool",) if frames is None else frames
    for name in names:
        if name not in known:
            raise SelectionError(f"--frames {quoted(name)}: expected tool or a link of the chain: "
                                 f"{listing(list(known), 20)}")
    return dataclasses.replace(model, parents=tuple(range(-1, n - 1)), root=root(kind, model.root.link),
                               frames=tuple(Frame(name, *known[name]) for name in names))


def tree_frames(model: Model, frames: tuple[str, ...] | None) -> Model:
    """A model-file tree reporting ``frames`` (links of its joints, at their joint frames; None: as it is)."""
    if frames is None:
        return model
    known = {j.link.name: k for k, j in enumerate(model.joints)}
    for name in frames:
        if name not in known:
            raise SelectionError(f"--frames {quoted(name)}: expected a link of the tree: {listing(list(known), 20)}")
    return dataclasses.replace(model, frames=tuple(Frame(name, known[name], Matrix(sp.eye(4))) for name in frames))


def parse_frames(text: str) -> tuple[str, ...]:
    """``--frames A,B``: link names, each once."""
    names = tuple(t.strip() for t in text.split(",") if t.strip())
    if not names:
        raise SelectionError("--frames: expected link names separated by commas")
    if len(set(names)) != len(names):
        raise SelectionError(f"--frames: a link is named twice in {quoted(text)}")
    return names


def lock_joints(model: Model, values: dict[str, sp.Expr]) -> Model:
    """The chain with the joints named in ``values`` rigid at those values (rad or m).

    A locked joint's motion is folded into the home pose of the next free joint (or the
    tool frame), its link and rotor ride on the link before it (on the base: left out),
    and its q, q̇, q̈ are no longer inputs.
    """
    if not values:
        return model
    names = [j.name for j in model.joints]
    unknown = [n for n in values if n not in names]
    if unknown:
        raise SelectionError(f"--lock: no joint {quoted(unknown[0], 40)} in model {model.id}; joints: "
                             f"{listing(names)}")
    if len(values) == model.dof:
        raise SelectionError(f"--lock: every joint of {model.id} would be locked; at least one must move")
    joints, pending, turn = [], sp.eye(4), sp.Matrix([1, 0, 0, 0])  # frame of the last free joint -> here
    links: list[Link] = []
    for j in model.joints:
        home = sp.Matrix(j.local.home)
        if j.name not in values:
            H = pending * home
            q = quat.qmul(turn, j.local.quaternion)
            local = LocalForm(j.local.axis, Matrix(H[:3, 3]), Matrix(H[:3, :3]), Matrix(q))
            joints.append(dataclasses.replace(j, local=local, dh=None, given=("local",)))
            links.append(j.link)
            pending, turn = sp.eye(4), sp.Matrix([1, 0, 0, 0])
            continue
        value = sp.sympify(values[j.name])
        axis = sp.Matrix(j.local.axis)
        if j.revolute:
            motion = g.homogeneous(g.rot(axis, value), (0, 0, 0))
            spin = quat.from_axis_angle(list(axis), value)
        else:
            motion = g.homogeneous(sp.eye(3), axis * value)
            spin = sp.Matrix([1, 0, 0, 0])
        at_home = pending * home
        pending = at_home * motion
        turn = quat.qmul(quat.qmul(turn, j.local.quaternion), spin)
        if links:  # its link, and its rotor (fixed to the link before it), ride on the last free link
            links[-1] = attached(links[-1], pending, j.link)
            if j.motor is not None:
                a = sp.Matrix(j.local.axis)
                rotor = Link(f"{j.name}_rotor", j.motor.mass, Matrix(sp.zeros(3, 1)),
                             Matrix(j.motor.rotor_inertia * a * a.T))
                links[-1] = attached(links[-1], at_home, rotor)
    frames = home_frames(tuple(j.local for j in joints))
    joints = [dataclasses.replace(j, link=link, base=BaseForm(Matrix(H[:3, :3] * j.local.axis), Matrix(H[:3, 3])))
              for j, link, H in zip(joints, links, frames)]
    tool = sp.expand(pending * sp.Matrix(model.tool))
    return dataclasses.replace(model, joints=tuple(joints), tool=Matrix(tool))


def _with_input(model: Model, name: str, symbols: tuple[sp.Symbol, ...]) -> tuple:
    """``model.inputs`` with the argument array ``name`` (last, replacing one of that name)."""
    return tuple((n, s) for n, s in model.inputs if n != name) + ((name, symbols),)


def with_gravity(model: Model, gravity) -> Model:
    """Gravity (m/s², base frame): three expressions, or ``"symbolic"``: the argument array ``g0``."""
    if gravity == "symbolic":
        symbols = tuple(sp.Dummy(name, real=True) for name in GRAVITY_NAMES)
        return dataclasses.replace(model, gravity=Matrix(symbols), inputs=_with_input(model, "g0", symbols))
    values = [sp.sympify(v) for v in gravity]
    if len(values) != 3:
        raise SelectionError(f"--gravity: expected three numbers gx,gy,gz, got {len(values)}")
    return dataclasses.replace(model, gravity=Matrix(values))


def with_friction(model: Model, choice: str) -> Model:
    """The joint friction terms of ``choice`` (a key of ``FRICTION_CHOICES``) act, with the joints'
    coefficients (0 where none is given)."""
    if choice not in FRICTION_CHOICES:
        raise SelectionError(f"--friction: {shown(choice)} is none of {', '.join(FRICTION_CHOICES)}")
    return dataclasses.replace(model, friction=FRICTION_CHOICES[choice])


def with_payload(model: Model, payload: Payload | str) -> Model:
    """A payload fixed to the tool frame, riding on the last link (``"symbolic"``: the argument array
    ``payload``, its ten inertial parameters about the tool-frame origin)."""
    tool = sp.Matrix(model.tool)
    if payload == "symbolic":
        s = tuple(sp.Dummy(name, real=True) for name in PAYLOAD_NAMES)
        XX, XY, XZ, YY, YZ, ZZ, MX, MY, MZ, M = s
        body = Link("payload", M, Matrix([MX, MY, MZ]), Matrix([[XX, XY, XZ], [XY, YY, YZ], [XZ, YZ, ZZ]]))
        inputs = _with_input(model, "payload", s)
    else:
        body = Link.from_com("payload", payload.mass, payload.com, payload.inertia)
        inputs = model.inputs
    last = model.joints[-1]
    joint = dataclasses.replace(last, link=attached(last.link, tool, body))
    return dataclasses.replace(model, joints=model.joints[:-1] + (joint,), inputs=inputs)


# --- the options as text -----------------------------------------------------------------------


def split_top_level(text: str) -> list[str]:
    """Split at commas outside parentheses, so atan2(1, 1) stays one item."""
    items, depth, current = [], 0, []
    for ch in text:
        depth += (ch == "(") - (ch == ")")
        if ch == "," and depth == 0:
            items.append("".join(current))
            current = []
        else:
            current.append(ch)
    items.append("".join(current))
    return items


def _number(text: str, where: str) -> sp.Expr:
    try:
        value = parse_expression(text.strip(), where=where)
    except ExpressionError as exc:
        raise SelectionError(str(exc)) from None
    if value.free_symbols or not value.is_real:
        raise SelectionError(f"{where}: expected a number, got {shown(text)}")
    return value


def parse_lock(text: str) -> tuple[tuple[str, sp.Expr], ...]:
    """``NAME=VALUE[,NAME=VALUE...]`` (values may be expressions such as pi/4)."""
    out = {}
    for item in filter(None, (t.strip() for t in split_top_level(text))):
        name, sep, value = item.partition("=")
        name = name.strip()
        if not sep or not name or not value.strip():
            raise SelectionError(f"--lock: {quoted(item, 60)}: expected NAME=VALUE")
        if name in out:
            raise SelectionError(f"--lock: joint {quoted(name, 40)} is given twice")
        out[name] = _number(value, f"--lock {clipped(name, 40)}")
    return tuple(out.items())


def parse_gravity(text: str):
    """``gx,gy,gz`` (m/s², base frame) or ``symbolic``."""
    if text.strip() == "symbolic":
        return "symbolic"
    parts = split_top_level(text)
    if len(parts) != 3:
        raise SelectionError(f"--gravity: expected gx,gy,gz or symbolic, got {shown(text)}")
    return tuple(_number(p, f"--gravity[{k}]") for k, p in enumerate(parts))


def parse_payload(text: str) -> Payload | str:
    """``symbolic``, or ``m=MASS[,c=X,Y,Z][,I=IXX,IXY,IXZ,IYY,IYZ,IZZ]`` (I about the centre of mass,
    tool-frame axes, in the order of a URDF ``<inertia>``; or ``I=IXX,IYY,IZZ`` for principal axes, or the
    nine entries of the matrix row by row)."""
    if text.strip() == "symbolic":
        return "symbolic"
    fields: dict[str, list[str]] = {}
    key = None
    for item in split_top_level(text):
        name, sep, value = item.partition("=")
        if sep:
            key = name.strip()
            if key not in ("m", "c", "I") or key in fields:
                raise SelectionError(f"--payload: {quoted(key, 20)}: expected each of m=, c=, I= at most once")
            fields[key] = [value]
        elif key is None:
            raise SelectionError(f"--payload: expected symbolic or m=...,c=x,y,z,I=..., got {shown(text)}")
        else:
            fields[key].append(item)
    if "m" not in fields or len(fields["m"]) != 1:
        raise SelectionError("--payload: m=MASS (one number) is required")
    mass = _number(fields["m"][0], "--payload m")
    if mass < 0:
        raise SelectionError(f"--payload m: negative mass {shown(mass)}")
    com = [_number(v, f"--payload c[{k}]") for k, v in enumerate(fields.get("c", ["0", "0", "0"]))]
    if len(com) != 3:
        raise SelectionError(f"--payload c: expected three numbers x,y,z, got {len(com)}")
    values = [_number(v, f"--payload I[{k}]") for k, v in enumerate(fields.get("I", ["0"] * 6))]
    if len(values) == 3:
        values = [values[0], 0, 0, values[1], 0, values[2]]
    elif len(values) == 9:  # the whole matrix, row by row: symmetric
        if any(values[3 * i + k] != values[3 * k + i] for i in range(3) for k in range(i)):
            raise SelectionError("--payload I: the nine numbers of the inertia matrix are not symmetric")
        values = [values[0], values[1], values[2], values[4], values[5], values[8]]
    if len(values) != 6:
        raise SelectionError("--payload I: expected six numbers ixx,ixy,ixz,iyy,iyz,izz (three principal ones, or "
                             "the nine of the matrix)")
    ixx, ixy, ixz, iyy, iyz, izz = values
    inertia = sp.Matrix([[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]])
    if not positive_semidefinite(inertia) or not positive_semidefinite(inertia.trace() / 2 * sp.eye(3) - inertia):
        raise SelectionError(f"--payload I: {inertia.tolist()} is no inertia of a real body (positive semi-definite, "
                             "principal moments with I1 + I2 >= I3)")
    return Payload(mass, Matrix(com), Matrix(inertia))
