"""Thesis checks of sections 2.1.1-2.1.4 and 2.2.1: rotations and Euler angles, the DH matrix,
groups, quaternions, and the direct geometric model.

* 2.1.1: the rotation matrices against the engine's Rodrigues formula
  (``derive.algebra.geometry.rot``), the product of the printed factor matrices against
  ``rpy_matrix``, the z-y-z Euler matrix against its factors, the gimbal-lock claims
  as claims about which angle combination (read from the entry) the matrix depends
  on, the 3-R wrist and its printed Euler angles against a wrist model built by
  ``derive.models.loader`` and ``derive.kinematics``.
* 2.1.2: equation (6) against ``derive.algebra.geometry.dh_modified`` (the thesis uses
  the modified, Khalil-Kleinfinger convention: its d_j runs along x, its r_j along z).
* 2.1.3: the group axioms, the printed defining condition of O(n) against
  orthogonality, SO(2), and the homogeneous transform and change of frame on generic
  elements (a general rotation and translation).
* 2.1.4: the quaternion product is derived independently from Hamilton's
  multiplication table of the units (not from the vector form (20) that
  ``derive.algebra.quaternion.qmul`` implements); Q(r) and W(r) are the matrices of left
  and right multiplication obtained from it; the identities (13)-(19), (25) are
  checked as claims in the notation.
* 2.2.1: the printed product of the successive transforms of the thesis's PUMA-like
  arm, and the printed block form of the pose, against the engine's space-frame
  product of exponentials.
"""

from __future__ import annotations

import re
from functools import reduce

import sympy as sp

from derive.algebra import geometry as geo
from derive import kinematics
from derive.models import loader
from derive.algebra import quaternion as quatlib
from derive.algebra.expr import symbol
from derive.thesis.algebra import NotationError, Quat, axis_env, compare, cross, evaluate, quaternion_env, rotation, vec
from derive.thesis.check import per_run, Check, Verdict, claim, entry_by_id, expect, identity, printed_value, verdict_of

S = symbol
PI = sp.pi


# --- shared helpers -----------------------------------------------------------------

def unit_vector(name: str) -> sp.Matrix:
    """A general unit vector in spherical coordinates (name_polar, name_azimuth)."""
    a, b = S(f"{name}_polar"), S(f"{name}_azimuth")
    return sp.Matrix([sp.sin(a) * sp.cos(b), sp.sin(a) * sp.sin(b), sp.cos(a)])


def general_rotation() -> sp.Matrix:
    """A general element of SO(3): fixed-axis angles (R_roll, R_pitch, R_yaw)."""
    return geo.rpy_matrix(S("R_roll"), S("R_pitch"), S("R_yaw"))


def symbolic_vector(name: str) -> sp.Matrix:
    return sp.Matrix([S(f"{name}{c}") for c in "xyz"])


def claim_verdict(ok: bool, derived, note: str, explanation: str = "", consequence: str = "",
                  difference: str = "") -> Verdict:
    """The verdict of a hand-written claim check (``ok`` decided by exact comparisons)."""
    if ok:
        return Verdict("match", derived, explanation=note, method="claim")
    return Verdict("mismatch", derived, difference, explanation, consequence, "claim")


# --- 2.1.1 rotations and Euler angles ------------------------------------------------

def zyz(phi, theta, psi) -> sp.Matrix:
    """The Euler matrix of 2.1.1 as the product of its factors: phi about z, theta about y, psi about z."""
    return geo.rot_z(psi) * geo.rot_y(theta) * geo.rot_z(phi)


# The printed R(Phi_x, Phi_y, Phi_z) is the product of three printed matrices, transcribed as the
# entries "... factor z", "factor y", "factor x"; the rhs R(Phiz, k)*R(Phiy, j)*R(Phix, i) names them.
FACTORS = {"i": ("2.1.1 R(Phix,Phiy,Phiz) factor x", "Phix"),
           "j": ("2.1.1 R(Phix,Phiy,Phiz) factor y", "Phiy"),
           "k": ("2.1.1 R(Phix,Phiy,Phiz) factor z", "Phiz")}

CHASLES = (
    "Remark: the text attributes the decomposition of any rotation into three rotations about the coordinate "
    "axes to the 'Theoreme de Chasles'; Chasles' theorem is about rigid displacements (every displacement is "
    "a screw motion: a rotation about an axis and a translation along it), whereas the decomposition into "
    "three rotations about coordinate axes is Euler's (Euler angles; with three distinct axes x, y, z also "
    "called Cardan or Tait-Bryan angles).")


def printed_factor(a, b) -> sp.Matrix:
    """R(angle, axis) of the rhs: the transcribed factor matrix of that coordinate axis, at that angle."""
    angle, axis = (b, a) if isinstance(a, sp.MatrixBase) else (a, b)
    axes = axis_env()
    name = next((n for n in "ijk" if isinstance(axis, sp.MatrixBase) and axis == axes[n]), None)
    if name is None:
        raise NotationError(f"R({a}, {b}): the printed factors are rotations about i, j or k")
    key, own = FACTORS[name]
    return printed_value(entry_by_id(key), {}).xreplace({S(own): angle})


