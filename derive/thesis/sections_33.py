"""Thesis checks of 3.3 and 3.4: the validation on the two-link planar arm.

3.3 a) (after Jazar and Yoshikawa): the direct model, X^2 + Y^2, the Jacobian and
the velocity / acceleration relations are compared with the forward kinematics of
the model ``thesis_planar2`` (its link lengths L1, L2 are the thesis's l1, l2);
the closed-form inverse kinematics (a), (b) and its k with ``derive.kinematics.ik.planar_ik``,
by composing with the forward model: exactly at the end points of the straight
line, numerically at sample configurations of both elbow branches.
3.3 b): the parameter values with the model ``siciliano_planar2`` (Siciliano et
al. 2009, sec. 7.3.2, whose names the thesis adopts here: a_i link lengths, l_i
centre-of-mass distances).
3.4: the straight line of application 1 and the half circle of application 2 with
their end points, duration, speed, acceleration and boundary conditions.
The printed input data (end points, times, boundary rows, radius) are held against the
other printed formulas they must agree with (the motion x(t), y(t), the circle), read
from the transcription, so that a change on either side shows.
"""

from __future__ import annotations

import math
import re
from typing import Callable

import mpmath
import sympy as sp

from derive.kinematics import ik
from derive import kinematics
from derive.models import loader
from derive.algebra.expr import symbol
from derive.algebra.exact import substitute
from derive.thesis.algebra import NotationError, evaluate
from derive.thesis.check import (per_run, Check, Verdict, claim, compare, entry_by_id, expect, identity, printed_value,
                    verdict_of)

l1, l2, x, y, k, pm, t = (symbol(n) for n in ("l1", "l2", "x", "y", "k", "pm", "t"))
NAMES = (l1, l2, x, y, k, pm)  # the arguments of a printed inverse-kinematics relation

TIME = {"t": t}  # t is the time here, not the translation call of 2.1.2
RANGE = re.compile(r"\s*(.+?)\s*<=\s*t\s*<=\s*(.+?)\s*s\s*")  # a printed "lo <= t <= hi s"

# Sample configurations (l1, l2, theta1, |theta2|) for the inverse kinematics; the
# elbow_down branch takes theta2 > 0, elbow_up theta2 < 0.
CONFIGURATIONS = ((1, 1, 0.3, 1.1), (1, 1, 2.2, 0.4), (0.7, 1.3, -1.9, 2.5), (1.4, 0.6, 0.8, 1.7),
                  (1.1, 0.9, -0.4, 0.2), (0.5, 1.6, 2.9, 2.8), (1.3, 1.2, -2.7, 0.9), (0.8, 0.8, 1.4, 3.0))
BRANCH_SIGN = {"elbow_down": 1, "elbow_up": -1}  # the thesis's upper / lower sign of (b)


# --- the printed data that the checks hold against one another ------------------------------

def _printed(entry_id: str):
    """The printed value of another entry, t the time (of an equation: its right-hand side)."""
    entry = entry_by_id(entry_id)
    value = printed_value(entry, TIME)
    return value[1] if entry["kind"] == "equation" else value


def _bounds(entry: dict) -> tuple:
    """(lo, hi) of a printed statement "lo <= t <= hi s"."""
    where = f"transcription {entry['id']!r}"
    match = RANGE.fullmatch(entry["claim"])
    if not match:
        raise NotationError(f"{where}: expected a claim 'lo <= t <= hi s'")
    return tuple(evaluate(text, where=where) for text in match.groups())


def _range() -> tuple:
    """The printed range 0 <= t <= 2.4 s of 3.3 a) (its own entry checks it)."""
    return _bounds(entry_by_id("3.3 t range"))


def _line() -> sp.Matrix:
    """The printed motion x = 1.2 - t, y = 1.5 of 3.3 a) (its own entries check it)."""
    return sp.Matrix([_printed(f"3.3 {n}(t)") for n in "xy"])


# --- the arm ---------------------------------------------------------------------------

@per_run
def _arm():
    """thesis_planar2 with its link lengths L1, L2 renamed l1, l2 (the thesis's 3.3 a) names)."""
    model = loader.load("thesis_planar2")
    return substitute(model, {symbol("L1"): l1, symbol("L2"): l2})


@per_run
def _position() -> sp.Matrix:
    """(X, Y): the tool point of the forward model."""
    return kinematics.fk(_arm())[:2, 3]


@per_run
def _jacobian() -> sp.Matrix:
    """The linear (vx, vy) rows of the engine's geometric Jacobian."""
    return kinematics.jacobian(_arm())[3:5, :]


def _time_derivative(expr, order: int):
    """d^order/dt^order of expr(theta(t)), written with omega_i and epsilon_i."""
    arm, time = _arm(), sp.Symbol("time")
    paths = [sp.Function(q.name)(time) for q in arm.q]
    moving = sp.Matrix(expr).xreplace(dict(zip(arm.q, paths)))
    out = moving.diff(time, order)
    out = out.subs({f.diff(time, 2): e for f, e in zip(paths, arm.qdd)})
    out = out.subs({f.diff(time): w for f, w in zip(paths, arm.qd)})
    return sp.expand(out.xreplace(dict(zip(paths, arm.q))))


