"""Checks of thesis 3.1.1 (the lengths), tables 3.1 and 3.2, 3.1.2 (Euler / conjugation method Ke),
3.1.3 (Lie-group method KL) and 3.1.5 (the methods compared).

The PUMA-like arm is ``thesis_puma``: its joints carry both printed tables, table
3.1 (axis and point in the base frame) and table 3.2 (local frames).  Ke and KL
entries are compared with the engine's ``kinematics.Ke`` / ``kinematics.Kl``
(exact proofs over trig polynomials).  The two tables are checked against each
other through the engine's frames: a row of table 3.1 must name the axis line
that table 3.2's frames put there, and the other way round.

The words of the verdicts (notes, errata, remarks) are data: ``sections_31.toml``
beside this module, filled with the values these checks compute (:mod:`derive.thesis.prose`).
"""

from __future__ import annotations


import sympy as sp

from derive import kinematics as kin
from derive.algebra import geometry as geo
from derive.algebra.expr import symbol
from derive.models.loader import load
from derive.thesis import prose
from derive.thesis.algebra import NotationError, axis_env, compare, evaluate
from derive.thesis.check import Verdict, claim, entry_by_id, expect, identity, not_checkable, printed_value, verdict_of
from derive.thesis.shared import per_run

PROSE = prose.load(__name__)

EXAMPLE = (sp.pi / 2, sp.pi / 2, 0, -sp.pi / 2, sp.pi / 2, sp.pi / 2)


@per_run
def model():
    """The PUMA-like arm of 3.1 (model thesis_puma): tables 3.1 and 3.2 on its joints."""
    return load("thesis_puma")


@per_run
def Ke() -> sp.Matrix:
    """Ke(theta1..theta6) of 3.1.2 (4x4): the product of the conjugated joint transforms (base frame)."""
    return kin.Ke(model())


@per_run
def Kl() -> sp.Matrix:
    """KL(theta1..theta6) of 3.1.3 (4x4): the product of the local joint transforms (Lie-group method)."""
    return kin.Kl(model())


def at_example(M: sp.Matrix) -> sp.Matrix:
    """A matrix at the angles of the worked example, theta = (pi/2, pi/2, 0, -pi/2, pi/2, pi/2)."""
    return M.subs(dict(zip(model().q, EXAMPLE)))


@per_run
def env() -> dict:
    """Axes i, j, k; C1..C6 and S1..S6 (3.1.2: Ci = cos(theta_i)); frame axes i1..k6 of table 3.2."""
    out = axis_env()
    for n, q in enumerate(model().q, start=1):
        out[f"C{n}"], out[f"S{n}"] = sp.cos(q), sp.sin(q)
        for name, axis in zip("ijk", ("i", "j", "k")):
            out[f"{name}{n}"] = out[axis]
    out["Ke"], out["KL"] = Ke(), Kl()
    return out


def K(*angles):
    """K(theta1..theta6) of 3.1.2: the engine's Ke at those angles."""
    if len(angles) != 6:
        raise ValueError("K takes the six joint angles")
    return Ke().subs(dict(zip(model().q, angles)), simultaneous=True)


FUNCTIONS = {"K": (K, 6)}


# --- tables 3.1 and 3.2 against each other -----------------------------------------

@per_run
def home_lines() -> list[tuple[sp.Matrix, sp.Matrix]]:
    """(axis, origin) of every joint frame at q = 0, from table 3.2's local frames."""
    zero = dict.fromkeys(model().q, 0)
    out = []
    for joint, T in zip(model().joints, kin.frames(model())):
        T = T.subs(zero)
        out.append((T[:3, :3] * joint.local.axis, T[:3, 3]))
    return out


def _on_line(point: sp.Matrix, axis: sp.Matrix, origin: sp.Matrix) -> bool:
    """True when ``point`` lies on the line through ``origin`` along ``axis``."""
    return all(sp.expand(x) == 0 for x in (point - origin).cross(axis))


