"""A Pinocchio model built from ours: the external reference implementation.

Pinocchio (Carpentier et al., "The Pinocchio C++ library", SII 2019) gets only the model
description: for each joint its placement in the parent joint frame at q = 0 (our home pose),
its type and axis (JointModelRX … or the unaligned forms for other axes), the link's mass,
centre of mass and inertia about it, moved from the link's parameter frame into the joint
frame; the tool as an operational frame on the last joint; gravity as the model's g.

Conventions to mind when comparing: Pinocchio's spatial vectors are (linear, angular), ours
(angular, linear); its external forces act *on* the body, our end-effector wrench is the one
the body exerts on its environment.
"""

from __future__ import annotations

import numpy as np
import pytest

from derive.models.model import Model, numeric
from reference.serial_chain import to_float

try:
    import pinocchio as pin
except ImportError:  # pragma: no cover - pinocchio is an optional reference
    pin = None

needs_pinocchio = pytest.mark.skipif(pin is None, reason="pinocchio is not installed")

_UNIT = {(1.0, 0.0, 0.0): "X", (0.0, 1.0, 0.0): "Y", (0.0, 0.0, 1.0): "Z"}


def _pin_joint(revolute: bool, axis: np.ndarray):
    letter = _UNIT.get(tuple(float(x) for x in axis))
    if letter is not None:
        return getattr(pin, f"JointModel{'R' if revolute else 'P'}{letter}")()
    return pin.JointModelRevoluteUnaligned(axis) if revolute else pin.JointModelPrismaticUnaligned(axis)


def _pin_inertia(link) -> "pin.Inertia":
    """Mass, centre of mass and inertia about it, moved from the link's parameter frame
    into the joint frame (from the com/inertia as written, not the ten parameters)."""
    F = to_float(link.frame)
    Rf, pf = F[:3, :3], F[:3, 3]
    c = Rf @ to_float(link.com).ravel() + pf
    Ic = Rf @ to_float(link.inertia) @ Rf.T
    return pin.Inertia(to_float(link.mass), c, Ic)


def pinocchio_model(model: Model):
    """A ``pinocchio.Model`` of the serial chain ``model`` (numbers put in), with a frame "tool"."""
    model = numeric(model)
    pm = pin.Model()
    pm.name = model.id
    pm.gravity = pin.Motion(to_float(model.gravity).ravel(), np.zeros(3))  # (linear, angular): acceleration
    parent = 0
    for j in model.joints:
        placement = pin.SE3(to_float(j.local.rotation), to_float(j.local.xyz).ravel())
        jid = pm.addJoint(parent, _pin_joint(j.type == "revolute", to_float(j.local.axis).ravel()), placement, j.name)
        pm.appendBodyToJoint(jid, _pin_inertia(j.link), pin.SE3.Identity())
        parent = jid
    tool = to_float(model.tool)
    pm.addFrame(pin.Frame("tool", parent, pin.SE3(tool[:3, :3], tool[:3, 3]), pin.FrameType.OP_FRAME))
    return pm


def pin_mass_matrix(pm, data, q) -> np.ndarray:
    """M(q) from ``pinocchio.crba``, both triangles filled."""
    M = np.array(pin.crba(pm, data, q))
    return np.triu(M) + np.triu(M, 1).T  # some versions fill only the upper triangle


def pin_tau_wrench(pm, data, q, wrench_frame_n) -> np.ndarray:
    """τ at rest from a wrench (moment, force) the end effector exerts on the environment,
    given in joint frame n: Pinocchio takes the force applied *to* the body."""
    fext = [pin.Force.Zero() for _ in range(pm.njoints)]
    fext[-1] = pin.Force(-wrench_frame_n[3:], -wrench_frame_n[:3])
    zero = np.zeros(pm.nv)
    return np.array(pin.rnea(pm, data, q, zero, zero, fext)) - np.array(pin.computeGeneralizedGravity(pm, data, q))
