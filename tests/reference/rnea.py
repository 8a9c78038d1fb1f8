"""Inverse dynamics τ(q, q̇, q̈) by the recursive Newton–Euler algorithm, in numpy.

The vector form of Luh, Walker and Paul ("On-line computational scheme for mechanical
manipulators", ASME J. Dyn. Sys. Meas. Control 102, 1980), every quantity in the body
(joint) frames, as in Craig, *Introduction to Robotics*, 3rd ed., §6.5, and Siciliano et al.,
*Robotics*, 2009, §7.5: an outward pass for ω_i, ω̇_i and the linear acceleration v̇_i of the
frame origin, gravity as a fictitious base acceleration −g, then an inward pass for the
wrenches.  Link forces are taken about the frame origin with the first moment h = m c, so
that a centre of mass off the origin needs no separate pass:

    f_i = m v̇_i + ω̇_i × h + ω_i × (ω_i × h),    n_i = I_o ω̇_i + ω_i × (I_o ω_i) + h × v̇_i.

Independent of derive's Ad/ad/ad* recursion (derive.dynamics.newton_euler): no spatial
algebra, no symbolic code.  Units SI: τ in N m (revolute) or N (prismatic).  No motors.
"""

from __future__ import annotations

import numpy as np

from reference.serial_chain import NumChain, joint_transform


def rnea_np(ch: NumChain, q, qd, qdd, gravity=None, wrench_tool=None) -> np.ndarray:
    """τ at the state (q, q̇, q̈) (arrays of length n).

    ``gravity``: g in the base frame (m/s²), the chain's own when None.  ``wrench_tool``:
    (moment, force) = (n_x, n_y, n_z, f_x, f_y, f_z) the end effector exerts on its
    environment, in the tool frame (N m, N); none when None.
    """
    g = ch.gravity if gravity is None else np.asarray(gravity, float)
    n = ch.n
    w, wd, vd = np.zeros(3), np.zeros(3), -g
    Rs, ps, f_link, n_link = [], [], [], []
    for i in range(n):
        R, p = joint_transform(ch, i, q[i])
        E = R.T
        vd = E @ (vd + np.cross(wd, p) + np.cross(w, np.cross(w, p)))
        w_in, wd_in = E @ w, E @ wd
        a = ch.axis[i]
        if ch.revolute[i]:
            w = w_in + a * qd[i]
            wd = wd_in + a * qdd[i] + np.cross(w_in, a * qd[i])
        else:
            w, wd = w_in, wd_in
            vd = vd + a * qdd[i] + 2.0 * np.cross(w, a * qd[i])
        m, h, I = ch.mass[i], ch.h[i], ch.I_o[i]
        f_link.append(m * vd + np.cross(wd, h) + np.cross(w, np.cross(w, h)))
        n_link.append(I @ wd + np.cross(w, I @ w) + np.cross(h, vd))
        Rs.append(R), ps.append(p)
    if wrench_tool is None:
        f_next, n_next = np.zeros(3), np.zeros(3)
    else:
        Rt, pt = ch.tool[:3, :3], ch.tool[:3, 3]
        f_next = Rt @ np.asarray(wrench_tool[3:], float)
        n_next = Rt @ np.asarray(wrench_tool[:3], float) + np.cross(pt, f_next)
    R_next, p_next = np.eye(3), np.zeros(3)
    tau = np.zeros(n)
    for i in reversed(range(n)):
        fc = R_next @ f_next
        f_i = f_link[i] + fc
        n_i = n_link[i] + R_next @ n_next + np.cross(p_next, fc)
        tau[i] = ch.axis[i] @ (n_i if ch.revolute[i] else f_i)
        f_next, n_next, R_next, p_next = f_i, n_i, Rs[i], ps[i]
    return tau