def table_31_row(n: int):
    """Table 3.1, row n + 1: the printed axis v and point t against the joint axis of table 3.2's frames."""
    def check(entry: dict) -> Verdict:
        fields = printed_value(entry, env())
        v = fields["v"]
        t = fields["t"] if isinstance(fields["t"], sp.MatrixBase) else sp.zeros(3, 1)
        axis, origin = home_lines()[n]
        derived = PROSE.text("table rows", "table 3.1", axis=list(axis), origin=list(origin), frame=n + 1)
        if list(v) == list(axis) and _on_line(t, axis, origin):
            return Verdict("match", derived, method="exact")
        raise AssertionError(f"table 3.1 row {n + 1} disagrees with table 3.2: {derived}")
    return check


def table_32_row(n: int):
    """Table 3.2, row n + 1: the printed local axis and offset against the model, and its line against table 3.1."""
    def check(entry: dict) -> Verdict:
        fields = printed_value(entry, env())
        joint = model().joints[n]
        axis, origin = home_lines()[n]
        base = joint.base
        same = (list(fields["v"]) == list(joint.local.axis) and list(fields["t"]) == list(joint.local.xyz)
                and _on_line(sp.Matrix(base.point), axis, origin) and list(base.axis) == list(axis))
        derived = f"axis {list(joint.local.axis)}, origin {list(joint.local.xyz)} in R{n}"
        if same:
            return Verdict("match", derived, method="exact",
                           values={"joint": n + 1, "axis": list(base.axis), "point": list(base.point)})
        raise AssertionError(f"table 3.2 row {n + 1} disagrees with the model or table 3.1: {derived}")
    return check


# --- 3.1.1: the named distances between joint frame axes -------------------------------

@per_run
def home_frames() -> list[sp.Matrix]:
    """The joint frames R1..R6 in R0 at theta = 0 (4x4 each)."""
    zero = dict.fromkeys(model().q, 0)
    return [T.subs(zero) for T in kin.frames(model())]


def axis_distance(a: tuple[int, int], b: tuple[int, int]) -> sp.Expr:
    """Distance between the axis (column) a[1] of frame R_a[0] and b[1] of R_b[0] at theta = 0."""
    (i, m), (j, n) = a, b
    Ta, Tb = home_frames()[i - 1], home_frames()[j - 1]
    u, v, d = Ta[:3, m], Tb[:3, n], Tb[:3, 3] - Ta[:3, 3]
    w = u.cross(v)
    if all(sp.simplify(x) == 0 for x in w):  # parallel lines
        return sp.sqrt(sp.factor(sum(x**2 for x in d.cross(u))))
    return sp.Abs(d.dot(w)) / sp.sqrt(sum(x**2 for x in w))


X_AXIS, Z_AXIS = 0, 2


def distance_check(name: str, a: tuple[int, int], b: tuple[int, int]):
    """3.1.1: the printed length ``name`` against the distance between two frame axes at theta = 0."""
    @claim
    def check(entry: dict) -> Verdict:
        got = sp.simplify(axis_distance(a, b))
        want = sp.Abs(symbol(name))  # lengths are real symbols: a distance is |L|
        axes = f"{'xz'[a[1] // 2]}{a[0]} and {'xz'[b[1] // 2]}{b[0]}"
        if sp.simplify(got - want) != 0:
            raise AssertionError(f"the distance between {axes} is {got}, not {name}")
        return Verdict("match", got, method="exact", values={"axes": axes})
    return check


@claim
def d5_definition(entry: dict) -> Verdict:
    """3.1.1: D5, defined and never used, where D3, used everywhere, is not defined (a text error)."""
    z12, z13 = sp.simplify(axis_distance((1, Z_AXIS), (2, Z_AXIS))), sp.simplify(axis_distance((1, Z_AXIS), (3, Z_AXIS)))
    D3, d3 = symbol("D3"), symbol("d3")
    if sp.simplify(z12 - sp.Abs(D3 + d3)) != 0 or sp.simplify(z13 - sp.Abs(D3)) != 0:
        raise AssertionError(f"unexpected axis distances {z12}, {z13}")
    return Verdict("mismatch", method="claim", category="text", values={"z12": z12, "z13": z13})


# --- the consequence of a misprinted Ke entry -----------------------------------------

