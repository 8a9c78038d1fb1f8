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

The words of the verdicts (notes, errata, remarks) are data: ``sections_2.toml``
beside this module, filled with the values these checks compute (:mod:`derive.thesis.prose`).
"""

from __future__ import annotations

import re
from functools import reduce
from pathlib import Path

import sympy as sp

from derive import kinematics
from derive.algebra import geometry as geo
from derive.algebra import quaternion as quatlib
from derive.algebra.expr import symbol
from derive.models import loader
from derive.thesis import prose
from derive.thesis.algebra import NotationError, Quat, axis_env, compare, cross, evaluate, quaternion_env, rotation, vec
from derive.thesis.check import Check, Verdict, claim, entry_by_id, expect, identity, printed_value, verdict_of
from derive.thesis.shared import per_run

PROSE = prose.load(__name__)
HERE = Path(__file__).resolve().parent  # beside this module: model_*.toml, the chains these checks build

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
    """A general 3-vector (name_x, name_y, name_z) of real symbols."""
    return sp.Matrix([S(f"{name}{c}") for c in "xyz"])


def claim_verdict(ok: bool, derived=None, values: dict | None = None) -> Verdict:
    """The verdict of a hand-written claim check (``ok`` decided by exact comparisons).

    ``derived`` None: the entry's ``derived`` text; the difference is its ``difference`` text.
    """
    return Verdict("match" if ok else "mismatch", derived, method="claim", values=values or {})


# --- 2.1.1 rotations and Euler angles ------------------------------------------------

def zyz(phi, theta, psi) -> sp.Matrix:
    """The Euler matrix of 2.1.1 as the product of its factors: phi about z, theta about y, psi about z."""
    return geo.rot_z(psi) * geo.rot_y(theta) * geo.rot_z(phi)


# The printed R(Phi_x, Phi_y, Phi_z) is the product of three printed matrices, transcribed as the
# entries "... factor z", "factor y", "factor x"; the rhs R(Phiz, k)*R(Phiy, j)*R(Phix, i) names them.
FACTORS = {"i": ("2.1.1 R(Phix,Phiy,Phiz) factor x", "Phix"),
           "j": ("2.1.1 R(Phix,Phiy,Phiz) factor y", "Phiy"),
           "k": ("2.1.1 R(Phix,Phiy,Phiz) factor z", "Phiz")}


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
    """2.1.1: the printed product R(Phiz, k) R(Phiy, j) R(Phix, i) of the printed factors against rpy_matrix."""
    printed = evaluate(entry["rhs"], axis_env(), {"R": (printed_factor, 2)}, entry["id"])
    derived = geo.rpy_matrix(S("Phix"), S("Phiy"), S("Phiz"))
    return verdict_of(compare(printed, derived), derived)


def env_211() -> dict:
    """Names of 2.1.1: the axes i, j, k, a general unit axis v, R = R(Phi, v), w = R(theta, j) k."""
    v = unit_vector("v")
    Phi, theta = S("Phi"), S("theta")
    return {**axis_env(), "v": v, "R": geo.rot(v, Phi),
            "w": sp.Matrix([sp.sin(theta), 0, sp.cos(theta)])}



@per_run
def wrist_matrix() -> sp.Matrix:
    """Orientation of the 3-R wrist (axes z, y, z through one point) by the engine's chain product."""
    model = loader.load_model(HERE / "model_wrist3r.toml")
    return sp.Matrix(kinematics.Ke(model))[:3, :3]


def wrist_K(*angles):
    """K(theta1, theta2, theta3): the engine's wrist orientation at the given joint angles."""
    joints = (S("theta1"), S("theta2"), S("theta3"))
    return wrist_matrix().xreplace(dict(zip(joints, angles)))


def no_angle_in(interval: sp.Interval, equation: sp.Expr, angle: sp.Symbol) -> bool:
    """True when ``equation`` = 0 has no solution for ``angle`` in ``interval``."""
    return sp.solveset(equation, angle, interval) == sp.S.EmptySet