def _motion_identity(note: str) -> Check:
    """An equation of the joint / tool motion as a claim, with J the engine's Jacobian.

    lhs - rhs is a rational function of the angles: over the common denominator (a power of
    det J = l1 l2 sin(theta2), non-zero away from the singularity) its numerator must vanish,
    which the trigonometric canonical form decides exactly.
    """
    def check(entry: dict) -> Verdict:
        lhs, rhs = printed_value(entry, _motion_env())
        numerators = (lhs - rhs).applyfunc(lambda e: sp.fraction(sp.together(e))[0])
        cmp = compare(numerators, sp.zeros(*numerators.shape))
        if not cmp.equal:
            cmp = compare(lhs, rhs)
        return verdict_of(cmp, lhs, "The printed relation does not hold for the correct Jacobian.",
                          match_note=note)
    return check


@per_run
def _motion_env() -> dict:
    """J and the true time derivatives of X and J along a joint motion theta(t)."""
    return {"J": _jacobian(), "qdot": sp.Matrix(_arm().qd), "qddot": sp.Matrix(_arm().qdd),
            "Xdot": _time_derivative(_position(), 1), "Xddot": _time_derivative(_position(), 2),
            "Jdot": _time_derivative(_jacobian(), 1)}


# --- inverse kinematics ------------------------------------------------------------------

@per_run
def _k_radicand() -> sp.Expr:
    """k^2 = (2 l1 l2 sin theta2)^2 from the law of cosines, via the engine's reach condition."""
    _, reach = ik.planar_ik(_arm(), x, y, "elbow_down")
    return sp.expand(4 * l1**2 * l2**2 * reach)


def _k() -> sp.Expr:
    return sp.sqrt(_k_radicand())


def _theta1() -> sp.Expr:
    """The relation (a) as the law of cosines gives it: the sign opposite to that of (b)."""
    return sp.atan2(y, x) - pm * sp.atan2(k, x**2 + y**2 + l1**2 - l2**2)


def _theta2() -> sp.Expr:
    return pm * sp.atan2(k, x**2 + y**2 - l1**2 - l2**2)


def _angle_gap(a, b) -> float:
    return abs(math.remainder(float(a - b), 2 * math.pi))


def _numeric(args, expr):
    """expr as a function of args in 30-digit arithmetic."""
    return sp.lambdify(args, expr, modules="mpmath")


@per_run
def _tool():
    """(l1, l2, theta1, theta2) -> the tool point of the forward model."""
    return _numeric((l1, l2, *_arm().q), list(_position()))


@per_run
def _engine_angles(branch: str):
    """(l1, l2, x, y) -> derive.kinematics.ik.planar_ik's (theta1, theta2) on the branch."""
    theta, _ = ik.planar_ik(_arm(), x, y, branch)
    return _numeric((l1, l2, x, y), list(theta))


@per_run
def _ik_samples() -> tuple:
    """(branch, values of (l1, l2, x, y, k, pm), the joint angles that reach x y) over the samples.

    The engine's IK must recover every sample configuration, and fk of its angles
    must return (x, y): a self-test of the comparison, not a finding.
    """
    out, k_of = [], _numeric((l1, l2, x, y), _k())
    with mpmath.workdps(30):
        for branch, sign in BRANCH_SIGN.items():
            for a, b, q1, q2 in CONFIGURATIONS:
                angles = (q1, sign * q2)
                px, py = _tool()(a, b, *angles)
                engine = _engine_angles(branch)(a, b, px, py)
                back = _tool()(a, b, *engine)
                if max(_angle_gap(u, v) for u, v in zip(engine, angles)) > 1e-9 or \
                        abs(back[0] - px) + abs(back[1] - py) > 1e-12:
                    raise AssertionError(f"derive.kinematics.ik.planar_ik misses {angles} on {branch}")
                out.append((branch, (a, b, px, py, k_of(a, b, px, py), sign), angles))
    return tuple(out)


def _misses(relation: sp.Expr, index: int) -> int:
    """How many sample configurations a relation for angle `index` misses (k at its correct value)."""
    f = _numeric(NAMES, relation)
    with mpmath.workdps(30):
        return sum(_angle_gap(f(*values), angles[index]) > 1e-9 for _, values, angles in _ik_samples())


def _ik_claim(index: int, correct, explanation: str = "", consequence: str = "", note: str = "") -> Check:
    """Angle `index` of the printed relation (with k = its correct value) against the angles
    that reach (x, y) on both branches; a mismatch is shown at P1 with l1 = l2 = 1."""
    def check(entry: dict) -> Verdict:
        _, printed = printed_value(entry)
        misses, derived = _misses(printed, index), correct()
        if _misses(derived, index):
            raise AssertionError(f"the corrected relation for theta{index + 1} misses samples")
        if not misses:
            return Verdict("match", derived, explanation=note, method="numeric")
        return Verdict("mismatch", derived, printed - derived,
                       f"{explanation} {_ik_witness(_numeric(NAMES, printed), index)} The printed "
                       f"relation fails at {misses} of {len(_ik_samples())} sample configurations of "
                       f"the two branches.", consequence, "witness")
    return check


