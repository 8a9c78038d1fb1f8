"""The three forms of a joint (local frame, base-frame axis, Denavit–Hartenberg) and how one gives another.

The loader reads any of them, makes the local-frame chain canonical, and checks every other form
written in the file against it (:func:`axis_lines_agree`); the URDF reader builds local forms.
"""

from __future__ import annotations

import sympy as sp

from derive.algebra import geometry as g
from derive.algebra import quaternion as quat
from derive.algebra.exact import compose, vanishes
from derive.models.model import DHForm, LocalForm, Matrix

def home_frames(locals_: tuple[LocalForm, ...]) -> list[sp.Matrix]:
    """Pose of every joint frame in the base frame at the home pose (H_1 … H_n)."""
    frames, H = [], sp.eye(4)
    for lf in locals_:
        H = compose(H, lf.home)
        frames.append(H)
    return frames


def local_from_base(axis, point, previous_point) -> LocalForm:
    """Frame j at home: base orientation, origin at the given point on the axis."""
    return LocalForm(Matrix(axis), Matrix(sp.Matrix(point) - sp.Matrix(previous_point)),
                     Matrix(sp.eye(3)), Matrix([1, 0, 0, 0]))


def dh_home(dh: DHForm) -> tuple[sp.Matrix, sp.Matrix]:
    """Fixed part of one DH transform and its exact quaternion.

    Modified: T = [Rx(α) Tx(a) Rz(θ0) Tz(d0)] · motion(q) about/along z_j.
    Standard: T = motion(q) · [Rz(θ0) Tz(d0) Tx(a) Rx(α)] about/along z_{j−1}.
    """
    zq = quat.from_axis_angle((0, 0, 1), dh.theta)
    xq = quat.from_axis_angle((1, 0, 0), dh.alpha)
    if dh.convention == "modified":
        return g.dh_modified(dh.alpha, dh.a, dh.theta, dh.d), quat.qmul(xq, zq)
    return g.dh_standard(dh.theta, dh.d, dh.a, dh.alpha), quat.qmul(zq, xq)


def axis_lines_agree(axis_a, point_a, axis_b, point_b, revolute: bool) -> bool:
    """Same directed axis, and for a revolute joint the same line."""
    if axis_a is axis_b and point_a is point_b:  # a form derived from the other one
        return True
    axis_a, axis_b = sp.Matrix(axis_a), sp.Matrix(axis_b)
    if not vanishes(axis_a - axis_b):
        return False
    if not revolute:
        return True
    return vanishes((sp.Matrix(point_a) - sp.Matrix(point_b)).cross(axis_b))