def rotation_sense(entry: dict) -> Verdict:
    """2.1.1: R(Phi, k) turns x towards y, R(-Phi, v) = R(Phi, -v), and the printed range of Phi."""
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
    return claim_verdict(not missed)


def euler_axes(entry: dict) -> Verdict:
    """2.1.1: the axes of the printed Euler angles (z, y, z) against their printed names roll, pitch, yaw."""
    phi, theta, psi = S("phi"), S("theta"), S("psi")
    printed = printed_value(entry_by_id("2.1.1 R(phi,theta,psi)"), axis_env())
    axes_ok = compare(printed, zyz(phi, theta, psi)).equal
    if not axes_ok:
        raise AssertionError("the printed Euler matrix is not Rz(psi) Ry(theta) Rz(phi)")
    return Verdict("mismatch", method="claim", category="text")


def euler_ranges(entry: dict) -> Verdict:
    """2.1.1: the printed ranges of the z-y-z Euler angles against the rotations they must reach."""
    theta = S("theta")
    example = geo.rot((1, 0, 0), PI)  # the half-turn about x, R33 = -1
    cos_theta = zyz(S("phi"), theta, S("psi"))[2, 2]
    missed = no_angle_in(sp.Interval.Ropen(0, PI), cos_theta - example[2, 2], theta)
    reached = compare(zyz(0, PI, PI), example).equal
    return claim_verdict(not (missed and reached))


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


def same_matrix_claim(entry: dict, matrix: sp.Matrix, a: sp.Symbol, b: sp.Symbol) -> Verdict:
    """'The same matrix for every <printed lhs> = constante': the combination is read from the entry.

    The entry's texts name the printed combination ``${combination}`` and the second angle ``${angle}``.
    """
    combination = evaluate(entry["lhs"], {}, where=entry["id"])
    ok = constant_on_level_sets(matrix, combination, a, b)
    return claim_verdict(ok, matrix, {"combination": combination, "angle": b})


def gimbal_lock(entry: dict) -> Verdict:
    """2.1.1: at Phiy = pi/2 the matrix depends on the printed combination of Phix and Phiz alone."""
    Phix, Phiz = S("Phix"), S("Phiz")
    return same_matrix_claim(entry, geo.rpy_matrix(Phix, PI / 2, Phiz), Phix, Phiz)


def euler_duplication(entry: dict) -> Verdict:
    """2.1.1 (3): at theta = 0 the Euler matrix depends on the printed combination of phi and psi alone."""
    phi, psi = S("phi"), S("psi")
    return same_matrix_claim(entry, zyz(phi, 0, psi), phi, psi)


WRIST_ASSIGNMENTS = ("2.1.1 (4) psi", "2.1.1 (4) theta", "2.1.1 (4) phi")


def wrist_euler() -> Check:
    """The printed psi = theta1, theta = theta2, phi = theta3 (this entry and its two siblings),
    substituted into the z-y-z product, against the engine's wrist matrix."""
    def check(entry: dict) -> Verdict:
        assignment = {}
        for key in WRIST_ASSIGNMENTS:
            lhs, rhs = printed_value(entry if key == entry["id"] else entry_by_id(key), {})
            assignment[lhs] = rhs
        printed = zyz(S("phi"), S("theta"), S("psi")).xreplace(assignment)
        derived = wrist_matrix()
        assignments = ", ".join(f"{k} = {v}" for k, v in assignment.items())
        return verdict_of(compare(printed, derived), derived, {"assignments": assignments})
    return claim(check)


def general_motion(entry: dict) -> Verdict:
    """2.1.1 (5): the printed block matrix [[R(theta, v), t], [0, 1]] acting on a point (p, 1)."""
    theta, v, t, p = S("theta"), unit_vector("v"), symbolic_vector("t"), symbolic_vector("p")
    M = printed_value(entry, {**env_211(), "v": v, "t": t})
    moved = M * vec(p, 1)
    derived = vec(geo.rot(v, theta) * p + t, 1)
    return verdict_of(compare(moved, derived), geo.homogeneous(geo.rot(v, theta), t))


# --- 2.1.2 Denavit-Hartenberg ----------------------------------------------------------