_THETA1_ERRORS = (
    "The printed theta1 = atan2(x, y) +- atan2(k, x^2 + y^2 + l1^2 - l2^2) has two errors, each of "
    "which alone makes it wrong. First, the angle of the point (x, y) is atan2(y, x): the second "
    "term and (b) use atan2(sine, cosine), so under no single convention of atan2 are both terms "
    "right. Second, the sign of the second term must be opposite to the sign of (b): with "
    "c2 = (x^2 + y^2 - l1^2 - l2^2)/(2 l1 l2) and theta2 > 0 (upper sign of (b)) link 1 lies "
    "clockwise of the line from O to (x, y) by atan2(l2 s2, l1 + l2 c2) = "
    "atan2(k, x^2 + y^2 + l1^2 - l2^2), so the correct relation is "
    "theta1 = atan2(y, x) -+ atan2(k, x^2 + y^2 + l1^2 - l2^2), which equals derive.kinematics.ik.planar_ik on "
    "both branches. The check takes k at its correct value, so that only (a) is judged.")
_THETA1_CONSEQUENCE = (
    "Since the thesis reports that its computed angles (figure 3.6) agree with the reference's "
    "(figure 3.5), its program must have used a correct relation; a reader who implements (a) as "
    "printed gets wrong joint angles along the whole trajectory.")


def _theta1_check(entry: dict) -> Verdict:
    """(a), after making sure that each of its two errors alone already breaks it."""
    half_fixed = (sp.atan2(x, y) - pm * sp.atan2(k, x**2 + y**2 + l1**2 - l2**2),
                  sp.atan2(y, x) + pm * sp.atan2(k, x**2 + y**2 + l1**2 - l2**2))
    if not all(_misses(relation, 0) for relation in half_fixed):
        raise AssertionError("each error of (a) is expected to matter on its own")
    return _ik_claim(0, _theta1, _THETA1_ERRORS, _THETA1_CONSEQUENCE)(entry)


def _ik_witness(printed, index: int) -> str:
    """The printed angle at P1 against the engine's, and where the forward model puts the tool."""
    parts = []
    with mpmath.workdps(30):
        px, py = (mpmath.mpf(v.p) / v.q for v in _printed("3.3 P1"))
        k_p1 = _numeric((l1, l2, x, y), _k())(1, 1, px, py)
        for branch, sign in BRANCH_SIGN.items():
            theta = _engine_angles(branch)(1, 1, px, py)
            wrong = list(theta)
            wrong[index] = printed(1, 1, px, py, k_p1, sign)
            tool = _tool()(1, 1, *wrong)
            if _angle_gap(wrong[index], theta[index]) < 1e-9:
                raise AssertionError("the witness point P1 does not show the error")
            parts.append(f"with the {'upper' if sign > 0 else 'lower'} sign ({branch}) the printed "
                         f"relation gives theta{index + 1} = {float(wrong[index]):.4f} rad where the arm "
                         f"reaches P1 with theta1 = {float(theta[0]):.4f}, theta2 = {float(theta[1]):.4f} "
                         f"rad, and the forward model then puts the tool at ({float(tool[0]):.4f}, "
                         f"{float(tool[1]):.4f})")
    return f"At P1 = ({float(px):g}, {float(py):g}) with l1 = l2 = 1 m: " + "; ".join(parts) + "."


@per_run
def _reached(point: tuple) -> bool:
    """fk(ik(P)) = P exactly for both branches, on the arm with l1 = l2 = 1 m."""
    arm = substitute(_arm(), {l1: 1, l2: 1})
    tool = kinematics.fk(arm)[:2, 3]
    for branch in ik.BRANCHES:
        theta, reach = ik.planar_ik(arm, point[0], point[1], branch)
        if reach < 0:
            return False
        image = tool.xreplace(dict(zip(arm.q, theta)))
        if any(sp.simplify(sp.expand_trig(v - p)) != 0 for v, p in zip(image, point)):
            return False
    return True


def _reachable_along(path: sp.Matrix, lo, hi) -> bool:
    """The engine's reach condition stays > 0 for lo <= t <= hi (l1 = l2 = 1 m), exactly."""
    _, reach = ik.planar_ik(substitute(_arm(), {l1: 1, l2: 1}), path[0], path[1], "elbow_down")
    reach = sp.expand(reach)
    inside = [r for r in sp.Poly(reach, t).real_roots() if lo <= r <= hi]
    return not inside and reach.xreplace({t: lo}) > 0


