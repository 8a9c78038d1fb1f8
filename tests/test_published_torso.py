"""Arms of published humanoids and mobile manipulators from the torso, against Pinocchio (slow).

Baxter's left and right arms (torso -> left_gripper / right_gripper; the head, the other arm
and the grippers locked off the chain; on the right, r_gripper_l_finger_joint locked at 0.015
by hand, which its <mimic> follower r_gripper_r_finger_joint must follow at x -1), TALOS's
arms from torso_2_link (talos_reduced.urdf; its base pose at the locked torso is not the
identity) to the gripper base, and TIAGo's arm from torso_lift_link to arm_tool_link (the
torso lift, head, wheels and the 36 hand joints locked).  All have <dynamics>: --friction full
is checked against Pinocchio's reading of it.  How: tests/reference/published.py.
"""

from __future__ import annotations

import subprocess
import sys

import pytest

from reference.published import (ROOT, Case, build, published, test_fk_and_jacobian_match_pinocchio,  # noqa: F401 (collected here)
                                 test_friction_payload_and_gravity_match_pinocchio,
                                 test_joints_off_the_chain_are_locked_by_the_rule,
                                 test_only_joints_below_the_base_are_reported_locked,
                                 test_regressor_matches_pinocchio_column_by_column, test_tau_M_g_match_pinocchio)

pytestmark = pytest.mark.slow

BAXTER = "baxter_description/urdf/baxter.urdf"
TALOS = "talos_data/robots/talos_reduced.urdf"
ARM = ("s0", "s1", "e0", "e1", "w0", "w1", "w2")
# derive/models/urdf.py: UrdfChain.locked takes the joints whose *child* is in the base's subtree,
# which the base itself is: the joint carrying the base is reported locked, its parent joints not
ABOVE = ("the joint whose child link is the base ({}) is reported locked at 0, though it is above the base "
         "(the other joints above it are not)")
# Baxter's regressor: `derive emit` dies of a RecursionError (test_baxter_arm_regressor_can_be_emitted)
NO_REGRESSOR = dict(regressor=False)
CASES = [
    Case("baxter_left", BAXTER, base="torso", tip="left_gripper", friction=True, **NO_REGRESSOR,
         chain=tuple(f"left_{j}" for j in ARM)),
    Case("baxter_right", BAXTER, base="torso", tip="right_gripper", friction=True, **NO_REGRESSOR,
         lock=(("r_gripper_l_finger_joint", 0.015),), known_locks=(("r_gripper_r_finger_joint", -0.015),),
         chain=tuple(f"right_{j}" for j in ARM)),
    Case("talos_left", TALOS, base="torso_2_link", tip="gripper_left_base_link", friction=True,
         gravity=(0.0, -1.0, -9.76), xfail_locks=ABOVE.format("torso_2_joint"),
         chain=tuple(f"arm_left_{k}_joint" for k in range(1, 8))),
    Case("talos_right", TALOS, base="torso_2_link", tip="gripper_right_base_link", friction=True,
         xfail_locks=ABOVE.format("torso_2_joint"),
         chain=tuple(f"arm_right_{k}_joint" for k in range(1, 8))),
    Case("tiago_arm", "tiago_description/robots/tiago.urdf", base="torso_lift_link", tip="arm_tool_link",
         friction=True, xfail_locks=ABOVE.format("torso_lift_joint"),
         payload=(0.5, (0.0, 0.0, 0.05), (0.001, 0.0, 0.0, 0.001, 0.0, 0.0005)),
         chain=tuple(f"arm_{k}_joint" for k in range(1, 8))),
]


@pytest.fixture(scope="module", params=CASES, ids=lambda c: c.name)
def built(request, tmp_path_factory):
    return build(request.param, tmp_path_factory.mktemp(request.param.name))


@pytest.mark.xfail(strict=True, reason="derive/codegen/passes.py _Factoring._sum recurses without end on a sum "
                   "whose terms share a Float coefficient (2.0*x + 2.0*y): t / k leaves a Float 1.0, which is not "
                   "== 1 in SymPy 1.13+, so 1.0 is a shared factor again")
def test_baxter_arm_regressor_can_be_emitted(tmp_path):
    """With the regressor, the fk of a Baxter arm cannot be lowered (fk and tau alone can)."""
    run = subprocess.run([sys.executable, "-m", "derive", "emit", str(published(BAXTER)), "--base", "torso", "--tip",
                          "left_gripper", "--quantities", "fk,regressor", "--out", str(tmp_path / "out")],
                         cwd=ROOT, capture_output=True, text=True)
    assert run.returncode == 0 and "Traceback" not in run.stderr, run.stderr[-300:]