def fixed_axis_product(entry: dict) -> Verdict:
    printed = evaluate(entry["rhs"], axis_env(), {"R": (printed_factor, 2)}, entry["id"])
    derived = geo.rpy_matrix(S("Phix"), S("Phiy"), S("Phiz"))
    return verdict_of(compare(printed, derived), derived, explanation=(
        "The printed product of the factor matrices is not the fixed-axis rotation Rz(Phi_z) Ry(Phi_y) "
        "Rx(Phi_x) (the engine's rpy_matrix) whose expansion is printed next (entry '... expanded')."),
        consequence="The expanded R(Phi_x, Phi_y, Phi_z) and its gimbal lock at Phi_y = pi/2 would not follow.",
        match_note=(
        "The product of the three printed factor matrices, in the printed order, equals the engine's "
        "fixed-axis rpy_matrix(roll=Phi_x, pitch=Phi_y, yaw=Phi_z) = Rz(Phi_z) Ry(Phi_y) Rx(Phi_x).  " + CHASLES))


def env_211() -> dict:
    v = unit_vector("v")
    Phi, theta = S("Phi"), S("theta")
    return {**axis_env(), "v": v, "R": geo.rot(v, Phi),
            "w": sp.Matrix([sp.sin(theta), 0, sp.cos(theta)])}


WRIST = """
id = "wrist3r"
title = "3-R spherical wrist of thesis 2.1.1"
[[joints]]
name = "J1"
type = "revolute"
q = "theta1"
base = { axis = [0, 0, 1], point = [0, 0, 0] }
local = { axis = [0, 0, 1] }
[[joints]]
name = "J2"
type = "revolute"
q = "theta2"
base = { axis = [0, 1, 0], point = [0, 0, 0] }
local = { axis = [0, 1, 0] }
[[joints]]
name = "J3"
type = "revolute"
q = "theta3"
base = { axis = [0, 0, 1], point = [0, 0, 0] }
local = { axis = [0, 0, 1] }
"""


@per_run
def wrist_matrix() -> sp.Matrix:
    """Orientation of the 3-R wrist (axes z, y, z through one point) by the engine's chain product."""
    model = loader.load_model_text(WRIST, "<thesis 2.1.1 wrist>")
    return sp.Matrix(kinematics.Ke(model))[:3, :3]


def wrist_K(*angles):
    """K(theta1, theta2, theta3): the engine's wrist orientation at the given joint angles."""
    joints = (S("theta1"), S("theta2"), S("theta3"))
    return wrist_matrix().xreplace(dict(zip(joints, angles)))


def no_angle_in(interval: sp.Interval, equation: sp.Expr, angle: sp.Symbol) -> bool:
    return sp.solveset(equation, angle, interval) == sp.S.EmptySet


def rotation_sense(entry: dict) -> Verdict:
    Phi, v = S("Phi"), unit_vector("v")
    turns_x_to_y = compare(geo.rot_z(Phi) * sp.Matrix([1, 0, 0]),
                           sp.Matrix([sp.cos(Phi), sp.sin(Phi), 0])).equal
    negative = compare(geo.rot(v, -Phi), geo.rot(-v, Phi)).equal
    # The rotation angle of R(Phi, u) is fixed by tr R = 1 + 2 cos(Phi); a half-turn has trace -1.
    half_turn = geo.rot((0, 0, 1), PI)
    trace = sp.simplify(half_turn.trace())
    missed = trace == -1 and no_angle_in(sp.Interval.Ropen(0, PI), 1 + 2 * sp.cos(Phi) - trace, Phi)
    if not (turns_x_to_y and negative):
        raise AssertionError("R(Phi, v) of the engine is not counter-clockwise or R(-Phi, v) != R(Phi, -v)")
    return claim_verdict(
        not missed, "0 <= Phi <= pi, with R(-Phi, v) = R(Phi, -v)", "",
        "The sense of rotation (R(Phi, k) turns the x axis towards the y axis) and R(-Phi, v) = R(Phi, -v) "
        "both hold (Rodrigues' formula of R(Phi, v) for a general unit v), but the printed range "
        "0 <= Phi < pi leaves out the half-turns: R(Phi, u) has trace 1 + 2 cos(Phi), a half-turn such as "
        "R(pi, k) = diag(-1, -1, 1) has trace -1, which needs Phi = pi whatever the axis u.  The range "
        "covering every rotation is 0 <= Phi <= pi.",
        "A boundary slip in a convention; no later formula of the thesis depends on the range.",
        "printed 0 <= Phi < pi, needed 0 <= Phi <= pi (half-turns)")


def euler_axes(entry: dict) -> Verdict:
    phi, theta, psi = S("phi"), S("theta"), S("psi")
    printed = printed_value(entry_by_id("2.1.1 R(phi,theta,psi)"), axis_env())
    axes_ok = compare(printed, zyz(phi, theta, psi)).equal
    if not axes_ok:
        raise AssertionError("the printed Euler matrix is not Rz(psi) Ry(theta) Rz(phi)")
    return Verdict(
        "mismatch", "z-y-z Euler angles, not roll, pitch and yaw",
        "named roll, pitch, yaw (rotations about x, y, z), defined as rotations about z, y, z",
        "The axes listed (phi about z, theta about y, psi about z) agree with the printed matrix "
        "R(phi, theta, psi), which equals Rz(psi) Ry(theta) Rz(phi) exactly; but these z-y-z Euler angles "
        "are not the roll, pitch and yaw angles the text calls them: roll, pitch and yaw are rotations "
        "about three different axes (x, y and z), i.e. the fixed-axis product Rz(Phi_z) Ry(Phi_y) Rx(Phi_x) "
        "printed just before (the engine's rpy_matrix); a z-y-z sequence repeats the z axis.",
        "Terminology only: the matrix R(phi, theta, psi), its duplication at theta = 0 (3) and the wrist (4) "
        "are consistent z-y-z Euler angles.", "claim", category="text")


