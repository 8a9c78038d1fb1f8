"""Which functions each shipped model emits, as target-agnostic Functions.

Symbols made here (tool point, applied torques) are Dummies: a model symbol
of the same name is a different object, never silently the same input.
"""

from __future__ import annotations

import sympy as sp

from derive import dynamics as dyn
from derive import kinematics as kin
from derive.kinematics.ik import BRANCHES, planar_ik, planar_ik_motion
from derive.codegen.ir import Function, Input, Output
from derive.models.loader import load
from derive.models.model import Model, inertial_symbols, numeric, symbolic_inertia
from derive.algebra.program import Program
from derive.dynamics.base_parameters import base_regressor
from derive.dynamics.derivatives import dtau_dq, dtau_dqd
from derive.kinematics.derivatives import jacobian_dot
from derive.dynamics.regressor import regressor

Matrix = sp.ImmutableMatrix
# identification and derivatives (issue 10): emitted for the two planar arms and the PUMA 560
IDENTIFICATION = ("regressor", "base_regressor", "dtau_dq", "dtau_dqd")
IDENTIFIED = ("thesis_planar2", "siciliano_planar2", "puma560")  # each gets generated/<id>/base_parameters.md


def _inputs(model: Model, *groups: str) -> tuple[Input, ...]:
    out = []
    for group in groups:
        symbols = {"q": model.q, "qd": model.qd, "qdd": model.qdd}.get(group)
        if symbols is not None:
            out.append(Input(group, tuple(symbols)))
    if model.parameters:
        out.append(Input("p", tuple(model.parameters)))
    return tuple(out)


def _with_point(inputs, point):
    """The tool point comes third, after q and p (and second for a model without p)."""
    return inputs + (Input("x", tuple(point)),)


