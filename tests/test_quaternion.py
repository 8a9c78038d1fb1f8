"""Proofs of the quaternion identities of thesis section 2.1.4 and of the dual-quaternion layer.

Polynomial identities are proved with ``sp.expand(a - b) == 0`` on generic real
symbols; identities with angles use ``trig_equal``.  Misprinted equations of the
thesis are checked to be false as printed.
"""

import numpy as np
import pytest
import sympy as sp

from derive.algebra.quaternion import (
    Q, W, DualQuaternion, conj, dot, from_axis_angle, from_matrix, inverse, norm,
    norm2, pure, qmul, quat, rodrigues, rotate, scalar, skew, to_matrix, vector,
)
from derive.algebra.trig import trig_equal, trig_is_zero

r0, rx, ry, rz, q0, qx, qy, qz, p0, px, py, pz = sp.symbols("r0 rx ry rz q0 qx qy qz p0 px py pz", real=True)
R_ = quat(r0, rx, ry, rz)
Q_ = quat(q0, qx, qy, qz)
P_ = quat(p0, px, py, pz)
E = quat(1, 0, 0, 0)
I_, J_, K_ = quat(0, 1, 0, 0), quat(0, 0, 1, 0), quat(0, 0, 0, 1)
theta, phi, a, b = sp.symbols("theta phi a b", real=True)
t = sp.Matrix(sp.symbols("t1:4", real=True))
u = sp.Matrix(sp.symbols("u1:4", real=True))
v = sp.Matrix(sp.symbols("v1:4", real=True))
Z_AXIS = sp.Matrix([0, 0, 1])


def is_zero(m) -> bool:
    m = sp.Matrix(m) if not isinstance(m, sp.Expr) else sp.Matrix([m])
    return all(sp.expand(x) == 0 for x in m)


def poly_equal(x, y) -> bool:
    return is_zero(sp.Matrix(x) - sp.Matrix(y))


def rational_axis():
    """Exactly unit axis n = m / D for all real a, b (inverse stereographic projection)."""
    D = 1 + a**2 + b**2
    return sp.Matrix([2 * a, 2 * b, 1 - a**2 - b**2]) / D, D


def numerator_is_trig_zero(m) -> bool:
    # Clear the common denominator (a power of 1 + a^2 + b^2 > 0) and prove the numerator zero.
    return all(trig_is_zero(sp.fraction(sp.together(x))[0]) for x in m)


# --- eqs. (2), (3): the units i, j, k -------------------------------------------------

def test_eq2_units_square_to_minus_one():
    for unit in (I_, J_, K_):
        assert qmul(unit, unit) == -E
    assert qmul(qmul(I_, J_), K_) == -E


def test_eq2_products_of_units():
    assert qmul(I_, J_) == K_ and qmul(J_, I_) == -K_
    assert qmul(J_, K_) == I_ and qmul(K_, J_) == -I_
    assert qmul(K_, I_) == J_ and qmul(I_, K_) == -J_


def test_eq3_as_printed_ij_equals_ji_is_false():
    # Printed: ij = ji = k.  Only ij = k holds; ji = -k.
    assert qmul(I_, J_) == K_
    assert qmul(J_, I_) != K_


# --- eqs. (5)-(12): product matrices ----------------------------------------------------

def test_eq5_eq6_left_product_is_Q():
    assert poly_equal(Q(R_) * Q_, qmul(R_, Q_))


def test_eq8_right_product_is_W():
    assert poly_equal(W(R_) * Q_, qmul(Q_, R_))


def test_eq7_as_printed_r_q_equals_W_r_q_is_false():
    assert not poly_equal(qmul(R_, Q_), W(R_) * Q_)
    # The difference is exactly the commutator [0, 2 r x q].
    assert poly_equal(qmul(R_, Q_) - W(R_) * Q_, pure(2 * vector(R_).cross(vector(Q_))))
    assert qmul(I_, J_) != W(I_) * J_  # concrete counterexample: ij = k, W(i) j = ji = -k


