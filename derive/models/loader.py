"""TOML model files → frozen :class:`~derive.models.model.Model`.

Files are read with the standard library's ``tomllib`` (floats kept as their
text, then exact decimals) and every value goes through
:func:`derive.algebra.expr.parse_expression`, which never evaluates text.  Every error
names the file and the field.

Input is bounded: a model file (TOML or URDF) is read only if it is a regular
file after following symlinks (not a FIFO, device, socket or folder) of at
most ``MAX_TOML_BYTES`` (TOML) or ``MAX_FILE_BYTES`` (URDF); numbers are bounded as :mod:`derive.algebra.expr` says; a
model id must match ``ID_PATTERN``.
"""

from __future__ import annotations

import dataclasses
import os
import tomllib
import warnings
from pathlib import Path

import sympy as sp

from derive.algebra import geometry as g
from derive.algebra import quaternion as quat
from derive.algebra.exact import compose, vanishes
from derive.algebra.expr import ExpressionError, NumberText, parse_expression, symbol
from derive.algebra.messages import clipped, listing, one_line, quoted, shown
from derive.models.bounds import (ID_PATTERN, MAX_DOF, MAX_NAMES, MAX_TOML_BYTES, is_identifier,
                                   positive_semidefinite, read_model_file)
from derive.models.forms import axis_lines_agree, dh_home, home_frames, local_from_base
from derive.models.model import (DH_CONVENTIONS, FRICTION_TERMS, JOINT_TYPES, REVOLUTE, BaseForm, DHForm, Friction,
                                 Frame, Joint, Link, LocalForm, Matrix, Model, ModelError, Motor, Root)

MODELS_DIR = Path(__file__).resolve().parent  # the shipped *.toml sit beside the loader
DEFAULT_GRAVITY = (0, 0, sp.Rational(-981, 100))
FORMS = ("local", "dh", "base")  # priority of the canonical chain

_TOP_KEYS = {"id", "title", "source", "parameters", "values", "gravity", "tool", "joints", "dh_table", "root"}
_DH_TABLE_KEYS = {"convention", "columns", "rows", "types", "links", "motors", "friction"}
_DH_COLUMNS = ("alpha", "a", "d", "theta")
_JOINT_KEYS = {"name", "type", "q", "qd", "qdd", "local", "base", "dh", "link", "motor", "friction", "parent"}
_FORM_KEYS = {"local": {"axis", "xyz", "rpy"}, "base": {"axis", "point"},
              "dh": {"convention", "a", "alpha", "d", "theta"}}
_LINK_KEYS = {"name", "mass", "com", "inertia", "lumped"}
_INERTIA_KEYS = ("ixx", "iyy", "izz", "ixy", "ixz", "iyz")
_MOTOR_KEYS = {"gear_ratio", "rotor_inertia", "mass"}
_FRICTION_KEYS = set(FRICTION_TERMS)


def available_models() -> dict[str, Path]:
    """Shipped models by id (the file stem), sorted."""
    return {p.stem: p for p in sorted(MODELS_DIR.glob("*.toml"))}


def load(ref: str | Path) -> Model:
    """Load a shipped model by id, or a model file by path."""
    shipped = available_models()
    if isinstance(ref, str) and ref in shipped:
        return load_model(shipped[ref])
    try:
        exists = os.path.lexists(ref)
    except ValueError:  # a NUL byte
        exists = False
    if not exists:
        raise ModelError(str(ref), "", f"no such model file or model id; shipped models: {', '.join(shipped)}")
    return load_model(ref)


def load_model(path: str | Path) -> Model:
    """A model file (TOML) by path; see :func:`derive.models.bounds.read_model_file` for what is refused."""
    try:
        text = read_model_file(path, MAX_TOML_BYTES).decode("utf-8")
    except UnicodeDecodeError:
        raise ModelError(str(path), "", "file is not UTF-8 text") from None
    return load_model_text(text, str(path))


def load_model_text(text: str, path: str = "<string>") -> Model:
    """A model from TOML text; ``path`` names it in error messages."""
    if len(text.encode("utf-8", "surrogatepass")) > MAX_TOML_BYTES:
        raise ModelError(path, "", f"text is over the {MAX_TOML_BYTES}-byte limit")
    try:
        # floats stay text (NumberText), so that 1e399 is refused by name, not read as inf
        data = tomllib.loads(text, parse_float=NumberText)
    except tomllib.TOMLDecodeError as exc:
        raise ModelError(path, "", f"malformed TOML: {exc}") from None
    except RecursionError:
        raise ModelError(path, "", "malformed TOML: arrays or tables nested too deeply") from None
    except ValueError:  # int() of tomllib refuses more than 4300 digits
        raise ModelError(path, "", "malformed TOML: an integer with more than 4300 digits") from None
    return _Reader(path).model(data)


