"""Thesis checks of section 3.1.4: the quaternion method on the PUMA-like arm.

The section states the one-line quaternion product for the tool position, the
rotation ``q V q^-1`` of a vector by a unit quaternion, and works the example of
3.1.2 (theta = (pi/2, pi/2, 0, -pi/2, pi/2, pi/2), tool point V = (-D3, 0, 0) in
R6) step by step from theta6 down to theta1.  Each step of the example rotates
the vector V, written in frame R_j relative to the joint point O_j, by the joint
quaternion q_j, and passes V' + t_j (t_j the offset of O_j in R_{j-1}, table 3.2)
on to the next step.  The engine's :func:`derive.kinematics.Kq_steps` performs
exactly these steps on the ``thesis_puma`` model; every printed quaternion,
vector and triple product of the example is compared with its step.

The words of the verdicts (notes, errata, remarks) are data: ``sections_314.toml``
beside this module, filled with the values these checks compute (:mod:`derive.thesis.prose`).
"""

from __future__ import annotations


import sympy as sp

from derive import kinematics as kin
from derive.algebra import geometry as geo
from derive.algebra import quaternion as quatlib
from derive.algebra.expr import symbol
from derive.algebra.trig import trig_is_zero
from derive.models import loader
from derive.thesis import algebra
from derive.thesis.algebra import NotationError, Quat
from derive.thesis.check import Check, Verdict, claim, expect, printed_value
from derive.thesis.shared import per_run

D3, L2, D4 = (symbol(n) for n in ("D3", "L2", "D4"))
X, Y, Z = (symbol(n) for n in ("x", "y", "z"))
THETA = symbol("theta")
HALF_PI = sp.pi / 2
EXAMPLE_ANGLES = (HALF_PI, HALF_PI, sp.Integer(0), -HALF_PI, HALF_PI, HALF_PI)




def _pure(v) -> sp.Matrix:
    """The pure quaternion [0, v] of a 3-vector v, scalar first."""
    return quatlib.pure(list(v))


@per_run
def _model():
    """The PUMA-like arm of 3.1 (model thesis_puma)."""
    return loader.load("thesis_puma")


def _at_example(M) -> sp.Matrix:
    """A matrix at the example angles of 3.1.2, expanded."""
    values = {j.q: a for j, a in zip(_model().joints, EXAMPLE_ANGLES)}
    return sp.Matrix(M).subs(values).applyfunc(sp.expand)


@per_run
def _tool_point_in_R6() -> sp.Matrix:
    """The point p = (0, 0, L2 + D4) of R1 (3.1.2 example), in R6 at home."""
    p = sp.Matrix([0, 0, L2 + D4, 1])
    return (algebra.inverse(kin.home_pose(_model())) * p)[:3, 0].applyfunc(sp.expand)


@per_run
def _steps() -> dict[int, kin.KqStep]:
    """The engine's steps of the worked example, by joint number, at the example angles."""
    out = {}
    for s in kin.Kq_steps(_model(), _tool_point_in_R6()):
        out[s.joint] = kin.KqStep(s.joint, _at_example(s.q), _at_example(s.V),
                                  _at_example(s.V_rotated), _at_example(s.passed_on))
    return out


@per_run
def _example_position() -> sp.Matrix:
    """The tool point in R0 at the example angles, by Kq; Ke (3.1.2) and Kl (3.1.3) agree."""
    model = _model()
    by_kq = _at_example(kin.Kq(model, _tool_point_in_R6())[0])
    by_ke = _at_example(kin.Ke(model) * sp.Matrix([0, 0, L2 + D4, 1]))[:3, 0]
    by_kl = _at_example(kin.Kl(model) * sp.Matrix([*_tool_point_in_R6(), 1]))[:3, 0]
    assert by_kq == by_ke == by_kl, (by_kq, by_ke, by_kl)
    return by_kq


def _step_quaternion(n: int) -> Check:
    """q_n of the step of joint n: the engine's joint quaternion at the example angles."""
    return expect(lambda: _steps()[n].q)


def _step_vector(n: int) -> Check:
    """V of the step of joint n: the vector the engine rotates at that step (Kq_steps)."""
    return expect(lambda: _pure(_steps()[n].V))


def _step_rotated(n: int, product: bool = False) -> Check:
    """V' of step n: a vector entry (its 4 components) or, for the printed triple product, a quaternion."""
    def derived():
        v = _pure(_steps()[n].V_rotated)
        return Quat(v) if product else v
    return expect(derived)


def _theta3_product(entry: dict) -> Verdict:
    """The theta3 triple product, whose middle factor is printed with two vector components."""
    derived = Quat(_pure(_steps()[3].V_rotated))
    try:
        printed_value(entry, None)
    except NotationError:
        return Verdict("mismatch", derived, method="claim")
    raise AssertionError("the theta3 product now parses: replace this claim by an expect check")