def test_eq9_W_is_Q_with_lower_block_transposed():
    expected = Q(R_).copy()
    expected[1:, 1:] = Q(R_)[1:, 1:].T
    assert W(R_) == expected


def test_eq10_eq11_block_forms():
    rv = vector(R_)
    Kr = skew(rv)
    assert Q(R_) == sp.Matrix(sp.BlockMatrix([[sp.Matrix([[r0]]), -rv.T], [rv, r0 * sp.eye(3) + Kr]]))
    assert W(R_) == sp.Matrix(sp.BlockMatrix([[sp.Matrix([[r0]]), -rv.T], [rv, r0 * sp.eye(3) - Kr]]))
    # And written out entry by entry, as the thesis prints (6).
    assert Q(R_) == sp.Matrix([[r0, -rx, -ry, -rz], [rx, r0, -rz, ry], [ry, rz, r0, -rx], [rz, -ry, rx, r0]])


def test_eq12_skew_is_cross_product_matrix():
    Kr = skew(vector(R_))
    assert Kr == sp.Matrix([[0, -rz, ry], [rz, 0, -rx], [-ry, rx, 0]])
    assert Kr.T == -Kr
    assert poly_equal(Kr * u, vector(R_).cross(u))


def test_eq12_as_printed_is_not_antisymmetric_and_breaks_eq6():
    misprinted = sp.Matrix([[0, -rz, ry], [rz, 0, rx], [-ry, rx, 0]])
    assert misprinted.T != -misprinted
    rv = vector(R_)
    bad_Q = sp.Matrix(sp.BlockMatrix([[sp.Matrix([[r0]]), -rv.T], [rv, r0 * sp.eye(3) + misprinted]]))
    assert not poly_equal(bad_Q * Q_, qmul(R_, Q_))


# --- eqs. (13)-(19): algebra of Q and W -------------------------------------------------

@pytest.mark.parametrize("M", [Q, W], ids=["eq13_Q", "eq14_W"])
def test_eq13_eq14_orthogonal_up_to_norm(M):
    n2 = (R_.T * R_)[0]
    assert poly_equal(M(R_).T * M(R_), n2 * sp.eye(4))
    assert poly_equal(M(R_) * M(R_).T, n2 * sp.eye(4))


def test_eq15_Q_r_q_equals_W_q_r():
    assert poly_equal(Q(R_) * Q_, W(Q_) * R_)


def test_eq16_transposes_map_r_to_norm_times_e():
    n2 = (R_.T * R_)[0]
    assert poly_equal(Q(R_).T * R_, n2 * E)
    assert poly_equal(W(R_).T * R_, n2 * E)


def test_eq17_Q_is_a_homomorphism():
    assert poly_equal(Q(R_) * Q(Q_), Q(Q(R_) * Q_))


def test_eq18_W_is_an_antihomomorphism():
    assert poly_equal(W(R_) * W(Q_), W(W(R_) * Q_))


def test_eq19_Q_and_W_transpose_commute():
    assert poly_equal(Q(R_) * W(Q_).T, W(Q_).T * Q(R_))


def test_transposes_are_matrices_of_the_conjugate():
    assert Q(R_).T == Q(conj(R_))
    assert W(R_).T == W(conj(R_))


# --- eqs. (20)-(26): products, conjugate, norm, inverse -----------------------------------

# Hamilton's rules as a table: unit_a * unit_b = sign * unit_c (0 = 1, 1 = i, 2 = j, 3 = k).
_TABLE = {
    (0, 0): (1, 0), (0, 1): (1, 1), (0, 2): (1, 2), (0, 3): (1, 3),
    (1, 0): (1, 1), (1, 1): (-1, 0), (1, 2): (1, 3), (1, 3): (-1, 2),
    (2, 0): (1, 2), (2, 1): (-1, 3), (2, 2): (-1, 0), (2, 3): (1, 1),
    (3, 0): (1, 3), (3, 1): (1, 2), (3, 2): (-1, 1), (3, 3): (-1, 0),
}


def test_eq20_vector_form_equals_componentwise_product():
    by_components = sp.zeros(4, 1)
    for (i, j), (sign, k) in _TABLE.items():
        by_components[k] += sign * R_[i] * Q_[j]
    assert poly_equal(qmul(R_, Q_), by_components)