def _k_verdict(entry: dict) -> Verdict:
    _, printed = printed_value(entry)
    radicand = _k_radicand()
    r2 = x**2 + y**2
    symmetric = (r2 + l1**2 + l2**2)**2 - 2 * (r2**2 + l1**4 + l2**4)
    if sp.expand(symmetric - radicand) != 0:
        raise AssertionError("the corrected k is expected to be the symmetric form")
    if sp.expand(printed**2 - radicand - 4 * l2**2 * (l2**2 - l1**2 - r2)) != 0:
        raise AssertionError("the printed k is expected to differ by two signs")
    cmp = compare(printed**2, radicand)
    if cmp.equal:
        return Verdict("match", sp.sqrt(radicand), method=cmp.method)
    lo, hi = _range()
    along = sp.expand((printed**2).xreplace({l1: 1, l2: 1, x: _line()[0], y: _line()[1]}))
    ends = [lo, hi, *(r for r in sp.Poly(along.diff(t), t).real_roots() if lo < r < hi)]
    highest = max(along.xreplace({t: s}) for s in ends)
    if highest >= 0:
        raise AssertionError("the printed k is expected to be imaginary along the line")
    start = _printed("3.3 P1")
    at_p1 = {l1: 1, l2: 1, x: start[0], y: start[1]}
    return Verdict(
        "mismatch", sp.sqrt(radicand), sp.factor(sp.expand(printed**2 - radicand)),
        "The printed k = sqrt((x^2 + y^2 + l1^2 - l2^2)^2 - 2[(x^2 + y^2)^2 + l1^4 - l2^4]) has the "
        "wrong sign on l2^2 and on l2^4. In (a) and (b) k must be 2 l1 l2 |sin(theta2)|, whose "
        "square follows from the law of cosines X^2 + Y^2 = l1^2 + l2^2 + 2 l1 l2 cos(theta2) (the "
        "reach condition of derive.kinematics.ik.planar_ik): k^2 = 4 l1^2 l2^2 - (x^2 + y^2 - l1^2 - l2^2)^2 "
        "= (x^2 + y^2 + l1^2 + l2^2)^2 - 2[(x^2 + y^2)^2 + l1^4 + l2^4] (exact). The printed "
        "radicand minus the correct one is 4 l2^2 (l2^2 - l1^2 - x^2 - y^2) (the difference shown), "
        f"not zero: at P1 = (1.2, 1.5) with l1 = l2 = 1 m the printed radicand is "
        f"{float(printed.xreplace(at_p1)**2):.4f} and the correct one {float(radicand.xreplace(at_p1)):.4f}.",
        "As printed, k is imaginary at every point of the straight line of 3.3 a) (with "
        f"l1 = l2 = 1 m the printed radicand is at most {float(highest):.3f} for 0 <= t <= 2.4 s), "
        "so the thesis's program, whose angles agree with the reference, cannot have used it; "
        "(b) holds with the corrected k, and so does (a) once corrected as described there.",
        "witness")


def _jacobian_verdict(entry: dict) -> Verdict:
    printed = printed_value(entry)
    derived = _jacobian()
    q1, q2 = _arm().q
    if (derived - _position().jacobian([q1, q2])).applyfunc(sp.expand) != sp.zeros(2):
        raise AssertionError("the engine's Jacobian is expected to be d(X, Y)/d(theta1, theta2)")
    printed_det = l1 * l2 * sp.sin(2 * q1 + q2) + l2**2 * sp.sin(2 * q1 + 2 * q2)
    if not (compare(printed.det(), printed_det).equal and compare(derived.det(), l1 * l2 * sp.sin(q2)).equal):
        raise AssertionError("unexpected Jacobian determinants")
    if not compare(printed[:, 0].col_join(printed[0:1, 1]), derived[:, 0].col_join(derived[0:1, 1])).equal:
        raise AssertionError("only J(2,2) is expected to be wrong")
    return verdict_of(
        compare(printed, derived), derived,
        "The entry J(2,2) is printed -l2 cos(theta1 + theta2); the derivative of the printed direct "
        "model Y = l1 sin(theta1) + l2 sin(theta1 + theta2) with respect to theta2 is "
        "+l2 cos(theta1 + theta2), as the engine's geometric Jacobian also gives. The other three "
        "entries are right.",
        "With the printed matrix, q_dot = J^-1 X_dot gives wrong joint velocities (its determinant "
        "is l1 l2 sin(2 theta1 + theta2) + l2^2 sin(2 theta1 + 2 theta2) instead of "
        "l1 l2 sin(theta2)); the velocity and acceleration relations that follow hold with the "
        "correct J, and figures 3.7 and 3.8 cannot be checked from the text.")


# --- the trajectories of 3.3 a) and 3.4 ------------------------------------------------------

def _uniform_line() -> sp.Matrix:
    """Uniform straight-line motion from the printed P1 to the printed P2 over the printed range of t."""
    lo, hi = _range()
    start, end = _printed("3.3 P1"), _printed("3.3 P2")
    return start + (end - start) * (t - lo) / (hi - lo)


def _time_at(x_value) -> sp.Expr:
    """The time at which the printed x(t) of 3.3 a) takes the value x_value."""
    times = sp.solve(_line()[0] - x_value, t)
    if len(times) != 1:
        raise AssertionError("the printed x(t) of 3.3 a) is expected to be linear in t")
    return times[0]


def _travel_time() -> sp.Expr:
    """The time the printed x(t) of 3.3 a) takes from the printed P1 to the printed P2 of application 1."""
    return _time_at(_printed("3.4 app1 P2")[0]) - _time_at(_printed("3.4 app1 P1")[0])


