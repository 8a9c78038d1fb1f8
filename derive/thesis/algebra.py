"""The values and notation calls of the thesis transcription, and how to compare them.

Transcribed formulas (``derive/thesis/transcription.toml``) are parsed by
:func:`derive.algebra.expr.parse_notation`, the whitelist parser of model files, with the
calls below as its only functions (never ``eval``).  A parsed formula is one of

* a SymPy scalar expression,
* a SymPy column or square matrix (vectors, rotations, 4x4 transforms, twists),
* a :class:`Quat` (quaternion ``q0 + i qx + j qy + k qz``; ``*`` between two
  quaternions is the Hamilton product, as the thesis writes ``i j = k``).

Names in a formula are looked up in an environment (``env``) chosen per section:
in 2.1.1 ``i, j, k`` are the axes, in 2.1.4 the quaternion units.  Names missing
from it become real symbols.  The notation calls follow the thesis's *definitions*
(``Q(r) q = r*q``, ``Ad_G(h) = G h G^-1``, ...), implemented from scratch here
or by the engine's modules, so a misprinted formula does not agree with them.
"""

from __future__ import annotations

import random
from dataclasses import dataclass, field
from typing import Any, Callable, Mapping

import mpmath
import sympy as sp

from derive.algebra import geometry as geo
from derive.algebra import quaternion as quatlib
from derive.algebra import spatial
from derive.algebra.expr import ExpressionError, parse_notation
from derive.algebra.trig import reduce_trig, trig_is_zero

__all__ = ["Quat", "NotationError", "evaluate", "FUNCTIONS", "as_matrix", "compare", "Comparison",
           "axis_env", "quaternion_env"]


class NotationError(ValueError):
    """A transcribed formula does not make sense in the notation (wrong shapes or arguments)."""


@dataclass(frozen=True)
class Quat:
    """A quaternion (q0, qx, qy, qz), scalar first (derive.algebra.quaternion's convention)."""

    m: sp.Matrix
    _op_priority = 20.0  # above SymPy matrices, so Matrix * Quat comes here

    @classmethod
    def of(cls, value) -> "Quat":
        if isinstance(value, Quat):
            return value
        if isinstance(value, sp.MatrixBase):
            if value.shape in ((4, 1), (1, 4)):
                return cls(sp.Matrix(list(value)))
            if value.shape in ((3, 1), (1, 3)):
                return cls(quatlib.pure(list(value)))
            raise NotationError(f"a {value.shape[0]}x{value.shape[1]} matrix is not a quaternion")
        return cls(sp.Matrix([sp.sympify(value), 0, 0, 0]))

    @property
    def scalar(self) -> sp.Expr:
        return self.m[0]

    @property
    def vector(self) -> sp.Matrix:
        return self.m[1:, 0]

    def __add__(self, other):
        return Quat(self.m + Quat.of(other).m)

    __radd__ = __add__

    def __sub__(self, other):
        return Quat(self.m - Quat.of(other).m)

    def __rsub__(self, other):
        return Quat(Quat.of(other).m - self.m)

    def __neg__(self):
        return Quat(-self.m)

    def __pos__(self):
        return self

    def __mul__(self, other):
        if isinstance(other, Quat):
            return Quat(quatlib.qmul(self.m, other.m))
        if isinstance(other, sp.MatrixBase):
            raise NotationError("a quaternion times a matrix is not defined")
        return Quat(self.m * sp.sympify(other))

    def __rmul__(self, other):
        if isinstance(other, sp.MatrixBase):
            if other.shape == (4, 4):
                return Quat(other * self.m)
            if other.shape == (1, 4):
                return (other * self.m)[0, 0]
            raise NotationError(f"a {other.shape[0]}x{other.shape[1]} matrix cannot multiply a quaternion")
        return Quat(self.m * sp.sympify(other))

    def __truediv__(self, other):
        if isinstance(other, (Quat, sp.MatrixBase)):
            raise NotationError("division by a quaternion or matrix: write inv(q)")
        return Quat(self.m / sp.sympify(other))

    def __pow__(self, n):
        if not (isinstance(n, sp.Integer) and n >= 0):
            raise NotationError("quaternion powers must be non-negative integers")
        out = Quat.of(1)
        for _ in range(int(n)):
            out = out * self
        return out

    def atoms(self, *types):
        return self.m.atoms(*types)

    def has(self, *patterns):
        return self.m.has(*patterns)