class _Reader:
    def __init__(self, path: str):
        self.path = path
        self.names: dict[str, sp.Expr] = {}  # what expressions may use
        self.used: set[str] = set()  # every declared symbol, joint variables too

    def fail(self, where: str, message: str):
        raise ModelError(self.path, where, message)

    # -- scalar readers --------------------------------------------------
    def expr(self, value, where: str) -> sp.Expr:
        try:
            return parse_expression(value, self.names)
        except ExpressionError as exc:
            self.fail(where, str(exc))

    def positive_or_symbolic(self, value, where: str, allow_zero: bool = False) -> sp.Expr:
        """A number that must be positive (or non-negative), or a symbolic expression."""
        e = self.expr(value, where)
        sign_ok = e.is_nonnegative if allow_zero else e.is_positive
        if sign_ok is False or (not e.free_symbols and not sign_ok):
            self.fail(where, f"must be {'non-negative' if allow_zero else 'positive'}, got {shown(e)}")
        return e

    def vector(self, value, where: str, n: int = 3) -> sp.Matrix:
        if not isinstance(value, list) or len(value) != n:
            self.fail(where, f"expected a list of {n} numbers or expressions, got {shown(value)}")
        return sp.Matrix([self.expr(v, f"{where}[{k}]") for k, v in enumerate(value)])

    def table(self, value, where: str, allowed: set[str], required: tuple[str, ...] = ()) -> dict:
        if not isinstance(value, dict):
            self.fail(where, f"expected a table, got {type(value).__name__}")
        unknown = sorted(set(value) - allowed)
        if unknown:
            key = clipped(unknown[0], 40)
            self.fail(f"{where}.{key}" if where else key,
                      f"unknown field; expected one of: {', '.join(sorted(allowed))}")
        for key in required:
            if key not in value:
                self.fail(f"{where}.{key}" if where else key, "required field is missing")
        return value

    def string(self, value, where: str) -> str:
        if not isinstance(value, str) or not value.strip():
            self.fail(where, f"expected a non-empty string, got {shown(value)}")
        return value

    def new_symbol(self, name, where: str) -> sp.Symbol:
        name = self.string(name, where)
        try:
            s = symbol(name)
        except ExpressionError as exc:
            self.fail(where, str(exc))
        if name in self.used:
            self.fail(where, f"symbol {quoted(name)} is already defined")
        self.used.add(name)
        return s

    def unit_axis(self, value, where: str) -> sp.Matrix:
        axis = self.vector(value, where)
        if axis.free_symbols:
            self.fail(where, "a joint axis must be numeric (its length could not be checked)")
        n2 = sp.expand(sum(x**2 for x in axis))
        if n2 == 0:
            self.fail(where, "zero-length axis")
        if not vanishes(n2 - 1):
            warnings.warn(f"{self.path}: {where}: axis {list(axis)} normalised to unit length", stacklevel=2)
            axis = axis / sp.sqrt(n2)
        return axis

    # -- model -----------------------------------------------------------
    def model(self, data: dict) -> Model:
        self.table(data, "", _TOP_KEYS, ("id",))
        if "joints" not in data and "dh_table" not in data:
            self.fail("joints", "required field is missing (or give the chain as one [dh_table])")
        if "joints" in data and "dh_table" in data:
            self.fail("joints", "give the chain either as [[joints]] tables or as one [dh_table], not both")
        model_id = self.string(data["id"], "id")
        if not is_identifier(model_id):
            self.fail("id", f"{quoted(model_id)} is not an identifier; expected {ID_PATTERN.pattern} "
                      "(letters, digits and _, not starting with a digit, at most 48 characters)")
        parameters = self.parameters(data.get("parameters", []))
        values = self.values(data.get("values", {}))
        if "dh_table" in data:
            data = dict(data, joints=self.dh_table(data["dh_table"]))
        gravity = self.vector(data["gravity"], "gravity") if "gravity" in data else sp.Matrix(DEFAULT_GRAVITY)
        joints_data = data["joints"]
        if not isinstance(joints_data, list) or not joints_data:
            self.fail("joints", "expected at least one [[joints]] table")
        if len(joints_data) > MAX_DOF:
            self.fail("joints", f"{len(joints_data)} joints, over the limit of {MAX_DOF} degrees of freedom")
        raw = [self.joint(i, j) for i, j in enumerate(joints_data)]
        self.unique([r["name"] for r in raw], "name", "joint")
        self.unique([r["link"].name for r in raw], "link.name", "link")
        tool = self.tool(data.get("tool"))
        # the body of the root link: it moves when the root does (--base-joint free or planar)
        self.root_body = self.link(data["root"], "root", "root") if "root" in data else None
        if any("parent" in r for r in raw):
            return self.tree(data, model_id, parameters, values, gravity, raw)
        joints, tool = self.chain(raw, tool)
        # shown in summaries and written into reports: one printable line
        title, source = (one_line(self.string(data[k], k), 300) if k in data else default
                         for k, default in (("title", model_id), ("source", "")))
        declared = {t for r in raw if r.get("friction") for t in r["friction"][1]}
        return Model(id=model_id, title=title, source=source,
                     path=self.path, joints=tuple(joints), parameters=tuple(parameters),
                     values=tuple(values), gravity=Matrix(gravity), tool=Matrix(tool),
                     friction=tuple(t for t in FRICTION_TERMS if t in declared), root=Root(link=self.root_body))

    def tree(self, data: dict, model_id: str, parameters, values, gravity, raw: list[dict]) -> Model:
        """A tree: joints with ``parent = "<joint name>"`` (none, or "", for a joint on the root link), each
        parent before its children, every joint in the local form (xyz, rpy in the parent joint's frame).
        Its frames are the links of the leaf joints, at their joint frames; it has no tool and no motors."""
        if "tool" in data:
            self.fail("tool", "a tree has no tool frame; its frames are the links of its leaf joints")
        index: dict[str, int] = {}
        parents, joints, world = [], [], []
        for k, r in enumerate(raw):
            where = r["where"]
            for form in ("dh", "base"):
                if form in r:
                    self.fail(f"{where}.{form}", "a tree's joints take the local form only (xyz, rpy and axis in "
                              "the parent joint's frame)")
            if "local" not in r:
                self.fail(where, "a tree's joints need the local form")
            if r["motor"] is not None:
                self.fail(f"{where}.motor", "motors on trees are not supported")
            parent = r.get("parent", "")
            if parent and parent not in index:
                self.fail(f"{where}.parent", f"{quoted(parent)} is no joint before this one; a parent comes before "
                          f"its children (joints before: {listing(list(index), 20)})")
            p = index[parent] if parent else -1
            index[r["name"]] = k
            lf = r["local"]
            H = compose(world[p] if p >= 0 else sp.eye(4), lf.home)
            world.append(H)
            parents.append(p)
            joints.append(Joint(r["name"], r["type"], r["q"], r["qd"], r["qdd"], lf,
                                BaseForm(Matrix(H[:3, :3] * lf.axis), Matrix(H[:3, 3])), None, r["link"], None,
                                r["given"], r["friction"][0] if r.get("friction") else Friction()))
        leaves = [k for k in range(len(joints)) if k not in parents]
        frames = tuple(Frame(joints[k].link.name, k, Matrix(sp.eye(4))) for k in leaves)
        title, source = (one_line(self.string(data[k], k), 300) if k in data else default
                         for k, default in (("title", model_id), ("source", "")))
        declared = {t for r in raw if r.get("friction") for t in r["friction"][1]}
        return Model(id=model_id, title=title, source=source, path=self.path, joints=tuple(joints),
                     parameters=tuple(parameters), values=tuple(values), gravity=Matrix(gravity),
                     friction=tuple(t for t in FRICTION_TERMS if t in declared), parents=tuple(parents),
                     frames=frames, root=Root(link=self.root_body))

    def dh_table(self, value) -> list[dict]:
        """The compact DH form: one row (alpha, a, d, theta by default) per joint, expanded to joint tables."""
        self.table(value, "dh_table", _DH_TABLE_KEYS, ("convention", "rows"))
        columns = value.get("columns", list(_DH_COLUMNS))
        if not isinstance(columns, list) or sorted(columns) != sorted(_DH_COLUMNS):
            self.fail("dh_table.columns", f"expected the four names {', '.join(_DH_COLUMNS)} in some order, "
                      f"got {shown(columns)}")
        rows = value["rows"]
        if not isinstance(rows, list) or not rows:
            self.fail("dh_table.rows", "expected a list of rows, one per joint")
        if len(rows) > MAX_DOF:
            self.fail("dh_table.rows", f"{len(rows)} rows, over the limit of {MAX_DOF} degrees of freedom")
        n = len(rows)
        types = value.get("types", [REVOLUTE] * n)
        for key in ("types", "links", "motors", "friction"):
            if key in value and (not isinstance(value[key], list) or len(value[key]) != n):
                self.fail(f"dh_table.{key}", f"expected a list of {n} entries, one per row")
        joints = []
        for i, row in enumerate(rows):
            where = f"dh_table.rows[{i}]"
            if not isinstance(row, list) or len(row) != 4:
                self.fail(where, f"expected 4 entries ({', '.join(columns)}), got {shown(row)}")
            for k, cell in enumerate(row):
                self.expr(cell, f"{where}[{k}] ({columns[k]})")  # named errors here, not in joints[i]
            joint = {"name": f"J{i + 1}", "type": types[i],
                     "dh": {"convention": value["convention"], **dict(zip(columns, row))}}
            for key, field_name in (("links", "link"), ("motors", "motor"), ("friction", "friction")):
                if key in value and value[key][i]:
                    joint[field_name] = value[key][i]
            joints.append(joint)
        return joints

    def parameters(self, value) -> list[sp.Symbol]:
        if not isinstance(value, list):
            self.fail("parameters", "expected a list of symbol names")
        if len(value) > MAX_NAMES:
            self.fail("parameters", f"{len(value)} parameters, over the limit of {MAX_NAMES}")
        out = []
        for k, name in enumerate(value):
            s = self.new_symbol(name, f"parameters[{k}]")
            self.names[s.name] = s
            out.append(s)
        return out

    def values(self, value) -> list[tuple[sp.Symbol, sp.Expr]]:
        if not isinstance(value, dict):
            self.fail("values", "expected a table of name = number")
        if len(value) > MAX_NAMES:
            self.fail("values", f"{len(value)} named values, over the limit of {MAX_NAMES}")
        out, numeric = [], {}
        for name, v in value.items():
            where = f"values.{clipped(name, 40)}"
            s = self.new_symbol(name, where)
            try:
                e = parse_expression(v, numeric)
            except ExpressionError as exc:
                self.fail(where, f"{exc} (a value may use numbers and earlier values only)")
            numeric[name] = e
            self.names[name] = s
            out.append((s, e))
        return out

    def joint(self, i: int, data) -> dict:
        where = f"joints[{i}]"
        self.table(data, where, _JOINT_KEYS, ("name", "type"))
        name = self.string(data["name"], f"{where}.name")
        where = f"joints[{i}] ({clipped(name, 40)})"
        jtype = data["type"]
        if jtype not in JOINT_TYPES:
            self.fail(f"{where}.type", f"unknown joint type {shown(jtype)}; expected one of: {', '.join(JOINT_TYPES)}")
        out = {"name": name, "type": jtype, "where": where}
        for var, default in (("q", "q"), ("qd", "qd"), ("qdd", "qdd")):
            out[var] = self.new_symbol(data.get(var, f"{default}{i + 1}"), f"{where}.{var}")
        forms = [f for f in FORMS if f in data]
        if not forms:
            self.fail(where, "no geometry: give at least one of local, base, dh")
        for f in forms:
            self.table(data[f], f"{where}.{f}", _FORM_KEYS[f], ("axis",) if f != "dh" else ("convention",))
        if "local" in data:
            d = data["local"]
            rpy = self.vector(d.get("rpy", [0, 0, 0]), f"{where}.local.rpy")
            rq = quat.qmul(quat.qmul(quat.from_axis_angle((0, 0, 1), rpy[2]),
                                     quat.from_axis_angle((0, 1, 0), rpy[1])),
                           quat.from_axis_angle((1, 0, 0), rpy[0]))
            out["local"] = LocalForm(Matrix(self.unit_axis(d["axis"], f"{where}.local.axis")),
                                     Matrix(self.vector(d.get("xyz", [0, 0, 0]), f"{where}.local.xyz")),
                                     Matrix(g.rpy_matrix(*rpy)), Matrix(rq))
        if "base" in data:
            d = data["base"]
            out["base"] = BaseForm(Matrix(self.unit_axis(d["axis"], f"{where}.base.axis")),
                                   Matrix(self.vector(d.get("point", [0, 0, 0]), f"{where}.base.point")))
        if "dh" in data:
            d = data["dh"]
            if d["convention"] not in DH_CONVENTIONS:
                self.fail(f"{where}.dh.convention", f"expected one of: {', '.join(DH_CONVENTIONS)}")
            out["dh"] = DHForm(d["convention"], *(self.expr(d.get(k, 0), f"{where}.dh.{k}")
                                                  for k in ("a", "alpha", "d", "theta")))
        if "parent" in data:
            out["parent"] = self.string(data["parent"], f"{where}.parent")
        out["given"] = tuple(f for f in data if f in FORMS)
        out["link"] = self.link(data.get("link"), f"{where}.link", f"{name}_link")
        out["motor"] = self.motor(data["motor"], f"{where}.motor") if "motor" in data else None
        out["friction"] = self.friction(data["friction"], f"{where}.friction") if "friction" in data else None
        return out

    def friction(self, data, where: str) -> tuple[Friction, tuple[str, ...]]:
        """The joint's friction coefficients, and the terms the file declares."""
        self.table(data, where, _FRICTION_KEYS)
        values = {}
        for term in FRICTION_TERMS:
            if term in data:
                values[term] = self.expr(data[term], f"{where}.{term}") if term == "offset" else \
                    self.positive_or_symbolic(data[term], f"{where}.{term}", allow_zero=True)
        return Friction(**values), tuple(t for t in FRICTION_TERMS if t in data)

    def link(self, data, where: str, default_name: str) -> Link:
        if data is None:
            return Link.from_com(default_name, sp.Integer(0), sp.zeros(3, 1), sp.zeros(3, 3))
        self.table(data, where, _LINK_KEYS, ("mass",))
        lumped = data.get("lumped", False)
        if not isinstance(lumped, bool):
            self.fail(f"{where}.lumped", f"expected true or false, got {shown(lumped)}")
        # A massless link (a tool flange, a frame marker) is legal; ``lumped`` relaxes only the inertia.
        mass = self.positive_or_symbolic(data["mass"], f"{where}.mass", allow_zero=True)
        com = self.vector(data.get("com", [0, 0, 0]), f"{where}.com")
        inertia_data = self.table(data.get("inertia", {}), f"{where}.inertia", set(_INERTIA_KEYS))
        ixx, iyy, izz, ixy, ixz, iyz = (self.expr(inertia_data.get(k, 0), f"{where}.inertia.{k}")
                                        for k in _INERTIA_KEYS)
        inertia = sp.Matrix([[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]])
        self.check_inertia(inertia, f"{where}.inertia", lumped)
        name = self.string(data.get("name", default_name), f"{where}.name")
        return Link.from_com(name, mass, com, inertia)

    def check_inertia(self, inertia: sp.Matrix, where: str, lumped: bool):
        """Numeric inertias must be physical: positive semi-definite, and (unless
        lumped) principal moments obeying the triangle inequality, which is the
        same as ½ tr(I)·1 − I (the body's second moment of mass) being PSD.
        Checked exactly, through principal minors of the exact matrix."""
        if inertia.free_symbols:
            return  # symbolic inertial parameters are the user's to choose
        if not positive_semidefinite(inertia):
            self.fail(where, f"inertia tensor {inertia.tolist()} is not positive semi-definite")
        if not lumped and not positive_semidefinite(inertia.trace() / 2 * sp.eye(3) - inertia):
            self.fail(where, f"principal moments of {inertia.tolist()} violate the triangle inequality "
                      "(a real body has I1 + I2 >= I3); set lumped = true for lumped joint-axis data")

    def motor(self, data, where: str) -> Motor:
        self.table(data, where, _MOTOR_KEYS, ("gear_ratio", "rotor_inertia"))
        mass = self.positive_or_symbolic(data["mass"], f"{where}.mass") if "mass" in data else sp.Integer(0)
        return Motor(self.positive_or_symbolic(data["gear_ratio"], f"{where}.gear_ratio"),
                     self.positive_or_symbolic(data["rotor_inertia"], f"{where}.rotor_inertia"), mass)

    def tool(self, data) -> sp.Matrix:
        if data is None:
            return sp.eye(4)
        self.table(data, "tool", {"xyz", "rpy"})
        xyz = self.vector(data.get("xyz", [0, 0, 0]), "tool.xyz")
        rpy = self.vector(data.get("rpy", [0, 0, 0]), "tool.rpy")
        return g.homogeneous(g.rpy_matrix(*rpy), xyz)

    def unique(self, names: list[str], key: str, what: str):
        seen = set()
        for i, n in enumerate(names):
            if n in seen:
                self.fail(f"joints[{i}].{key}", f"duplicate {what} name {quoted(n)}")
            seen.add(n)

    # -- one canonical chain ---------------------------------------------
    def chain(self, raw: list[dict], tool: sp.Matrix) -> tuple[list[Joint], sp.Matrix]:
        for form in FORMS:
            having = [form in r for r in raw]
            if any(having) and not all(having):
                missing = raw[having.index(False)]
                self.fail(missing["where"], f"form {form!r} is given for some joints but not this one; "
                          "a form must be given for every joint or for none")
        if "dh" in raw[0]:
            first = raw[0]["dh"].convention
            for r in raw:
                if r["dh"].convention != first:
                    self.fail(f"{r['where']}.dh.convention", f"{shown(r['dh'].convention)} differs from "
                              f"joint 0's {shown(first)}; all joints must use the same DH convention")
        canonical = next(f for f in FORMS if form_on_all(raw, f))
        links = [r["link"] for r in raw]
        if canonical == "local":
            locals_ = [r["local"] for r in raw]
        elif canonical == "dh":
            locals_, links, tool = self.from_dh(raw, links, tool)
        else:
            prev = sp.zeros(3, 1)
            locals_ = []
            for r in raw:
                locals_.append(local_from_base(r["base"].axis, r["base"].point, prev))
                prev = r["base"].point
        frames = home_frames(tuple(locals_))
        joints = []
        for r, lf, H, link in zip(raw, locals_, frames, links):
            derived = BaseForm(Matrix(H[:3, :3] * lf.axis), Matrix(H[:3, 3]))
            base = r.get("base", derived)
            revolute = r["type"] == REVOLUTE
            if not axis_lines_agree(base.axis, base.point, derived.axis, derived.point, revolute):
                self.fail(f"{r['where']}.base", f"disagrees with the {canonical} form: axis {list(base.axis)} "
                          f"through {list(base.point)} vs {list(derived.axis)} through {list(derived.point)}")
            joints.append(Joint(r["name"], r["type"], r["q"], r["qd"], r["qdd"], lf, base,
                                r.get("dh"), link, r["motor"], r["given"],
                                r["friction"][0] if r.get("friction") else Friction()))
        if canonical != "dh" and "dh" in raw[0]:
            self.check_dh(raw, joints)
        return joints, tool

    def from_dh(self, raw, links, tool):
        conventions = {r["dh"].convention for r in raw}
        fixed = [dh_home(r["dh"]) for r in raw]
        z = Matrix([0, 0, 1])
        if conventions == {"modified"}:
            locals_ = [LocalForm(z, Matrix(F[:3, 3]), Matrix(F[:3, :3]), Matrix(qf)) for F, qf in fixed]
            return locals_, links, tool
        # Standard DH moves joint j about z_{j-1}: joint frame j is DH frame j-1
        # turned by q_j, and DH frame j (where link data are given) is joint
        # frame j times the fixed part F_j.
        previous = [(sp.eye(4), sp.Matrix([1, 0, 0, 0]))] + fixed[:-1]
        locals_ = [LocalForm(z, Matrix(F[:3, 3]), Matrix(F[:3, :3]), Matrix(qf)) for F, qf in previous]
        placed = [dataclasses.replace(link, frame=Matrix(F)) for link, (F, _) in zip(links, fixed)]
        return locals_, placed, fixed[-1][0] * tool

    def check_dh(self, raw, joints):
        """Each DH joint axis must be the same line as in the canonical chain."""
        H = sp.eye(4)
        standard = raw[0]["dh"].convention == "standard"
        for r, joint in zip(raw, joints):
            F, _ = dh_home(r["dh"])
            if not standard:
                H = H * F
            axis, point = H[:3, 2], H[:3, 3]
            if not axis_lines_agree(axis, point, joint.base.axis, joint.base.point, joint.revolute):
                self.fail(f"{r['where']}.dh", f"disagrees with the local form: DH axis {list(axis)} through "
                          f"{list(point)} vs {list(joint.base.axis)} through {list(joint.base.point)}")
            if standard:
                H = H * F


def form_on_all(raw: list[dict], form: str) -> bool:
    """True if every joint of the file's ``joints`` array is written in ``form``."""
    return all(form in r for r in raw)


__all__ = ["available_models", "load", "load_model", "load_model_text"]
