"""The joint-space mass matrix M(q) by the composite-rigid-body algorithm, in numpy.

Featherstone, *Rigid Body Dynamics Algorithms*, 2008, ch. 6 (the composite-rigid-body
algorithm), with spatial vectors ordered (ω, v) as in the thesis rather than Featherstone's
own order, which permutes the blocks below and changes nothing else:

- ⁱX_{i−1} = [[E, 0], [−E [p]×, E]], E = Rᵀ, (R, p) the joint transform of
  :func:`reference.serial_chain.joint_transform`;
- spatial inertia about the origin of frame i: [[I_o, [h]×], [−[h]×, m 1]];
- motion subspace S_i = (a, 0) for a revolute joint, (0, a) for a prismatic one.

Composite inertias I^c_{i−1} += ⁱX_{i−1}ᵀ I^c_i ⁱX_{i−1}, then M_ii = S_iᵀ I^c_i S_i and the
off-diagonals by carrying F = I^c_i S_i inwards.  Independent of the Newton–Euler recursion
of :mod:`reference.rnea` (τ(q, q̇, q̈) − τ(q, q̇, 0) = M q̈ is a test of both).  Units SI.
"""

from __future__ import annotations

import numpy as np

from reference.serial_chain import NumChain, joint_transform, skew


def crba_np(ch: NumChain, q) -> np.ndarray:
    """M(q), the symmetric n×n mass matrix, both triangles filled (kg m², kg m or kg)."""
    n = ch.n
    X, S, Ic = [], [], []
    for i in range(n):
        R, p = joint_transform(ch, i, q[i])
        E = R.T
        Xi = np.zeros((6, 6))
        Xi[:3, :3], Xi[3:, 3:], Xi[3:, :3] = E, E, -E @ skew(p)
        X.append(Xi)
        a = ch.axis[i]
        S.append(np.concatenate([a, np.zeros(3)]) if ch.revolute[i] else np.concatenate([np.zeros(3), a]))
        H = skew(ch.h[i])
        I6 = np.zeros((6, 6))
        I6[:3, :3], I6[:3, 3:], I6[3:, :3], I6[3:, 3:] = ch.I_o[i], H, -H, ch.mass[i] * np.eye(3)
        Ic.append(I6)
    for i in reversed(range(1, n)):
        Ic[i - 1] = Ic[i - 1] + X[i].T @ Ic[i] @ X[i]
    M = np.zeros((n, n))
    for i in range(n):
        F = Ic[i] @ S[i]
        M[i, i] = S[i] @ F
        j = i
        while j > 0:
            F = X[j].T @ F
            j -= 1
            M[i, j] = M[j, i] = S[j] @ F
    return M
