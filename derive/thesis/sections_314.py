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
"""

from __future__ import annotations


import sympy as sp

from derive.algebra import geometry as geo
from derive import kinematics as kin
from derive.models import loader
from derive.algebra import quaternion as quatlib
from derive.algebra.expr import symbol
from derive.algebra.trig import trig_is_zero
from derive.thesis import algebra
from derive.thesis.algebra import NotationError, Quat
from derive.thesis.check import per_run, Check, Verdict, claim, expect, printed_value

D3, L2, D4 = (symbol(n) for n in ("D3", "L2", "D4"))
X, Y, Z = (symbol(n) for n in ("x", "y", "z"))
THETA = symbol("theta")
HALF_PI = sp.pi / 2
EXAMPLE_ANGLES = (HALF_PI, HALF_PI, sp.Integer(0), -HALF_PI, HALF_PI, HALF_PI)




def _pure(v) -> sp.Matrix:
    return quatlib.pure(list(v))


@per_run
def _model():
    return loader.load("thesis_puma")


def _at_example(M) -> sp.Matrix:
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


STEP_NOTE = {
    6: "theta6 = pi/2 about z6: V = (-D3, 0, 0) is the tool point in R6, relative to O6.",
    5: "theta5 = pi/2 about x5: O5 = O6, so V is V' of the theta6 step unchanged.",
    4: "theta4 = -pi/2 about z4: O4 = O5, so V is V' of the theta5 step unchanged.",
    3: ("theta3 = 0 about x3: V is V' of the theta4 step plus t4 = (0, 0, D4), the offset of O4 "
        "from O3 (table 3.2), i.e. the point in R3 relative to O3."),
    2: ("theta2 = pi/2 about x2: V is V' of the theta3 step plus t3 = (-d3, 0, L2), the point in R2 "
        "relative to O2."),
    1: ("theta1 = pi/2 about z1: V is V' of the theta2 step plus t2 = (D3 + d3, 0, 0), the point "
        "in R1 = R0."),
}


def _step_quaternion(n: int, **kw) -> Check:
    return expect(lambda: _steps()[n].q,
                  note=kw.pop("note", f"The joint quaternion q{n} at the example angles. {STEP_NOTE[n]}"),
                  **kw)


def _step_vector(n: int) -> Check:
    return expect(lambda: _pure(_steps()[n].V),
                  note=f"The engine's vector to rotate at this step (Kq_steps). {STEP_NOTE[n]}")


def _step_rotated(n: int, product: bool = False) -> Check:
    """V' of step n: a vector entry (its 4 components) or, for the printed triple product, a quaternion."""
    def derived():
        v = _pure(_steps()[n].V_rotated)
        return Quat(v) if product else v
    return expect(derived,
                  note=f"q V q^-1 of the engine's step (Kq_steps), before the offset to the next joint "
                       f"point is added. {STEP_NOTE[n]}")


def _theta3_product(entry: dict) -> Verdict:
    """The theta3 triple product, whose middle factor is printed with two vector components."""
    derived = Quat(_pure(_steps()[3].V_rotated))
    try:
        printed_value(entry, None)
    except NotationError:
        return Verdict(
            "mismatch", derived, "the middle factor [0, (0, (D4 - D3))] has two vector components",
            "The middle factor of the theta3 product is printed [0, (0, (D_4 - D_3))], with only two "
            "vector components, so the product is not defined as printed. It must be the vector V "
            "printed just above, [0, (0, 0, D_4 - D_3)]: V' of the theta4 step, (0, 0, -D3), plus the "
            "offset (0, 0, D4) of O4 from O3 (table 3.2), as the engine's step-by-step computation "
            "gives. With that factor the product is [0, (0, 0, D4 - D3)], since theta3 = 0 makes q the "
            "unit quaternion.",
            "A typo: the result V' = [0, (0, 0, (D_4 - D_3))] printed next is correct and the example "
            "continues from it.",
            "claim")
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
    return Verdict(
        "mismatch", Quat(_pure(position)), Quat(-_pure(offset)),
        "The thesis presents V' = q1 * q2 * ... * q6 * V * q6^-1 * ... * q1^-1 as the new position in "
        "R0 of the tool point V given in R6. A product of unit quaternions only rotates V: this one "
        "equals R V, R the rotation part of K (Kl of 3.1.3), as the exact comparison with the engine's "
        "one-line product and rotation shows. The position is R V + t, with t the position of the "
        "wrist centre O6 in R0 (the translation column of Kl), so the printed form misses t for every "
        "angle; at the example angles it gives (-D3, 0, 0) instead of (L2 - D3 + D4, D3, 0). A correct "
        "quaternion form interleaves the offsets t_j of table 3.2 (O_j in R_{j-1}): "
        "V' = t1 + q1 (t2 + q2 ( ... (t6 + q6 V q6^-1) ... ) q2^-1) q1^-1, or uses dual quaternions.",
        "The worked example that follows does not use the one-line form: between the rotations it adds "
        "the offsets between the joint points (the vectors V of the theta3, theta2 and theta1 steps), "
        "and its final result (L2 + D4 - D3, D3, 0) is correct.",
        "exact")


