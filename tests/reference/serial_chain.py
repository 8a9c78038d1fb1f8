"""The float data of a serial chain, as every numpy reference reads it.

A :class:`NumChain` holds, for joints i = 1 … n (0-based lists), the numbers of the model
description and nothing derived by derive's kinematics or dynamics:

- ``R_home[i]``, ``p_home[i]``: rotation and origin (m) of joint frame i in frame i − 1 at
  q_i = 0 (the model's ``local`` home pose);
- ``axis[i]``: the unit joint axis in frame i; ``revolute[i]``: revolute (q in rad) or
  prismatic (q in m);
- ``mass[i]`` (kg), ``h[i]`` = m c (kg m, first moment about the origin of frame i),
  ``I_o[i]`` (kg m², inertia about the origin of frame i, axes of frame i);
- ``tool``: the 4×4 tool frame in frame n; ``gravity``: g in the base frame (m/s²).

The link data of a model may be written in a parameter frame F of its own (``Link.frame``, e.g.
a DH frame): it is moved into the joint frame here with the parallel-axis theorem (Steiner) and
the rotation of a tensor, independently of derive's ``joint_frame_link``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
import sympy as sp

from derive.models.model import Model, numeric


def to_float(x) -> np.ndarray | float:
    """A SymPy matrix as a float array, a SymPy expression as a float."""
    return np.array(sp.Matrix(x).evalf(), dtype=float) if isinstance(x, sp.MatrixBase) else float(sp.N(x))


def skew(w) -> np.ndarray:
    """[w]×, the 3×3 matrix with [w]× r = w × r."""
    return np.array([[0.0, -w[2], w[1]], [w[2], 0.0, -w[0]], [-w[1], w[0], 0.0]])


def rodrigues(axis, angle: float) -> np.ndarray:
    """Rotation by ``angle`` (rad) about the unit ``axis``: 1 + sin θ [k]× + (1 − cos θ) [k]×²."""
    K = skew(axis)
    return np.eye(3) + math.sin(angle) * K + (1.0 - math.cos(angle)) * (K @ K)


def homogeneous(R, p) -> np.ndarray:
    """The 4×4 transform [[R, p], [0, 1]]."""
    T = np.eye(4)
    T[:3, :3], T[:3, 3] = R, p
    return T


@dataclass
class NumChain:
    """Float data of a serial chain; link data already in the joint frames (see the module)."""

    revolute: list[bool] = field(default_factory=list)
    R_home: list[np.ndarray] = field(default_factory=list)
    p_home: list[np.ndarray] = field(default_factory=list)
    axis: list[np.ndarray] = field(default_factory=list)
    mass: list[float] = field(default_factory=list)
    h: list[np.ndarray] = field(default_factory=list)  # first moment m c about the joint origin
    I_o: list[np.ndarray] = field(default_factory=list)  # inertia about the joint origin
    tool: np.ndarray = field(default_factory=lambda: np.eye(4))
    gravity: np.ndarray = field(default_factory=lambda: np.zeros(3))

    @property
    def n(self) -> int:
        return len(self.revolute)


def num_chain(model: Model) -> NumChain:
    """Floats from the model description: home pose, axis, type, ten link parameters, tool, gravity."""
    model = numeric(model)
    ch = NumChain(tool=to_float(model.tool), gravity=to_float(model.gravity).ravel())
    for j in model.joints:
        ch.revolute.append(j.type == "revolute")
        ch.R_home.append(to_float(j.local.rotation))
        ch.p_home.append(to_float(j.local.xyz).ravel())
        ch.axis.append(to_float(j.local.axis).ravel())
        link = j.link
        m = to_float(link.mass)
        h_p, I_p, F = to_float(link.first_moment).ravel(), to_float(link.inertia_origin), to_float(link.frame)
        Rf, pf = F[:3, :3], F[:3, 3]
        # Parameter frame P (origin pf, axes Rf) -> joint frame O:
        # h_O = Rf h_P + m pf;  I_O = Rf I_P Rfᵀ − m[pf]² − [pf][Rf h_P] − [Rf h_P][pf]
        hr = Rf @ h_p
        P, H = skew(pf), skew(hr)
        ch.mass.append(m)
        ch.h.append(hr + m * pf)
        ch.I_o.append(Rf @ I_p @ Rf.T - m * P @ P - P @ H - H @ P)
    return ch


def joint_transform(ch: NumChain, i: int, qi: float) -> tuple[np.ndarray, np.ndarray]:
    """Rotation and origin (m) of frame i in frame i − 1 at joint value ``qi`` (rad or m):
    the home pose followed by the joint's motion along its axis (given in frame i)."""
    if ch.revolute[i]:
        return ch.R_home[i] @ rodrigues(ch.axis[i], qi), ch.p_home[i]
    return ch.R_home[i], ch.p_home[i] + ch.R_home[i] @ (ch.axis[i] * qi)