def _one_line(entry: dict) -> Verdict:
    """V' = q1 * ... * q6 * V * q6^-1 * ... * q1^-1 as the new position of the tool point."""
    model = _model()
    env = {f"q{n}": Quat(kin.joint_quaternion(j)) for n, j in enumerate(model.joints, start=1)}
    env["V"] = Quat(_pure([X, Y, Z]))
    _, printed = printed_value(entry, env)
    K = kin.Kl(model)
    position = (K * sp.Matrix([X, Y, Z, 1]))[:3, 0]  # R V + t: the tool point in R0
    offset = K[:3, 3]  # t: the position of O6 in R0
    rotates_only = trig_is_zero(printed.m - _pure(kin.Kq_one_line(model, [X, Y, Z])))
    misses_offset = trig_is_zero(printed.m - _pure(position) + _pure(offset))
    assert rotates_only and misses_offset, "the one-line product is neither R V nor the point"
    at_example = _at_example(kin.Kq_one_line(model, _tool_point_in_R6()))
    assert list(at_example) == [-D3, 0, 0], at_example
    return Verdict("mismatch", Quat(_pure(position)), Quat(-_pure(offset)), method="exact")


def _wrist_centre(entry: dict) -> Verdict:
    """Joints 4, 5, 6 turn about one point, O4 = O5 = O6, in every configuration."""
    model = _model()
    origins = [T[:3, 3] for T in kin.frames(model)[3:6]]
    same_point = all(trig_is_zero(o - origins[0]) for o in origins[1:])
    home = kin.home_pose(model)[:3, 3]  # O6 = O4 at theta = 0
    on_axes = all(geo.skew(j.base.axis) * (home - j.base.point) == sp.zeros(3, 1)
                  for j in model.joints[3:6])
    if same_point and on_axes:
        return Verdict("match", home, method="claim")
    return Verdict("mismatch", home, method="claim")


def _rotation_by_quaternion() -> sp.Matrix:
    """R(theta, n) V of 2.1.1 (Rodrigues) as a pure quaternion, n a unit axis in spherical angles."""
    return _pure(geo.rot(_unit_axis(), THETA) * sp.Matrix([X, Y, Z]))


def _unit_axis() -> list:
    """A general unit axis n = (sin a cos b, sin a sin b, cos a) in spherical angles alpha, beta."""
    a, b = symbol("alpha"), symbol("beta")
    return [sp.sin(a) * sp.cos(b), sp.sin(a) * sp.sin(b), sp.cos(a)]


def _rotation_env() -> dict:
    """q = [cos(theta/2), sin(theta/2) n] for the general unit axis n, and V = [0, (x, y, z)]."""
    return {"q": Quat(quatlib.from_axis_angle(_unit_axis(), THETA)), "V": Quat(_pure([X, Y, Z]))}


CHECKS: dict[str, Check] = {
    "3.1.4 V'": claim(_one_line),
    "3.1.4 V'_e": expect(
        _rotation_by_quaternion, _rotation_env),
    "3.1.4 q": expect(
        lambda: quatlib.from_axis_angle([symbol("nx"), symbol("ny"), symbol("nz")], THETA),
        {"i": 1, "j": 1, "k": 1}),
    "3.1.4 wrist centre": claim(_wrist_centre),
    "3.1.4 step theta6 q": _step_quaternion(6),
    "3.1.4 step theta6 V": _step_vector(6),
    "3.1.4 step theta6 V' product": _step_rotated(6, product=True),
    "3.1.4 step theta6 V'": _step_rotated(6),
    "3.1.4 step theta5 q": _step_quaternion(5),
    "3.1.4 step theta5 V": _step_vector(5),
    "3.1.4 step theta5 V' product": _step_rotated(5, product=True),
    "3.1.4 step theta5 V'": _step_rotated(5),
    "3.1.4 step theta4 q": _step_quaternion(4),
    "3.1.4 step theta4 V": _step_vector(4),
    "3.1.4 step theta4 V' product": _step_rotated(4, product=True),
    "3.1.4 step theta4 V'": _step_rotated(4),
    "3.1.4 step theta3 V": _step_vector(3),
    "3.1.4 step theta3 q": _step_quaternion(
        3),
    "3.1.4 step theta3 V' product": claim(_theta3_product),
    "3.1.4 step theta3 V'": _step_rotated(3),
    "3.1.4 step theta2 V": _step_vector(2),
    "3.1.4 step theta2 q": _step_quaternion(2),
    "3.1.4 step theta2 V' product": _step_rotated(2, product=True),
    "3.1.4 step theta2 V'": _step_rotated(2),
    "3.1.4 step theta1 V": _step_vector(1),
    "3.1.4 step theta1 q": _step_quaternion(
        1),
    "3.1.4 step theta1 q in product": _step_quaternion(1),
    "3.1.4 step theta1 V' product": _step_rotated(1, product=True),
    "3.1.4 step theta1 V'": _step_rotated(1),
    "3.1.4 V'^T": expect(
        _example_position),
    "3.1.4 V^T": expect(
        _tool_point_in_R6),
}