def _point_check(when: Callable[[], sp.Expr], note: str) -> Check:
    """A printed end point of the straight line against the printed motion of 3.3 a) at time when()."""
    def check(entry: dict) -> Verdict:
        at = when()
        derived = _line().xreplace({t: at})
        cmp = compare(printed_value(entry), derived)
        if cmp.equal and not _reached(tuple(derived)):
            raise AssertionError(f"the arm cannot reach {list(derived)}")
        return verdict_of(cmp, derived, f"The printed point is not where the printed motion x(t), y(t) "
                                        f"of 3.3 a) puts the tool at t = {at} s.", match_note=note)
    return check


def _time_range(entry: dict) -> Verdict:
    """The printed range of t against the times at which the printed x(t) is at P1 and at P2."""
    lo, hi = _bounds(entry)
    derived = sp.Matrix([_time_at(_printed(f"3.3 {p}")[0]) for p in ("P1", "P2")])
    cmp = compare(sp.Matrix([lo, hi]), derived)
    if cmp.equal and not _reachable_along(_line(), lo, hi):
        raise AssertionError("every point of the straight line is expected to be reachable")
    return verdict_of(cmp, derived,
                      "The printed range of t is not the interval in which the printed x(t) runs from the "
                      "printed P1 to the printed P2.",
                      match_note="The printed x = 1.2 - t is at P1 (x = 1.2) at t = 0 and at P2 (x = -1.2) "
                                 "at t = 2.4 s, the ends of the printed range; the engine's reach condition "
                                 "1 - c2^2 stays positive on the whole interval (exact, with l1 = l2 = 1 m: "
                                 "no root for 0 <= t <= 2.4), so every point of the line is reachable.")


def _acceleration(entry: dict) -> Verdict:
    derived = _line().diff(t, 2)
    start, end = _printed("3.4 app1 P1")[0], _printed("3.4 app1 P2")[0]
    late = max(float(r) for r in sp.solve(start - t - t**2 / 2 - end, t))
    return verdict_of(
        compare(printed_value(entry), derived), derived,
        "The printed tool acceleration a = (-1, 0) contradicts the motion it comes with: the "
        "straight line x = 1.2 - t, y = 1.5 of 3.3 a) (velocity V = (-1, 0), P1 to P2 in 2.4 s) is "
        "traversed at constant velocity, so its acceleration, the second time derivative, is "
        "(0, 0). A constant acceleration (-1, 0) with the initial velocity (-1, 0) would bring the "
        f"tool to x = -1.2 at t = {late:.3f} s, not at the printed total time of 2.4 s.",
        "The torques of figure 3.12 are computed from the kinematic results of figures 3.6 to "
        "3.8, which come from x = 1.2 - t, i.e. with zero tool acceleration; the printed "
        "a = (-1, 0) is most likely a slip, and no printed result depends on it.")


CIRCLE_POINTS = ((-1, 0), (-sp.Rational(3, 5), sp.Rational(4, 5)), (0, 1), (1, 0))


def _boundary_rows() -> list:
    """The two printed boundary rows {t, x, y} of application 2."""
    return [_printed(f"3.4 app2 boundary t={when}") for when in ("0", "2.4")]


def _radius(entry: dict) -> Verdict:
    _, printed = printed_value(entry)
    distances = sp.Matrix([sp.sqrt(row["x"]**2 + row["y"]**2) for row in _boundary_rows()])  # from O
    if not all(_reached(p) for p in CIRCLE_POINTS):
        raise AssertionError("the circle of radius 1 about O is expected to be in the workspace")
    return verdict_of(compare(sp.Matrix([printed, printed]), distances), distances[0],
                      f"The printed radius is not the distance of the printed boundary points from the "
                      f"centre O(0, 0), which is {distances[0]} and {distances[1]}.",
                      match_note="The radius is input data; the boundary rows, printed separately, put "
                                 "the ends of the half circle at (-1, 0) and (1, 0), both at distance 1 "
                                 "from the centre O(0, 0), and the circle of radius 1 is in the workspace "
                                 "of the arm with l1 = l2 = 1 m (fk(ik(p)) = p exactly on both branches "
                                 "at points of the circle).")


def _circle_equation(entry: dict) -> Verdict:
    lhs, rhs = printed_value(entry)
    r, phi = symbol("r"), sp.Symbol("phi", real=True)
    on_circle = {x: r * sp.cos(phi), y: r * sp.sin(phi)}
    return verdict_of(compare(lhs.xreplace(on_circle), rhs.xreplace(on_circle)), rhs,
                      "The printed equation is not that of the circle about O.",
                      match_note="Every point (r cos phi, r sin phi) of the circle of centre O(0, 0) "
                                 "and radius r satisfies it (exact).")


def _circle_x() -> sp.Expr:
    """x = a t + b through the two printed boundary rows, solved for a and b."""
    a, b = sp.symbols("a b")
    sol = sp.solve([a * row["t"] + b - row["x"] for row in _boundary_rows()], [a, b], dict=True)
    if len(sol) != 1:
        raise AssertionError("the boundary rows are expected to fix a and b")
    return sol[0][a] * t + sol[0][b]