def kinematics_functions(model: Model, prefix: str, quantities) -> list[Function]:
    out = []
    q_in = _inputs(model, "q")
    for quantity in quantities:
        name = f"{prefix}_{quantity.lower()}"
        if quantity == "Ke":
            doc = "Ke: product of the base-frame conjugations [R, (I - R)t; 0 1] (thesis 3.1.2)."
            out.append(Function(name, model.id, "Ke", doc, q_in, (Output("T", Matrix(kin.Ke(model))),)))
        elif quantity == "Kl":
            doc = "Kl: product of the local-frame transforms [R, t; 0 1]: pose of the last frame (thesis 3.1.3)."
            out.append(Function(name, model.id, "Kl", doc, q_in, (Output("T", Matrix(kin.Kl(model))),)))
        elif quantity == "Kq":
            point = tuple(sp.Dummy(n, real=True) for n in ("x", "y", "z"))
            p, quat = kin.Kq(model, point)
            doc = ("Kq: quaternion chain of thesis 3.1.4: tool point (x, y, z) of the last frame in the base "
                   "frame, and the total rotation quaternion [q0, qx, qy, qz].")
            out.append(Function(name, model.id, "Kq", doc, _with_point(q_in, point),
                                (Output("point", Matrix(p)), Output("quaternion", Matrix(quat)))))
        elif quantity == "fk":
            doc = "Forward kinematics: pose of the end effector (tool frame) in the base frame."
            T, steps = kin.structured(kin.fk, model)
            out.append(Function(name, model.id, "fk", doc, q_in, (Output("T", Matrix(T)),), steps))
        elif quantity == "frames":
            doc = ("Pose of every joint frame in the base frame: T_0_1 stacked over ... T_0_n, a (4 n) x 4 "
                   "matrix (rows 4 (j - 1) ... 4 j - 1 hold T_0_j).")
            stacked, steps = kin.structured(lambda m, program=None: sp.Matrix.vstack(*kin.frames(m, program)), model)
            out.append(Function(name, model.id, "frames", doc, q_in, (Output("T", Matrix(stacked)),), steps))
        elif quantity == "jacobian":
            doc = ("Geometric Jacobian of the end effector, 6 x n: rows (wx, wy, wz, vx, vy, vz), angular "
                   "velocity and tool-point velocity in the base frame.")
            J, steps = kin.structured(kin.jacobian, model)
            out.append(Function(name, model.id, "jacobian", doc, q_in, (Output("J", Matrix(J)),), steps))
        elif quantity == "jacobian_dot":
            program = Program()
            value = jacobian_dot(model, program)
            doc = ("Time derivative of the geometric Jacobian, Jdot(q, qd), 6 x n, rows as in the Jacobian: "
                   "Jdot qd + J qdd is the angular acceleration and the tool point's acceleration (base frame).")
            out.append(Function(name, model.id, "jacobian_dot", doc, _inputs(model, "q", "qd"),
                                (Output("Jdot", Matrix(value)),), tuple(program.needed(list(value)))))
        elif quantity == "ik":
            xy = tuple(sp.Dummy(n, real=True) for n in ("x", "y"))
            for branch in BRANCHES:
                q, reach = planar_ik(model, *xy, branch)
                doc = (f"Inverse kinematics ({branch}: theta2 {'>' if branch == 'elbow_down' else '<'} 0) of the "
                       "tool point (x, y) (thesis 3.3 a); no result out of reach: C returns 1, Octave raises an error, "
                       "CasADi gives NaN.")
                inputs = (Input("x", xy),) + _inputs(model)
                out.append(Function(f"{name}_{branch}", model.id, "ik", doc, inputs, (Output("q", Matrix(q)),),
                                    branch=branch, checks=((reach, "point out of reach"),)))
        elif quantity == "ik_motion":
            for branch in BRANCHES:
                symbols, assignments, q, qd, qdd, checks = planar_ik_motion(model, branch)
                doc = (f"Joint motion ({branch}) of a tool motion (thesis 3.3): q = IK(x), qd = J^-1 xd, "
                       "qdd = J^-1 (xdd - Jdot qd), J the tool-point rows of the Jacobian. No result out of reach "
                       "(C returns 1) or at a singular configuration, |sin(theta2)| < 1e-6 (C returns 2); "
                       "Octave raises an error, CasADi gives NaN.")
                inputs = tuple(Input(n, s) for n, s in symbols.items()) + _inputs(model)
                outputs = (Output("q", Matrix(q)), Output("qd", Matrix(qd)), Output("qdd", Matrix(qdd)))
                out.append(Function(f"{prefix}_ik_motion_{branch}", model.id, "ik", doc, inputs, outputs,
                                    assignments, branch=branch, checks=checks))
    return out


