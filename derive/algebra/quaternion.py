"""Quaternions and dual quaternions for rotations of a serial chain (thesis section 2.1.4).

Conventions
-----------
* A quaternion is a SymPy 4x1 ``Matrix([q0, qx, qy, qz])``, scalar first, as the
  thesis writes ``q = q0 + i qx + j qy + k qz``; ``e = [1, 0, 0, 0]`` is the unit.
* ``r*q`` is the Hamilton product (``i j = k``); ``Q(r) q = r*q`` (eq. 6) and
  ``W(r) q = q*r`` (eq. 8).  The thesis misprints eq. (3) as ``ij = ji = k``,
  eq. (7) as ``r*q = W(r) q`` and entry (2,3) of ``K`` in eq. (12) as ``+rx``;
  this module uses the correct forms (``skew`` is antisymmetric).
* Every function accepts numbers or symbols and returns SymPy objects.  Nothing
  here introduces floats (halves are ``sp.Rational(1, 2)``), so exact input gives
  exact output and symbolic results stay polynomial where the algebra allows.
* Rotation helpers assume unit quaternions / unit axes, which keeps the results
  polynomial in the components (conjugate instead of inverse, no square roots).

Dual quaternions ``a + eps b`` (``eps**2 = 0``) extend this to rigid motions,
which the thesis notes are needed for prismatic joints but does not develop.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import partial

import sympy as sp

from derive.algebra.geometry import exp_rotation
from derive.algebra.geometry import skew as _skew
from derive.algebra.trig import trig_is_zero

__all__ = [
    "quat", "pure", "scalar", "vector", "skew", "Q", "W", "qmul", "conj", "dot",
    "norm2", "norm", "inverse", "from_axis_angle", "rotate", "to_matrix",
    "from_matrix", "rodrigues", "DualQuaternion",
]

_HALF = sp.Rational(1, 2)


def _column(v, n: int) -> sp.Matrix:
    m = sp.Matrix(v)
    if m.shape not in ((n, 1), (1, n)):
        raise ValueError(f"expected a {n}-vector, got shape {m.shape}")
    return m.reshape(n, 1)


_vec3 = partial(_column, n=3)
_quat = partial(_column, n=4)


def quat(q0, qx, qy, qz) -> sp.Matrix:
    """The quaternion q0 + qx i + qy j + qz k as a 4 × 1 column [q0, qx, qy, qz] (scalar first)."""
    return sp.Matrix([q0, qx, qy, qz])


def pure(v) -> sp.Matrix:
    """The pure quaternion [0, v]: how a point or direction enters a product."""
    return sp.Matrix([sp.Integer(0), *_vec3(v)])


def scalar(q) -> sp.Expr:
    """The scalar part q0 of a quaternion."""
    return _quat(q)[0]


def vector(q) -> sp.Matrix:
    """The vector part (qx, qy, qz) of a quaternion, 3 × 1."""
    return _quat(q)[1:, 0]


def skew(v) -> sp.Matrix:
    """K(v) with K(v) w = v x w (thesis eq. 12, with its sign misprint corrected)."""
    return _skew(_vec3(v))


def _block(r0, v, lower) -> sp.Matrix:
    top = sp.Matrix([[r0, *(-v).T]])
    return top.col_join(v.row_join(lower))


def Q(r) -> sp.Matrix:
    """Left-multiplication matrix: r*q = Q(r) q (eqs. 6, 10)."""
    r = _quat(r)
    v = vector(r)
    return _block(r[0], v, r[0] * sp.eye(3) + skew(v))


def W(r) -> sp.Matrix:
    """Right-multiplication matrix: q*r = W(r) q (eqs. 8, 11)."""
    r = _quat(r)
    v = vector(r)
    # Swapping the factors flips the cross product, hence K transposed (eq. 9).
    return _block(r[0], v, r[0] * sp.eye(3) - skew(v))


def qmul(r, q) -> sp.Matrix:
    """Hamilton product r*q from the vector form (eq. 20)."""
    r, q = _quat(r), _quat(q)
    rv, qv = vector(r), vector(q)
    s = r[0] * q[0] - rv.dot(qv)
    v = r[0] * qv + q[0] * rv + rv.cross(qv)
    return sp.Matrix([s, *v])


def conj(q) -> sp.Matrix:
    """Conjugate q0 - v (eq. 24)."""
    q = _quat(q)
    return sp.Matrix([q[0], *(-vector(q))])


def dot(r, q) -> sp.Expr:
    """Euclidean inner product r0 q0 + r.q (eq. 23)."""
    return _quat(r).dot(_quat(q))


def norm2(q) -> sp.Expr:
    """|q|² = q0² + qx² + qy² + qz²."""
    return dot(q, q)


def norm(q) -> sp.Expr:
    """|q|, the Euclidean norm of the four components."""
    return sp.sqrt(norm2(q))


def inverse(q) -> sp.Matrix:
    """q^-1 = conj(q) / |q|^2 (eq. 26); prefer conj for unit quaternions."""
    return conj(q) / norm2(q)


def from_axis_angle(axis, angle) -> sp.Matrix:
    """cos(angle/2) + sin(angle/2) n (eq. 27).  ``axis`` must be a unit vector."""
    half = sp.sympify(angle) / 2  # sympify first: a Python int / 2 would be a float
    return sp.Matrix([sp.cos(half), *(sp.sin(half) * _vec3(axis))])


def rotate(q, v, unit=True) -> sp.Matrix:
    """Vector part of q*[0, v]*q^-1.

    With ``unit=True`` the conjugate replaces the inverse, which is the same for
    a unit quaternion and keeps the result a polynomial in the components.
    """
    back = conj(q) if unit else inverse(q)
    return vector(qmul(qmul(q, pure(v)), back))


def to_matrix(q) -> sp.Matrix:
    """Rotation matrix of a unit quaternion: (q0^2 - |v|^2) I + 2 v v^T + 2 q0 K(v)."""
    q = _quat(q)
    v = vector(q)
    return (q[0] ** 2 - v.dot(v)) * sp.eye(3) + 2 * v * v.T + 2 * q[0] * skew(v)


def _provably_zero(expr) -> bool:
    if sp.expand(expr) == 0:
        return True
    try:
        return trig_is_zero(expr)
    except ValueError:  # trig of a non-linear angle: cannot decide, so not provable
        return False


def _exact_number(x) -> bool:
    return x.is_number and not x.has(sp.Float)


def from_matrix(R) -> sp.Matrix:
    """Unit quaternion of a rotation matrix (Shepperd's method), q0 >= 0 when decidable.

    Each of the four branches divides by the square root of one of 1 + tr,
    1 + 2 R_ii - tr; the largest is the best conditioned.  Numeric or exact-
    constant matrices pick that branch.  Symbolic matrices cannot be ordered, so
    they use the trace branch q0 = sqrt(1 + tr)/2 unless 1 + tr is provably zero
    (then the first diagonal branch whose radicand is not provably zero).
    """
    R = sp.Matrix(R)
    if R.shape != (3, 3):
        raise ValueError(f"expected a 3x3 matrix, got shape {R.shape}")
    tr = R.trace()
    keys = [tr, R[0, 0], R[1, 1], R[2, 2]]
    radicands = [1 + tr] + [1 + 2 * R[i, i] - tr for i in range(3)]
    if all(x.is_number for x in R):
        branch = max(range(4), key=lambda b: float(sp.re(sp.N(keys[b]))))
    else:
        branch = next((b for b in range(4) if not _provably_zero(radicands[b])), 0)
    rad = radicands[branch]
    big = sp.sqrt(rad) / 2
    if _exact_number(rad):
        big = sp.sqrtdenest(big)  # sqrt(2 + sqrt(3)) -> (sqrt(6) + sqrt(2))/2
    d = 4 * big
    # The antisymmetric part of R gives q0 * v, the symmetric part v v^T, so
    # each remaining component is an off-diagonal sum or difference over 4*big.
    anti = [R[2, 1] - R[1, 2], R[0, 2] - R[2, 0], R[1, 0] - R[0, 1]]
    if branch == 0:
        q = [big] + [a / d for a in anti]
    else:
        i = branch - 1
        q = [anti[i] / d] + [big if j == i else (R[i, j] + R[j, i]) / d for j in range(3)]
    if _exact_number(big):
        q = [sp.radsimp(c) for c in q]
    q = sp.Matrix(q)
    # q and -q are the same rotation; prefer q0 >= 0.
    return -q if q[0].is_negative else q


def rodrigues(axis, angle) -> sp.Matrix:
    """R(angle, n) = I + sin K(n) + (1 - cos) K(n)^2 of section 2.1.1 (unit n)."""
    return exp_rotation(_vec3(axis), sp.sympify(angle))


@dataclass(frozen=True)
class DualQuaternion:
    """real + eps dual, eps**2 = 0; unit real with dual = t*real/2 is a rigid motion.

    Parts are stored as ImmutableMatrix so the frozen dataclass is truly immutable and hashable.
    """

    real: sp.Matrix
    dual: sp.Matrix

    def __post_init__(self):
        object.__setattr__(self, "real", sp.ImmutableMatrix(_quat(self.real)))
        object.__setattr__(self, "dual", sp.ImmutableMatrix(_quat(self.dual)))

    def __mul__(self, other: DualQuaternion) -> DualQuaternion:
        # (a + eps b)(c + eps d) = ac + eps (ad + bc): the eps**2 term drops.
        a, b, c, d = self.real, self.dual, other.real, other.dual
        return DualQuaternion(qmul(a, c), qmul(a, d) + qmul(b, c))

    def conj(self) -> DualQuaternion:
        """Quaternion conjugate of both parts (reverses products)."""
        return DualQuaternion(conj(self.real), conj(self.dual))

    @classmethod
    def from_rotation_translation(cls, q, t) -> DualQuaternion:
        """Rotate by unit q first, then translate by t: dual = 1/2 [0, t] * q."""
        q = _quat(q)
        return cls(q, _HALF * qmul(pure(t), q))

    @classmethod
    def from_rotation(cls, q) -> DualQuaternion:
        return cls(q, sp.zeros(4, 1))

    @classmethod
    def from_translation(cls, t) -> DualQuaternion:
        """Pure translation, e.g. a prismatic joint: t = d * axis."""
        return cls(quat(1, 0, 0, 0), _HALF * pure(t))

    def rotation(self) -> sp.Matrix:
        return sp.Matrix(self.real)

    def translation(self) -> sp.Matrix:
        """t = vector(2 dual * conj(real)), inverting dual = t*real/2 for unit real."""
        return vector(2 * qmul(self.dual, conj(self.real)))

    def transform_point(self, p) -> sp.Matrix:
        """R p + t, as the dual part of sigma (1 + eps p) sigma-bar*.

        sigma-bar* conjugates both the quaternion and the dual unit (eps -> -eps),
        the combination under which points 1 + eps p map to points.
        """
        full = DualQuaternion(conj(self.real), -conj(self.dual))
        moved = self * DualQuaternion(quat(1, 0, 0, 0), pure(p)) * full
        return vector(moved.dual)

    def to_matrix(self) -> sp.Matrix:
        """Homogeneous 4x4 [R t; 0 1]."""
        top = to_matrix(self.real).row_join(self.translation())
        return top.col_join(sp.Matrix([[0, 0, 0, 1]]))

    @classmethod
    def from_matrix(cls, T) -> DualQuaternion:
        T = sp.Matrix(T)
        if T.shape != (4, 4):
            raise ValueError(f"expected a 4x4 matrix, got shape {T.shape}")
        return cls.from_rotation_translation(from_matrix(T[:3, :3]), T[:3, 3])