def _x_linear(entry: dict) -> Verdict:
    """The printed form of x, fitted to the printed boundary rows, against the printed x(t)."""
    lhs, rhs = printed_value(entry, TIME)
    coefficients, printed_x = rhs.free_symbols - {t}, _printed("3.4 app2 x(t)")
    fits = sp.solve([rhs.xreplace({t: row["t"]}) - row["x"] for row in _boundary_rows()],
                    sorted(coefficients, key=str), dict=True)
    unique = len(fits) == 1 and set(fits[0]) == coefficients and all(v.is_number for v in fits[0].values())
    form = rhs.xreplace(fits[0]) if len(fits) == 1 else rhs
    problems = [text for failed, text in (
        (lhs != x, f"its left-hand side is {lhs}, not x"),
        (not (rhs.is_polynomial(t) and sp.degree(rhs, t) == 1), f"{rhs} is not linear in t"),
        (not unique, "the two boundary rows do not fix its coefficients uniquely"),
        (not compare(form, printed_x).equal,
         f"fitted to the boundary rows it gives x = {form}, not the printed x = {printed_x}"),
    ) if failed]
    if problems:
        return Verdict("mismatch", _circle_x(), explanation="The printed assumption on x does not hold: "
                       + "; ".join(problems) + ".", method="claim")
    return Verdict("match", form, method="claim",
                   explanation="An assumption of the thesis: x linear in t; the two boundary rows fix its "
                               "coefficients uniquely (a = 1/1.2, b = -1), which gives the printed "
                               "x = t/1.2 - 1.")


def _upper_circle(at_x) -> sp.Expr:
    """y >= 0 on the printed circle x^2 + y^2 = r^2 (with the printed r) at x = at_x."""
    lhs, rhs = printed_value(entry_by_id("3.4 app2 circle"), {"r": _printed("3.4 app2 r")})
    (upper,) = [root for root in sp.solve(lhs - rhs, y) if root.xreplace({x: 0}).is_positive]
    return sp.sqrt(sp.expand((upper**2).xreplace({x: at_x})))


def _half_circle() -> sp.Matrix:
    """The half circle y >= 0 traversed with the printed x = t/1.2 - 1."""
    along = _printed("3.4 app2 x(t)")
    return sp.Matrix([along, _upper_circle(along)])


def _boundary(entry: dict) -> Verdict:
    printed = printed_value(entry)
    at = printed["t"]
    along = _printed("3.4 app2 x(t)").xreplace({t: at})
    derived = {"t": at, "x": along, "y": _upper_circle(along)}
    return verdict_of(compare(sp.Matrix([printed["x"], printed["y"]]), sp.Matrix([along, derived["y"]])),
                      derived, "The boundary row is not where the printed x = t/1.2 - 1 and the printed "
                               "circle put the tool at the printed time.",
                      match_note="A boundary condition (input data, from which the thesis solves x(t)); "
                                 "the printed x = t/1.2 - 1 gives this x at the printed time, and the "
                                 "printed circle x^2 + y^2 = r^2 with r = 1 this y (the thesis writes 2,4 "
                                 "with a decimal comma).")


def _ends(parabola: sp.Expr) -> str:
    """The half circle and the parabola at t -> 0+ and t -> 2.4-, verified, as a sentence.

    The half circle's dy/dt and joint rates and accelerations are unbounded there while the
    Jacobian is regular; the parabola's joint rates there are finite.
    """
    path, u = _half_circle(), sp.Symbol("u", positive=True)
    unit = {l1: 1, l2: 1}
    theta, reach = ik.planar_ik(substitute(_arm(), unit), path[0], path[1], "elbow_down")
    if sp.expand(reach) != sp.Rational(3, 4):  # 1 - c2^2 with c2 = -1/2 on the unit circle about O
        raise AssertionError("s2^2 is expected to be 3/4 along the half circle")
    rate = sp.cancel(sp.expand(theta[0].diff(t)))  # theta2 is constant: theta1 carries the motion
    start, end = (row["t"] for row in _boundary_rows())
    near = {start: start + u, end: end - u}  # each end, approached from inside the motion
    for f, signs in ((path[1].diff(t), (1, -1)), (rate, (-1, -1)), (rate.diff(t), (1, -1))):
        if [sp.limit(f.xreplace({t: a}), u, 0) for a in near.values()] != [s * sp.oo for s in signs]:
            raise AssertionError(f"{f} is expected to be unbounded at both ends")
    rates = []
    for when in near:
        J = _jacobian().xreplace({**unit, **dict(zip(_arm().q, theta.xreplace({t: when})))})
        if sp.simplify(J.det()) != sp.sqrt(3) / 2:
            raise AssertionError("the Jacobian is expected to be regular at the ends of the half circle")
        speed = sp.Matrix([path[0], parabola]).diff(t).xreplace({t: when})
        rates.append(", ".join(f"{float(v):.3f}" for v in sp.simplify(J.LUsolve(speed))))
    return (
        "With the stated x = t/1.2 - 1 the true half circle y = sqrt(t/0.6 - t^2/1.44) has "
        "dy/dt -> +oo as t -> 0+ and -> -oo as t -> 2.4- (SymPy limits), while the Jacobian is "
        "regular there: on the circle of radius 1 about O the engine's reach condition gives "
        "1 - c2^2 = 3/4 exactly, so |s2| = sqrt(3)/2 and theta2 is constant, and the engine's J has "
        "det J = l1 l2 s2 = sqrt(3)/2 at both ends. Along the half circle the engine's inverse "
        "kinematics gives theta1dot -> -oo at both ends and theta1ddot -> +oo as t -> 0+, -oo as "
        "t -> 2.4- (limits, l1 = l2 = 1 m), so the joint rates and accelerations are unbounded at "
        "both ends, and so are the torques (with theta2 constant, tau1 is M11 theta1ddot plus "
        "gravity, with M11 > 0). The parabola has the finite "
        f"slopes dy/dt = {parabola.diff(t).xreplace({t: start})} and "
        f"{parabola.diff(t).xreplace({t: end})} at the ends, through the same regular configurations, "
        f"so its joint rates q_dot = J^-1 X_dot there are finite: ({rates[0]}) and ({rates[1]}) rad/s. "
        "Finite curves in figures 3.15 to 3.17 therefore point to the parabola having been used.")


