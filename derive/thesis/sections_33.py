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

The words of the verdicts (notes, errata, remarks) are data: ``sections_33.toml``
beside this module, filled with the values these checks compute (:mod:`derive.thesis.prose`).
"""

from __future__ import annotations

import math
import re
from typing import Callable

import mpmath
import sympy as sp

from derive import kinematics
from derive.algebra.exact import substitute
from derive.algebra.expr import symbol
from derive.kinematics import ik
from derive.models import loader
from derive.thesis import prose
from derive.thesis.algebra import NotationError, evaluate
from derive.thesis.check import (Check, Verdict, claim, compare, entry_by_id, expect, identity, printed_value,
                    verdict_of)
from derive.thesis.shared import per_run

PROSE = prose.load(__name__)

l1, l2, x, y, k, pm, t = (symbol(n) for n in ("l1", "l2", "x", "y", "k", "pm", "t"))
NAMES = (l1, l2, x, y, k, pm)  # the arguments of a printed inverse-kinematics relation

TIME = {"t": t}  # t is the time here, not the translation call of 2.1.2
RANGE = re.compile(r"\s*(.+?)\s*<=\s*t\s*<=\s*(.+?)\s*s\s*")  # a printed "lo <= t <= hi s"

# Sample configurations (l1, l2, theta1, |theta2|) for the inverse kinematics; the
# elbow_down branch takes theta2 > 0, elbow_up theta2 < 0.
CONFIGURATIONS = ((1, 1, 0.3, 1.1), (1, 1, 2.2, 0.4), (0.7, 1.3, -1.9, 2.5), (1.4, 0.6, 0.8, 1.7),
                  (1.1, 0.9, -0.4, 0.2), (0.5, 1.6, 2.9, 2.8), (1.3, 1.2, -2.7, 0.9), (0.8, 0.8, 1.4, 3.0))
BRANCH_SIGN = {"elbow_down": 1, "elbow_up": -1}  # the thesis's upper / lower sign of (b)
SIGN_NAME = {1: "upper", -1: "lower"}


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


def _motion_identity() -> Check:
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
        return verdict_of(cmp, lhs)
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
    """k = sqrt of the correct radicand: 2 l1 l2 |sin theta2| (m^2)."""
    return sp.sqrt(_k_radicand())


def _theta1() -> sp.Expr:
    """The relation (a) as the law of cosines gives it: the sign opposite to that of (b)."""
    return sp.atan2(y, x) - pm * sp.atan2(k, x**2 + y**2 + l1**2 - l2**2)


def _theta2() -> sp.Expr:
    """The relation (b): theta2 = +-atan2(k, x^2 + y^2 - l1^2 - l2^2), pm the thesis's sign (rad)."""
    return pm * sp.atan2(k, x**2 + y**2 - l1**2 - l2**2)


def _angle_gap(a, b) -> float:
    """|a - b| modulo 2 pi, in [0, pi] (rad)."""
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


def _ik_claim(index: int, correct) -> Check:
    """Angle `index` of the printed relation (with k = its correct value) against the angles
    that reach (x, y) on both branches; a mismatch is shown at P1 with l1 = l2 = 1.

    A mismatch's texts name ``${witness}`` (the sentence at P1), ``${misses}`` and ``${samples}``.
    """
    def check(entry: dict) -> Verdict:
        _, printed = printed_value(entry)
        misses, derived = _misses(printed, index), correct()
        if _misses(derived, index):
            raise AssertionError(f"the corrected relation for theta{index + 1} misses samples")
        if not misses:
            return Verdict("match", derived, method="numeric")
        values = {"witness": _ik_witness(_numeric(NAMES, printed), index), "misses": misses,
                  "samples": len(_ik_samples())}
        return Verdict("mismatch", derived, printed - derived, method="witness", values=values)
    return check


def _theta1_check(entry: dict) -> Verdict:
    """(a), after making sure that each of its two errors alone already breaks it."""
    half_fixed = (sp.atan2(x, y) - pm * sp.atan2(k, x**2 + y**2 + l1**2 - l2**2),
                  sp.atan2(y, x) + pm * sp.atan2(k, x**2 + y**2 + l1**2 - l2**2))
    if not all(_misses(relation, 0) for relation in half_fixed):
        raise AssertionError("each error of (a) is expected to matter on its own")
    return _ik_claim(0, _theta1)(entry)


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
            parts.append(PROSE.text("IK witness", "branch", sign=SIGN_NAME[sign], branch=branch, angle=index + 1,
                                    printed=float(wrong[index]), theta1=float(theta[0]), theta2=float(theta[1]),
                                    x=float(tool[0]), y=float(tool[1])))
    return PROSE.text("IK witness", "at P1", x=float(px), y=float(py), branches="; ".join(parts))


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


