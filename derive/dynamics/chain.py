"""The prepared chain: what every pass of the Newton–Euler recursion shares for one model and one q.

A :class:`Chain` is built once (``Chain.of(model, q, motors)``) and passed to as many
recursions as a quantity needs (M runs one per column, C two per column, q̈ three kinds):
it is the explicit, reusable object of a derivation, never a hidden cache.

Frames follow the model: frame i is the joint frame of joint i, fixed to link i;
T_{i−1,i}(q_i) = home_i · motion_i maps frame-i coordinates into frame i − 1, with
the constant home pose of joint i and the joint's motion (a rotation about, or a
translation along, its axis) as separate rigid steps.

Motors (Siciliano 7.3.2): the rotor of joint i sits on link i − 1 at joint i and spins
at k_r q̇_i relative to it about the joint axis (for a prismatic joint k_r is in rad/m,
as through a ball screw); it is a body of its own, in the home frame of joint i
(exact for an axisymmetric rotor).
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property
from typing import NamedTuple

import sympy as sp

from derive.algebra.geometry import rot
from derive.algebra.spatial import Ad, inverse_transform, link_inertia, screw
from derive.kinematics.forward import local_transforms
from derive.models.model import Joint, Model


class Step(NamedTuple):
    """One rigid step G = [R, t; 0, 1]: maps child coordinates into the parent's (t in metres)."""

    rotation: sp.Matrix  # R, 3×3
    translation: sp.Matrix  # t, 3×1, the child's origin in parent coordinates


class JointSteps(NamedTuple):
    """T_{i−1,i} = home · motion, as the two steps the recursion applies one after the other.

    Iterates as (home, motion), the form of :func:`derive.algebra.spatial.twist_to_child`.
    """

    home: Step  # constant pose of joint i's frame at q_i = 0 in frame i − 1
    motion: Step  # the joint's own motion: rotation by q_i (revolute) or translation q_i (prismatic)


@dataclass(frozen=True)
class Rotor:
    """The motor rotor of one joint, a body fixed to link i − 1 at joint i (see the module docstring)."""

    gear_ratio: sp.Expr  # k_r: rotor angle per unit of joint coordinate (rad/rad, or rad/m for a slider)
    home: Step  # its frame: the home frame of joint i, in frame i − 1
    inertia: sp.Matrix  # 6×6 spatial inertia in that frame: axial I_m a aᵀ, mass m_m at the origin
    screw: sp.Matrix  # 6×1 axis it spins about, (a, 0) in its frame, for either joint type


def joint_steps(joint: Joint, q) -> JointSteps:
    """T_{parent, joint}(q) as its home pose and the joint's motion at q (rad or m)."""
    home = Step(sp.Matrix(joint.local.rotation), sp.Matrix(joint.local.xyz))
    if joint.revolute:
        return JointSteps(home, Step(rot(joint.local.axis, q), sp.zeros(3, 1)))
    return JointSteps(home, Step(sp.eye(3), sp.Matrix(joint.local.axis) * q))


def rotor_screw(joint: Joint) -> sp.Matrix:
    """The rotor spins about the joint axis for either joint type (a ball screw for sliders)."""
    return screw(joint.local.axis, revolute=True)


def rotor_inertia(joint: Joint) -> sp.Matrix:
    """Spatial inertia of a joint's rotor: axial inertia I_m a aᵀ and mass m_m at the joint."""
    a = sp.Matrix(joint.local.axis)
    m = joint.motor
    return sp.diag(m.rotor_inertia * a * a.T, m.mass * sp.eye(3))


@dataclass(frozen=True)
class Chain:
    """One model at one q, ready for the recursion; per-joint tuples are in joint order.

    ``T``, ``S`` and ``J`` are what the thesis's algorithm 2.3.2 names; ``steps`` are the same
    T_{i−1,i} as rigid steps (what the recursion applies, so that exact zeros and ±1 of the
    geometry stay visible); ``rotor`` is None for a joint without a motor, or when the chain
    was prepared with ``motors=False``.
    """

    model: Model
    T: tuple[sp.Matrix, ...]  # T_{i−1,i}(q), 4×4
    S: tuple[sp.Matrix, ...]  # joint screws S_i in frame i, 6×1 (angular part first)
    J: tuple[sp.Matrix, ...]  # link spatial inertias J_i about the origin of frame i, 6×6
    rotor: tuple[Rotor | None, ...]
    steps: tuple[JointSteps, ...]

    @cached_property
    def X(self) -> tuple[sp.Matrix, ...]:
        """Ad(T_{i−1,i}⁻¹): twists of frame i−1 into frame i (as matrices, for the thesis checks)."""
        return tuple(Ad(inverse_transform(Ti)) for Ti in self.T)

    @cached_property
    def X_star(self) -> tuple[sp.Matrix, ...]:
        """Ad*(T_{i−1,i}⁻¹) = Xᵀ: wrenches of frame i into frame i−1."""
        return tuple(x.T for x in self.X)

    @classmethod
    def of(cls, model: Model, q=None, motors: bool = True) -> "Chain":
        """The chain of ``model`` at ``q`` (default: the model's symbols; numbers give one configuration).

        ``motors=False`` leaves the rotors out (the links alone).
        """
        q = list(model.q if q is None else q)
        subs = dict(zip(model.q, q))
        T = tuple(A.xreplace(subs) for A in local_transforms(model))
        rotor, steps = [], []
        for j, qj in zip(model.joints, q):
            steps.append(joint_steps(j, qj))
            home = steps[-1].home
            if motors and j.motor is not None:
                rotor.append(Rotor(j.motor.gear_ratio, home, rotor_inertia(j), rotor_screw(j)))
            else:
                rotor.append(None)
        return cls(model, T,
                   tuple(screw(j.local.axis, j.revolute) for j in model.joints),
                   tuple(link_inertia(j.link) for j in model.joints), tuple(rotor), tuple(steps))


def prepared(model: Model, chain: Chain | None, q=None, motors: bool = True) -> Chain:
    """``chain`` when the caller has prepared it (it must be of ``model``), else ``Chain.of(model, q, motors)``.

    A prepared chain carries its own q and rotors, so ``q`` must then be left out.
    """
    if chain is None:
        return Chain.of(model, q, motors)
    if chain.model != model:
        raise ValueError(f"{model.id}: the prepared chain is of another model ({chain.model.id})")
    if q is not None:
        raise ValueError(f"{model.id}: give q or a prepared chain, not both")
    return chain