def test_eq21_product_of_pure_quaternions():
    assert poly_equal(qmul(pure(u), pure(v)), sp.Matrix([-u.dot(v), *u.cross(v)]))


def test_eq22_pure_quaternion_squares_to_minus_norm():
    assert poly_equal(qmul(pure(u), pure(u)), -u.dot(u) * E)
    assert poly_equal(qmul(pure(u), pure(v)) + qmul(pure(v), pure(u)), -2 * u.dot(v) * E)


def test_eq23_dot_product():
    assert sp.expand(dot(R_, Q_) - (r0 * q0 + rx * qx + ry * qy + rz * qz)) == 0
    assert poly_equal(dot(R_, Q_) * E, (qmul(R_, conj(Q_)) + qmul(Q_, conj(R_))) / 2)


def test_eq24_conjugate_reverses_products():
    assert conj(R_) == quat(r0, -rx, -ry, -rz)
    assert poly_equal(conj(qmul(R_, Q_)), qmul(conj(Q_), conj(R_)))


def test_eq25_product_with_conjugate_is_norm():
    assert poly_equal(qmul(Q_, conj(Q_)), norm2(Q_) * E)
    assert poly_equal(qmul(conj(Q_), Q_), norm2(Q_) * E)
    assert norm(quat(1, 2, 2, 4)) == 5


def test_eq26_inverse():
    prod = qmul(Q_, inverse(Q_))
    assert all(sp.cancel(x - y) == 0 for x, y in zip(prod, E))
    assert inverse(quat(1, 1, 1, 1)) == quat(1, -1, -1, -1) / 4


def test_scalar_and_vector_parts():
    assert scalar(R_) == r0 and vector(R_) == sp.Matrix([rx, ry, rz])
    assert pure(u) == sp.Matrix([0, *u])


# --- eq. (27): rotations ----------------------------------------------------------------

def test_eq27_rotation_equals_rodrigues_for_rational_unit_axis():
    n, _ = rational_axis()
    assert sp.expand(sp.cancel(n.dot(n))) == 1
    diff = rotate(from_axis_angle(n, theta), v) - rodrigues(n, theta) * v
    assert numerator_is_trig_zero(diff)


@pytest.mark.parametrize("axis", [(1, 0, 0), (0, 1, 0), (0, 0, 1),
                                  (sp.Rational(3, 13), sp.Rational(4, 13), sp.Rational(12, 13))])
def test_eq27_rotation_equals_rodrigues_numeric_axes(axis):
    q = from_axis_angle(axis, theta)
    assert trig_equal(rotate(q, v), rodrigues(axis, theta) * v)
    assert trig_equal(to_matrix(q), rodrigues(axis, theta))


def test_to_matrix_equals_rodrigues_for_rational_unit_axis():
    n, _ = rational_axis()
    assert numerator_is_trig_zero(to_matrix(from_axis_angle(n, theta)) - rodrigues(n, theta))


def test_to_matrix_is_rotate_and_orthogonal_up_to_norm():
    Rq = to_matrix(Q_)
    assert poly_equal(Rq * v, rotate(Q_, v))
    assert poly_equal(Rq.T * Rq, norm2(Q_) ** 2 * sp.eye(3))
    # For a non-unit q the inverse gives the same rotation, divided by |q|^2.
    assert all(sp.cancel(x - y / norm2(Q_)) == 0 for x, y in zip(rotate(Q_, v, unit=False), Rq * v))


def test_from_matrix_roundtrip_numeric_random():
    rng = np.random.default_rng(2012)
    samples = [rng.normal(size=4) for _ in range(150)]
    # Half-turns and near half-turns force the three diagonal branches of Shepperd's method.
    samples += [np.array([1e-4, *rng.normal(size=3)]) for _ in range(30)]
    samples += [np.array([0.0, *np.eye(3)[k]]) + 1e-3 * rng.normal(size=4) for k in range(3) for _ in range(10)]
    for s in samples:
        s = s / np.linalg.norm(s)
        q = sp.Matrix(s.tolist())
        back = np.array(from_matrix(to_matrix(q)), dtype=float).ravel()
        assert min(np.abs(back - s).max(), np.abs(back + s).max()) < 1e-12
        assert back[0] >= 0