def _k_radicand_check(entry: dict) -> Verdict:
    """k of (a), (b): its printed radicand against (2 l1 l2 sin theta2)^2 from the law of cosines (m^4)."""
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
    values = {"printed_at_p1": float(printed.xreplace(at_p1)**2), "correct_at_p1": float(radicand.xreplace(at_p1)),
              "highest": float(highest)}
    return Verdict("mismatch", sp.sqrt(radicand), sp.factor(sp.expand(printed**2 - radicand)), method="witness",
                   values=values)


def _jacobian_check(entry: dict) -> Verdict:
    """The printed 2x2 J = d(X, Y)/d(theta1, theta2) (m/rad) against the engine's geometric Jacobian."""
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
    return verdict_of(compare(printed, derived), derived)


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


def _point_check(when: Callable[[], sp.Expr]) -> Check:
    """A printed end point of the straight line against the printed motion of 3.3 a) at time when().

    The entry's texts name that time ``${time}``.
    """
    def check(entry: dict) -> Verdict:
        at = when()
        derived = _line().xreplace({t: at})
        cmp = compare(printed_value(entry), derived)
        if cmp.equal and not _reached(tuple(derived)):
            raise AssertionError(f"the arm cannot reach {list(derived)}")
        return verdict_of(cmp, derived, {"time": at})
    return check


def _time_range(entry: dict) -> Verdict:
    """The printed range of t against the times at which the printed x(t) is at P1 and at P2."""
    lo, hi = _bounds(entry)
    derived = sp.Matrix([_time_at(_printed(f"3.3 {p}")[0]) for p in ("P1", "P2")])
    cmp = compare(sp.Matrix([lo, hi]), derived)
    if cmp.equal and not _reachable_along(_line(), lo, hi):
        raise AssertionError("every point of the straight line is expected to be reachable")
    return verdict_of(cmp, derived)


def _acceleration(entry: dict) -> Verdict:
    """3.4, application 1: the printed tool acceleration a (m/s^2) against the second derivative of x(t), y(t)."""
    derived = _line().diff(t, 2)
    start, end = _printed("3.4 app1 P1")[0], _printed("3.4 app1 P2")[0]
    late = max(float(r) for r in sp.solve(start - t - t**2 / 2 - end, t))
    return verdict_of(compare(printed_value(entry), derived), derived, {"late": late})


CIRCLE_POINTS = ((-1, 0), (-sp.Rational(3, 5), sp.Rational(4, 5)), (0, 1), (1, 0))


def _boundary_rows() -> list:
    """The two printed boundary rows {t, x, y} of application 2."""
    return [_printed(f"3.4 app2 boundary t={when}") for when in ("0", "2.4")]


def _radius(entry: dict) -> Verdict:
    """3.4, application 2: the printed radius r (m) against the distances of the boundary points from O."""
    _, printed = printed_value(entry)
    distances = sp.Matrix([sp.sqrt(row["x"]**2 + row["y"]**2) for row in _boundary_rows()])  # from O
    if not all(_reached(p) for p in CIRCLE_POINTS):
        raise AssertionError("the circle of radius 1 about O is expected to be in the workspace")
    return verdict_of(compare(sp.Matrix([printed, printed]), distances), distances[0],
                      {"first": distances[0], "second": distances[1]})


def _circle_equation(entry: dict) -> Verdict:
    """3.4, application 2: the printed circle equation against the points (r cos phi, r sin phi)."""
    lhs, rhs = printed_value(entry)
    r, phi = symbol("r"), sp.Symbol("phi", real=True)
    on_circle = {x: r * sp.cos(phi), y: r * sp.sin(phi)}
    return verdict_of(compare(lhs.xreplace(on_circle), rhs.xreplace(on_circle)), rhs)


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
    problems = [PROSE.text("x linear", key, **values) for failed, key, values in (
        (lhs != x, "left-hand side", {"lhs": lhs}),
        (not (rhs.is_polynomial(t) and sp.degree(rhs, t) == 1), "not linear", {"rhs": rhs}),
        (not unique, "not unique", {}),
        (not compare(form, printed_x).equal, "other fit", {"fitted": form, "printed": printed_x}),
    ) if failed]
    values = {"problems": "; ".join(problems)}
    if problems:
        return Verdict("mismatch", _circle_x(), method="claim", values=values)
    return Verdict("match", form, method="claim", values=values)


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
    """3.4, application 2: a printed boundary row {t, x, y} against x(t) and the printed circle at t (s, m)."""
    printed = printed_value(entry)
    at = printed["t"]
    along = _printed("3.4 app2 x(t)").xreplace({t: at})
    derived = {"t": at, "x": along, "y": _upper_circle(along)}
    return verdict_of(compare(sp.Matrix([printed["x"], printed["y"]]), sp.Matrix([along, derived["y"]])),
                      derived)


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
    slope = parabola.diff(t)
    return PROSE.text("half circle", "ends", slope_start=slope.xreplace({t: start}), slope_end=slope.xreplace({t: end}),
                      rates_start=rates[0], rates_end=rates[1])


