"""Closed-form inverse kinematics of a planar two-link arm (thesis 3.3 a).

For a tool point (x, y) and links L1, L2: with
c2 = (x² + y² − L1² − L2²) / (2 L1 L2) and s2 = ±√(1 − c2²),
θ2 = atan2(s2, c2) and θ1 = atan2(y, x) − atan2(L2 s2, L1 + L2 c2).
Branch ``elbow_down`` takes s2 ≥ 0 (θ2 > 0), ``elbow_up`` s2 ≤ 0.  The point
is reachable exactly when 1 − c2² ≥ 0; that condition is returned with the
solution so that emitted code can refuse unreachable points.
"""

from __future__ import annotations

from typing import NamedTuple

import sympy as sp

from derive.kinematics.forward import jacobian
from derive.models.model import Model

BRANCHES = ("elbow_down", "elbow_up")


class PlanarIk(NamedTuple):
    """Joint angles (θ1, θ2) of a tool point, and the reach condition ``reach`` ≥ 0 (1 − c2²)."""

    q: sp.Matrix
    reach: sp.Expr


class IkMotion(NamedTuple):
    """The joint motion of a tool motion, as emitted code computes it.

    ``inputs``: the symbols of x, xd, xdd by argument name; ``assignments``: intermediate values
    (symbol, expression) in dependency order; ``q``, ``qd``, ``qdd``: 2 × 1 results (rad, rad/s,
    rad/s²); ``checks``: (expression ≥ 0, message) for the result to exist.
    """

    inputs: dict[str, tuple[sp.Symbol, ...]]
    assignments: tuple[tuple[sp.Symbol, sp.Expr], ...]
    q: sp.Matrix
    qd: sp.Matrix
    qdd: sp.Matrix
    checks: tuple[tuple[sp.Expr, str], ...]


def planar_link_lengths(model: Model) -> tuple[sp.Expr, sp.Expr]:
    """L1, L2 of a planar 2R arm: both axes z, joint 2 and the tool on the x axis of their frames."""
    if model.dof != 2 or not all(j.revolute for j in model.joints):
        raise ValueError(f"model {model.id}: planar IK needs two revolute joints")
    z = sp.Matrix([0, 0, 1])
    j1, j2 = model.joints
    tool = sp.Matrix(model.tool)
    planar = (j1.local.axis == z and j2.local.axis == z and j1.local.rotation == sp.eye(3)
              and j2.local.rotation == sp.eye(3) and j1.local.xyz == sp.zeros(3, 1)
              and j2.local.xyz[1:, 0] == sp.zeros(2, 1) and tool[1:3, 3] == sp.zeros(2, 1))
    if not planar:
        raise ValueError(f"model {model.id}: not a planar 2R arm in its x-y plane")
    return j2.local.xyz[0], tool[0, 3]


def planar_ik(model: Model, x, y, branch: str) -> PlanarIk:
    """(θ1, θ2) for the tool point (x, y), and the reach condition (≥ 0 when reachable)."""
    if branch not in BRANCHES:
        raise ValueError(f"unknown IK branch {branch!r}; expected one of {BRANCHES}")
    L1, L2 = planar_link_lengths(model)
    c2 = (x**2 + y**2 - L1**2 - L2**2) / (2 * L1 * L2)
    reach = 1 - c2**2
    s2 = sp.sqrt(reach) if branch == "elbow_down" else -sp.sqrt(reach)
    theta2 = sp.atan2(s2, c2)
    theta1 = sp.atan2(y, x) - sp.atan2(L2 * s2, L1 + L2 * c2)
    return PlanarIk(sp.Matrix([theta1, theta2]), reach)


# Below this |sin(theta2)| the Jacobian of the arm (det J = L1 L2 sin(theta2)) counts as singular.
SINGULAR_SIN = 1e-6
MOTION_INPUTS = (("x", ("x", "y")), ("xd", ("xd", "yd")), ("xdd", ("xdd", "ydd")))


def planar_ik_motion(model: Model, branch: str) -> IkMotion:
    """Joint motion of a tool motion: q = IK(x), qd = J^-1 xd, qdd = J^-1 (xdd - Jdot qd) (thesis 3.3).

    The checks: the point is reachable, and the arm is not singular there
    (sin² θ2 = 1 − c2² ≥ SINGULAR_SIN²).  J is the tool-point rows of the engine's
    geometric Jacobian, J⁻¹ its adjugate over det J.
    """
    # Dummies: never the same object as a model symbol of the same name
    inputs = {name: tuple(sp.Dummy(s, real=True) for s in names) for name, names in MOTION_INPUTS}
    (x, y), xd, xdd = inputs["x"], sp.Matrix(inputs["xd"]), sp.Matrix(inputs["xdd"])
    q_ik, reach = planar_ik(model, x, y, branch)
    q = [sp.Dummy(f"ik_q{k + 1}", real=True) for k in range(2)]
    qd = [sp.Dummy(f"ik_qd{k + 1}", real=True) for k in range(2)]
    J = jacobian(model)[3:5, :].xreplace(dict(zip(model.q, q)))
    det = sp.trigsimp(J.det())  # L1 L2 sin(theta2)
    adj = J.adjugate()
    qd_expr = adj * xd / det
    Jdot = sum((J.diff(qk) * qdk for qk, qdk in zip(q, qd)), sp.zeros(2, 2))
    qdd_expr = adj * (xdd - Jdot * sp.Matrix(qd)) / det
    assignments = tuple(zip(q, q_ik)) + tuple(zip(qd, qd_expr))
    checks = ((reach, "point out of reach"),
              (reach - SINGULAR_SIN**2, "singular configuration (sin(theta2) near 0)"))
    return IkMotion(inputs, assignments, sp.Matrix(q), sp.Matrix(qd), qdd_expr, checks)