def dh_env() -> dict:
    """The unit axes x, y, z of 2.1.2 (columns of the identity)."""
    e = sp.eye(3)
    return {"x": e[:, 0], "y": e[:, 1], "z": e[:, 2]}


def homogeneous_rotation(a, b):
    """R(a, b) of 2.1.2 (6) as a 4x4 homogeneous rotation (angle and axis in either order)."""
    return geo.homogeneous(rotation(a, b))


def dh_matrix() -> sp.Matrix:
    """The engine's modified (Khalil-Kleinfinger) DH matrix Rx(alpha_j) Tx(d_j) Rz(theta_j) Tz(r_j), 4x4."""
    alpha, d, theta, r = S("alpha_j"), S("d_j"), S("theta_j"), S("r_j")
    return geo.dh_modified(alpha, d, theta, r)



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
    """True when matrix Q makes every member of the printed condition equal (I the identity of its size)."""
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
    failures = "; ".join(PROSE.text("orthogonal group", case, matrices=", ".join(names))
                         for case, names in (("orthogonal fail", rejected), ("others satisfy", accepted)) if names)
    return claim_verdict(not rejected and not accepted, values={"condition": condition, "failures": failures})


def special_orthogonal(entry: dict) -> Verdict:
    """2.1.3: the group of rotations, printed O(n, F) where SO(n, F) is meant (a text error)."""
    A, B = general_rotation(), reflection()
    conjugate = B * A * B.T
    normal = compare(sp.Matrix([conjugate.det(method="berkowitz")]), sp.ones(1, 1)).equal and \
        compare(conjugate.T * conjugate, sp.eye(3)).equal
    if not normal:
        raise AssertionError("B A B^T should be a rotation for A in SO(3), B in O(3)")
    return Verdict("mismatch", method="claim", category="text")


def so2(entry: dict) -> Verdict:
    """2.1.3: the printed SO(2) matrix against the planar rotation by theta (orthogonal, determinant 1)."""
    theta = S("theta")
    M = printed_value(entry, {})
    derived = geo.rot_z(theta)[:2, :2]
    if not (compare(M.T * M, sp.eye(2)).equal and compare(sp.Matrix([M.det()]), sp.ones(1, 1)).equal):
        raise AssertionError("the printed SO(2) matrix should be orthogonal with determinant 1")
    return verdict_of(compare(M, derived), derived)


def homogeneous_form(entry: dict) -> Verdict:
    """2.1.3 (3): the printed [[R, t], [0, 1]] against the engine's homogeneous transform."""
    env = env_213()
    M = printed_value(entry, env)
    derived = geo.homogeneous(env["R"], env["t"])
    return verdict_of(compare(M, derived), derived)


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
    """The units 1, i, j, k as quaternions."""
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
    """A general quaternion (name0, namex, namey, namez), scalar first."""
    return Quat(sp.Matrix([S(f"{name}{c}") for c in "0xyz"]))


def env_214() -> dict:
    """Names of 2.1.4: the units i, j, k, general quaternions r, q, their vector parts rvec, qvec, and qbar."""
    r, q = general_quat("r"), general_quat("q")
    return {**quaternion_env(), "r": r, "q": q, "rvec": r.vector, "qvec": q.vector, "qbar": conjugate(q)}


def cross_matrix(v: sp.Matrix) -> sp.Matrix:
    """K(v) with K(v) w = v x w: its columns are v x (unit axes)."""
    return sp.Matrix.hstack(*[cross(v, sp.eye(3)[:, n]) for n in range(3)])


K_ANTISYMMETRIC = {"K": (cross_matrix, 1)}


def quat_identity(assume: dict | None = None, corrected_in_text: bool = False) -> Check:
    """An equation between quaternions, a real (a real quaternion) or a 3-vector (a pure quaternion).

    As check.identity: ``derived`` is the lhs as evaluated (what the printed rhs should be), or
    with ``corrected_in_text`` the corrected relation written in the entry's ``derived`` text;
    ``difference`` is printed rhs - lhs.
    """
    def check(entry: dict) -> Verdict:
        lhs, rhs = printed_value(entry, env_214())
        a, b = Quat.of(lhs), Quat.of(rhs)
        return verdict_of(compare(b, a, assume=assume), None if corrected_in_text else a)
    return claim(check)