def euler_ranges(entry: dict) -> Verdict:
    theta = S("theta")
    example = geo.rot((1, 0, 0), PI)  # the half-turn about x, R33 = -1
    cos_theta = zyz(S("phi"), theta, S("psi"))[2, 2]
    missed = no_angle_in(sp.Interval.Ropen(0, PI), cos_theta - example[2, 2], theta)
    reached = compare(zyz(0, PI, PI), example).equal
    return claim_verdict(
        not (missed and reached), "0 <= phi < 2*pi, 0 <= psi < 2*pi, 0 <= theta <= pi", "",
        "With theta limited to 0 <= theta < pi the z-y-z parametrization misses every rotation whose "
        "entry (3, 3) is -1: that entry is cos(theta), so for instance the half-turn about x, "
        "R(pi, i) = diag(1, -1, -1), needs theta = pi (it is R(phi = 0, theta = pi, psi = pi)).  The usual "
        "and sufficient range is 0 <= theta <= pi.",
        "A boundary slip; nothing later in the thesis depends on the range of theta.",
        "printed 0 <= theta < pi, needed 0 <= theta <= pi")


def constant_on_level_sets(matrix: sp.Matrix, combination: sp.Expr, a: sp.Symbol, b: sp.Symbol) -> bool:
    """matrix(a, b) takes one value on each level set combination(a, b) = constant.

    That is: the combination is not constant, and every entry is a function of it alone, i.e. the
    Jacobian of (entry, combination) with respect to (a, b) is singular:
    d(entry)/da * d(combination)/db - d(entry)/db * d(combination)/da = 0.
    """
    ca, cb = sp.diff(combination, a), sp.diff(combination, b)
    if ca == 0 and cb == 0:
        return False
    jacobians = matrix.diff(a) * cb - matrix.diff(b) * ca
    return compare(jacobians, sp.zeros(*matrix.shape)).equal


def same_matrix_claim(entry: dict, matrix: sp.Matrix, a: sp.Symbol, b: sp.Symbol, depends_on: str,
                      note: str, consequence: str) -> Verdict:
    """'The same matrix for every <printed lhs> = constante': the combination is read from the entry."""
    combination = evaluate(entry["lhs"], {}, where=entry["id"])
    ok = constant_on_level_sets(matrix, combination, a, b)
    return claim_verdict(
        ok, matrix, note,
        f"The matrix is a function of {depends_on} alone, so it is not constant along the printed level "
        f"sets {combination} = constant (on them its entries still vary with {b}).",
        consequence, f"printed {combination} = constant, the matrix depends on {depends_on}")


def gimbal_lock(entry: dict) -> Verdict:
    Phix, Phiz = S("Phix"), S("Phiz")
    return same_matrix_claim(
        entry, geo.rpy_matrix(Phix, PI / 2, Phiz), Phix, Phiz, "Phix - Phiz",
        "The engine's Rz(Phi_z) Ry(pi/2) Rx(Phi_x) takes one value on each level set of the printed "
        "combination Phi_x - Phi_z (every entry is a function of it: the Jacobian of (entry, Phi_x - Phi_z) "
        "with respect to (Phi_x, Phi_z) is singular).",
        "The gimbal-lock statement would misname the lost combination of angles.")


def euler_duplication(entry: dict) -> Verdict:
    phi, psi = S("phi"), S("psi")
    return same_matrix_claim(
        entry, zyz(phi, 0, psi), phi, psi, "phi + psi",
        "At theta = 0, Rz(psi) Ry(0) Rz(phi) = Rz(phi + psi) takes one value on each level set of the "
        "printed combination phi + psi (every entry is a function of it).",
        "The duplication statement (3) would misname the lost combination of angles.")


WRIST_ASSIGNMENTS = ("2.1.1 (4) psi", "2.1.1 (4) theta", "2.1.1 (4) phi")


def wrist_euler(angle: str) -> Check:
    """The printed psi = theta1, theta = theta2, phi = theta3 (this entry and its two siblings),
    substituted into the z-y-z product, against the engine's wrist matrix."""
    def check(entry: dict) -> Verdict:
        assignment = {}
        for key in WRIST_ASSIGNMENTS:
            lhs, rhs = printed_value(entry if key == entry["id"] else entry_by_id(key), {})
            assignment[lhs] = rhs
        printed = zyz(S("phi"), S("theta"), S("psi")).xreplace(assignment)
        derived = wrist_matrix()
        return verdict_of(compare(printed, derived), derived, explanation=(
            f"With the printed assignments {', '.join(f'{k} = {v}' for k, v in assignment.items())} the "
            "z-y-z Euler matrix R(phi, theta, psi) = Rz(psi) Ry(theta) Rz(phi) is not the wrist matrix "
            "K(theta1, theta2, theta3) = Rz(theta1) Ry(theta2) Rz(theta3) of the engine's wrist model; "
            "K is R(phi = theta3, theta = theta2, psi = theta1)."),
            consequence="The wrist angles would be read off the Euler angles in the wrong order.",
            match_note=(
                f"{angle}: with the printed psi = theta1, theta = theta2, phi = theta3 the Euler matrix "
                "R(phi, theta, psi) equals the wrist matrix K(theta1, theta2, theta3) derived from the wrist "
                "model."))
    return claim(check)


def general_motion(entry: dict) -> Verdict:
    theta, v, t, p = S("theta"), unit_vector("v"), symbolic_vector("t"), symbolic_vector("p")
    M = printed_value(entry, {**env_211(), "v": v, "t": t})
    moved = M * vec(p, 1)
    derived = vec(geo.rot(v, theta) * p + t, 1)
    return verdict_of(compare(moved, derived), geo.homogeneous(geo.rot(v, theta), t), match_note=(
        "Acting on the homogeneous point (p, 1) the block matrix rotates p by theta about v and adds t."))