def ke_consequence(i: int, j: int, text: str) -> str:
    """What a misprinted Ke entry changes: the worked example, KL and the 3.1.5 claim."""
    printed = at_example(sp.Matrix([evaluate(text, env())]))[0]
    correct = at_example(Ke())[i, j]
    example = entry_by_id("3.1.2 example K")
    shown = evaluate(example["rows"][i][j], env())
    start = PROSE.text("Ke consequence", "confined", row=i + 1, column=j + 1, printed=printed, correct=correct)
    if printed == correct:
        example_text = PROSE.text("Ke consequence", "example unaffected")
    else:
        case = "example from the correct Ke" if shown == correct else "example shows"
        example_text = PROSE.text("Ke consequence", case, shown=shown)
    return start + example_text + PROSE.text("Ke consequence", "claim 3.1.5")


def ke_entry(i: int, j: int):
    """Ke(i+1, j+1) of 3.1.2 against the engine's Ke."""
    return expect(lambda: Ke()[i, j], env)


def ke_sign(row: int):
    """Ke(1,3) and Ke(2,3): the sign of the C1*S4 (S1*S4) term."""
    def check(entry: dict) -> Verdict:
        value = evaluate(entry["text"], env())
        ours = Ke()[row - 1, 2]
        cmp = compare(value, ours)
        diff = sp.factor(cmp.difference_value).xreplace(
            {sp.cos(q): sp.Symbol(f"C{n}") for n, q in enumerate(model().q, 1)} |
            {sp.sin(q): sp.Symbol(f"S{n}") for n, q in enumerate(model().q, 1)})
        return verdict_of(cmp, ours, {"difference": diff, "consequence": ke_consequence(row - 1, 2, entry["text"])})
    return check


def kl_entry(i: int, j: int):
    """KL(i+1, j+1) of 3.1.3 against the engine's KL."""
    return expect(lambda: Kl()[i, j], env)


# --- the conjugation matrix A(theta) -----------------------------------------------

@claim
def a_theta(entry: dict) -> Verdict:
    """The printed block form, read with a generic rotation R and point t, is the conjugation T M T^-1."""
    R = sp.Matrix(3, 3, lambda r, c: symbol(f"r{r + 1}{c + 1}"))
    t = sp.Matrix([symbol("tx"), symbol("ty"), symbol("tz")])
    # R(theta, v) and the R of (I - R) t both stand for the rotation: any R, any point t
    printed = printed_value(entry, {**env(), "R": R, "t": t}, {"R": (lambda angle, axis: R, 2)})
    conj = geo.translation(list(t)) * geo.homogeneous(R) * geo.translation(list(-t))
    return verdict_of(compare(printed, conj), conj)


# --- examples ---------------------------------------------------------------------

def p_home() -> sp.Matrix:
    """The example point: (-D3, 0, 0) in R6 (3.1.3), in R0 at theta = 0."""
    D3 = symbol("D3")
    return kin.home_pose(model()) * sp.Matrix([-D3, 0, 0, 1])


def p_final() -> sp.Matrix:
    """The example point (-D3, 0, 0) of R6 at the example angles, in R0, by KL (homogeneous 4-vector)."""
    D3 = symbol("D3")
    return at_example(Kl()) * sp.Matrix([-D3, 0, 0, 1])


@claim
def example_equation(entry: dict) -> Verdict:
    """p' = K p with K = Ke at the example: the same point as the Lie method's KL (-D3, 0, 0, 1)."""
    _, rhs = printed_value(entry, {**env(), "p": p_home()[:3, 0]}, FUNCTIONS)
    return verdict_of(compare(rhs, p_final()), p_final())


@claim
def example_p_r6(entry: dict) -> Verdict:
    """3.1.3, example: the printed coordinates in R6 of the point (0, 0, L2 + D4) of R0 at theta = 0."""
    D = kin.home_pose(model()).inv() * sp.Matrix([0, 0, symbol("L2") + symbol("D4"), 1])
    return verdict_of(compare(printed_value(entry, env()), D), D)


@claim
def example_p_statement(entry: dict) -> Verdict:
    """The coordinates are right; the cross-reference to the example's angles is not."""
    D = kin.home_pose(model()).inv() * sp.Matrix([0, 0, symbol("L2") + symbol("D4"), 1])
    if not compare(D[:3, 0], sp.Matrix([-symbol("D3"), 0, 0])).equal:
        raise AssertionError("the example point is not (-D3, 0, 0) in R6")
    return Verdict(
        "mismatch", D[:3, 0], method="claim", category="text")