def _circle_y(entry: dict) -> Verdict:
    _, printed = printed_value(entry, TIME)
    path = _half_circle()
    sample = sp.Rational(3, 5)
    cmp = compare(printed.xreplace({t: sample}), path[1].xreplace({t: sample}))
    if sp.expand(printed - (1 - path[0]**2)) != 0 or cmp.equal:
        raise AssertionError("the printed y of 3.4 is expected to be 1 - x^2")
    return Verdict(
        "mismatch", path[1], sp.expand(printed) - path[1],
        "The printed y = -t^2/1.44 + t/0.6 is y^2, not y: on the circle x^2 + y^2 = 1 with "
        "x = t/1.2 - 1 one has y^2 = 1 - x^2 = t/0.6 - t^2/1.44 (exact), so the half circle is "
        "y = sqrt(t/0.6 - t^2/1.44). The printed y equals 1 - x^2 identically, i.e. it describes "
        "the parabola y = 1 - x^2, which meets the circle only at t = 0, 1.2 and 2.4 s; at t = 0.6 s "
        "(x = -0.5) it gives y = 0.75 instead of sqrt(0.75) = 0.866.",
        "The boundary conditions still hold (y = 0 at t = 0 and 2.4 s), which is why the slip does "
        "not show there. If the program used the printed y, the joint trajectories and torques of "
        "figures 3.14 to 3.17 are those of the parabola y = 1 - x^2 and not of the half circle of "
        "figure 3.13. " + _ends(printed),
        "witness")


# --- parameter values of 3.3 b) ------------------------------------------------------------

def _value_check(name: str, note: str) -> Check:
    """A printed parameter value against the named value of siciliano_planar2."""
    return expect(lambda: loader.load("siciliano_planar2").value_map()[symbol(name)], note=note)


def _equal_motor_inertias(entry: dict) -> Verdict:
    """The printed relation, solved for I_m1, against the ratio of Siciliano's rotor inertias."""
    lhs, rhs = printed_value(entry)
    values = loader.load("siciliano_planar2").value_map()
    first, second = symbol("I_m1"), symbol("I_m2")
    inertia = values[symbol("Im1")]
    derived = inertia / values[symbol("Im2")] * second  # I_m1 in terms of I_m2
    solved = sp.solve(lhs - rhs, first)
    if len(solved) == 1 and compare(solved[0], derived).equal:
        return Verdict("match", inertia, method="model",
                       explanation=f"Siciliano's two rotor inertias are equal (I_m1 = I_m2 = "
                                   f"{float(inertia):g} kg m^2); the thesis states only their equality "
                                   "and prints no value, which Siciliano 7.3.2 supplies.")
    return Verdict("mismatch", inertia, method="model",
                   explanation=f"The printed relation {lhs} = {rhs} gives I_m1 = "
                               f"{' or '.join(map(str, solved)) or 'any value'}, but Siciliano's two "
                               f"rotor inertias are equal (I_m1 = I_m2 = {float(inertia):g} kg m^2).")


# --- the checks ------------------------------------------------------------------------------

_ARM_NOTE = ("The thesis's l1, l2 are the link lengths (the model's L1, L2); X, Y the tool point "
             "of the forward model.")
_SICILIANO = ("In 3.3 b) the thesis adopts Siciliano's names: a_i are the link lengths (the "
              "model's L_i) and l_i the distances of the centres of mass from the joints (the "
              "model's a_i); in 3.2 and 3.3 a) the same letters meant other lengths.")