# --- 2.1.2 Denavit-Hartenberg ----------------------------------------------------------

def dh_env() -> dict:
    e = sp.eye(3)
    return {"x": e[:, 0], "y": e[:, 1], "z": e[:, 2]}


def homogeneous_rotation(a, b):
    return geo.homogeneous(rotation(a, b))


def dh_matrix() -> sp.Matrix:
    alpha, d, theta, r = S("alpha_j"), S("d_j"), S("theta_j"), S("r_j")
    return geo.dh_modified(alpha, d, theta, r)


DH_NOTE = ("Modified (Khalil-Kleinfinger) DH convention Rx(alpha) Tx(d) Rz(theta) Tz(r), the engine's "
           "dh_modified(alpha, a = d_j, theta, d = r_j); R(axis, angle) as a 4x4 homogeneous rotation.")


# --- 2.1.3 groups ----------------------------------------------------------------------

def env_213() -> dict:
    """g a general element of SE(3); p_i the engine's change of frame of p_j (not the printed (4))."""
    R, t = general_rotation(), symbolic_vector("t")
    pj = symbolic_vector("p_j")
    T = geo.homogeneous(R, t)
    return {"g": T, "e": sp.eye(4), "R": R, "t": t, "p_j": pj,
            "p_i": (T * vec(pj, 1))[:3, 0], "T_hom": T}


def reflection() -> sp.Matrix:
    """A general orthogonal matrix of determinant -1: a reflection composed with a rotation."""
    return sp.diag(1, 1, -1) * geo.rot_y(S("B_angle"))


ORTHOGONAL_SET = re.compile(r"\s*O\(n, F\)\s*=\s*\{\s*Q in GL\(n, F\)\s*\|\s*(?P<condition>.+?)\s*\}\s*")


def condition_members(claim_text: str) -> list[str]:
    """The members of the printed defining condition 'A = B = ...' of O(n, F), in the notation:
    X^T is T(X), juxtaposition is a product."""
    m = ORTHOGONAL_SET.fullmatch(claim_text)
    if not m:
        raise NotationError(f"not a definition of O(n, F) as {{Q in GL(n, F) | ...}}: {claim_text!r}")
    members = []
    for member in m.group("condition").split("="):
        member = re.sub(r"(\w+)\^T", r"T(\1)", member.strip())
        members.append("*".join(member.split()))
    return members


def satisfies(members: list[str], Q: sp.Matrix, where: str) -> bool:
    values = [evaluate(text, {"Q": Q, "I": sp.eye(Q.rows)}, where=where) for text in members]
    return all(compare(v, values[0]).equal for v in values[1:])


def orthogonal_group(entry: dict) -> Verdict:
    """The printed condition, read from the entry, against orthogonality (n = 3): every orthogonal
    matrix (of either determinant), their products and inverses satisfy it (the text: a subgroup of
    GL(n, F)), and invertible matrices that are not orthogonal do not."""
    members = condition_members(entry["claim"])
    A, B = general_rotation(), reflection()
    orthogonal = {"a general rotation A": A, "a general reflection B": B, "the product A B": A * B,
                  "the inverse B^-1 = B^T": B.T}
    shear = sp.Matrix([[1, S("s_shear"), 0], [0, 1, 0], [0, 0, 1]])
    others = {"the scaled rotation 2 A": 2 * A, "the shear [[1, s, 0], [0, 1, 0], [0, 0, 1]]": shear,
              "the diagonal matrix diag(2, 1, 1)": sp.diag(2, 1, 1)}
    rejected = [name for name, Q in orthogonal.items() if not satisfies(members, Q, entry["id"])]
    accepted = [name for name, Q in others.items() if satisfies(members, Q, entry["id"])]
    condition = " = ".join(members)
    return claim_verdict(
        not rejected and not accepted, "O(n, F) = {Q in GL(n, F) | Q^T Q = Q Q^T = I}",
        f"The printed condition {condition}, read from the entry, holds for a general rotation A, a general "
        "reflection B, their product and the inverse B^-1 = B^T (so the set is a subgroup of GL(n, F), as "
        "the text says), and fails for the non-orthogonal invertible matrices 2 A, a shear and diag(2, 1, 1) "
        "(checked for n = 3).",
        f"The printed defining condition {condition} is not orthogonality Q^T Q = Q Q^T = I: "
        + "; ".join(([f"orthogonal matrices fail it ({', '.join(rejected)})"] if rejected else [])
                    + ([f"invertible matrices that are not orthogonal satisfy it ({', '.join(accepted)})"]
                       if accepted else [])) + ".",
        "The definition of O(n, F) would be wrong; SO(n, F) and the later rotation groups rely on it.",
        f"printed condition {condition}, needed Q^T Q = Q Q^T = I")


def special_orthogonal(entry: dict) -> Verdict:
    A, B = general_rotation(), reflection()
    conjugate = B * A * B.T
    normal = compare(sp.Matrix([conjugate.det(method="berkowitz")]), sp.ones(1, 1)).equal and \
        compare(conjugate.T * conjugate, sp.eye(3)).equal
    if not normal:
        raise AssertionError("B A B^T should be a rotation for A in SO(3), B in O(3)")
    return Verdict(
        "mismatch", "SO(n, F)", "printed O(n, F) for the special orthogonal group SO(n, F)",
        "The mathematics is right (for A of determinant +1 and any orthogonal B, B A B^-1 is orthogonal with "
        "determinant +1, so these matrices form a normal subgroup), but the special orthogonal group is "
        "printed O(n, F), the symbol of the whole orthogonal group defined just before; it should be SO(n, F).",
        "A typo in a symbol: the text goes on with SO(2) and SO(3) correctly.", "claim", category="text")