def as_matrix(value) -> sp.Matrix:
    """Any notation value as a SymPy matrix (scalars 1x1, quaternions 4x1)."""
    if isinstance(value, Quat):
        return sp.Matrix(value.m)
    if isinstance(value, sp.MatrixBase):
        return sp.Matrix(value)
    return sp.Matrix([[sp.sympify(value)]])


# --- notation calls ----------------------------------------------------------------

def _vec3(v) -> sp.Matrix:
    """A 3-vector: the vector part of a quaternion, or a 3x1 / 1x3 matrix as a column."""
    if isinstance(v, Quat):
        return v.vector
    m = sp.Matrix(v) if isinstance(v, sp.MatrixBase) else None
    if m is None or m.shape not in ((3, 1), (1, 3)):
        raise NotationError(f"expected a 3-vector, got {v}")
    return m.reshape(3, 1)


def _is_vector(v, n: int | None = None) -> bool:
    """True for a row or column matrix (of length n when given)."""
    return isinstance(v, sp.MatrixBase) and 1 in v.shape and (n is None or len(v) == n)


def vec(*items):
    """Column vector; a vector item is spliced in, so vec(p, 1) is the homogeneous p."""
    out = []
    for item in items:
        if isinstance(item, Quat):
            raise NotationError("a quaternion inside vec(...): write quat(s, v)")
        if isinstance(item, sp.MatrixBase):
            if 1 not in item.shape:
                raise NotationError("a matrix inside vec(...)")
            out.extend(item)
        else:
            out.append(sp.sympify(item))
    return sp.Matrix(out)


def quat(s, v):
    """quat(s, v): the quaternion [s, v] of a scalar and a 3-vector (or a pure quaternion written with units)."""
    if isinstance(v, Quat):  # quat(s, i*nx + ...) with units: the vector part of v
        if v.scalar != 0:
            raise NotationError("quat(s, v) with a quaternion v that has a scalar part")
        return Quat(sp.Matrix([sp.sympify(s), *v.vector]))
    return Quat(sp.Matrix([sp.sympify(s), *_vec3(v)]))


def qmul(a, b):
    """qmul(a, b): the Hamilton product a * b."""
    return Quat.of(a) * Quat.of(b)


def cross(a, b):
    """cross(a, b): the cross product of two 3-vectors (or vector parts)."""
    return _vec3(a).cross(_vec3(b))


def dot(a, b):
    """dot(a, b): the Euclidean inner product (of R^4 for quaternions)."""
    if isinstance(a, Quat) or isinstance(b, Quat):
        return quatlib.dot(Quat.of(a).m, Quat.of(b).m)
    a, b = sp.Matrix(a), sp.Matrix(b)
    if len(a) != len(b):
        raise NotationError("dot of vectors of different lengths")
    return sum((x * y for x, y in zip(a, b)), sp.Integer(0))


def skew(v):
    """[w] of a 3-vector; for a 6-vector twist (w, v) the 4x4 matrix [[w], v; 0 0] of se(3)."""
    if _is_vector(v, 6):
        v = sp.Matrix(v)
        out = sp.zeros(4)
        out[:3, :3] = geo.skew(v[:3, 0])
        out[:3, 3] = v[3:, 0]
        return out
    return geo.skew(_vec3(v))


def transpose(M):
    """T(M): the transpose (a quaternion as a 1x4 row)."""
    if isinstance(M, Quat):
        return M.m.T
    if isinstance(M, sp.MatrixBase):
        return M.T
    return M