def printed_As(section: str) -> dict[str, sp.Matrix]:
    """A1 ... A6 as printed in 3.1.2 or 3.1.3."""
    return {f"A{n}": printed_value(entry_by_id(f"{section} A{n}"), env()) for n in range(1, 7)}


@claim
def kl_is_product(entry: dict) -> Verdict:
    """The product of the six printed A matrices of 3.1.3 equals the engine's KL."""
    A = printed_As("3.1.3")
    printed = A["A1"] * A["A2"] * A["A3"] * A["A4"] * A["A5"] * A["A6"]
    return verdict_of(compare(printed, Kl()), Kl())


@claim
def ke_is_product(entry: dict) -> Verdict:
    """K(theta1..theta6) = A1 ... A6 with the printed A matrices of 3.1.2 and K the engine's Ke."""
    lhs, rhs = printed_value(entry, {**env(), **printed_As("3.1.2")}, FUNCTIONS)
    return verdict_of(compare(rhs, lhs), lhs)


# --- 3.1.5 -----------------------------------------------------------------------

XYZ = [symbol("x"), symbol("y"), symbol("z")]

@per_run
def tip() -> sp.Matrix:
    """The point (x, y, z) of R6 in R0 by a third method: the space-frame product of exponentials."""
    return kin.poe_space(model()) * sp.Matrix([*XYZ, 1])




def rotation_of_joint(angle):
    """R(theta_j) of 3.1.5: rotation of joint j about its base-frame axis (table 3.1)."""
    q = list(model().q)
    if angle in q:
        n = q.index(angle)
        return geo.rot(list(model().joints[n].base.axis), angle)
    raise ValueError(f"R({angle}) names no joint angle")


@claim
def c_equals_d(entry: dict) -> Verdict:
    """Printed with 3-vectors (not defined): the homogeneous relation holds, the rotation-part reading fails."""
    try:
        printed_value(entry, env())
    except NotationError:
        pass
    else:
        raise AssertionError("KL times a 3-vector was expected not to be defined")
    shifted = [XYZ[0] + symbol("D3"), XYZ[1], symbol("L2") + symbol("D4") + XYZ[2]]
    homogeneous = compare(Kl() * sp.Matrix([*XYZ, 1]), Ke() * sp.Matrix([*shifted, 1]))
    rotations = compare(Kl()[:3, :3] * sp.Matrix(XYZ), Ke()[:3, :3] * sp.Matrix(shifted))
    if not homogeneous.equal or rotations.equal:
        raise AssertionError("expected C = D in homogeneous form only")
    return Verdict("match", Kl() * sp.Matrix([*XYZ, 1]), method="claim")


@claim
def rotation_parts(entry: dict) -> Verdict:
    """R(theta1) ... R(theta6), rotations about the base-frame joint axes, is the rotation of Ke and of KL."""
    product = evaluate(entry["rhs"], env(), {"R": (rotation_of_joint, 1)}, entry["id"])  # lhs R(theta): the claim
    if not compare(product, Ke()[:3, :3]).equal:
        raise AssertionError("the product of the joint rotations is not the rotation part of Ke")
    return verdict_of(compare(product, Kl()[:3, :3]), Kl()[:3, :3])


@claim
def rotation_ox(entry: dict) -> Verdict:
    """3.1.5: the rotation part of Ke at the example is R(pi/2, i)."""
    R = at_example(Ke())[:3, :3]
    cmp = compare(R, geo.rot([1, 0, 0], sp.pi / 2))
    return verdict_of(cmp, R)


@claim
def translation_column(entry: dict) -> Verdict:
    """3.1.5: the last column of KL is the image of the origin of R6 (the translation, in R0)."""
    origin = Kl() * sp.Matrix([0, 0, 0, 1])
    return verdict_of(compare(Kl()[:3, 3], origin[:3, 0]), origin[:3, 0])


@claim
def example_translation(entry: dict) -> Verdict:
    """3.1.5: the printed translation t at the example against the last column of KL there."""
    t = at_example(Kl())[:3, 3]
    return verdict_of(compare(printed_value(entry, env()), t), t)


