"""Published arms through `derive emit` against Pinocchio's reduced model (slow: 6 and 7 joints).

UR5 and UR10 to tool0, a UR3 with its elbow locked on the chain, the Kinova arm, Franka Panda
(to its default tip panda_hand_tcp, the fingers locked at 0 off the chain; and to panda_link8
with finger_joint1 locked at 0.03, which its <mimic> follower finger_joint2 must follow) and
xarm7 (default tip link_eef).  How each chain is derived and compared:
tests/reference/published.py.

What the package does not have, so is not here: KUKA iiwa and Kinova Gen3 (example-robot-data
6.0 ships neither; its kinova.urdf is the 6-joint Jaco2 j2s6s200, whose joints 2, 3 and 5 have
limits that exclude 0: q is drawn within them).  A Panda without the hand: the URDF has no
hand-less variant and derive has no option to drop a subtree, so the hand (fixed to
panda_link8) rides on link 7 in both Panda cases; the panda_link8 case tests the other tip.
"""

from __future__ import annotations

import pytest

from reference.published import Case, build
from reference.published import (test_fk_and_jacobian_match_pinocchio,  # noqa: F401 (collected here)
                                 test_friction_payload_and_gravity_match_pinocchio,
                                 test_joints_off_the_chain_are_locked_by_the_rule,
                                 test_only_joints_below_the_base_are_reported_locked,
                                 test_regressor_matches_pinocchio_column_by_column, test_tau_M_g_match_pinocchio)

pytestmark = pytest.mark.slow

PANDA = "panda_description/urdf/panda.urdf"
CASES = [
    Case("ur5", "ur_description/urdf/ur5_robot.urdf", tip="tool0"),
    Case("ur10", "ur_description/urdf/ur10_robot.urdf", tip="tool0", gravity=(9.81, 0.0, 0.0)),  # on a wall
    # a joint locked on the chain: the chain loses it as an input, Pinocchio locks it too
    Case("ur3_elbow", "ur_description/urdf/ur3_robot.urdf", tip="tool0", lock=(("elbow_joint", 0.7),),
         chain=("shoulder_pan_joint", "shoulder_lift_joint", "wrist_1_joint", "wrist_2_joint", "wrist_3_joint")),
    Case("kinova", "kinova_description/robots/kinova.urdf", tip="j2s6s200_end_effector",
         chain=tuple(f"j2s6s200_joint_{k}" for k in range(1, 7))),
    Case("panda", PANDA, expect_tip="panda_hand_tcp", friction=True,
         payload=(0.8, (0.0, 0.01, 0.04), (0.002, 0.0, 0.0001, 0.0025, 0.0, 0.001)),
         chain=tuple(f"panda_joint{k}" for k in range(1, 8))),
    Case("panda_link8", PANDA, tip="panda_link8", lock=(("panda_finger_joint1", 0.03),),
         known_locks=(("panda_finger_joint2", 0.03),)),  # <mimic joint="panda_finger_joint1"/>: x1 + 0
    Case("xarm7", "xarm_description/urdf/xarm7.urdf", expect_tip="link_eef",
         payload=(2.0, (0.02, 0.0, 0.08), (0.01, 0.001, 0.0, 0.012, -0.002, 0.008))),
]


@pytest.fixture(scope="module", params=CASES, ids=lambda c: c.name)
def built(request, tmp_path_factory):
    return build(request.param, tmp_path_factory.mktemp(request.param.name))
