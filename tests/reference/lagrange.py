"""τ(q, q̇, q̈) from the Euler–Lagrange equations, two ways, independent of Newton–Euler.

    τ = d/dt ∂L/∂q̇ − ∂L/∂q,   L = T − U,   T = ½ q̇ᵀ M(q) q̇,   U = −Σ_k m_k gᵀ c_k

(Siciliano et al., *Robotics*, 2009, §7.1; the thesis's §2.3.3).

- :func:`lagrange_np`: in numpy, from the CRBA mass matrix of :mod:`reference.crba` and the
  potential energy, every derivative by central differences (:mod:`reference.finite_differences`):
  τ = M q̈ + Ṁ q̇ − ∂T/∂q + ∂U/∂q.  Agrees to about 1e-6 relative (h = 1e-5).
- :func:`lagrange_casadi`: T and U of every link written from the model's numbers (the home
  poses, axes, link frames, ten parameters and motors: rotor spin k q̇_i + z·ω of the parent,
  rotor mass at the joint origin), differentiated exactly by CasADi's automatic
  differentiation.  Agrees to rounding; covers motors, which the numpy references do not.

Units SI, gravity from the model.
"""

from __future__ import annotations

import casadi as ca
import numpy as np
import sympy as sp

from reference.crba import crba_np
from reference.finite_differences import directional_derivative
from reference.fk import fk_np
from reference.serial_chain import NumChain


def lagrange_np(ch: NumChain, q, qd, qdd, h: float = 1e-5) -> np.ndarray:
    """τ = d/dt ∂T/∂q̇ − ∂T/∂q + ∂U/∂q, by central differences of M(q) and U(q) along each q_k."""
    n = len(q)

    def potential(x):
        frames = fk_np(ch, x)[0]
        return -sum(ch.mass[i] * ch.gravity @ (F[:3, :3] @ (ch.h[i] / ch.mass[i]) + F[:3, 3])
                    for i, F in enumerate(frames))

    M = crba_np(ch, q)
    dM = [directional_derivative(lambda x: crba_np(ch, x), q, e, h) for e in np.eye(n)]
    Mdot = sum(dMk * qdk for dMk, qdk in zip(dM, qd))
    dT = np.array([0.5 * qd @ dMk @ qd for dMk in dM])
    dU = np.array([directional_derivative(potential, q, e, h) for e in np.eye(n)])
    return M @ qdd + Mdot @ qd - dT + dU


def lagrange_casadi(model):
    """A CasADi function τ(q, q̇, q̈) of the (numeric) ``model``, motors included."""
    n = model.dof
    q, qd, qdd = ca.SX.sym("q", n), ca.SX.sym("qd", n), ca.SX.sym("qdd", n)
    num = lambda M: np.array(sp.Matrix(M).evalf(), dtype=float)  # noqa: E731
    g = num(model.gravity).ravel()

    def rot(axis, angle):
        k = ca.DM(axis)
        K = ca.skew(k)
        return ca.SX.eye(3) + ca.sin(angle) * K + (1 - ca.cos(angle)) * K @ K

    def pose(R, p):
        return ca.vertcat(ca.horzcat(R, p), ca.DM([[0, 0, 0, 1]]))

    def body_angular_velocity(R):
        # ω in the body frame from the skew part of Rᵀ Ṙ, Ṙ along q̇ by AD
        W = ca.mtimes(R.T, ca.jtimes(R, q, qd))
        return ca.vertcat(*[0.5 * W[a, b] - 0.5 * W[b, a] for a, b in ((2, 1), (0, 2), (1, 0))])

    T, Tprev = ca.SX.eye(4), ca.SX.eye(4)
    KE, U = 0, 0
    for i, j in enumerate(model.joints):
        axis = num(j.local.axis).ravel()
        home = ca.DM(num(j.local.home))
        motion = pose(rot(axis, q[i]), ca.DM.zeros(3)) if j.revolute else pose(ca.DM.eye(3), ca.DM(axis) * q[i])
        Tprev, T = T, T @ home @ motion
        P = T @ ca.DM(num(j.link.frame))
        R, p = P[:3, :3], P[:3, 3]
        mass = float(j.link.mass)
        h = ca.DM(num(j.link.first_moment))
        Io = ca.DM(num(j.link.inertia_origin))
        w_body = body_angular_velocity(R)
        v_origin_body = R.T @ ca.jtimes(p, q, qd)
        KE += 0.5 * (ca.dot(w_body, Io @ w_body) + mass * ca.dot(v_origin_body, v_origin_body)
                     + 2 * ca.dot(v_origin_body, ca.cross(w_body, h)))
        U -= ca.dot(ca.DM(g), R @ h + mass * p)
        if j.motor is not None:
            k, Im, mm = (float(x) for x in (j.motor.gear_ratio, j.motor.rotor_inertia, j.motor.mass))
            Ph = Tprev @ home
            Rh, ph = Ph[:3, :3], Ph[:3, 3]
            spin = ca.dot(ca.DM(axis), body_angular_velocity(Rh)) + k * qd[i]
            v_motor = ca.jtimes(ph, q, qd)
            KE += 0.5 * Im * spin**2 + 0.5 * mm * ca.dot(v_motor, v_motor)
            U -= mm * ca.dot(ca.DM(g), ph)
    L = KE - U
    dL_dqd = ca.gradient(L, qd)
    tau = ca.jtimes(dL_dqd, q, qd) + ca.jtimes(dL_dqd, qd, qdd) - ca.gradient(L, q)
    return ca.Function("tau", [q, qd, qdd], [tau])
