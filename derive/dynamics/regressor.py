"""Dynamic regressor: τ = Y(q, q̇, q̈) π, linear in the standard inertial parameters.

π has ten entries per link j, in the joint frame and in Khalil's notation:
XXj, XYj, XZj, YYj, YZj, ZZj (inertia about the joint-frame origin), MXj, MYj,
MZj (first moment m·c) and Mj (mass); then, for each joint with a motor, its
rotor's axial inertia IAj and mass MAj (the gear ratio stays a number or a
parameter: τ is linear in k_r² I_A, not in k_r); then, where the model's joint friction
acts, each joint's FVj, FCj, OFFj (viscous, Coulomb, offset: columns q̇_j, sign(q̇_j), 1 in
row j), joint by joint.

Column k of Y is our Newton–Euler recursion run with parameter k equal to one
and every other inertial parameter zero: τ is linear in π, so that is exactly
∂τ/∂π_k, derived from the recursion itself (no numeric differentiation).
"""

from __future__ import annotations

import dataclasses

import sympy as sp

from derive.algebra.exact import substitute
from derive.algebra.program import Program
from derive.dynamics.friction import columns as friction_columns
from derive.dynamics.newton_euler import tau
from derive.models.model import Model, inertial_symbols, numeric, symbolic_inertia


NAMES = ("XX", "XY", "XZ", "YY", "YZ", "ZZ", "MX", "MY", "MZ", "M")


def motor_symbols(model: Model) -> tuple[sp.Symbol, ...]:
    """IAj, MAj for each joint j (1-based) that has a motor."""
    out = []
    for k, joint in enumerate(model.joints, start=1):
        if joint.motor is not None:
            out += [sp.Symbol(f"IA{k}", real=True), sp.Symbol(f"MA{k}", real=True)]
    return tuple(out)


def friction_symbols(model: Model) -> tuple[sp.Symbol, ...]:
    """FVj, FCj, OFFj for each joint j (1-based), the terms of friction that act."""
    return tuple(sp.Symbol(f"{stem}{k}", real=True) for stem, k, _, _ in friction_columns(model))


def parameter_symbols(model: Model) -> tuple[sp.Symbol, ...]:
    """π, in the order of Y's columns: Khalil's names, except that a name the model already
    uses (a length called ``XX1``) takes the suffix ``_pi``, so that π and the model's own
    symbols never merge in a formula."""
    taken = {s.name for s in model.parameters + model.q + model.qd + model.qdd} | {s.name for s, _ in model.values}
    out = []
    for s in inertial_symbols(model, NAMES) + motor_symbols(model) + friction_symbols(model):
        name = s.name
        while name in taken:
            name += "_pi"
        out.append(s if name == s.name else sp.Symbol(name, real=True))
    return tuple(out)


def parametrised(model: Model, symbols=None) -> tuple[Model, tuple[sp.Symbol, ...], dict]:
    """The model with π as symbols (other named values folded), π, and π's values for this model.

    π are :func:`parameter_symbols` (Khalil's names), or ``symbols`` in their
    place (as many, in the same order).
    """
    pi = parameter_symbols(model) if symbols is None else tuple(symbols)
    friction = friction_columns(model)
    rigid = pi[:len(pi) - len(friction)]
    inertial, motors = rigid[:len(NAMES) * model.dof], iter(rigid[len(NAMES) * model.dof:])
    sym = symbolic_inertia(model, NAMES, inertial)
    values = dict(numeric(sym, keep=inertial).values)
    joints = []
    for joint in sym.joints:
        if joint.motor is not None:
            Im, mm = next(motors), next(motors)
            values[Im], values[mm] = joint.motor.rotor_inertia, joint.motor.mass
            joint = dataclasses.replace(joint, motor=dataclasses.replace(joint.motor, rotor_inertia=Im, mass=mm))
        joints.append(joint)
    for s, (_, k, term, _) in zip(pi[len(rigid):], friction):
        values[s] = getattr(model.joints[k - 1].friction, term)
    sym = dataclasses.replace(sym, joints=tuple(joints))
    # parameters of the model that are not inertial (lengths, g, gear ratios) stay what they were
    folded = numeric(sym, keep=set(pi) | set(model.parameters))
    folded = dataclasses.replace(folded, parameters=model.parameters)
    return folded, pi, {s: substitute(values[s], dict(model.values)) for s in pi}


def regressor(model: Model, program: Program | None = None) -> tuple[sp.Matrix, tuple[sp.Symbol, ...]]:
    """(Y, π): Y is n × len(π), τ = Y π, for the model's symbols q, q̇, q̈.

    The derivation stands π by Dummies, so a model parameter that happens to be
    called ``XX1`` or ``MA2`` stays a parameter of its own; π returned are the names.
    """
    pi = parameter_symbols(model)
    sym, internal, _ = parametrised(model, tuple(sp.Dummy(s.name, real=True) for s in pi))
    friction = friction_columns(model)
    columns = []
    for s in internal[:len(internal) - len(friction)]:
        unit = substitute(sym, {p: sp.Integer(int(p == s)) for p in internal})
        columns.append(tau(unit, program=program, friction=False))
    columns += [column for _, _, _, column in friction]
    return sp.Matrix.hstack(*columns), pi
