"""Gravity torques G(q) = ∂U/∂q, through the geometric Jacobian, in numpy.

U(q) = −Σ_k gᵀ (m_k c_k), c_k the centre of mass of link k in the base frame.  Its gradient
is taken link by link with the columns of the geometric Jacobian of each centre of mass
(Siciliano et al., *Robotics*, 2009, §7.1, the gravity term g(q)): joint i moves m_k c_k (k ≥ i) by
z_i × (m_k c_k − m_k o_i) if it is revolute, by m_k z_i if it is prismatic, z_i and o_i the axis
and origin of joint i in the base frame (:func:`reference.fk.fk_np`).  Independent of the
inverse dynamics of :mod:`reference.rnea` (τ(q, 0, 0) = G(q) is a test of both).  Units SI.
"""

from __future__ import annotations

import numpy as np

from reference.fk import fk_np
from reference.serial_chain import NumChain


def gravity_np(ch: NumChain, q) -> np.ndarray:
    """G(q), length n (N m or N), for the chain's gravity vector."""
    T, _ = fk_np(ch, q)
    g = ch.gravity
    mc = [T[k][:3, :3] @ ch.h[k] + ch.mass[k] * T[k][:3, 3] for k in range(ch.n)]  # m_k c_k in base
    G = np.zeros(ch.n)
    for i in range(ch.n):
        z, o = T[i][:3, :3] @ ch.axis[i], T[i][:3, 3]
        for k in range(i, ch.n):
            d = np.cross(z, mc[k] - ch.mass[k] * o) if ch.revolute[i] else ch.mass[k] * z
            G[i] -= g @ d
    return G