def so2(entry: dict) -> Verdict:
    theta = S("theta")
    M = printed_value(entry, {})
    derived = geo.rot_z(theta)[:2, :2]
    if not (compare(M.T * M, sp.eye(2)).equal and compare(sp.Matrix([M.det()]), sp.ones(1, 1)).equal):
        raise AssertionError("the printed SO(2) matrix should be orthogonal with determinant 1")
    return verdict_of(compare(M, derived), derived, match_note=(
        "The rotation of the plane by theta (the xy block of R(theta, k)), orthogonal with determinant 1."))


def homogeneous_form(entry: dict) -> Verdict:
    env = env_213()
    M = printed_value(entry, env)
    derived = geo.homogeneous(env["R"], env["t"])
    return verdict_of(compare(M, derived), derived,
                      match_note="The engine's homogeneous transform [[R, t], [0, 1]] for a general R in SO(3).")


def frame_change() -> sp.Matrix:
    """The engine's change of frame: p_j (in frame j) expressed in frame i, by [[R, t], [0, 1]]."""
    return env_213()["p_i"]


# --- 2.1.4 quaternions -------------------------------------------------------------------

# Hamilton's rules i^2 = j^2 = k^2 = ijk = -1 give the products of the units
# (index 0 = 1, 1 = i, 2 = j, 3 = k): UNIT_PRODUCT[a][b] = (sign, index) of e_a e_b.
UNIT_PRODUCT = (
    ((1, 0), (1, 1), (1, 2), (1, 3)),
    ((1, 1), (-1, 0), (1, 3), (-1, 2)),
    ((1, 2), (-1, 3), (-1, 0), (1, 1)),
    ((1, 3), (1, 2), (-1, 1), (-1, 0)),
)


def hamilton(a: Quat, b: Quat) -> Quat:
    """a * b expanded by distributivity over the units, with Hamilton's table."""
    out = [sp.Integer(0)] * 4
    for m in range(4):
        for n in range(4):
            sign, c = UNIT_PRODUCT[m][n]
            out[c] += sign * a.m[m] * b.m[n]
    return Quat(sp.Matrix(out))


def units() -> list[Quat]:
    return [Quat(sp.eye(4)[:, n]) for n in range(4)]


def left_matrix(r: Quat) -> sp.Matrix:
    """The matrix of x -> r * x (its columns are r times the units)."""
    return sp.Matrix.hstack(*[hamilton(r, u).m for u in units()])


def right_matrix(r: Quat) -> sp.Matrix:
    """The matrix of x -> x * r."""
    return sp.Matrix.hstack(*[hamilton(u, r).m for u in units()])


def conjugate(q: Quat) -> Quat:
    """q bar = -(q + i q i + j q j + k q k) / 2, which needs no component-wise definition."""
    total = q
    for u in units()[1:]:
        total = total + hamilton(hamilton(u, q), u)
    return total * sp.Rational(-1, 2)


def general_quat(name: str) -> Quat:
    return Quat(sp.Matrix([S(f"{name}{c}") for c in "0xyz"]))


def env_214() -> dict:
    r, q = general_quat("r"), general_quat("q")
    return {**quaternion_env(), "r": r, "q": q, "rvec": r.vector, "qvec": q.vector, "qbar": conjugate(q)}


def cross_matrix(v: sp.Matrix) -> sp.Matrix:
    """K(v) with K(v) w = v x w: its columns are v x (unit axes)."""
    return sp.Matrix.hstack(*[cross(v, sp.eye(3)[:, n]) for n in range(3)])


K_ANTISYMMETRIC = {"K": (cross_matrix, 1)}


def quat_identity(explanation: str = "", consequence: str = "", assume: dict | None = None,
                  note: str = "", derived: str | None = None) -> Check:
    """An equation between quaternions, a real (a real quaternion) or a 3-vector (a pure quaternion).

    As check.identity: ``derived`` is the lhs as evaluated (what the printed rhs should be) unless a
    corrected relation is given as text; ``difference`` is printed rhs - lhs.
    """
    def check(entry: dict) -> Verdict:
        lhs, rhs = printed_value(entry, env_214())
        a, b = Quat.of(lhs), Quat.of(rhs)
        return verdict_of(compare(b, a, assume=assume), a if derived is None else derived,
                          explanation, consequence, note)
    return claim(check)


def env_214_blocks() -> dict:
    return {**env_214(), "I": sp.eye(3)}


def block_expect(derived, functions: dict, note: str) -> Check:
    def check(entry: dict) -> Verdict:
        value = printed_value(entry, env_214_blocks(), functions)
        ours = derived()
        return verdict_of(compare(value, ours), ours, match_note=note)
    return claim(check)


def sub_matrix(entry: dict) -> Verdict:
    r = env_214()["r"]
    printed = printed_value(entry, env_214())
    q_block, w_block = left_matrix(r)[1:, 1:], right_matrix(r)[1:, 1:]
    cmp = compare(sp.Matrix.vstack(printed, printed.T), sp.Matrix.vstack(q_block, w_block))
    return verdict_of(cmp, q_block, match_note=(
        "The printed 3x3 block is the lower-right block of Q(r), and its transpose is that of W(r)."))


def unit_quaternion_e(entry: dict) -> Verdict:
    e, q = Quat.of(printed_value(entry, {})), env_214()["q"]
    cmp = compare(sp.Matrix.hstack(hamilton(e, q).m, hamilton(q, e).m), sp.Matrix.hstack(q.m, q.m))
    return verdict_of(cmp, e, match_note="e * q = q * e = q for a general q.")