@pytest.mark.parametrize("axis,angle", [((1, 0, 0), sp.pi), ((0, 1, 0), sp.pi), ((0, 0, 1), sp.pi),
                                        ((0, 0, 1), sp.pi / 6), ((0, 0, 1), -sp.pi / 2),
                                        ((sp.Rational(3, 13), sp.Rational(4, 13), sp.Rational(12, 13)), sp.pi)])
def test_from_matrix_exact_constants(axis, angle):
    q = from_matrix(rodrigues(axis, angle))
    expected = from_axis_angle(axis, angle)
    assert expected[0] >= 0
    assert all(sp.simplify(x - y) == 0 for x, y in zip(q, expected))
    assert not q.has(sp.Float)


def test_from_matrix_symbolic_uses_trace_branch():
    R = rodrigues(Z_AXIS, theta)
    q = from_matrix(R)
    assert q[0] == sp.sqrt(1 + R.trace()) / 2
    assert q[1] == 0 and q[2] == 0


def test_from_matrix_symbolic_half_turn_avoids_trace_branch():
    # Half-turn about (cos phi, sin phi, 0): 1 + tr vanishes for all phi.
    n = sp.Matrix([sp.cos(phi), sp.sin(phi), 0])
    R = 2 * n * n.T - sp.eye(3)
    assert trig_is_zero(1 + R.trace())
    q = from_matrix(R)
    assert q[0] == 0
    assert trig_equal(4 * q[1] ** 2, 4 * sp.cos(phi) ** 2)


def test_exact_inputs_stay_exact():
    q = from_axis_angle((0, 0, 1), 1)  # integer angle: cos(1/2), not cos(0.5)
    assert q[0] == sp.cos(sp.Rational(1, 2))
    results = [qmul(quat(1, 2, 3, 4), quat(5, 6, 7, 8)), inverse(quat(1, 2, 3, 4)),
               DualQuaternion.from_rotation_translation(quat(1, 0, 0, 0), (1, 2, 3)).dual]
    assert not any(m.has(sp.Float) for m in results)


# --- dual quaternions -------------------------------------------------------------------

def homogeneous(Rm, tv):
    return Rm.row_join(sp.Matrix(tv)).col_join(sp.Matrix([[0, 0, 0, 1]]))


def test_dual_composition_is_matrix_product():
    A = DualQuaternion.from_rotation_translation(from_axis_angle(Z_AXIS, theta), t)
    B = DualQuaternion.from_rotation_translation(from_axis_angle(Z_AXIS, phi), u)
    assert trig_equal((A * B).to_matrix(), A.to_matrix() * B.to_matrix())
    assert trig_equal(A.to_matrix(), homogeneous(rodrigues(Z_AXIS, theta), t))


def test_dual_composition_generic_quaternions_polynomial():
    # Without unit constraints: |q|^2 q u r = (q u q-bar)(q r) = [0, to_matrix(q) u] * (q r),
    # so 2 |q|^2 dual(AB) = [0, |q|^2 t + R_A u] * (q r), a polynomial identity.
    A = DualQuaternion.from_rotation_translation(Q_, t)
    B = DualQuaternion.from_rotation_translation(R_, u)
    AB = A * B
    assert poly_equal(AB.real, qmul(Q_, R_))
    t_ab = norm2(Q_) * t + to_matrix(Q_) * u
    assert poly_equal(2 * norm2(Q_) * AB.dual, qmul(pure(t_ab), qmul(Q_, R_)))


def test_dual_transform_point_is_homogeneous_product():
    D = DualQuaternion.from_rotation_translation(from_axis_angle(Z_AXIS, theta), t)
    expected = (D.to_matrix() * sp.Matrix([*v, 1]))[:3, 0]
    assert trig_equal(D.transform_point(v), expected)
    assert trig_equal(D.transform_point(v), rodrigues(Z_AXIS, theta) * v + t)
    assert trig_equal(D.translation(), t) and D.rotation() == from_axis_angle(Z_AXIS, theta)


