"""Kinematics of a serial chain: Ke, Kl, Kq (thesis 3.1), DH, POE, fk, Jacobians and J̇, IK.

Every function is a pure function of a frozen :class:`~derive.models.model.Model`.
"""

from derive.kinematics.derivatives import jacobian_dot
from derive.kinematics.forward import (Ke, Kl, Kq, Kq_dual, Kq_one_line, KqStep, Kq_steps, base_transforms,
                                       dh_fk, dh_transforms, fk, frames, home_pose, jacobian, joint_motion,
                                       joint_quaternion, local_transforms, poe_local, poe_space, space_screws,
                                       structured)
from derive.kinematics.ik import BRANCHES, planar_ik, planar_ik_motion

__all__ = ["Ke", "Kl", "Kq", "Kq_dual", "Kq_one_line", "KqStep", "Kq_steps", "base_transforms", "dh_fk",
           "dh_transforms", "fk", "frames", "home_pose", "jacobian", "jacobian_dot", "joint_motion",
           "joint_quaternion", "local_transforms", "poe_local", "poe_space", "space_screws", "structured",
           "BRANCHES", "planar_ik", "planar_ik_motion"]