def quaternion_inverse(entry: dict) -> Verdict:
    env = env_214()
    q, x = env["q"], Quat.of(printed_value(entry, env)[1])
    e = Quat.of(1)
    cmp = compare(sp.Matrix.hstack(hamilton(q, x).m, hamilton(x, q).m), sp.Matrix.hstack(e.m, e.m))
    derived = Quat(quatlib.inverse(q.m))
    return verdict_of(cmp, derived, match_note=(
        "The printed qbar / |q|^2 satisfies q * x = x * q = e (Hamilton's table), so it is q^-1."))


def unit_inverse(entry: dict) -> Verdict:
    a, b, c = S("q_a"), S("q_b"), S("q_c")
    q = Quat(sp.Matrix([sp.cos(a), sp.sin(a) * sp.cos(b), sp.sin(a) * sp.sin(b) * sp.cos(c),
                        sp.sin(a) * sp.sin(b) * sp.sin(c)]))  # a general unit quaternion
    qbar = conjugate(q)
    e = Quat.of(1)
    cmp = compare(sp.Matrix.hstack(hamilton(q, qbar).m, hamilton(qbar, q).m), sp.Matrix.hstack(e.m, e.m))
    return verdict_of(cmp, qbar, match_note="For a general unit quaternion q, q * qbar = qbar * q = e.")


def rotation_quaternion(entry: dict) -> Verdict:
    theta, n = S("theta"), unit_vector("n")
    q = Quat.of(evaluate(entry["rhs"], {**quaternion_env(), "nx": n[0], "ny": n[1], "nz": n[2]},
                         where=entry["id"]))
    qbar = conjugate(q)
    columns = [hamilton(hamilton(q, Quat.of(sp.eye(3)[:, m])), qbar).vector for m in range(3)]
    rotated = sp.Matrix.hstack(*columns)
    derived = geo.rot(n, theta)
    return verdict_of(compare(rotated, derived), derived, match_note=(
        "For a general unit axis n, v -> q v qbar is the rotation R(theta, n) of Rodrigues' formula."))


# --- 2.2.1 direct geometric model ---------------------------------------------------------

@per_run
def puma():
    return loader.load("thesis_puma")


@per_run
def puma_pose() -> sp.Matrix:
    """T_0n of the thesis's 6R arm by the space-frame product of exponentials e^{S1 q1} ... e^{S6 q6} M."""
    return sp.Matrix(kinematics.poe_space(puma()))


def product(matrices) -> sp.Matrix:
    return reduce(lambda a, b: a * b, matrices, sp.eye(4))


def chain_product(entry: dict) -> Verdict:
    """The printed rhs with T_01 = A1, T_12 = A2, dots = A3 ... A5, T_nm1_n = A6 (the engine's local
    transforms of the chain), against the pose by an independent route (product of exponentials)."""
    A = kinematics.local_transforms(puma())
    env = {"T_01": A[0], "T_12": A[1], "dots": product(A[2:-1]), "T_nm1_n": A[-1], "T_0n": puma_pose()}
    pose, printed = printed_value(entry, env)
    return verdict_of(compare(printed, pose), pose, explanation=(
        "The printed product of the successive transforms is not the pose of the chain: the engine's "
        "product of exponentials gives T_01 T_12 ... T_56."),
        consequence="The direct geometric model would compose the joint transforms wrongly.",
        match_note=(
            "For the thesis's 6R arm, the printed T_01(q1) T_12(q2) ... T_56(q6) (T_01 = A1, T_12 = A2, the "
            "dots = A3 A4 A5, T_nm1_n = A6, the engine's local transforms) equals the space-frame product "
            "of exponentials e^{S1 q1} ... e^{S6 q6} M, an independent route to the pose."))


def pose_form(entry: dict) -> Verdict:
    """The printed block form with R_0n and p_0n taken from the pose, against the pose."""
    T = puma_pose()
    R, p = T[:3, :3], T[:3, 3]
    # orthonormal columns with x × y = z: R_0n is in SO(3) (determinant +1), as its name says
    in_so3 = sp.Matrix([*(R.T * R - sp.eye(3)), *(R[:, 0].cross(R[:, 1]) - R[:, 2])])
    if not compare(in_so3, sp.zeros(in_so3.rows, 1)).equal:
        raise AssertionError("the rotation block of the engine's pose is not in SO(3)")
    printed = printed_value(entry, {"R_0n": R, "p_0n": p})
    return verdict_of(compare(printed, T), T, explanation=(
        "The printed block matrix, with R_0n and p_0n the rotation and translation of the pose, is not the "
        "pose T_0n of the chain."),
        consequence="The pose would not be a homogeneous transform [[R, p], [0, 1]].",
        match_note=(
            "The printed [[R_0n, p_0n], [0, 1]], with R_0n and p_0n the rotation and translation blocks of the "
            "pose of the thesis's 6R arm, is that pose (its last row is (0, 0, 0, 1)); R_0n is in SO(3)."))


# --- the checks ----------------------------------------------------------------------------

ROT_NOTE = "The engine's R(Phi, v) (Rodrigues' formula) for the coordinate axis."