def _circle_y(entry: dict) -> Verdict:
    """3.4, application 2: the printed y(t) against the half circle y = sqrt(r^2 - x^2) along x(t) (m)."""
    _, printed = printed_value(entry, TIME)
    path = _half_circle()
    sample = sp.Rational(3, 5)
    cmp = compare(printed.xreplace({t: sample}), path[1].xreplace({t: sample}))
    if sp.expand(printed - (1 - path[0]**2)) != 0 or cmp.equal:
        raise AssertionError("the printed y of 3.4 is expected to be 1 - x^2")
    return Verdict("mismatch", path[1], sp.expand(printed) - path[1], method="witness",
                   values={"ends": _ends(printed)})


# --- parameter values of 3.3 b) ------------------------------------------------------------

def _value_check(name: str) -> Check:
    """A printed parameter value against the named value of siciliano_planar2."""
    return expect(lambda: loader.load("siciliano_planar2").value_map()[symbol(name)])


def _equal_motor_inertias(entry: dict) -> Verdict:
    """The printed relation, solved for I_m1, against the ratio of Siciliano's rotor inertias."""
    lhs, rhs = printed_value(entry)
    values = loader.load("siciliano_planar2").value_map()
    first, second = symbol("I_m1"), symbol("I_m2")
    inertia = values[symbol("Im1")]
    derived = inertia / values[symbol("Im2")] * second  # I_m1 in terms of I_m2
    solved = sp.solve(lhs - rhs, first)
    values = {"inertia": float(inertia), "lhs": lhs, "rhs": rhs,
              "solutions": " or ".join(map(str, solved)) or PROSE.text("motor inertias", "any value")}
    if len(solved) == 1 and compare(solved[0], derived).equal:
        return Verdict("match", inertia, method="model", values=values)
    return Verdict("mismatch", inertia, method="model", values=values)


# --- the checks ------------------------------------------------------------------------------


CHECKS: dict[str, Check] = {
    "3.3 a) l1": _value_check("L1"),
    "3.3 a) l2": _value_check("L2"),
    "3.3 P1": claim(_point_check(lambda: _range()[0])),
    "3.3 P2": claim(_point_check(lambda: _range()[1])),
    "3.3 direct model": expect(_position),
    "3.3 X^2+Y^2": identity(lambda: {"X": _position()[0], "Y": _position()[1]}),
    "3.3 (a)": claim(_theta1_check),
    "3.3 (b)": claim(_ik_claim(1, _theta2)),
    "3.3 k": claim(_k_radicand_check),
    "3.3 x(t)": expect(lambda: _uniform_line()[0], TIME),
    "3.3 y(t)": expect(lambda: _uniform_line()[1], TIME),
    "3.3 t range": claim(_time_range),
    "3.3 J": claim(_jacobian_check),
    "3.3 qdot": _motion_identity(),
    "3.3 Xddot": _motion_identity(),
    "3.3 qddot": _motion_identity(),
    "3.3 b) a1": _value_check("L1"),
    "3.3 b) a2": _value_check("L2"),
    "3.3 b) l1": _value_check("a1"),
    "3.3 b) l2": _value_check("a2"),
    "3.3 b) m_l1": _value_check("m1"),
    "3.3 b) m_l2": _value_check("m2"),
    "3.3 b) I_l1": _value_check("Izz1"),
    "3.3 b) I_l2": _value_check("Izz2"),
    "3.3 b) k_r1": _value_check("kr1"),
    "3.3 b) k_r2": _value_check("kr2"),
    "3.3 b) m_m1": _value_check("mm1"),
    "3.3 b) m_m2": _value_check("mm2"),
    "3.3 b) I_m": claim(_equal_motor_inertias),
    "3.4 app1 V": expect(lambda: _line().diff(t)),
    "3.4 app1 a": claim(_acceleration),
    "3.4 app1 t": expect(_travel_time, TIME),
    "3.4 app1 P1": claim(_point_check(lambda: sp.Integer(0))),
    "3.4 app1 P2": claim(_point_check(lambda: _printed("3.4 app1 t"))),
    "3.4 app2 r": claim(_radius),
    "3.4 app2 circle": claim(_circle_equation),
    "3.4 app2 x linear": claim(_x_linear),
    "3.4 app2 boundary t=0": claim(_boundary),
    "3.4 app2 boundary t=2.4": claim(_boundary),
    "3.4 app2 x(t)": expect(_circle_x, TIME),
    "3.4 app2 y(t)": claim(_circle_y),
}
