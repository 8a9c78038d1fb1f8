"""Rigid-body geometry in SymPy: rotations, homogeneous transforms, DH matrices.

Conventions, fixed here once for the whole package:
- vectors are SymPy column matrices; transforms are 4×4 homogeneous matrices
  ``[[R, t], [0, 1]]`` mapping coordinates in a child frame to its parent;
- rotations are right-handed, positive counter-clockwise (thesis 2.1.1);
- ``rpy = (roll, pitch, yaw)`` means ``Rz(yaw) Ry(pitch) Rx(roll)`` (URDF);
- Denavit–Hartenberg: standard ``Rz(θ) Tz(d) Tx(a) Rx(α)``, modified
  (Khalil–Kleinfinger, thesis 2.1.2 eq. (6)) ``Rx(α) Tx(a) Rz(θ) Tz(d)``; the
  thesis's ``d_j`` (along x) is ``a`` here and its ``r_j`` (along z) is ``d``.
"""

from __future__ import annotations

import sympy as sp

__all__ = [
    "vec", "skew", "rot", "rot_x", "rot_y", "rot_z", "rpy_matrix", "homogeneous",
    "translation", "rotation_part", "translation_part", "inverse_transform",
    "dh_standard", "dh_modified", "exp_rotation", "exp_twist",
]


def vec(*xs) -> sp.Matrix:
    """Column vector from components (or from one iterable)."""
    if len(xs) == 1 and not isinstance(xs[0], (sp.Basic, int, float)):
        xs = tuple(xs[0])
    return sp.Matrix([sp.sympify(x) for x in xs])


def skew(w) -> sp.Matrix:
    """[w]: the 3×3 antisymmetric matrix with [w] v = w × v."""
    wx, wy, wz = list(w)
    return sp.Matrix([[0, -wz, wy], [wz, 0, -wx], [-wy, wx, 0]])


def exp_rotation(w, angle) -> sp.Matrix:
    """exp([w] θ) = I + sin θ [w] + (1 − cos θ) [w]² for a unit axis w (Rodrigues)."""
    K = skew(w)
    return sp.eye(3) + sp.sin(angle) * K + (1 - sp.cos(angle)) * K * K


def rot(axis, angle) -> sp.Matrix:
    """R(θ, v): rotation by θ about the unit vector v (thesis 2.1.1)."""
    return exp_rotation(axis, angle)


def rot_x(angle) -> sp.Matrix:
    """R_x(angle), 3 × 3: rotation about x by ``angle`` (rad)."""
    return rot((1, 0, 0), angle)


def rot_y(angle) -> sp.Matrix:
    """R_y(angle), 3 × 3: rotation about y by ``angle`` (rad)."""
    return rot((0, 1, 0), angle)


def rot_z(angle) -> sp.Matrix:
    """R_z(angle), 3 × 3: rotation about z by ``angle`` (rad)."""
    return rot((0, 0, 1), angle)


def rpy_matrix(roll, pitch, yaw) -> sp.Matrix:
    """Fixed-axis roll-pitch-yaw, R = Rz(yaw) Ry(pitch) Rx(roll), as URDF uses."""
    return rot_z(yaw) * rot_y(pitch) * rot_x(roll)


def homogeneous(R=None, t=None) -> sp.Matrix:
    """[[R, t], [0, 1]]; missing parts are the identity and zero."""
    T = sp.eye(4)
    if R is not None:
        T[:3, :3] = sp.Matrix(R)
    if t is not None:
        T[:3, 3] = sp.Matrix(list(t))
    return T


def translation(t) -> sp.Matrix:
    """[I, t; 0 1], 4 × 4: the pure translation by the 3-vector ``t``."""
    return homogeneous(None, t)


def rotation_part(T) -> sp.Matrix:
    """R of a homogeneous transform T = [R, t; 0 1]."""
    return sp.Matrix(T)[:3, :3]


def translation_part(T) -> sp.Matrix:
    """t (3 × 1) of a homogeneous transform T = [R, t; 0 1]."""
    return sp.Matrix(T)[:3, 3]


def inverse_transform(T) -> sp.Matrix:
    """[[R, t], [0, 1]]⁻¹ = [[Rᵀ, −Rᵀ t], [0, 1]]."""
    R, t = rotation_part(T), translation_part(T)
    return homogeneous(R.T, -R.T * t)


def dh_standard(theta, d, a, alpha) -> sp.Matrix:
    """Standard DH: Rz(θ) Tz(d) Tx(a) Rx(α)."""
    return (homogeneous(rot_z(theta)) * translation((0, 0, d))
            * translation((a, 0, 0)) * homogeneous(rot_x(alpha)))


def dh_modified(alpha, a, theta, d) -> sp.Matrix:
    """Modified DH (Khalil–Kleinfinger, thesis 2.1.2 (6)): Rx(α) Tx(a) Rz(θ) Tz(d)."""
    return (homogeneous(rot_x(alpha)) * translation((a, 0, 0))
            * homogeneous(rot_z(theta)) * translation((0, 0, d)))


def exp_twist(w, v, q) -> sp.Matrix:
    """e^{S q} for a joint screw S = (ω, v) in closed form (thesis 3.2.1).

    For a unit ω: ``[[exp([ω]q), b], [0, 1]]`` with
    ``b = (q I + (1 − cos q)[ω] + (q − sin q)[ω]²) v``; for ω = 0 (prismatic)
    it is a pure translation ``v q``.
    """
    w, v = sp.Matrix(list(w)), sp.Matrix(list(v))
    if all(x == 0 for x in w):
        return translation(v * q)
    K = skew(w)
    b = (q * sp.eye(3) + (1 - sp.cos(q)) * K + (q - sp.sin(q)) * K * K) * v
    return homogeneous(exp_rotation(w, q), b)