@pytest.mark.parametrize("axis", [(1, 0, 0), (sp.Rational(3, 13), sp.Rational(4, 13), sp.Rational(12, 13))])
def test_dual_prismatic_joint_from_translation(axis):
    d = sp.Symbol("d", real=True)
    n = sp.Matrix(axis)
    P = DualQuaternion.from_translation(d * n)
    assert P.to_matrix() == homogeneous(sp.eye(3), d * n)
    assert poly_equal(P.transform_point(v), v + d * n)
    # Revolute joint about z followed by the prismatic joint: rotation and translation combine.
    chain = DualQuaternion.from_rotation(from_axis_angle(Z_AXIS, theta)) * P
    assert trig_equal(chain.to_matrix(), homogeneous(rodrigues(Z_AXIS, theta), rodrigues(Z_AXIS, theta) * d * n))


def test_dual_conj_reverses_products():
    A, B = DualQuaternion(Q_, P_), DualQuaternion(R_, quat(*t, 1))
    lhs, rhs = (A * B).conj(), B.conj() * A.conj()
    assert poly_equal(lhs.real, rhs.real) and poly_equal(lhs.dual, rhs.dual)


def test_dual_is_frozen_and_hashable():
    D = DualQuaternion.from_translation((1, 2, 3))
    with pytest.raises(AttributeError):
        D.real = E
    assert hash(D) == hash(DualQuaternion.from_translation((1, 2, 3)))


def test_dual_matrix_roundtrip_exact():
    T = homogeneous(rodrigues((0, 0, 1), sp.pi / 3), (1, -2, sp.Rational(1, 2)))
    D = DualQuaternion.from_matrix(T)
    assert all(sp.simplify(x) == 0 for x in D.to_matrix() - T)


def _numpy_rotation(axis, angle):
    K = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
    return np.eye(3) + np.sin(angle) * K + (1 - np.cos(angle)) * K @ K


def _numpy_homogeneous(Rm, tv):
    T = np.eye(4)
    T[:3, :3], T[:3, 3] = Rm, tv
    return T


def test_dual_numeric_random_points():
    n, _ = rational_axis()
    c, d = sp.symbols("c d", real=True)
    m = sp.Matrix([2 * c, 2 * d, 1 - c**2 - d**2]) / (1 + c**2 + d**2)
    A = DualQuaternion.from_rotation_translation(from_axis_angle(n, theta), t)
    B = DualQuaternion.from_rotation_translation(from_axis_angle(m, phi), u)
    args = [theta, a, b, *t, phi, c, d, *u, *v]
    point = sp.lambdify(args, A.transform_point(v), "numpy")
    composed = sp.lambdify(args, (A * B).to_matrix(), "numpy")
    roundtrip = sp.lambdify(args, DualQuaternion.from_matrix(A.to_matrix()).to_matrix(), "numpy")
    rng = np.random.default_rng(7)
    for _ in range(120):
        x = rng.uniform(-3, 3, size=len(args))
        ax = np.array([2 * x[1], 2 * x[2], 1 - x[1] ** 2 - x[2] ** 2]) / (1 + x[1] ** 2 + x[2] ** 2)
        bx = np.array([2 * x[7], 2 * x[8], 1 - x[7] ** 2 - x[8] ** 2]) / (1 + x[7] ** 2 + x[8] ** 2)
        TA = _numpy_homogeneous(_numpy_rotation(ax, x[0]), x[3:6])
        TB = _numpy_homogeneous(_numpy_rotation(bx, x[6]), x[9:12])
        p = x[12:15]
        assert np.allclose(np.asarray(point(*x), dtype=float).ravel(), TA[:3, :3] @ p + TA[:3, 3], atol=1e-10)
        assert np.allclose(np.asarray(composed(*x), dtype=float), TA @ TB, atol=1e-10)
        assert np.allclose(np.asarray(roundtrip(*x), dtype=float), TA, atol=1e-10)