CHECKS: dict[str, Check] = {
    # 2.1.1
    "2.1.1 R(Phi,k)": expect(lambda: geo.rot((0, 0, 1), S("Phi")), note=ROT_NOTE),
    "2.1.1 R(Phi,i)": expect(lambda: geo.rot((1, 0, 0), S("Phi")), note=ROT_NOTE),
    "2.1.1 R(Phi,j)": expect(lambda: geo.rot((0, 1, 0), S("Phi")), note=ROT_NOTE),
    "2.1.1 rotation sense": claim(rotation_sense),
    "2.1.1 (1)": identity(env_211, note="For a general unit axis v (spherical coordinates v_polar, v_azimuth)."),
    "2.1.1 (1) det": identity(env_211, note="R = R(Phi, v) for a general unit axis v."),
    "2.1.1 (2)": identity(env_211, note=(
        "With w = (sin theta, 0, cos theta) = R(theta, j) k: the z axis turned by theta towards x.")),
    "2.1.1 R(Phix,Phiy,Phiz)": claim(fixed_axis_product),
    "2.1.1 R(Phix,Phiy,Phiz) factor z": expect(lambda: geo.rot_z(S("Phiz")), note=ROT_NOTE),
    "2.1.1 R(Phix,Phiy,Phiz) factor y": expect(lambda: geo.rot_y(S("Phiy")), note=ROT_NOTE),
    "2.1.1 R(Phix,Phiy,Phiz) factor x": expect(lambda: geo.rot_x(S("Phix")), note=ROT_NOTE),
    "2.1.1 R(Phix,Phiy,Phiz) expanded": expect(lambda: geo.rpy_matrix(S("Phix"), S("Phiy"), S("Phiz")),
                                               note="The engine's rpy_matrix(Phi_x, Phi_y, Phi_z) multiplied out."),
    "2.1.1 R(Phix,pi/2,Phiz)": expect(lambda: geo.rpy_matrix(S("Phix"), PI / 2, S("Phiz")),
                                      note="The engine's rpy_matrix at Phi_y = pi/2."),
    "2.1.1 Phix - Phiz constant": claim(gimbal_lock),
    "2.1.1 Euler angle axes": claim(euler_axes),
    "2.1.1 R(phi,theta,psi)": expect(lambda: zyz(S("phi"), S("theta"), S("psi")), note=(
        "Equals Rz(psi) Ry(theta) Rz(phi): z-y-z Euler angles, phi applied first.")),
    "2.1.1 Euler ranges": claim(euler_ranges),
    "2.1.1 (3)": claim(euler_duplication),
    "2.1.1 (4)": expect(wrist_matrix, axis_env(), {"K": (wrist_K, 3)}, note=(
        "The orientation of a 3-R wrist with axes z, y, z through one point, computed by the engine "
        "(loader + kinematics.Ke) from the joint axes.")),
    "2.1.1 (4) psi": wrist_euler("psi = theta1"),
    "2.1.1 (4) theta": wrist_euler("theta = theta2"),
    "2.1.1 (4) phi": wrist_euler("phi = theta3"),
    "2.1.1 (5)": claim(general_motion),
    # 2.1.2
    "2.1.2 (6)": expect(dh_matrix, dh_env(), {"R": (homogeneous_rotation, 2)}, note=DH_NOTE),
    "2.1.2 (6) matrix": expect(dh_matrix, note=DH_NOTE),
    # 2.1.3
    "2.1.3 (1)": identity(env_213, note="g a general element of SE(3), e = I (4x4)."),
    "2.1.3 (1) b": identity(env_213, note="g a general element of SE(3), e = I (4x4)."),
    "2.1.3 (2)": claim(orthogonal_group),
    "2.1.3 SO(n) naming": claim(special_orthogonal),
    "2.1.3 SO(2)": claim(so2),
    "2.1.3 (3)": claim(homogeneous_form),
    "2.1.3 (4)": expect(frame_change, env_213, note=(
        "The engine's transform [[R, t], [0, 1]] (frame j in frame i) applied to (p_j, 1).")),
    "2.1.3 (5)": identity(env_213, explanation=(
        "The printed homogeneous relation does not give the engine's change of frame: a point with "
        "coordinates p_j in frame j has coordinates p_i = R p_j + t in frame i, i.e. (p_i, 1) = T (p_j, 1) "
        "with T = [[R, t], [0, 1]]."),
        consequence="The homogeneous form of the change of frame (4) would be wrong.", note=(
        "p_i is the engine's change of frame of p_j (not the printed (4)); T = [[R, t], [0, 1]] as in (3).")),
    # 2.1.4
    "2.1.4 (1)": expect(lambda: general_quat("q"), quaternion_env(), note=(
        "The quaternion (q0, qx, qy, qz), scalar first, on the units 1, i, j, k.")),
    "2.1.4 (2)": quat_identity(),
    "2.1.4 (2) j": quat_identity(),
    "2.1.4 (2) k": quat_identity(),
    "2.1.4 (2) ijk": quat_identity(),
    "2.1.4 (3)": quat_identity(),
    "2.1.4 (3) ji": quat_identity(
        explanation=("The thesis prints ij = ji = k, but quaternion units anticommute: from i^2 = j^2 = k^2 "
                     "= ijk = -1 (2), ji = -k (the Hamilton product gives j*i = -k), as the neighbouring "
                     "jk = -kj and ki = -ik show; it should read ij = -ji = k."),
        consequence=("A typo: the product Q(r) (6) and the vector form (20) are printed with the correct "
                     "sign (ji = -k).")),
    "2.1.4 (3) jk": quat_identity(),
    "2.1.4 (3) kj": quat_identity(),
    "2.1.4 (3) ki": quat_identity(),
    "2.1.4 (3) ik": quat_identity(),
    "2.1.4 (4)": expect(lambda: hamilton(env_214()["r"], env_214()["q"]), env_214, note=(
        "The expansion by distributivity with Hamilton's table of the units.")),
    "2.1.4 (5)": quat_identity(note="Q(r) of (6)."),
    "2.1.4 (6)": expect(lambda: left_matrix(env_214()["r"]), env_214, note=(
        "The matrix of left multiplication x -> r * x, from Hamilton's table.")),
    "2.1.4 (7)": quat_identity(
        derived="q*r = W(r)*q (equivalently r*q = W(q)*r)",
        explanation=("The thesis prints r * q = W(r) q, but with W(r) as printed in (8) (the matrix of right "
                     "multiplication, obtained from Hamilton's table) W(r) q = q * r, and "
                     "W(r) q - r * q = q * r - r * q = 2 [0, qvec x rvec] is not zero; the correct statement is "
                     "q * r = W(r) q (equivalently r * q = W(q) r, as (15) says)."),
        consequence=("A typo: (15) Q(r) q = W(q) r and (18) are printed correctly and hold only with "
                     "W(r) q = q * r; W is not used in the later applications (3.1.4 works with products q V q^-1).")),
    "2.1.4 (8)": expect(lambda: right_matrix(env_214()["r"]), env_214, note=(
        "The matrix of right multiplication x -> x * r, from Hamilton's table (so W(r) q = q * r).")),
    "2.1.4 (9)": claim(sub_matrix),
    "2.1.4 (10)": block_expect(lambda: left_matrix(env_214()["r"]), K_ANTISYMMETRIC, (
        "With K(rvec) the antisymmetric (cross-product) matrix the text defines, K(rvec) w = rvec x w; "
        "with (12) as printed, entry (3, 4) would be +rx instead of -rx.")),
    "2.1.4 (11)": block_expect(lambda: right_matrix(env_214()["r"]), K_ANTISYMMETRIC, (
        "With K(rvec) the antisymmetric (cross-product) matrix, as for (10).")),
    "2.1.4 (12)": expect(
        lambda: cross_matrix(env_214()["rvec"]), env_214,
        explanation=("Entry (2, 3) of K(rvec) is printed +rx; the antisymmetric matrix of rvec, the one with "
                     "K(rvec) w = rvec x w that (10) and (11) need to reproduce (6) and (8), has -rx there "
                     "(the printed matrix is not even antisymmetric: its entries (2, 3) and (3, 2) are both rx)."),
        consequence=("A sign typo: Q(r) (6) and W(r) (8) are printed correctly, and (10), (11) hold with the "
                     "correct K; K(rvec) is not used numerically later.")),
    "2.1.4 (13)": identity(env_214, note="r^T r I = |r|^2 I."),
    "2.1.4 (13) b": identity(env_214),
    "2.1.4 (14)": identity(env_214),
    "2.1.4 (14) b": identity(env_214),
    "2.1.4 (15)": identity(env_214, note="Both sides are r * q (W(q) r = r * q)."),
    "2.1.4 (16)": identity(env_214, note="Q(r)^T r = rbar * r = |r|^2 e."),
    "2.1.4 (16) b": identity(env_214, note="W(r)^T r = r * rbar = |r|^2 e."),
    "2.1.4 (17)": identity(env_214, note="Associativity: r * (q * x) = (r * q) * x."),
    "2.1.4 (18)": identity(env_214, note="(x * q) * r = x * (q * r), with W(r) q = q * r."),
    "2.1.4 (19)": identity(env_214, note="Left and right multiplications commute (associativity)."),
    "2.1.4 e": claim(unit_quaternion_e),
    "2.1.4 (20)": expect(lambda: hamilton(env_214()["q"], env_214()["r"]), env_214, note=(
        "The vector form agrees with the product from Hamilton's table.")),
    "2.1.4 (21)": quat_identity(assume={S("q0"): 0, S("r0"): 0}, note=(
        "For pure quaternions q, r (q0 = r0 = 0), as the thesis states: q * r + r * q is then the real "
        "-2 qvec . rvec; for general quaternions it is not (it has the extra terms 2 q0 r0 and "
        "2 (q0 rvec + r0 qvec)).")),
    "2.1.4 (22)": quat_identity(assume={S("q0"): 0, S("r0"): 0}, note=(
        "For pure quaternions q, r, as the thesis states: q * r - r * q = 2 [0, qvec x rvec] "
        "(this part also holds for general quaternions).")),
    "2.1.4 (23)": expect(lambda: hamilton(conjugate(env_214()["r"]), env_214()["q"]).scalar, env_214, note=(
        "The real part of rbar * q, the Euclidean inner product of R^4.")),
    "2.1.4 q.q": expect(lambda: hamilton(env_214()["q"], conjugate(env_214()["q"])).scalar, env_214, note=(
        "|q|^2 as the real part of q * qbar.")),
    "2.1.4 (24)": expect(lambda: conjugate(env_214()["q"]), env_214, note=(
        "qbar = -(q + iqi + jqj + kqk)/2.")),
    "2.1.4 Q(qbar)": expect(lambda: left_matrix(conjugate(env_214()["q"])), env_214, note=(
        "The left-multiplication matrix of qbar, from Hamilton's table.")),
    "2.1.4 W(qbar)": expect(lambda: right_matrix(conjugate(env_214()["q"])), env_214, note=(
        "The right-multiplication matrix of qbar, from Hamilton's table.")),
    "2.1.4 (25)": quat_identity(note="q * qbar is the real quaternion q . q."),
    "2.1.4 (25) b": expect(lambda: hamilton(env_214()["q"], conjugate(env_214()["q"])).scalar, env_214),
    "2.1.4 (26)": claim(quaternion_inverse),
    "2.1.4 unit inverse": claim(unit_inverse),
    "2.1.4 (27)": claim(rotation_quaternion),
    # 2.2.1
    "2.2.1 (1)": claim(chain_product),
    "2.2.1 (2)": claim(pose_form),
}