def _wrist_centre(entry: dict) -> Verdict:
    """Joints 4, 5, 6 turn about one point, O4 = O5 = O6, in every configuration."""
    model = _model()
    origins = [T[:3, 3] for T in kin.frames(model)[3:6]]
    same_point = all(trig_is_zero(o - origins[0]) for o in origins[1:])
    home = kin.home_pose(model)[:3, 3]  # O6 = O4 at theta = 0
    on_axes = all(geo.skew(j.base.axis) * (home - j.base.point) == sp.zeros(3, 1)
                  for j in model.joints[3:6])
    if same_point and on_axes:
        return Verdict("match", home, method="claim", explanation=(
            "The origins of R4, R5 and R6 coincide for all angles (Kl frames, offsets t5 = t6 = 0 of "
            "table 3.2), and the axes of J4, J5, J6 of table 3.1 all pass through O4 = (D3, 0, L2 + D4) "
            "at home, so these three rotations leave the wrist centre fixed."))
    return Verdict("mismatch", home, explanation=(
        "The axes of joints 4, 5 and 6 of the thesis's tables do not all pass through one point."),
        consequence="The steps theta6 to theta4 of the example would need offsets between them.",
        method="claim")


def _rotation_by_quaternion() -> sp.Matrix:
    """R(theta, n) V of 2.1.1 (Rodrigues) as a pure quaternion, n a unit axis in spherical angles."""
    return _pure(geo.rot(_unit_axis(), THETA) * sp.Matrix([X, Y, Z]))


def _unit_axis() -> list:
    a, b = symbol("alpha"), symbol("beta")
    return [sp.sin(a) * sp.cos(b), sp.sin(a) * sp.sin(b), sp.cos(a)]


def _rotation_env() -> dict:
    return {"q": Quat(quatlib.from_axis_angle(_unit_axis(), THETA)), "V": Quat(_pure([X, Y, Z]))}


CHECKS: dict[str, Check] = {
    "3.1.4 V'": claim(_one_line),
    "3.1.4 V'_e": expect(
        _rotation_by_quaternion, _rotation_env,
        note="With q = [cos(theta/2), sin(theta/2) n] for a unit axis n (written in spherical angles), "
             "q V q^-1 is the rotation R(theta, n) V of 2.1.1 (Rodrigues' formula), proved exactly."),
    "3.1.4 q": expect(
        lambda: quatlib.from_axis_angle([symbol("nx"), symbol("ny"), symbol("nz")], THETA),
        {"i": 1, "j": 1, "k": 1},
        note="The printed (n_x i, n_y j, n_z k) lists the components of the unit axis n with their unit "
             "labels; read with the labels as 1 it is the vector n, and q is the unit quaternion of the "
             "rotation by theta about n (2.1.4)."),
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
        3, note="Remark: q3 at theta3 = 0 is the unit quaternion [1, (0, 0, 0)], as printed. The printed "
                "form [cos(0), (0, 0, sin(0))] (also in the product that follows) puts sin(0) on the z "
                "component although the rotation is about x3, where it would read "
                "[cos(0), (sin(0), 0, 0)]; as sin(0) = 0 the value is the same."),
    "3.1.4 step theta3 V' product": claim(_theta3_product),
    "3.1.4 step theta3 V'": _step_rotated(3),
    "3.1.4 step theta2 V": _step_vector(2),
    "3.1.4 step theta2 q": _step_quaternion(2),
    "3.1.4 step theta2 V' product": _step_rotated(2, product=True),
    "3.1.4 step theta2 V'": _step_rotated(2),
    "3.1.4 step theta1 V": _step_vector(1),
    "3.1.4 step theta1 q": _step_quaternion(
        1,
        explanation="The last quaternion is printed q = [cos(pi/4), (0, 0, -sin(pi/4))], the rotation "
                    "by -pi/2 about z1 (it is not -q of the correct one, so it is a different rotation). "
                    "For theta1 = pi/2 about z1 the quaternion is [cos(pi/4), (0, 0, sin(pi/4))], the "
                    "engine's joint quaternion q1 and the first factor of the product printed right "
                    "after it.",
        consequence="A sign typo: the product uses the correct quaternion and its result V' = "
                    "[0, (L2 + D4 - D3, D3, 0)] is correct; with the printed q it would have been "
                    "(-(L2 + D4 - D3), -D3, 0)."),
    "3.1.4 step theta1 q in product": _step_quaternion(1),
    "3.1.4 step theta1 V' product": _step_rotated(1, product=True),
    "3.1.4 step theta1 V'": _step_rotated(1),
    "3.1.4 V'^T": expect(
        _example_position,
        note="The tool point at the example angles in R0: Kq (the steps above), Ke of 3.1.2 applied to "
             "p = (0, 0, L2 + D4) and Kl of 3.1.3 applied to (-D3, 0, 0) in R6 all give it."),
    "3.1.4 V^T": expect(
        _tool_point_in_R6,
        note="The point p = (0, 0, L2 + D4) of R1 written in R6 at home (O6 = (D3, 0, L2 + D4)), as "
             "the 3.1.3 example states."),
}