def inverse(M):
    """inv(M): the inverse; a unit quaternion's conjugate, a rigid motion's [[R^T, -R^T t], [0, 1]] (exact)."""
    if isinstance(M, Quat):
        if trig_is_zero(quatlib.norm2(M.m) - 1):  # a unit quaternion: the conjugate, no division
            return Quat(quatlib.conj(M.m))
        return Quat(quatlib.inverse(M.m))
    if isinstance(M, sp.MatrixBase):
        if M.shape == (4, 4) and list(M[3, :]) == [0, 0, 0, 1]:
            R, t = M[:3, :3], M[:3, 3]
            if trig_is_zero(R.T * R - sp.eye(3)):  # a rigid motion: exact inverse without division
                return geo.homogeneous(R.T, -R.T * t)
        if M.is_square and trig_is_zero(M.T * M - sp.eye(M.rows)):
            return M.T
        return M.adjugate() / M.det()  # no simplification: much faster than M.inv() on trig entries
    return 1 / sp.sympify(M)


def norm(q):
    """norm(q) = sqrt(dot(q, q))."""
    return sp.sqrt(dot(q, q))


def det(M):
    """det(M): the determinant."""
    return sp.Matrix(M).det()


def Q(r):
    """Q(r) of 2.1.4 (6): the 4x4 matrix of left multiplication, Q(r) q = r * q."""
    return quatlib.Q(Quat.of(r).m)


def W(r):
    """W(r) of 2.1.4 (8): the 4x4 matrix of right multiplication, W(r) q = q * r."""
    return quatlib.W(Quat.of(r).m)


def rotation(a, b=None):
    """R(angle, axis) or R(axis, angle): rotation about a 3-vector axis (2.1.1, 2.1.2 (6))."""
    if b is None:
        raise NotationError("R(angle) with one argument has no meaning outside a section's own use")
    if _is_vector(a, 3) and not _is_vector(b):
        a, b = b, a
    return geo.rot(list(_vec3(b)), a)


def translation(axis, d):
    """t(axis, d): the 4x4 translation by d along axis (arguments in either order)."""
    if _is_vector(d, 3) and not _is_vector(axis):
        axis, d = d, axis
    return geo.translation(list(_vec3(axis) * d))


def Ad(G, h):
    """Ad_G(h) = G h G^-1 (2.3.1 (1)); h a 4x4 element of se(3) or a 6-vector twist (w, v)."""
    G = sp.Matrix(G)
    if isinstance(h, sp.MatrixBase) and h.shape == (4, 4):
        return G * h * inverse(G)
    return spatial.Ad(G) * sp.Matrix(h)


def ad(g, h):
    """ad_g(h) = g h - h g (2.3.1 (5)), as matrices of se(3) or as twists."""
    if isinstance(h, sp.MatrixBase) and h.shape == (4, 4):
        g = skew(g) if _is_vector(g, 6) else g
        return g * h - h * g
    return spatial.ad(sp.Matrix(g)) * sp.Matrix(h)


def Adstar(G, h):
    """Ad*_G(h*) = Ad_G^T h* on wrenches (m, f): the dual of Ad, <Ad*_G h*, x> = <h*, Ad_G x>."""
    return spatial.Ad_star(sp.Matrix(G)) * sp.Matrix(h)


def adstar(g, h):
    """ad*_g(h*) = ad_g^T h*: the dual of ad, <ad*_g h*, x> = <h*, ad_g x>."""
    return spatial.ad_star(sp.Matrix(g)) * sp.Matrix(h)


def matrix_exp(M):
    """exp of a scalar; of a 6-vector twist S q (the closed form of 3.2.1); of a square matrix."""
    if isinstance(M, sp.MatrixBase):
        if _is_vector(M, 6):
            w, v = M[:3, 0], M[3:, 0]
            if all(x == 0 for x in w):
                return geo.translation(list(v))
            # S q with a symbolic q: take q out as the common factor, so the angle keeps its sign
            # (the norm would give |q|)
            factor = sp.gcd_list([x for x in w if x != 0])
            unit = w / factor
            size = sp.sqrt(sum(x**2 for x in unit))
            if not size.is_number:
                factor, unit, size = sp.Integer(1), w, sp.simplify(size)
            angle = factor * size
            return geo.exp_twist(unit / size, v / angle, angle)
        if M.is_square:
            return sp.simplify(M.exp())
        raise NotationError("exp of a non-square matrix")
    if isinstance(M, Quat):
        raise NotationError("exp of a quaternion is not part of the notation")
    return sp.exp(M)