def dynamics_functions(model: Model, prefix: str, quantities, motors: bool = True) -> list[Function]:
    out = []
    for quantity in quantities:
        program = Program()
        if quantity == "tau":
            value, groups, outname = dyn.tau(model, motors=motors, program=program), ("q", "qd", "qdd"), "tau"
            doc = "Inverse dynamics tau(q, qd, qdd) by recursive Newton-Euler (thesis 2.3.2)."
        elif quantity == "M":
            value, groups, outname = dyn.mass_matrix(model, motors=motors, program=program), ("q",), "M"
            doc = "Joint-space mass matrix M(q)."
        elif quantity == "C":
            value, groups, outname = dyn.coriolis_matrix(model, motors=motors, program=program), ("q", "qd"), "C"
            doc = "Coriolis/centrifugal matrix C(q, qd) of the Christoffel symbols (Mdot - 2C skew)."
        elif quantity == "g":
            value, groups, outname = dyn.gravity_vector(model, motors=motors, program=program), ("q",), "g"
            doc = "Gravity torques g(q) = tau(q, 0, 0)."
        elif quantity == "qdd":
            applied = tuple(sp.Dummy(f"tau{i + 1}", real=True) for i in range(model.dof))
            value, checks = dyn.forward_dynamics(model, applied, motors=motors, program=program, with_checks=True)
            doc = ("Forward dynamics qdd = M(q)^-1 (tau - C(q, qd) qd - g(q)), by an L D L^T solve. M must be "
                   f"positive definite: where pivot j of L D L^T is not above {float(dyn.SINGULAR_PIVOT):g} tr M "
                   "(joints whose links carry no mass or inertia, or a singular configuration) there is no result: "
                   "C returns j, Octave raises an error, CasADi gives NaN.")
            inputs = _inputs(model, "q", "qd")
            inputs = inputs[:2] + (Input("tau", applied),) + inputs[2:]
            out.append(Function(f"{prefix}_qdd", model.id, "qdd", doc, inputs, (Output("qdd", Matrix(value)),),
                                tuple(program.assignments), checks=checks))
            continue
        elif quantity == "regressor":
            value, pi = regressor(model, program=program)
            groups, outname = ("q", "qd", "qdd"), "Y"
            doc = (f"Dynamic regressor Y(q, qd, qdd), {value.rows} x {value.cols}: tau = Y pi, linear in the "
                   f"standard parameters pi (joint frames; XX..ZZ about the joint origin, MX..MZ = m c, M, and "
                   f"rotor IA, MA): pi = ({', '.join(s.name for s in pi)}).")
        elif quantity == "base_regressor":
            value, bp = base_regressor(model, program=program)
            groups, outname = ("q", "qd", "qdd"), "Yb"
            doc = (f"Base regressor Yb(q, qd, qdd), {value.rows} x {value.cols}: tau = Yb beta, beta the "
                   f"{bp.count} base parameters (identifiable combinations of the standard parameters of the "
                   f"regressor; formulas in base_parameters.md): beta = ({', '.join(s.name for s in bp.base)}).")
        elif quantity == "dtau_dq":
            value, groups, outname = dtau_dq(model, motors=motors, program=program), ("q", "qd", "qdd"), "dtau_dq"
            doc = ("Partial derivatives of the inverse dynamics, dtau_dq(i, j) = d tau_i / d q_j at (q, qd, qdd), "
                   "in closed form (the Newton-Euler recursion differentiated step by step).")
        elif quantity == "dtau_dqd":
            value, groups, outname = dtau_dqd(model, motors=motors, program=program), ("q", "qd", "qdd"), "dtau_dqd"
            doc = ("Partial derivatives of the inverse dynamics, dtau_dqd(i, j) = d tau_i / d qd_j at (q, qd, qdd), "
                   "in closed form (the Newton-Euler recursion differentiated step by step; d tau / d qdd is M).")
        elif quantity == "forces":
            F = dyn.forces(model, motors=motors)
            value = sp.Matrix([e for Fi in F for e in Fi[3:5]])
            groups, outname = ("q", "qd", "qdd"), "f"
            doc = "Joint forces (f1x, f1y, f2x, f2y, ...): force of link i-1 on link i along x_i, y_i, in frame i."
        else:
            continue
        out.append(Function(f"{prefix}_{quantity.lower()}",
                            model.id, quantity, doc, _inputs(model, *groups), (Output(outname, Matrix(value)),),
                            tuple(program.assignments)))
    return out


def functions() -> list[Function]:
    """Every emitted function, in a fixed order."""
    fns: list[Function] = []
    puma = load("thesis_puma")
    fns += kinematics_functions(puma, "thesis_puma", ("Ke", "Kl", "Kq"))
    planar = load("thesis_planar2")
    fns += kinematics_functions(planar, "thesis_planar2", ("fk", "jacobian", "jacobian_dot", "ik", "ik_motion"))
    fns += dynamics_functions(planar, "thesis_planar2", ("tau", "forces", "M", "C", "g") + IDENTIFICATION)
    sic = numeric(load("siciliano_planar2"))
    fns += kinematics_functions(sic, "siciliano_planar2", ("jacobian_dot",))
    fns += dynamics_functions(sic, "siciliano_planar2", ("tau", "M", "C", "g", "qdd") + IDENTIFICATION)
    p560 = load("puma560")
    num = numeric(p560)
    fns += kinematics_functions(num, "puma560", ("fk", "jacobian", "jacobian_dot"))
    fns += dynamics_functions(num, "puma560", ("tau", "M", "C", "g", "qdd") + IDENTIFICATION)
    sym = numeric(symbolic_inertia(p560), keep=inertial_symbols(p560))
    fns += dynamics_functions(sym, "puma560_sym", ("tau", "M", "C", "g", "qdd"))
    return fns