def env_214_blocks() -> dict:
    """The names of 2.1.4 and I, the 3x3 identity, for the printed block matrices (10), (11)."""
    return {**env_214(), "I": sp.eye(3)}


def block_expect(derived, functions: dict) -> Check:
    """A printed block matrix (3x3 blocks, I the identity) against ``derived()``."""
    def check(entry: dict) -> Verdict:
        value = printed_value(entry, env_214_blocks(), functions)
        ours = derived()
        return verdict_of(compare(value, ours), ours)
    return claim(check)


def sub_matrix(entry: dict) -> Verdict:
    """2.1.4 (9): the printed 3x3 block against the lower-right blocks of Q(r) and W(r)."""
    r = env_214()["r"]
    printed = printed_value(entry, env_214())
    q_block, w_block = left_matrix(r)[1:, 1:], right_matrix(r)[1:, 1:]
    cmp = compare(sp.Matrix.vstack(printed, printed.T), sp.Matrix.vstack(q_block, w_block))
    return verdict_of(cmp, q_block)


def unit_quaternion_e(entry: dict) -> Verdict:
    """2.1.4: e = 1 is the unit of the Hamilton product: e q = q e = q for a general q."""
    e, q = Quat.of(printed_value(entry, {})), env_214()["q"]
    cmp = compare(sp.Matrix.hstack(hamilton(e, q).m, hamilton(q, e).m), sp.Matrix.hstack(q.m, q.m))
    return verdict_of(cmp, e)


def quaternion_inverse(entry: dict) -> Verdict:
    """2.1.4 (26): the printed q^-1 = qbar / |q|^2 satisfies q x = x q = e."""
    env = env_214()
    q, x = env["q"], Quat.of(printed_value(entry, env)[1])
    e = Quat.of(1)
    cmp = compare(sp.Matrix.hstack(hamilton(q, x).m, hamilton(x, q).m), sp.Matrix.hstack(e.m, e.m))
    derived = Quat(quatlib.inverse(q.m))
    return verdict_of(cmp, derived)


def unit_inverse(entry: dict) -> Verdict:
    """2.1.4: for a unit quaternion q, q qbar = qbar q = e (q written with three angles)."""
    a, b, c = S("q_a"), S("q_b"), S("q_c")
    q = Quat(sp.Matrix([sp.cos(a), sp.sin(a) * sp.cos(b), sp.sin(a) * sp.sin(b) * sp.cos(c),
                        sp.sin(a) * sp.sin(b) * sp.sin(c)]))  # a general unit quaternion
    qbar = conjugate(q)
    e = Quat.of(1)
    cmp = compare(sp.Matrix.hstack(hamilton(q, qbar).m, hamilton(qbar, q).m), sp.Matrix.hstack(e.m, e.m))
    return verdict_of(cmp, qbar)


def rotation_quaternion(entry: dict) -> Verdict:
    """2.1.4 (27): v -> q v qbar with the printed q of (theta, n) against Rodrigues' R(theta, n)."""
    theta, n = S("theta"), unit_vector("n")
    q = Quat.of(evaluate(entry["rhs"], {**quaternion_env(), "nx": n[0], "ny": n[1], "nz": n[2]},
                         where=entry["id"]))
    qbar = conjugate(q)
    columns = [hamilton(hamilton(q, Quat.of(sp.eye(3)[:, m])), qbar).vector for m in range(3)]
    rotated = sp.Matrix.hstack(*columns)
    derived = geo.rot(n, theta)
    return verdict_of(compare(rotated, derived), derived)


# --- 2.2.1 direct geometric model ---------------------------------------------------------

@per_run
def puma():
    """The thesis's PUMA-like 6R arm (model thesis_puma)."""
    return loader.load("thesis_puma")


