"""Forward kinematics in numpy: joint frames and tool frame of a serial chain.

Three readings of a chain, kept apart on purpose:

- :func:`fk_np` from a :class:`~reference.serial_chain.NumChain` (the floats of a loaded model):
  ⁰T_i = ⁰T_{i−1} · home_i · motion_i(q_i), the product of the local transforms of an open
  chain (Siciliano et al., *Robotics: Modelling, Planning and Control*, 2009, §2.8.1);
- :func:`local_fk` from the raw entries of a ``local`` table (axis, xyz, rpy as written, text
  such as "3/5" or "-pi/6"), without the loader: rpy is R_z(yaw) R_y(pitch) R_x(roll), the
  URDF convention;
- :func:`dh_fk` from the raw entries of a DH table: standard (Siciliano et al. §2.8.2:
  Rot_z(θ) Trans_z(d) Trans_x(a) Rot_x(α)) or modified (Craig, *Introduction to Robotics*,
  3rd ed., §3.5: Rot_x(α) Trans_x(a) Rot_z(θ) Trans_z(d)).

Lengths in m, angles in rad; every frame is a 4×4 homogeneous transform in the base frame.
"""

from __future__ import annotations

import math
import numpy as np

from reference.serial_chain import NumChain, homogeneous, joint_transform, rodrigues


def fk_np(ch: NumChain, q) -> tuple[list[np.ndarray], np.ndarray]:
    """The joint frames [⁰T_1, …, ⁰T_n] and the tool frame ⁰T_tool at joint values ``q``."""
    out, T = [], np.eye(4)
    for i in range(ch.n):
        T = T @ homogeneous(*joint_transform(ch, i, q[i]))
        out.append(T)
    return out, T @ ch.tool


def literal(text) -> float:
    """A number as the model tables write it: "0.25", "3/5", "pi", "-pi/6", "2*pi/3".

    Parsed, never evaluated: the same float as Python's arithmetic on those literals.
    """
    text = str(text)
    if "pi" not in text:
        num, _, den = text.partition("/")
        return float(num) / float(den or 1)
    sign = -1.0 if text.startswith("-") else 1.0
    head, _, den = text.lstrip("+-").partition("/")
    factor = head[:-len("pi")].rstrip("*")
    value = sign * (float(factor) * math.pi if factor else math.pi)
    return value / float(den) if den else value


def _rotation(axis, angle: float) -> np.ndarray:
    k = np.asarray(axis, float)
    return rodrigues(k / np.linalg.norm(k), angle)


def local_fk(joints, q) -> np.ndarray:
    """⁰T_n of a ``local`` table: ``joints`` are dicts with "type", "axis", "xyz", "rpy" as
    written (numbers or the text of :func:`literal`); the axis need not be of unit length."""
    T = np.eye(4)
    for j, qi in zip(joints, q):
        r, p, y = (literal(a) for a in j["rpy"])
        R_home = _rotation((0, 0, 1), y) @ _rotation((0, 1, 0), p) @ _rotation((1, 0, 0), r)
        axis = np.array([literal(a) for a in j["axis"]])
        motion = (homogeneous(_rotation(axis, qi), np.zeros(3)) if j["type"] == "revolute"
                  else homogeneous(np.eye(3), axis / np.linalg.norm(axis) * qi))
        T = T @ homogeneous(R_home, [literal(a) for a in j["xyz"]]) @ motion
    return T


def dh_fk(rows, q, convention: str) -> np.ndarray:
    """⁰T_n of a DH table: ``rows`` are dicts with "type", "a", "d", "alpha", "theta";
    q adds to θ (revolute) or d (prismatic); ``convention`` "standard" or "modified"."""
    T = np.eye(4)
    for j, qi in zip(rows, q):
        a, d, alpha, theta = (literal(j[k]) for k in ("a", "d", "alpha", "theta"))
        if j["type"] == "revolute":
            theta += qi
        else:
            d += qi
        rz, tz = homogeneous(_rotation((0, 0, 1), theta), np.zeros(3)), homogeneous(np.eye(3), (0, 0, d))
        rx, tx = homogeneous(_rotation((1, 0, 0), alpha), np.zeros(3)), homogeneous(np.eye(3), (a, 0, 0))
        T = T @ (rz @ tz @ tx @ rx if convention == "standard" else rx @ tx @ rz @ tz)
    return T