CHECKS: dict[str, Check] = {
    "3.3 a) l1": _value_check("L1", "The link length of Siciliano's arm (a_1 = 1 m), the same "
                                    "mechanism as in 3.3 b); the straight line and the half circle "
                                    "are reachable with it."),
    "3.3 a) l2": _value_check("L2", "The link length of Siciliano's arm (a_2 = 1 m)."),
    "3.3 P1": claim(_point_check(lambda: _range()[0],
                                 "Input data of the example; the printed motion x = 1.2 - t, y = 1.5 is "
                                 "there at the start t = 0 of the printed range 0 <= t <= 2.4 s, and "
                                 "fk(ik(P1)) = P1 exactly on both elbow branches.")),
    "3.3 P2": claim(_point_check(lambda: _range()[1],
                                 "Input data of the example; the printed motion is there at the end "
                                 "t = 2.4 s of the printed range, and fk(ik(P2)) = P2 exactly on both "
                                 "elbow branches.")),
    "3.3 direct model": expect(_position, note=_ARM_NOTE),
    "3.3 X^2+Y^2": identity(lambda: {"X": _position()[0], "Y": _position()[1]},
                            note="With X, Y the engine's forward model (the law of cosines)."),
    "3.3 (a)": claim(_theta1_check),
    "3.3 (b)": claim(_ik_claim(
        1, _theta2,
        note="With k at its correct value (see 3.3 k): the upper sign is the elbow_down branch "
             "(theta2 > 0) of derive.kinematics.ik.planar_ik and the lower sign elbow_up; both agree at every "
             "sample configuration, and fk of the engine's angles returns (x, y).")),
    "3.3 k": claim(_k_verdict),
    "3.3 x(t)": expect(lambda: _uniform_line()[0], TIME,
                       explanation="The printed x(t) is not the uniform motion from the printed P1 to "
                                   "the printed P2 over the printed range of t.",
                       note="Uniform motion from the printed P1 to the printed P2 over the printed "
                            "0 <= t <= 2.4 s (speed 1 m/s)."),
    "3.3 y(t)": expect(lambda: _uniform_line()[1], TIME,
                       explanation="The printed y(t) is not the uniform motion from the printed P1 to "
                                   "the printed P2 over the printed range of t.",
                       note="P1 and P2 both have y = 1.5."),
    "3.3 t range": claim(_time_range),
    "3.3 J": claim(_jacobian_verdict),
    "3.3 qdot": _motion_identity("With J the correct Jacobian (the engine's) and Xdot the time "
                                 "derivative of the forward model, away from the singularity "
                                 "sin(theta2) = 0."),
    "3.3 Xddot": _motion_identity("Xddot and Jdot are the time derivatives of the forward model and "
                                  "of the engine's J along theta(t)."),
    "3.3 qddot": _motion_identity("With the correct J, away from the singularity sin(theta2) = 0."),
    "3.3 b) a1": _value_check("L1", _SICILIANO),
    "3.3 b) a2": _value_check("L2", _SICILIANO),
    "3.3 b) l1": _value_check("a1", _SICILIANO),
    "3.3 b) l2": _value_check("a2", _SICILIANO),
    "3.3 b) m_l1": _value_check("m1", "Siciliano's link mass m_l1."),
    "3.3 b) m_l2": _value_check("m2", "Siciliano's link mass m_l2."),
    "3.3 b) I_l1": _value_check("Izz1", "Siciliano's link inertia about the axis through the centre "
                                        "of mass."),
    "3.3 b) I_l2": _value_check("Izz2", "Siciliano's link inertia about the axis through the centre "
                                        "of mass."),
    "3.3 b) k_r1": _value_check("kr1", "Siciliano's gear ratio."),
    "3.3 b) k_r2": _value_check("kr2", "Siciliano's gear ratio."),
    "3.3 b) m_m1": _value_check("mm1", "Siciliano's motor mass."),
    "3.3 b) m_m2": _value_check("mm2", "Siciliano's motor mass."),
    "3.3 b) I_m": claim(_equal_motor_inertias),
    "3.4 app1 V": expect(lambda: _line().diff(t),
                         explanation="The printed V is not the time derivative of the printed motion "
                                     "x(t), y(t) of 3.3 a).",
                         note="The time derivative of the printed motion x = 1.2 - t, y = 1.5 of 3.3 a)."),
    "3.4 app1 a": claim(_acceleration),
    "3.4 app1 t": expect(_travel_time, TIME,
                         explanation="The printed total time is not the time the printed x(t) of "
                                     "3.3 a) takes from the printed P1 to the printed P2.",
                         note="Input data of application 1; the printed x = 1.2 - t of 3.3 a) takes "
                              "this time from the printed P1 (t = 0) to the printed P2."),
    "3.4 app1 P1": claim(_point_check(lambda: sp.Integer(0),
                                      "The same start point as in 3.3 a): the printed motion "
                                      "x = 1.2 - t, y = 1.5 is there at t = 0, the start of the "
                                      "printed total time.")),
    "3.4 app1 P2": claim(_point_check(lambda: _printed("3.4 app1 t"),
                                      "The same end point as in 3.3 a): the printed motion is there "
                                      "at the printed total time t = 2.4 s.")),
    "3.4 app2 r": claim(_radius),
    "3.4 app2 circle": claim(_circle_equation),
    "3.4 app2 x linear": claim(_x_linear),
    "3.4 app2 boundary t=0": claim(_boundary),
    "3.4 app2 boundary t=2.4": claim(_boundary),
    "3.4 app2 x(t)": expect(_circle_x, TIME,
                            explanation="The printed x(t) is not the linear function of t through the "
                                        "two printed boundary rows.",
                            note="x = a t + b solved from the two printed boundary rows."),
    "3.4 app2 y(t)": claim(_circle_y),
}