@per_run
def puma_pose() -> sp.Matrix:
    """T_0n of the thesis's 6R arm by the space-frame product of exponentials e^{S1 q1} ... e^{S6 q6} M."""
    return sp.Matrix(kinematics.poe_space(puma()))


def product(matrices) -> sp.Matrix:
    """The product of 4x4 matrices in order (the identity for none)."""
    return reduce(lambda a, b: a * b, matrices, sp.eye(4))


def chain_product(entry: dict) -> Verdict:
    """The printed rhs with T_01 = A1, T_12 = A2, dots = A3 ... A5, T_nm1_n = A6 (the engine's local
    transforms of the chain), against the pose by an independent route (product of exponentials)."""
    A = kinematics.local_transforms(puma())
    env = {"T_01": A[0], "T_12": A[1], "dots": product(A[2:-1]), "T_nm1_n": A[-1], "T_0n": puma_pose()}
    pose, printed = printed_value(entry, env)
    return verdict_of(compare(printed, pose), pose)


def pose_form(entry: dict) -> Verdict:
    """The printed block form with R_0n and p_0n taken from the pose, against the pose."""
    T = puma_pose()
    R, p = T[:3, :3], T[:3, 3]
    # orthonormal columns with x × y = z: R_0n is in SO(3) (determinant +1), as its name says
    in_so3 = sp.Matrix([*(R.T * R - sp.eye(3)), *(R[:, 0].cross(R[:, 1]) - R[:, 2])])
    if not compare(in_so3, sp.zeros(in_so3.rows, 1)).equal:
        raise AssertionError("the rotation block of the engine's pose is not in SO(3)")
    printed = printed_value(entry, {"R_0n": R, "p_0n": p})
    return verdict_of(compare(printed, T), T)


# --- the checks ----------------------------------------------------------------------------