def derivative(f, x):
    """diff(f, x): the partial derivative (component-wise for a quaternion)."""
    if isinstance(f, Quat):
        return Quat(f.m.diff(x))
    return sp.diff(f, x)


def _scalar(fn):
    """``fn`` refused on matrices and quaternions (cos, sin, ... of scalars only)."""
    def call(*args):
        if any(isinstance(a, (Quat, sp.MatrixBase)) for a in args):
            raise NotationError(f"{fn.__name__} of a matrix or quaternion")
        return fn(*args)
    return call


FUNCTIONS: dict[str, tuple[Callable, int | None]] = {
    "sin": (_scalar(sp.sin), 1), "cos": (_scalar(sp.cos), 1), "tan": (_scalar(sp.tan), 1),
    "atan2": (_scalar(sp.atan2), 2), "sqrt": (_scalar(sp.sqrt), 1), "log": (_scalar(sp.log), 1),
    "exp": (matrix_exp, 1),
    "qmul": (qmul, 2), "quat": (quat, 2), "vec": (vec, None), "cross": (cross, 2), "dot": (dot, 2),
    "skew": (skew, 1), "T": (transpose, 1), "inv": (inverse, 1), "norm": (norm, 1), "det": (det, 1),
    "Q": (Q, 1), "W": (W, 1), "R": (rotation, None), "t": (translation, 2),
    "Ad": (Ad, 2), "ad": (ad, 2), "Adstar": (Adstar, 2), "adstar": (adstar, 2),
    "diff": (derivative, 2),
}


def evaluate(text: str, env: Mapping[str, Any] | None = None,
             functions: Mapping[str, tuple[Callable, int | None]] | None = None, where: str = ""):
    """Parse one transcribed formula into a notation value (see the module docstring).

    ``functions`` adds or overrides calls for one section (e.g. ``K``, ``A`` or
    ``Sum``); a call missing from both tables is an error, never a lookup.
    """
    table = {**FUNCTIONS, **(functions or {})}
    try:
        return parse_notation(text, dict(env or {}), table, where=where)
    except ExpressionError as exc:
        raise NotationError(str(exc)) from None


def axis_env(I_size: int = 3) -> dict[str, Any]:
    """i, j, k (and x, y, z) as the unit axes; I the identity."""
    e = sp.eye(3)
    axes = {name: e[:, n] for n, name in enumerate("ijk")}
    return {**axes, "I": sp.eye(I_size)}


def quaternion_env() -> dict[str, Any]:
    """i, j, k as quaternion units, e the unit quaternion, I the 4x4 identity."""
    units = {name: Quat(sp.eye(4)[:, n + 1]) for n, name in enumerate("ijk")}
    return {**units, "e": Quat.of(1), "I": sp.eye(4)}


# --- comparison --------------------------------------------------------------------

@dataclass
class Comparison:
    """printed - derived: whether it vanishes, how that was decided, and a witness if not."""

    equal: bool
    difference: sp.Matrix
    # "exact": proven zero; "numeric": no proof found, random points agree;
    # "witness": not equal, non-zero at ``witness`` (evaluated with 30 digits)
    method: str
    witness: dict[str, float] = field(default_factory=dict)  # a point where they differ

    @property
    def difference_value(self):
        d = self.difference
        return d[0, 0] if d.shape == (1, 1) else d


def trig_polynomial(expr: sp.Expr) -> bool:
    """True when ``expr`` is a polynomial in symbols and cos/sin of symbols: trig reduction decides it."""
    for node in sp.preorder_traversal(expr):
        if isinstance(node, sp.Pow) and not (node.exp.is_Integer and node.exp > 0):
            return False
        if isinstance(node, sp.Function) and not isinstance(node, (sp.sin, sp.cos)):
            return False
        if isinstance(node, (sp.sin, sp.cos)) and not node.args[0].is_polynomial():
            return False
    return True