def _abbreviation(kind: str):
    """3.1.2: Ci = cos(theta_i), Si = sin(theta_i), the abbreviations of the generated printouts."""
    from derive.reports.notation import trig_abbreviations

    @claim
    def check(entry: dict) -> Verdict:
        table = trig_abbreviations(model())
        fn = sp.cos if kind == "C" else sp.sin
        ok = all(table[fn(q)] == sp.Symbol(f"{kind}{n}") for n, q in enumerate(model().q, 1))
        if not ok:
            raise AssertionError("derive.reports.notation does not use the thesis's abbreviations")
        return Verdict("match", f"{kind}i = {fn.__name__}(theta_i), i = 1..6", method="model")
    return check


CHECKS = {
    "3.1.1 D5": d5_definition,
    "3.1.1 L2": distance_check("L2", (2, X_AXIS), (3, X_AXIS)),
    "3.1.1 D4": distance_check("D4", (3, X_AXIS), (4, X_AXIS)),
    "3.1.1 d3": distance_check("d3", (2, Z_AXIS), (3, Z_AXIS)),
    "3.1.2 A(theta)": a_theta,
    **{f"table 3.1 J{n + 1}": table_31_row(n) for n in range(6)},
    **{f"3.1.2 A{n + 1}": expect(lambda n=n: kin.base_transforms(model())[n], env) for n in range(6)},
    "3.1.2 (I-R)t I": expect(lambda: sp.eye(3), env),
    "3.1.2 (I-R)t R": expect(lambda: geo.rot(list(model().joints[2].base.axis), model().q[2]), env),
    "3.1.2 (I-R)t t": expect(lambda: sp.Matrix(model().joints[2].base.point), env),
    "3.1.2 (I-R)t": expect(lambda: (sp.eye(3) - geo.rot(list(model().joints[2].base.axis), model().q[2]))
                           * sp.Matrix(model().joints[2].base.point), env),
    "3.1.2 K": ke_is_product,
    **{f"Ke({i + 1},{j + 1})": ke_entry(i, j) for i in range(4) for j in range(4) if (i, j) not in ((0, 2), (1, 2))},
    "Ke(1,3)": ke_sign(1),
    "Ke(2,3)": ke_sign(2),
    "3.1.2 Ci": _abbreviation("C"),
    "3.1.2 Si": _abbreviation("S"),
    "3.1.2 example p": expect(lambda: p_home()[:3, 0], env),
    "3.1.2 example angles": not_checkable(),
    "3.1.2 example equation": example_equation,
    "3.1.2 example K": expect(lambda: at_example(Ke()), env),
    "3.1.2 example p homogeneous": expect(lambda: p_home(), env),
    "3.1.2 example p'": expect(lambda: at_example(Ke()) * p_home(), env),
    **{f"table 3.2 R{n + 1}{n}": table_32_row(n) for n in range(6)},
    **{f"3.1.3 A{n + 1}": expect(lambda n=n: kin.local_transforms(model())[n], env) for n in range(6)},
    "3.1.3 K_L": kl_is_product,
    **{f"KL({i + 1},{j + 1})": kl_entry(i, j) for i in range(4) for j in range(4)},
    "3.1.3 example p": example_p_statement,
    "3.1.3 example K": expect(lambda: at_example(Kl()), env),
    "3.1.3 example p in R6": example_p_r6,
    "3.1.3 example p'": expect(p_final, env),
    "3.1.5 point in R1": expect(lambda: (kin.home_pose(model()) * sp.Matrix([*XYZ, 1]))[:3, 0], env),
    "3.1.5 C": expect(tip, env),
    "3.1.5 D": expect(tip, env),
    "3.1.5 (C = D)": c_equals_d,
    "3.1.5 C - D": identity(lambda: {**env(), "C": Kl() * sp.Matrix([*XYZ, 1]),
                                     "D": Ke() * sp.Matrix([XYZ[0] + symbol("D3"), XYZ[1],
                                                            symbol("L2") + symbol("D4") + XYZ[2], 1])}),
    "3.1.5 result P": expect(lambda: p_final()[:3, 0], env),
    "3.1.5 result P Ke": expect(lambda: (at_example(Ke()) * p_home())[:3, 0], env),
    "3.1.5 R(theta)": rotation_parts,
    "3.1.5 rotation Ox": rotation_ox,
    "3.1.5 translation KL": translation_column,
    "3.1.5 translation": example_translation,
}