CHECKS: dict[str, Check] = {
    # 2.1.1
    "2.1.1 R(Phi,k)": expect(lambda: geo.rot((0, 0, 1), S("Phi"))),
    "2.1.1 R(Phi,i)": expect(lambda: geo.rot((1, 0, 0), S("Phi"))),
    "2.1.1 R(Phi,j)": expect(lambda: geo.rot((0, 1, 0), S("Phi"))),
    "2.1.1 rotation sense": claim(rotation_sense),
    "2.1.1 (1)": identity(env_211),
    "2.1.1 (1) det": identity(env_211),
    "2.1.1 (2)": identity(env_211),
    "2.1.1 R(Phix,Phiy,Phiz)": claim(fixed_axis_product),
    "2.1.1 R(Phix,Phiy,Phiz) factor z": expect(lambda: geo.rot_z(S("Phiz"))),
    "2.1.1 R(Phix,Phiy,Phiz) factor y": expect(lambda: geo.rot_y(S("Phiy"))),
    "2.1.1 R(Phix,Phiy,Phiz) factor x": expect(lambda: geo.rot_x(S("Phix"))),
    "2.1.1 R(Phix,Phiy,Phiz) expanded": expect(lambda: geo.rpy_matrix(S("Phix"), S("Phiy"), S("Phiz"))),
    "2.1.1 R(Phix,pi/2,Phiz)": expect(lambda: geo.rpy_matrix(S("Phix"), PI / 2, S("Phiz"))),
    "2.1.1 Phix - Phiz constant": claim(gimbal_lock),
    "2.1.1 Euler angle axes": claim(euler_axes),
    "2.1.1 R(phi,theta,psi)": expect(lambda: zyz(S("phi"), S("theta"), S("psi"))),
    "2.1.1 Euler ranges": claim(euler_ranges),
    "2.1.1 (3)": claim(euler_duplication),
    "2.1.1 (4)": expect(wrist_matrix, axis_env(), {"K": (wrist_K, 3)}),
    "2.1.1 (4) psi": wrist_euler(),
    "2.1.1 (4) theta": wrist_euler(),
    "2.1.1 (4) phi": wrist_euler(),
    "2.1.1 (5)": claim(general_motion),
    # 2.1.2
    "2.1.2 (6)": expect(dh_matrix, dh_env(), {"R": (homogeneous_rotation, 2)}),
    "2.1.2 (6) matrix": expect(dh_matrix),
    # 2.1.3
    "2.1.3 (1)": identity(env_213),
    "2.1.3 (1) b": identity(env_213),
    "2.1.3 (2)": claim(orthogonal_group),
    "2.1.3 SO(n) naming": claim(special_orthogonal),
    "2.1.3 SO(2)": claim(so2),
    "2.1.3 (3)": claim(homogeneous_form),
    "2.1.3 (4)": expect(frame_change, env_213),
    "2.1.3 (5)": identity(env_213),
    # 2.1.4
    "2.1.4 (1)": expect(lambda: general_quat("q"), quaternion_env()),
    "2.1.4 (2)": quat_identity(),
    "2.1.4 (2) j": quat_identity(),
    "2.1.4 (2) k": quat_identity(),
    "2.1.4 (2) ijk": quat_identity(),
    "2.1.4 (3)": quat_identity(),
    "2.1.4 (3) ji": quat_identity(),
    "2.1.4 (3) jk": quat_identity(),
    "2.1.4 (3) kj": quat_identity(),
    "2.1.4 (3) ki": quat_identity(),
    "2.1.4 (3) ik": quat_identity(),
    "2.1.4 (4)": expect(lambda: hamilton(env_214()["r"], env_214()["q"]), env_214),
    "2.1.4 (5)": quat_identity(),
    "2.1.4 (6)": expect(lambda: left_matrix(env_214()["r"]), env_214),
    "2.1.4 (7)": quat_identity(corrected_in_text=True),
    "2.1.4 (8)": expect(lambda: right_matrix(env_214()["r"]), env_214),
    "2.1.4 (9)": claim(sub_matrix),
    "2.1.4 (10)": block_expect(lambda: left_matrix(env_214()["r"]), K_ANTISYMMETRIC),
    "2.1.4 (11)": block_expect(lambda: right_matrix(env_214()["r"]), K_ANTISYMMETRIC),
    "2.1.4 (12)": expect(lambda: cross_matrix(env_214()["rvec"]), env_214),
    "2.1.4 (13)": identity(env_214),
    "2.1.4 (13) b": identity(env_214),
    "2.1.4 (14)": identity(env_214),
    "2.1.4 (14) b": identity(env_214),
    "2.1.4 (15)": identity(env_214),
    "2.1.4 (16)": identity(env_214),
    "2.1.4 (16) b": identity(env_214),
    "2.1.4 (17)": identity(env_214),
    "2.1.4 (18)": identity(env_214),
    "2.1.4 (19)": identity(env_214),
    "2.1.4 e": claim(unit_quaternion_e),
    "2.1.4 (20)": expect(lambda: hamilton(env_214()["q"], env_214()["r"]), env_214),
    "2.1.4 (21)": quat_identity(assume={S("q0"): 0, S("r0"): 0}),
    "2.1.4 (22)": quat_identity(assume={S("q0"): 0, S("r0"): 0}),
    "2.1.4 (23)": expect(lambda: hamilton(conjugate(env_214()["r"]), env_214()["q"]).scalar, env_214),
    "2.1.4 q.q": expect(lambda: hamilton(env_214()["q"], conjugate(env_214()["q"])).scalar, env_214),
    "2.1.4 (24)": expect(lambda: conjugate(env_214()["q"]), env_214),
    "2.1.4 Q(qbar)": expect(lambda: left_matrix(conjugate(env_214()["q"])), env_214),
    "2.1.4 W(qbar)": expect(lambda: right_matrix(conjugate(env_214()["q"])), env_214),
    "2.1.4 (25)": quat_identity(),
    "2.1.4 (25) b": expect(lambda: hamilton(env_214()["q"], conjugate(env_214()["q"])).scalar, env_214),
    "2.1.4 (26)": claim(quaternion_inverse),
    "2.1.4 unit inverse": claim(unit_inverse),
    "2.1.4 (27)": claim(rotation_quaternion),
    # 2.2.1
    "2.2.1 (1)": claim(chain_product),
    "2.2.1 (2)": claim(pose_form),
}