def _exactly_zero(expr: sp.Expr) -> bool | None:
    """True: proven zero; False: proven non-zero; None: undecided (the random points decide)."""
    if expr == 0:
        return True
    if expr.is_number:
        value = sp.nsimplify(expr) if expr.has(sp.Float) else expr
        value = sp.simplify(value)
        return True if value == 0 else (False if value.is_zero is False else None)
    polynomial = trig_polynomial(expr)
    try:
        if trig_is_zero(expr):
            return True
        if polynomial:  # the reduced form is canonical: non-zero means non-zero somewhere
            return False
    except (ValueError, TypeError, NotImplementedError, sp.PolynomialError):
        pass
    try:
        return True if sp.simplify(expr) == 0 else None
    except Exception:  # simplify gives up on some radicals; the numeric opinion decides
        return None


def _numeric_points(free, n: int, seed: int):
    """n random points for the symbols ``free`` in [-1.7, 1.7], reproducible from ``seed``."""
    rng = random.Random(seed)
    return [{s: rng.uniform(-1.7, 1.7) for s in free} for _ in range(n)]


def _magnitudes(expr: sp.Expr, free, points) -> list[float]:
    """|expr| at each point: double precision, or 30-digit mpmath where doubles fail (complex values)."""
    fast = sp.lambdify(free, expr, modules="math")
    slow = None
    out = []
    for point in points:
        args = [point[s] for s in free]
        try:
            out.append(abs(float(fast(*args))))
            continue
        except (TypeError, ValueError, ZeroDivisionError, OverflowError):
            pass
        slow = slow or sp.lambdify(free, expr, modules="mpmath")
        try:
            with mpmath.workdps(30):
                out.append(float(abs(slow(*(mpmath.mpf(a) for a in args)))))
        except (TypeError, ValueError, ZeroDivisionError):
            out.append(0.0)  # outside the formula's domain: no opinion at this point
    return out


def compare(printed, derived, *, points: int = 24, seed: int = 2012, assume: Mapping | None = None) -> Comparison:
    """Compare two notation values: exact proof of zero first, random points as a second opinion.

    The shapes must agree (a scalar and a 1x1 matrix are the same).  ``assume``
    substitutes values before comparing (e.g. a unit norm).  A proof of zero
    that random points contradict raises AssertionError: that is a bug here,
    never a finding.
    """
    a, b = as_matrix(printed), as_matrix(derived)
    if a.shape != b.shape:
        raise NotationError(f"cannot compare a {a.shape} value with a {b.shape} value")
    diff = a - b
    if assume:
        diff = diff.xreplace(dict(assume))
    diff = diff.applyfunc(lambda e: sp.nsimplify(e, rational=True) if e.has(sp.Float) else e)
    exact = [_exactly_zero(e) for e in diff]
    free = sorted(diff.free_symbols, key=lambda s: s.name)
    worst, witness = 0.0, {}
    sample = _numeric_points(free, points if free else 1, seed)
    for e in diff:
        if e == 0:
            continue
        for point, size in zip(sample, _magnitudes(e, free, sample)):
            if size > worst:
                worst, witness = size, {s.name: round(v, 6) for s, v in point.items()}
    numeric_zero = worst < 1e-9
    if any(x is False for x in exact) and numeric_zero:
        raise AssertionError(f"proved non-zero but zero at {points} random points: {diff}")
    if all(x is True for x in exact):
        if not numeric_zero:
            raise AssertionError(f"proved zero but {worst:.3g} at {witness}: {diff}")
        return Comparison(True, diff.applyfunc(lambda e: sp.Integer(0)), "exact")
    simplified = diff.applyfunc(_tidy)
    if numeric_zero and not any(x is False for x in exact):
        return Comparison(True, simplified, "numeric")
    return Comparison(False, simplified, "witness", witness)


def _tidy(e: sp.Expr) -> sp.Expr:
    """A readable form of a non-zero difference (same value)."""
    if e == 0:
        return e
    try:
        r = sp.factor_terms(reduce_trig(e) if trig_polynomial(e) else sp.expand(e))
    except Exception:
        return e
    return r if sp.count_ops(r) <= sp.count_ops(e) else e
