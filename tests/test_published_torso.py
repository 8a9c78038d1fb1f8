"""Arms of published humanoids and mobile manipulators from the torso, against Pinocchio (slow).

Baxter's left and right arms (torso -> left_gripper / right_gripper; the head, the other arm
and the grippers locked off the chain; on the right, r_gripper_l_finger_joint locked at 0.015
by hand, which its <mimic> follower r_gripper_r_finger_joint must follow at x -1), TALOS's
arms from torso_2_link (talos_reduced.urdf; its base pose at the locked torso is not the
identity) to the gripper base, and TIAGo's arm from torso_lift_link to arm_tool_link (the
torso lift, head, wheels and the 36 hand joints locked).  All have <dynamics>: --friction full
is checked against Pinocchio's reading of it.  How: tests/reference/published.py.

Baxter's arms fold unsnapped rotations (yaw 0.7854 at the arm mounts) into floats, whose sums
once sent the factoring pass into endless recursion: test_baxter_arm_jacobian_can_be_emitted is
the smallest such emit.
"""

from __future__ import annotations

import subprocess
import sys

import pytest

from reference.published import ROOT, Case, build, published
from reference.published import (test_fk_and_jacobian_match_pinocchio,  # noqa: F401 (collected here)
                                 test_friction_payload_and_gravity_match_pinocchio,
                                 test_joints_off_the_chain_are_locked_by_the_rule,
                                 test_only_joints_below_the_base_are_reported_locked,
                                 test_regressor_matches_pinocchio_column_by_column, test_tau_M_g_match_pinocchio)

pytestmark = pytest.mark.slow

BAXTER = "baxter_description/urdf/baxter.urdf"
TALOS = "talos_data/robots/talos_reduced.urdf"
ARM = ("s0", "s1", "e0", "e1", "w0", "w1", "w2")
CASES = [
    pytest.param(Case("baxter_left", BAXTER, base="torso", tip="left_gripper", friction=True,
                      chain=tuple(f"left_{j}" for j in ARM))),
    pytest.param(Case("baxter_right", BAXTER, base="torso", tip="right_gripper", friction=True,
                      lock=(("r_gripper_l_finger_joint", 0.015),),
                      known_locks=(("r_gripper_r_finger_joint", -0.015),),  # <mimic ... multiplier="-1"/>
                      chain=tuple(f"right_{j}" for j in ARM))),
    Case("talos_left", TALOS, base="torso_2_link", tip="gripper_left_base_link", friction=True,
         gravity=(0.0, -1.0, -9.76),
         chain=tuple(f"arm_left_{k}_joint" for k in range(1, 8))),
    Case("talos_right", TALOS, base="torso_2_link", tip="gripper_right_base_link", friction=True,
         chain=tuple(f"arm_right_{k}_joint" for k in range(1, 8))),
    pytest.param(Case("tiago_arm", "tiago_description/robots/tiago.urdf", base="torso_lift_link",
                      tip="arm_tool_link", friction=True,
                      payload=(0.5, (0.0, 0.0, 0.05), (0.001, 0.0, 0.0, 0.001, 0.0, 0.0005)),
                      chain=tuple(f"arm_{k}_joint" for k in range(1, 8)))),
]


@pytest.fixture(scope="module", params=CASES, ids=lambda c: c.name)
def built(request, tmp_path_factory):
    return build(request.param, tmp_path_factory.mktemp(request.param.name))


def test_baxter_arm_jacobian_can_be_emitted(tmp_path):
    """The smallest failing emit of a Baxter arm (tau, M, g alone can be emitted)."""
    run = subprocess.run([sys.executable, "-m", "derive", "emit", str(published(BAXTER)), "--base", "torso", "--tip",
                          "left_gripper", "--quantities", "jacobian", "--out", str(tmp_path / "out")],
                         cwd=ROOT, capture_output=True, text=True)
    assert run.returncode == 0 and "Traceback" not in run.stderr, run.stderr[-300:]


def test_baxter_grippers_follow_their_locked_leader():
    """Without the emit: a Baxter arm's locks by select() (what the CLI prints), against the rule:
    r_gripper_r_finger_joint mimics r_gripper_l_finger_joint x -1, both off the left arm's chain."""
    import pinocchio as pin

    from derive.models.selection import Selection, select
    from reference.published import expected_lock

    path = published(BAXTER)
    chosen = select(path, Selection(base="torso", tip="left_gripper", lock=(("r_gripper_l_finger_joint", 0.015),)))
    chain = {j.name for j in chosen.model.joints}
    want = expected_lock(pin.buildModelFromUrdf(str(path)), path, chain, {"r_gripper_l_finger_joint": 0.015})
    assert {n: float(v) for n, v in chosen.locked} == pytest.approx(want, abs=1e-15)
    assert want["r_gripper_r_finger_joint"] == -0.015 and len(want) == 12
