"""The registry of quantities, and the functions each shipped model emits.

Each quantity (``fk``, ``tau``, ``M``, ...) is declared once, in ``QUANTITIES``:
what it derives, its arguments and outputs with their shapes, its targets,
whether ``derive emit`` offers it and by default, and how its target-agnostic
:class:`~derive.codegen.ir.Function` is built.  The command line, ``make
derive`` (:mod:`derive.generate`), the manifest (written from the Functions)
and the docs' table of quantities (:func:`markdown_table`) read it.
``SHIPPED`` says which quantities each shipped model emits.

A derivation that several quantities reuse (the base parameters: the base
regressor and ``base_parameters.md``) lives in an explicit :class:`Workspace`
that the caller makes and passes on, never in a hidden cache.

Symbols made here (tool point, applied torques) are Dummies: a model symbol
of the same name is a different object, never silently the same input.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable
from dataclasses import dataclass
from functools import cached_property

import sympy as sp

from derive import dynamics as dyn
from derive import kinematics as kin
from derive.algebra.program import Program
from derive.codegen.ir import Function, Input, Output
from derive.codegen.names import labelled
from derive.dynamics.base_parameters import BaseParameters, base_parameters, base_regressor
from derive.dynamics.chain import Chain
from derive.dynamics.derivatives import dtau_dq, dtau_dqd
from derive.dynamics import tree as dt
from derive.dynamics.regressor import regressor
from derive.dynamics.tree import Tree
from derive.kinematics.derivatives import jacobian_dot
from derive.kinematics import tree as tk
from derive.kinematics.ik import BRANCHES, planar_ik, planar_ik_motion
from derive.models.loader import load
from derive.models.model import (Model, coordinates, coupling, free_joints, inertial_symbols, numeric, root,
                                 symbolic_inertia, tree_coupling)

Matrix = sp.ImmutableMatrix
TARGETS = ("c", "octave", "casadi")


@dataclass
class Workspace:
    """One model on its way to code: the model, the functions' name prefix, and what is derived once.

    ``motors=False`` leaves the motors out of the dynamics.  The base parameters
    and the Newton–Euler chain are made on first use and then shared by every
    quantity and report of this model that needs them.
    """

    model: Model
    prefix: str
    motors: bool = True

    @cached_property
    def base_parameters(self) -> BaseParameters:
        model = self.model
        if not model.mimic and not model.is_tree:
            return base_parameters(model)
        # a tree: its own regressor, by the numeric rank (a moving root's orientation drawn on its sphere
        # or circle); mimic joints: the identifiable combinations in the independent coordinates
        work = Program()
        Y, pi = dt.regressor(self.tree, work) if model.is_tree else regressor(model, work)
        if not model.mimic:
            return base_parameters(model, derived=(Y, pi, work), method="numeric")
        G, follow = tree_coupling(model) if model.is_tree else coupling(model)
        reduced = Program()
        reduced.assignments.extend((s, e.xreplace(follow)) for s, e in work.assignments)
        return base_parameters(model, derived=(G.T * Y.xreplace(follow), pi, reduced), method="numeric")

    @cached_property
    def tree(self) -> Tree:
        """What every recursion of a tree model shares (:mod:`derive.dynamics.tree`)."""
        return Tree.of(self.model)

    def state(self, independent: bool = True) -> dict[str, tuple[str, tuple[sp.Symbol, ...]]]:
        """A tree's state arrays: "q", "v", "a" -> (name in code, symbols).  A moving root puts its
        coordinates first and names them ``q``, ``v``, ``a`` (Pinocchio's); on a fixed root they are
        ``q``, ``qd``, ``qdd``, as on chains.  Mimic joints are in none of them (``independent=False``:
        every joint, what the derivations are written in before :func:`tree_coupled`)."""
        m = self.model
        q, qd, qdd = coordinates(m) if independent else (m.q, m.qd, m.qdd)
        r = m.root
        if r.kind == "fixed":
            return {"q": ("q", q), "v": ("qd", qd), "a": ("qdd", qdd)}
        return {"q": ("q", r.q + q), "v": ("v", r.v + qd), "a": ("a", r.a + qdd)}

    def tree_inputs(self, *groups: str) -> tuple[Input, ...]:
        """The argument arrays of a tree function: state arrays among "q", "v", "a", then g0 where
        the model has it, then p; every joint's coordinates (:func:`tree_coupled` maps mimic joints)."""
        state = self.state(independent=False)
        out = [Input(*state[g]) for g in groups if g in state]
        out += [Input(name, tuple(symbols)) for name, symbols in self.model.inputs if name in groups]
        if self.model.parameters:
            out.append(Input("p", tuple(self.model.parameters)))
        return tuple(out)

    @cached_property
    def chain(self) -> Chain:
        """What every Newton–Euler pass of this model shares: T_{i−1,i}(q), screws, inertias, rotors."""
        return Chain.of(self.model, motors=self.motors)

    def inputs(self, *groups: str) -> tuple[Input, ...]:
        """The argument arrays named in ``groups`` (in that order), then p if the model has any.

        q, qd and qdd are always there; ``OPTIONAL`` ones (g0, payload) only when the model has them
        (``--gravity symbolic``, ``--payload symbolic``)."""
        symbols = {"q": self.model.q, "qd": self.model.qd, "qdd": self.model.qdd, **dict(self.model.inputs)}
        out = [Input(g, tuple(symbols[g])) for g in groups if g in symbols]
        if self.model.parameters:
            out.append(Input("p", tuple(self.model.parameters)))
        return tuple(out)

    def name(self, quantity: str) -> str:
        return f"{self.prefix}_{quantity.lower()}"


@dataclass(frozen=True)
class Quantity:
    """One emitted quantity, declared once.

    ``arguments``: the argument arrays in calling order, as documented (``p``,
    the model's symbolic parameters, comes last when the model has any, except
    where listed); ``outputs``: (array name, shape) with n the number of joints;
    ``offered``: ``derive emit`` accepts it (``default``: emitted when
    ``--quantities`` is not given); ``build``: the Functions of one model;
    ``value``: for the dynamics, the derivation itself (``derive dynamics`` prints it).
    Shapes are ``rows x columns`` in n (joints), m (motors), f (friction parameters) and b (base
    parameters).  Arguments in ``OPTIONAL`` are there only when the model has them.
    """

    name: str
    kind: str  # "kinematics", "ik" or "dynamics"
    summary: str
    arguments: tuple[str, ...]
    outputs: tuple[tuple[str, str], ...]
    build: Callable[[Workspace], list[Function]] | None  # None: for trees only
    offered: bool = False
    default: bool = False
    targets: tuple[str, ...] = TARGETS
    value: Callable[..., sp.Matrix] | None = None  # the matrix alone, value(model, motors=, program=)
    reported_as: str = ""  # the Functions' quantity in headers and manifest, if not ``name``
    # how a chain with mimic joints maps its outputs onto the independent coordinates (see ``coupled``):
    # "same" (the followers' values put in), "columns" (X G), "rows" (Gᵀ X), "both" (Gᵀ X G),
    # "built" (the build does it), "none" (the quantity is not offered for such chains)
    coupling: str = "same"
    # the build for tree models (None: not offered for trees), its outputs' shapes (in nv, the
    # generalised velocities, and f, the frames), and whether ``derive emit`` emits it by default there
    tree: Callable[[Workspace], list[Function]] | None = None
    tree_outputs: tuple[tuple[str, str], ...] = ()
    tree_default: bool = False
    tree_coupling: str = "same"

    @property
    def reported(self) -> str:
        return self.reported_as or self.name

    @property
    def chains(self) -> bool:
        """Whether it is offered for serial chains (a tree-only quantity is not)."""
        return self.build is not None


# --- kinematics ------------------------------------------------------------------------------


def _conjugation(ws: Workspace) -> list[Function]:
    doc = "Ke: product of the base-frame conjugations [R, (I - R)t; 0 1] (thesis 3.1.2)."
    return [Function(ws.name("Ke"), ws.model.id, "Ke", doc, ws.inputs("q"), (Output("T", Matrix(kin.Ke(ws.model))),))]


def _local_frames(ws: Workspace) -> list[Function]:
    doc = "Kl: product of the local-frame transforms [R, t; 0 1]: pose of the last frame (thesis 3.1.3)."
    return [Function(ws.name("Kl"), ws.model.id, "Kl", doc, ws.inputs("q"), (Output("T", Matrix(kin.Kl(ws.model))),))]


def _quaternion_chain(ws: Workspace) -> list[Function]:
    point = tuple(sp.Dummy(n, real=True) for n in ("x", "y", "z"))
    p, quat = kin.Kq(ws.model, point)
    doc = ("Kq: quaternion chain of thesis 3.1.4: tool point (x, y, z) of the last frame in the base "
           "frame, and the total rotation quaternion [q0, qx, qy, qz].")
    return [Function(ws.name("Kq"), ws.model.id, "Kq", doc, ws.inputs("q") + (Input("x", point),),
                     (Output("point", Matrix(p)), Output("quaternion", Matrix(quat))))]


def _forward_kinematics(ws: Workspace) -> list[Function]:
    doc = "Forward kinematics: pose of the end effector (tool frame) in the base frame."
    T, steps = kin.structured(kin.fk, ws.model)
    return [Function(ws.name("fk"), ws.model.id, "fk", doc, ws.inputs("q"), (Output("T", Matrix(T)),), steps)]


def _stacked_frames(model: Model, program: Program | None = None) -> sp.Matrix:
    return sp.Matrix.vstack(*kin.frames(model, program))


def _frames(ws: Workspace) -> list[Function]:
    doc = ("Pose of every joint frame in the base frame: T_0_1 stacked over ... T_0_n, a (4 n) x 4 "
           "matrix (rows 4 (j - 1) ... 4 j - 1 hold T_0_j).")
    stacked, steps = kin.structured(_stacked_frames, ws.model)
    return [Function(ws.name("frames"), ws.model.id, "frames", doc, ws.inputs("q"), (Output("T", Matrix(stacked)),),
                     steps)]


def _jacobian(ws: Workspace) -> list[Function]:
    doc = ("Geometric Jacobian of the end effector, 6 x n: rows (wx, wy, wz, vx, vy, vz), angular "
           "velocity and tool-point velocity in the base frame.")
    J, steps = kin.structured(kin.jacobian, ws.model)
    return [Function(ws.name("jacobian"), ws.model.id, "jacobian", doc, ws.inputs("q"), (Output("J", Matrix(J)),),
                     steps)]


def _jacobian_dot(ws: Workspace) -> list[Function]:
    program = Program()
    value = jacobian_dot(ws.model, program)
    doc = ("Time derivative of the geometric Jacobian, Jdot(q, qd), 6 x n, rows as in the Jacobian: "
           "Jdot qd + J qdd is the angular acceleration and the tool point's acceleration (base frame).")
    return [Function(ws.name("jacobian_dot"), ws.model.id, "jacobian_dot", doc, ws.inputs("q", "qd"),
                     (Output("Jdot", Matrix(value)),), tuple(program.needed(list(value))))]


def _inverse_kinematics(ws: Workspace) -> list[Function]:
    xy = tuple(sp.Dummy(n, real=True) for n in ("x", "y"))
    out = []
    for branch in BRANCHES:
        q, reach = planar_ik(ws.model, *xy, branch)
        doc = (f"Inverse kinematics ({branch}: theta2 {'>' if branch == 'elbow_down' else '<'} 0) of the "
               "tool point (x, y) (thesis 3.3 a); no result out of reach: C returns 1, Octave raises an error, "
               "CasADi gives NaN.")
        out.append(Function(f"{ws.name('ik')}_{branch}", ws.model.id, "ik", doc, (Input("x", xy),) + ws.inputs(),
                            (Output("q", Matrix(q)),), branch=branch, checks=((reach, "point out of reach"),)))
    return out


def _ik_motion(ws: Workspace) -> list[Function]:
    out = []
    for branch in BRANCHES:
        symbols, assignments, q, qd, qdd, checks = planar_ik_motion(ws.model, branch)
        doc = (f"Joint motion ({branch}) of a tool motion (thesis 3.3): q = IK(x), qd = J^-1 xd, "
               "qdd = J^-1 (xdd - Jdot qd), J the tool-point rows of the Jacobian. No result out of reach "
               "(C returns 1) or at a singular configuration, |sin(theta2)| < 1e-6 (C returns 2); "
               "Octave raises an error, CasADi gives NaN.")
        inputs = tuple(Input(n, s) for n, s in symbols.items()) + ws.inputs()
        outputs = (Output("q", Matrix(q)), Output("qd", Matrix(qd)), Output("qdd", Matrix(qdd)))
        out.append(Function(f"{ws.prefix}_ik_motion_{branch}", ws.model.id, REGISTRY["ik_motion"].reported, doc,
                            inputs, outputs,
                            assignments, branch=branch, checks=checks))
    return out


# --- dynamics --------------------------------------------------------------------------------


def friction_note(model: Model) -> str:
    """What the header of a function with joint friction says of it ("" without)."""
    if not model.friction:
        return ""
    laws = {"viscous": "Fv*qd", "coulomb": "Fc*sign(qd)", "offset": "tau_off"}
    return (f" Joint friction included: {' + '.join(laws[t] for t in model.friction)} per joint"
            + (", with sign(0) = 0 (no Coulomb torque at rest)." if "coulomb" in model.friction else "."))


def _recorded(quantity: str, value: Callable[..., sp.Matrix], groups: tuple[str, ...], output: str,
              doc: str, frictional: bool = False) -> Callable[[Workspace], list[Function]]:
    """The build of a quantity whose matrix ``value(model, motors=, program=)`` records its steps in a
    program of the function's own."""
    def build(ws: Workspace) -> list[Function]:
        program = Program()
        matrix = value(ws.model, motors=ws.motors, program=program, chain=ws.chain)
        text = doc + friction_note(ws.model) if frictional else doc
        return [Function(ws.name(quantity), ws.model.id, quantity, text, ws.inputs(*groups),
                         (Output(output, Matrix(matrix)),), tuple(program.assignments))]
    return build


STATE = ("q", "qd", "qdd")
# argument arrays that only a model made with --gravity symbolic or --payload symbolic has
OPTIONAL = {"g0": "with --gravity symbolic", "payload": "with --payload symbolic"}
GRAVITY, INERTIA = ("g0",), ("payload",)  # what each quantity depends on, beyond its state
_inverse_dynamics = _recorded("tau", dyn.tau, STATE + GRAVITY + INERTIA, "tau",
                              "Inverse dynamics tau(q, qd, qdd) by recursive Newton-Euler (thesis 2.3.2).", True)
_mass_matrix = _recorded("M", dyn.mass_matrix, ("q",) + INERTIA, "M", "Joint-space mass matrix M(q).")
_coriolis = _recorded("C", dyn.coriolis_matrix, ("q", "qd") + INERTIA, "C",
                      "Coriolis/centrifugal matrix C(q, qd) of the Christoffel symbols (Mdot - 2C skew).")
_gravity = _recorded("g", dyn.gravity_vector, ("q",) + GRAVITY + INERTIA, "g",
                     "Gravity torques g(q) = tau(q, 0, 0).")
_dtau_dq = _recorded("dtau_dq", dtau_dq, STATE + GRAVITY + INERTIA, "dtau_dq",
                     "Partial derivatives of the inverse dynamics, dtau_dq(i, j) = d tau_i / d q_j at (q, qd, qdd), "
                     "in closed form (the Newton-Euler recursion differentiated step by step).")
_dtau_dqd = _recorded("dtau_dqd", dtau_dqd, STATE + GRAVITY + INERTIA, "dtau_dqd",
                      "Partial derivatives of the inverse dynamics, dtau_dqd(i, j) = d tau_i / d qd_j at (q, qd, qdd), "
                      "in closed form (the Newton-Euler recursion differentiated step by step; d tau / d qdd is M).",
                      True)


def _forward_dynamics(ws: Workspace) -> list[Function]:
    q, qd, _ = coordinates(ws.model)  # mimic joints: the independent coordinates (the solve maps them)
    applied = tuple(sp.Dummy(f"tau{i + 1}", real=True) for i in range(len(q)))
    program = Program()
    value, checks = dyn.forward_dynamics(ws.model, applied, motors=ws.motors, program=program, with_checks=True,
                                         chain=None if ws.model.mimic else ws.chain)
    doc = ("Forward dynamics qdd = M(q)^-1 (tau - C(q, qd) qd - g(q)), by an L D L^T solve. M must be "
           f"positive definite: where pivot j of L D L^T is not above {float(dyn.SINGULAR_PIVOT):g} tr M "
           "(joints whose links carry no mass or inertia, or a singular configuration) there is no result: "
           "C returns j, Octave raises an error, CasADi gives NaN." + friction_note(ws.model))
    inputs = (Input("q", q), Input("qd", qd), Input("tau", applied)) + ws.inputs(*GRAVITY, *INERTIA)
    if ws.model.mimic:
        doc += " Mimic joints: qdd and tau are those of the independent joints (M_c = G^T M G)."
    return [Function(ws.name("qdd"), ws.model.id, "qdd", doc, inputs, (Output("qdd", Matrix(value)),),
                     tuple(program.assignments), checks=checks)]


def _regressor(ws: Workspace) -> list[Function]:
    program = Program()
    value, pi = regressor(ws.model, program=program)
    doc = (f"Dynamic regressor Y(q, qd, qdd), {value.rows} x {value.cols}: tau = Y pi, linear in the "
           f"standard parameters pi (joint frames; XX..ZZ about the joint origin, MX..MZ = m c, M, and "
           f"rotor IA, MA{'; joint friction FV, FC, OFF' if ws.model.friction else ''}): "
           f"pi = ({', '.join(s.name for s in pi)})." + friction_note(ws.model))
    return [Function(ws.name("regressor"), ws.model.id, "regressor", doc, ws.inputs(*STATE, *GRAVITY),
                     (Output("Y", Matrix(value)),), tuple(program.assignments))]


def _base_regressor(ws: Workspace) -> list[Function]:
    program = Program()
    value, bp = base_regressor(ws.model, program=program, bp=ws.base_parameters)
    doc = (f"Base regressor Yb(q, qd, qdd), {value.rows} x {value.cols}: tau = Yb beta, beta the "
           f"{bp.count} base parameters (identifiable combinations of the standard parameters of the "
           f"regressor; formulas in base_parameters.md): beta = ({', '.join(s.name for s in bp.base)}).")
    return [Function(ws.name("base_regressor"), ws.model.id, "base_regressor", doc, ws.inputs(*STATE, *GRAVITY),
                     (Output("Yb", Matrix(value)),), tuple(program.assignments))]


def _joint_forces(ws: Workspace) -> list[Function]:
    F = dyn.forces(ws.model, motors=ws.motors, chain=ws.chain)
    value = sp.Matrix([e for Fi in F for e in Fi[3:5]])
    doc = "Joint forces (f1x, f1y, f2x, f2y, ...): force of link i-1 on link i along x_i, y_i, in frame i."
    return [Function(ws.name("forces"), ws.model.id, "forces", doc, ws.inputs(*STATE, *GRAVITY, *INERTIA),
                     (Output("f", Matrix(value)),))]


# --- trees -----------------------------------------------------------------------------------


def _tree_doc(ws: Workspace) -> str:
    """What every tree function's header says of the tree: its root and its coordinates."""
    m = ws.model
    r = m.root
    text = {"fixed": "Tree on a fixed root (the root link is the world frame).",
            "free": "Tree on a free-flyer root (Pinocchio's JointModelFreeFlyer): q = (x, y, z, qx, qy, qz, qw, "
                    "joints), the root position in the world and its unit quaternion; v = (vx, vy, vz, wx, wy, wz, "
                    "joint rates), the root's linear and angular velocity in the root frame.",
            "planar": "Tree on a planar root (Pinocchio's JointModelPlanar): q = (x, y, cos theta, sin theta, "
                      "joints), v = (vx, vy, wz, joint rates) in the root frame."}[r.kind]
    return f"{text} Gravity in the world frame."


def frame_output_names(ws: Workspace, prefix: str) -> tuple[str, ...]:
    """The array names of a tree's per-frame outputs: ``prefix`` (``T_``, ``J_``) and each frame's link
    name, made portable and distinct from each other and from the arguments."""
    taken = [i.name for i in ws.tree_inputs("q", "v", "a", "g0")] + ["p"]
    return labelled(prefix, [f.name for f in ws.model.frames], taken)


def _frame_outputs(ws: Workspace, prefix: str, matrices) -> tuple[Output, ...]:
    return tuple(Output(n, Matrix(M)) for n, M in zip(frame_output_names(ws, prefix), matrices))


def _tree_fk(ws: Workspace) -> list[Function]:
    program = Program()
    T = tk.frame_transforms(ws.model, program)
    doc = (f"Forward kinematics of a tree: the pose T (4 x 4, world frame) of each frame, one output per frame "
           f"(T_<link>, in the order of the manifest's frames). {_tree_doc(ws)}")
    return [Function(ws.name("fk"), ws.model.id, "fk", doc, ws.tree_inputs("q"), _frame_outputs(ws, "T_", T),
                     tuple(program.assignments))]


def _tree_jacobian(ws: Workspace) -> list[Function]:
    program = Program()
    J = tk.frame_jacobians(ws.model, program)
    doc = ("Frame Jacobians of a tree, one output per frame (J_<link>, 6 x nv): rows (wx, wy, wz, vx, vy, vz), the "
           "frame's angular velocity and the velocity of its origin in world axes (Pinocchio's LOCAL_WORLD_ALIGNED, "
           f"angular rows first), columns the generalised velocities v, the root's included. {_tree_doc(ws)}")
    return [Function(ws.name("jacobian"), ws.model.id, "jacobian", doc, ws.tree_inputs("q"),
                     _frame_outputs(ws, "J_", J), tuple(program.assignments))]


def _tree_recorded(quantity: str, value, groups: tuple[str, ...], output: str, doc: str, frictional=False):
    def build(ws: Workspace) -> list[Function]:
        program = Program()
        matrix = value(ws.tree, program=program)
        text = f"{doc} {_tree_doc(ws)}" + (friction_note(ws.model) if frictional else "")
        return [Function(ws.name(quantity), ws.model.id, quantity, text, ws.tree_inputs(*groups),
                         (Output(output, Matrix(matrix)),), tuple(program.assignments))]
    return build


_ROOT_ROWS = (" The first rows (6 for a free flyer: force, then torque; 3 for a planar root: fx, fy, nz) are the "
              "wrench on the root in the root frame.")
_tree_tau = _tree_recorded("tau", dt.inverse_dynamics, ("q", "v", "a", "g0"), "tau",
                           "Inverse dynamics of a tree, tau(q, v, a), nv x 1, by recursive Newton-Euler (RNEA)."
                           + _ROOT_ROWS, True)
_tree_M = _tree_recorded("M", dt.mass_matrix, ("q",), "M",
                         "Mass matrix M(q) of a tree, nv x nv, by the composite-rigid-body algorithm: entries between "
                         "joints on different branches are exact zeros.")
_tree_nle = _tree_recorded("nle", dt.nonlinear_effects, ("q", "v", "g0"), "nle",
                           "Nonlinear effects nle(q, v) = C(q, v) v + g(q) = tau(q, v, 0) of a tree, nv x 1 "
                           "(Pinocchio's nonLinearEffects)." + _ROOT_ROWS)
_tree_g = _tree_recorded("g", dt.generalized_gravity, ("q", "g0"), "g",
                         "Generalised gravity g(q) = tau(q, 0, 0) of a tree, nv x 1." + _ROOT_ROWS)
_tree_com = _tree_recorded("com", dt.com, ("q",), "com",
                           "Centre of mass of a tree, 3 x 1, in the world frame (a fixed root's own body is the "
                           "world's and does not count, as in Pinocchio).")
_tree_jacobian_com = _tree_recorded("jacobian_com", dt.com_jacobian, ("q",), "Jcom",
                                    "Jacobian of the centre of mass of a tree, 3 x nv, world axes: com velocity = "
                                    "Jcom v.")
_tree_centroidal = _tree_recorded("centroidal", dt.centroidal_map, ("q",), "Ag",
                                  "Centroidal momentum matrix Ag(q) of a tree, 6 x nv: Ag v is the linear momentum, "
                                  "then the angular momentum about the centre of mass, in world axes (Pinocchio's "
                                  "computeCentroidalMap).")


def _tree_function(ws: Workspace, quantity: str, doc: str, output: str, matrix, program: Program) -> Function:
    """A tree Function of (q, v, a, g0, p) (:func:`tree_coupled` then maps mimic followers: Gᵀ Y)."""
    return Function(ws.name(quantity), ws.model.id, quantity, doc, ws.tree_inputs("q", "v", "a", "g0"),
                    (Output(output, Matrix(matrix)),), tuple(program.assignments))


def _tree_regressor(ws: Workspace) -> list[Function]:
    program = Program()
    value, pi = dt.regressor(ws.tree, program)
    root = "the root body's (XX0 ... M0, root frame) first, then " if ws.tree.nr else ""
    doc = (f"Dynamic regressor Y(q, v, a) of a tree, {value.rows} x {value.cols}: tau = Y pi, linear in the standard "
           f"parameters pi, ten per body: {root}each joint body's in its joint frame (XX..ZZ about the frame "
           f"origin, MX..MZ = m c, M{'; then joint friction FV, FC, OFF' if ws.model.friction else ''}): "
           f"pi = ({', '.join(s.name for s in pi)}).{_ROOT_ROWS} {_tree_doc(ws)}" + friction_note(ws.model))
    return [_tree_function(ws, "regressor", doc, "Y", value, program)]


def _tree_base_regressor(ws: Workspace) -> list[Function]:
    program = Program()
    Y, _ = dt.regressor(ws.tree, program)
    bp = ws.base_parameters
    value = Y.extract(list(range(Y.rows)), list(bp.columns))
    doc = (f"Base regressor Yb(q, v, a) of a tree, {value.rows} x {value.cols}: tau = Yb beta, beta the {bp.count} "
           f"base parameters (identifiable combinations of the standard parameters of the regressor, found by its "
           f"numeric rank at random states; formulas in base_parameters.md): "
           f"beta = ({', '.join(s.name for s in bp.base)}).{_ROOT_ROWS} {_tree_doc(ws)}")
    return [_tree_function(ws, "base_regressor", doc, "Yb", value, program)]


def _tree_qdd(ws: Workspace) -> list[Function]:
    model, tree = ws.model, ws.tree
    n_c = len(ws.state()["v"][1])
    applied = tuple(sp.Dummy(f"tau{i + 1}", real=True) for i in range(n_c))
    program = Program()
    if model.mimic:  # the independent coordinates: M_c = G^T M G, h_c = G^T h, a dense factorisation
        G, follow = tree_coupling(model)
        bias = dt.inverse_dynamics(tree, a=[0] * tree.nv, program=program)
        M = dt.mass_matrix(tree, program)
        # the followers' values put in: no later value can equal one that still names a follower
        program.assignments[:] = [(s, e.xreplace(follow)) for s, e in program.assignments]
        bias, M = G.T * bias.xreplace(follow), G.T * M.xreplace(follow) * G
        rhs = [program.let(t - b) for t, b in zip(applied, bias)]
        free = set(free_joints(model))
        names = [n for k, n in enumerate(dt.dof_names(model)) if k < tree.nr or k - tree.nr in free]
        value, checks = dt.ltdl_solve(M.applyfunc(program.let), rhs, list(range(-1, n_c - 1)), names, program)
    else:
        value, checks = dt.forward_dynamics(tree, applied, program)
    doc = ("Forward dynamics of a tree, qdd = M(q)^-1 (tau - nle(q, v)), nv x 1, by the L^T D L factorisation of M "
           "that the tree allows without fill-in (Featherstone's LTDL). Where pivot j is not above "
           f"{float(dyn.SINGULAR_PIVOT):g} tr M there is no result: C returns j, Octave raises an error, CasADi "
           f"gives NaN. {_tree_doc(ws)}" + friction_note(model))
    state = ws.state()
    inputs = ((Input(*state["q"]), Input(*state["v"]), Input("tau", applied))
              + tuple(i for i in ws.tree_inputs("g0") if i.name == "g0")
              + ((Input("p", tuple(model.parameters)),) if model.parameters else ()))
    fn = Function(ws.name("qdd"), model.id, "qdd", doc, inputs, (Output("qdd", Matrix(value)),),
                  tuple(program.assignments), checks=checks)
    return [fn]


def tree_coupled(fn: Function, rule: str, ws: Workspace) -> Function:
    """A tree Function with the mimic followers' coordinates no longer inputs (see :func:`coupled`)."""
    model = ws.model
    G, follow = tree_coupling(model)
    state = {name: symbols for name, symbols in ws.state().values()}
    inputs = tuple(Input(i.name, state.get(i.name, i.symbols)) for i in fn.inputs)

    def mapped(M):
        M = sp.Matrix(M).xreplace(follow)
        if rule in ("rows", "both"):
            M = G.T * M
        if rule in ("columns", "both"):
            M = M * G
        return Matrix(M)

    follows = "; ".join(f"{model.joints[m.follower].name} follows {model.joints[m.leader].name}" for m in model.mimic)
    return dataclasses.replace(
        fn, doc=f"{fn.doc} Mimic joints, no inputs: {follows}.", inputs=inputs,
        assignments=tuple((s, e.xreplace(follow)) for s, e in fn.assignments),
        outputs=tuple(Output(o.name, mapped(o.matrix)) for o in fn.outputs),
        checks=tuple((e.xreplace(follow), m) for e, m in fn.checks))


QUANTITIES: tuple[Quantity, ...] = (
    Quantity("Ke", "kinematics", "pose of the last frame by base-frame conjugations (thesis 3.1.2)",
             ("q", "p"), (("T", "4 x 4"),), _conjugation),
    Quantity("Kl", "kinematics", "pose of the last frame by local frames, the Lie-group method (thesis 3.1.3)",
             ("q", "p"), (("T", "4 x 4"),), _local_frames),
    Quantity("Kq", "kinematics", "tool point and rotation quaternion by the quaternion chain (thesis 3.1.4)",
             ("q", "p", "x"), (("point", "3 x 1"), ("quaternion", "4 x 1")), _quaternion_chain),
    Quantity("fk", "kinematics", "pose of the tool frame in the base frame",
             ("q", "p"), (("T", "4 x 4"),), _forward_kinematics, offered=True, default=True,
             tree=_tree_fk, tree_outputs=(("T_<frame>", "4 x 4 per frame"),), tree_default=True),
    Quantity("frames", "kinematics", "pose of every joint frame in the base frame, stacked",
             ("q", "p"), (("T", "4n x 4"),), _frames, offered=True),
    Quantity("jacobian", "kinematics", "geometric Jacobian, rows (ω, tool-point velocity), base frame",
             ("q", "p"), (("J", "6 x n"),), _jacobian, offered=True, default=True, coupling="columns",
             tree=_tree_jacobian, tree_outputs=(("J_<frame>", "6 x nv per frame"),), tree_default=True,
             tree_coupling="columns"),
    Quantity("jacobian_dot", "kinematics", "time derivative of the geometric Jacobian",
             ("q", "qd", "p"), (("Jdot", "6 x n"),), _jacobian_dot, offered=True, coupling="columns"),
    Quantity("ik", "ik", "planar two-link inverse kinematics, one function per elbow branch (thesis 3.3)",
             ("x", "p"), (("q", "2 x 1"),), _inverse_kinematics, coupling="none"),
    Quantity("ik_motion", "ik", "joint position, velocity and acceleration of a tool motion, per branch (thesis 3.3)",
             ("x", "xd", "xdd", "p"), (("q", "2 x 1"), ("qd", "2 x 1"), ("qdd", "2 x 1")), _ik_motion,
             reported_as="ik", coupling="none"),
    Quantity("tau", "dynamics", "inverse dynamics by recursive Newton-Euler (thesis 2.3.2)",
             ("q", "qd", "qdd", "g0", "payload", "p"), (("tau", "n x 1"),), _inverse_dynamics, offered=True, default=True, value=dyn.tau,
             coupling="rows", tree=_tree_tau, tree_outputs=(("tau", "nv x 1"),), tree_default=True, tree_coupling="rows"),
    Quantity("forces", "dynamics", "planar joint forces (f_ix, f_iy) of link i-1 on link i, frame i",
             ("q", "qd", "qdd", "g0", "payload", "p"), (("f", "2n x 1"),), _joint_forces),
    Quantity("M", "dynamics", "joint-space mass matrix", ("q", "payload", "p"), (("M", "n x n"),), _mass_matrix,
             offered=True, default=True, value=dyn.mass_matrix, coupling="both",
             tree=_tree_M, tree_outputs=(("M", "nv x nv"),), tree_default=True, tree_coupling="both"),
    Quantity("C", "dynamics", "Coriolis matrix of the Christoffel symbols (Mdot - 2C skew)",
             ("q", "qd", "payload", "p"), (("C", "n x n"),), _coriolis, offered=True, default=True, value=dyn.coriolis_matrix,
             coupling="both"),
    Quantity("g", "dynamics", "gravity torques g(q) = tau(q, 0, 0)", ("q", "g0", "payload", "p"), (("g", "n x 1"),), _gravity,
             offered=True, default=True, value=dyn.gravity_vector, coupling="rows",
             tree=_tree_g, tree_outputs=(("g", "nv x 1"),), tree_default=True, tree_coupling="rows"),
    Quantity("qdd", "dynamics", "forward dynamics by an L D L^T solve of M; C returns the failing pivot",
             ("q", "qd", "tau", "g0", "payload", "p"), (("qdd", "n x 1"),), _forward_dynamics, offered=True, default=True,
             coupling="built", tree=_tree_qdd, tree_outputs=(("qdd", "nv x 1"),), tree_default=True,
             tree_coupling="built"),
    Quantity("nle", "dynamics", "nonlinear effects C(q, v) v + g(q) = tau(q, v, 0) (trees)", ("q", "v", "g0", "p"),
             (), None, offered=True, tree=_tree_nle, tree_outputs=(("nle", "nv x 1"),), tree_default=True,
             tree_coupling="rows"),
    Quantity("com", "kinematics", "centre of mass in the world frame (trees)", ("q", "p"), (), None, offered=True,
             tree=_tree_com, tree_outputs=(("com", "3 x 1"),), tree_default=True),
    Quantity("jacobian_com", "kinematics", "Jacobian of the centre of mass, world axes (trees)", ("q", "p"), (),
             None, offered=True, tree=_tree_jacobian_com, tree_outputs=(("Jcom", "3 x nv"),), tree_default=True,
             tree_coupling="columns"),
    Quantity("centroidal", "dynamics", "centroidal momentum matrix Ag: linear, then angular momentum at the "
             "centre of mass (trees)", ("q", "p"), (), None, offered=True, tree=_tree_centroidal,
             tree_outputs=(("Ag", "6 x nv"),), tree_default=True, tree_coupling="columns"),
    Quantity("regressor", "dynamics", "dynamic regressor: tau = Y pi, pi the standard inertial parameters",
             ("q", "qd", "qdd", "g0", "p"), (("Y", "n x 10n+2m+f"),), _regressor, offered=True, coupling="rows",
             tree=_tree_regressor, tree_outputs=(("Y", "nv x len(pi)"),), tree_coupling="rows"),
    Quantity("base_regressor", "dynamics", "base regressor: tau = Yb beta, beta the base parameters",
             ("q", "qd", "qdd", "g0", "p"), (("Yb", "n x b"),), _base_regressor, offered=True, coupling="rows",
             tree=_tree_base_regressor, tree_outputs=(("Yb", "nv x b"),), tree_coupling="rows"),
    Quantity("dtau_dq", "dynamics", "partial derivatives d tau / d q", ("q", "qd", "qdd", "g0", "payload", "p"),
             (("dtau_dq", "n x n"),), _dtau_dq, offered=True, value=dtau_dq, coupling="both"),
    Quantity("dtau_dqd", "dynamics", "partial derivatives d tau / d qd", ("q", "qd", "qdd", "g0", "payload", "p"),
             (("dtau_dqd", "n x n"),), _dtau_dqd, offered=True, value=dtau_dqd, coupling="both"),
)
REGISTRY: dict[str, Quantity] = {q.name: q for q in QUANTITIES}
OFFERED = tuple(q.name for q in QUANTITIES if q.offered)
DEFAULT = tuple(q.name for q in QUANTITIES if q.default)
TREE_OFFERED = tuple(q.name for q in QUANTITIES if q.offered and q.tree is not None)
TREE_DEFAULT = tuple(q.name for q in QUANTITIES if q.tree_default)


def functions_of(ws: Workspace, quantities) -> list[Function]:
    """The Functions of ``quantities`` (registry names) for one workspace, in the order given; for a
    chain with mimic joints, in its independent coordinates (:func:`coupled`).  A tree model (see
    :attr:`Model.is_tree`) takes each quantity's tree build."""
    model = ws.model
    out = []
    for name in quantities:
        quantity = REGISTRY[name]
        if model.is_tree:
            if quantity.tree is None:
                raise ValueError(f"{model.id}: {name} is for serial chains; trees offer {', '.join(TREE_OFFERED)}")
            built = [tree_coupled(fn, quantity.tree_coupling, ws) if model.mimic and quantity.tree_coupling != "built"
                     else fn for fn in quantity.tree(ws)]
        else:
            if quantity.build is None:
                raise ValueError(f"{model.id}: {name} is for trees (a URDF tree, --base-joint free or planar, or "
                                 "--frames); serial chains offer the others")
            if model.mimic and quantity.coupling == "none":
                raise ValueError(f"{model.id}: {name} is not offered for chains with mimic joints")
            built = [coupled(fn, quantity.coupling, model) if model.mimic and quantity.coupling != "built" else fn
                     for fn in quantity.build(ws)]
        out += [_sized(fn, ws) for fn in built]
    return out


def _sized(fn: Function, ws: Workspace) -> Function:
    """``fn`` with the manifest's joints (q order), nq, nv and, for per-frame outputs, the frames."""
    model = ws.model
    joints = tuple(model.joints[k].name for k in free_joints(model))
    nq, nv = model.root.nq + len(joints), model.root.nv + len(joints)
    frames = tuple(f.name for f in model.frames) if model.is_tree and fn.quantity in ("fk", "jacobian") else ()
    return dataclasses.replace(fn, joints=joints, nq=nq, nv=nv, frames=frames)


def coupled_matrix(rule: str, model: Model, matrix: sp.Matrix) -> sp.Matrix:
    """``matrix`` of the chain's joints as a matrix of its independent coordinates: the followers'
    q, q̇, q̈ put in, then X G, Gᵀ X or Gᵀ X G by ``rule`` (see :class:`Quantity`)."""
    G, follow = coupling(model)
    matrix = sp.Matrix(matrix).xreplace(follow)
    if rule in ("rows", "both"):
        matrix = G.T * matrix
    if rule in ("columns", "both"):
        matrix = matrix * G
    return matrix


def coupled(fn: Function, rule: str, model: Model) -> Function:
    """A Function of a chain with mimic joints, with the followers' coordinates no longer inputs."""
    _, follow = coupling(model)
    q, qd, qdd = coordinates(model)
    groups = {"q": q, "qd": qd, "qdd": qdd}
    inputs = tuple(Input(i.name, groups.get(i.name, i.symbols)) for i in fn.inputs)
    follows = "; ".join(f"{model.joints[m.follower].q} = {sp.sstr(follow[model.joints[m.follower].q])}"
                        for m in model.mimic)
    doc = (f"{fn.doc} Mimic joints, no inputs: {follows}" +
           ("; torques are those of the independent joints, G^T tau (virtual work)." if rule in ("rows", "both")
            else "."))
    return dataclasses.replace(
        fn, doc=doc, inputs=inputs, assignments=tuple((s, e.xreplace(follow)) for s, e in fn.assignments),
        outputs=tuple(Output(o.name, Matrix(coupled_matrix(rule, model, o.matrix))) for o in fn.outputs),
        checks=tuple((e.xreplace(follow), m) for e, m in fn.checks))


def functions_for(model: Model, quantities, prefix: str | None = None, motors: bool = True) -> list[Function]:
    """The Functions of ``quantities`` for a model, named ``<prefix>_<quantity>`` (prefix: the model id)."""
    return functions_of(Workspace(model, model.id if prefix is None else prefix, motors), quantities)


# --- the shipped models ------------------------------------------------------------------------

# identification and derivatives: emitted for the two planar arms and the PUMA 560
IDENTIFICATION = ("regressor", "base_regressor", "dtau_dq", "dtau_dqd")


@dataclass(frozen=True)
class Shipped:
    """What one shipped model emits: ``model`` makes the emitted model from the loaded one;
    ``base_parameters_report``: make derive writes generated/<model_id>/base_parameters.md."""

    model_id: str
    prefix: str
    quantities: tuple[str, ...]
    model: Callable[[Model], Model] = lambda m: m
    base_parameters_report: bool = False


def _symbolic_inertia(p560: Model) -> Model:
    """The PUMA 560 with its inertial parameters as symbols (puma560_sym): numbers for the geometry."""
    return numeric(symbolic_inertia(p560), keep=inertial_symbols(p560))


def _free_flyer(walker: Model) -> Model:
    """The walker on a free-flyer root (Pinocchio's layout), its numbers folded."""
    return numeric(dataclasses.replace(walker, root=root("free", walker.root.link)))


SHIPPED: tuple[Shipped, ...] = (
    Shipped("thesis_puma", "thesis_puma", ("Ke", "Kl", "Kq")),
    Shipped("thesis_planar2", "thesis_planar2", ("fk", "jacobian", "jacobian_dot", "ik", "ik_motion",
                                                 "tau", "forces", "M", "C", "g") + IDENTIFICATION,
            base_parameters_report=True),
    Shipped("siciliano_planar2", "siciliano_planar2", ("jacobian_dot", "tau", "M", "C", "g", "qdd") + IDENTIFICATION,
            numeric, base_parameters_report=True),
    Shipped("puma560", "puma560", ("fk", "jacobian", "jacobian_dot", "tau", "M", "C", "g", "qdd") + IDENTIFICATION,
            numeric, base_parameters_report=True),
    Shipped("puma560", "puma560_sym", ("tau", "M", "C", "g", "qdd"), _symbolic_inertia),
    Shipped("walker4", "walker4", TREE_DEFAULT, _free_flyer),
)


def shipped_workspaces() -> list[tuple[Shipped, Workspace]]:
    """A workspace per entry of ``SHIPPED``, in order."""
    return [(s, Workspace(s.model(load(s.model_id)), s.prefix)) for s in SHIPPED]


def functions(workspaces: list[tuple[Shipped, Workspace]] | None = None) -> list[Function]:
    """Every emitted function of the shipped models, in a fixed order."""
    workspaces = shipped_workspaces() if workspaces is None else workspaces
    return [fn for shipped, ws in workspaces for fn in functions_of(ws, shipped.quantities)]


def markdown_table() -> str:
    """The table of quantities in docs/generated-code.md (a test holds the docs to it): what each gives
    on a serial chain and on a tree (docs/trees.md), and what ``derive emit`` does with it."""
    lines = ["| quantity | computes | arguments | outputs (chains) | outputs (trees) | `derive emit` |",
             "|---|---|---|---|---|---|"]
    for q in QUANTITIES:
        outputs = ", ".join(f"`{name}` {shape}" for name, shape in q.outputs) if q.chains else "trees only"
        tree = ", ".join(f"`{name}` {shape}" for name, shape in q.tree_outputs) if q.tree else "chains only"
        on_chains, on_trees = q.offered and q.chains and q.default, q.offered and q.tree is not None and q.tree_default
        emit = ("default" if on_chains and on_trees else "default on chains" if on_chains
                else "default on trees" if on_trees else "on request" if q.offered else "shipped models only")
        arguments = ", ".join(f"[{a}]" if a in OPTIONAL else a for a in q.arguments)
        lines.append(f"| `{q.name}` | {q.summary} | {arguments} | {outputs} | {tree} | {emit} |")
    notes = "; ".join(f"[{a}] only {when}" for a, when in OPTIONAL.items())
    return ("\n".join(lines) + f"\n\nArguments in brackets are there only where they apply: {notes}. On a tree the "
            "state arguments are q, v, a (q, qd, qdd on a fixed root; qdd takes tau in place of a), nv counts the root's "
            "velocities and the joints', a shape per frame is one output per frame, and there is no payload.\n")
