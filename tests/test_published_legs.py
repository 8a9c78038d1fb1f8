"""Legs of published quadrupeds from the trunk, and a UR3, through `derive emit` against Pinocchio.

The legs of the matrix of example-robot-data robots (see tests/reference/published.py for how
each chain is derived and compared; Solo12's leg is the fast case, the rest is slow): the
front-left legs of Solo12 (base_link ->
FL_FOOT), ANYmal C (base -> LF_FOOT: links and joints share names, frames are taken by
pin.BODY) and Unitree Go1 (trunk -> FL_foot: the other calves locked at -0.888, the limit
closest to 0; <dynamics> damping 0.01, friction 0.2); slow: a UR3 with a payload, and ANYmal's
leg from its rolled hip link LF_HAA, where -z of the base is not -z of the world.  Each is
emitted twice: with the defaults, and with a gravity not along -z of the base (and the
URDF's friction, and a payload, where given; ANYmal, whose interleaved fixed joints make it the
slowest leg, only once).  Also: the CLI's errors and notes on these files.
"""

from __future__ import annotations

import json
import re
import subprocess
import sys
import xml.etree.ElementTree as ET

import pytest

from reference.published import ROOT, Case, build, published, snapped_field
from reference.published import (test_fk_and_jacobian_match_pinocchio,  # noqa: F401 (collected here)
                                 test_friction_payload_and_gravity_match_pinocchio,
                                 test_joints_off_the_chain_are_locked_by_the_rule,
                                 test_only_joints_below_the_base_are_reported_locked,
                                 test_regressor_matches_pinocchio_column_by_column, test_tau_M_g_match_pinocchio)

CASES = [
    Case("solo12_fl", "solo_description/robots/solo12.urdf", tip="FL_FOOT", chain=("FL_HAA", "FL_HFE", "FL_KFE"),
         gravity=(0.3, -1.2, -9.7)),
    pytest.param(Case("anymal_lf", "anymal_c_simple_description/urdf/anymal.urdf", tip="LF_FOOT",
                      chain=("LF_HAA", "LF_HFE", "LF_KFE")), marks=pytest.mark.slow),
    # from the link LF_HAA, rolled 5 pi / 6 from the trunk: gravity -z of that base is not -z of the
    # world, so Pinocchio's gravity is R_world_base (0, 0, -9.81)
    pytest.param(Case("anymal_lf_rolled", "anymal_c_simple_description/urdf/anymal.urdf", base="LF_HAA", tip="LF_FOOT",
                      chain=("LF_HAA", "LF_HFE", "LF_KFE")), marks=pytest.mark.slow),
    pytest.param(Case("go1_fl", "go1_description/urdf/go1.urdf", base="trunk", tip="FL_foot",
                      chain=("FL_hip_joint", "FL_thigh_joint", "FL_calf_joint"), friction=True,
                      # 0 is outside the calves' limits [-2.818, -0.888]
                      known_locks=tuple((f"{leg}_calf_joint", -0.888) for leg in ("FR", "RL", "RR"))),
                 marks=pytest.mark.slow),
    # six joints: the long case of this file
    pytest.param(Case("ur3", "ur_description/urdf/ur3_robot.urdf", tip="tool0", payload=(1.3, (0.01, -0.02, 0.05),
                      (0.004, 0.0002, -0.0001, 0.005, 0.0003, 0.003)), gravity=(0.0, 9.81 * 0.5, -9.81 * 0.75 ** 0.5)),
                 marks=pytest.mark.slow),
]


@pytest.fixture(scope="module", params=CASES, ids=lambda c: c.name)
def built(request, tmp_path_factory):
    return build(request.param, tmp_path_factory.mktemp(request.param.name))


def _leaves(path, below: str) -> set[str]:
    """Links without child joints in the subtree of ``below`` (read from the file)."""
    root = ET.parse(path).getroot()
    children: dict[str, list[str]] = {}
    for j in root.findall("joint"):
        children.setdefault(j.find("parent").get("link"), []).append(j.find("child").get("link"))
    out, todo = set(), [below]
    while todo:
        link = todo.pop()
        todo += children.get(link, [])
        if link not in children:
            out.add(link)
    return out


def test_a_branching_tree_without_tip_is_taken_as_its_tree(tmp_path):
    """Baxter from its torso: two arms and a head, no unique tip, so the whole tree (trees issue):
    every leaf below the torso is a frame of fk, and the grippers' mimic followers are no input."""
    path = published("baxter_description/urdf/baxter.urdf")
    out = tmp_path / "out"
    run = subprocess.run([sys.executable, "-m", "derive", "emit", str(path), "--base", "torso", "--quantities", "fk",
                          "--out", str(out)], cwd=ROOT, capture_output=True, text=True)
    assert run.returncode == 0, run.stderr
    (entry,) = json.loads((out / "manifest.json").read_text())["functions"]
    assert set(entry["frames"]) == _leaves(path, "torso")
    moving = {j.get("name") for j in ET.parse(path).getroot().findall("joint") if j.get("type") != "fixed"}
    followers = {j.get("name") for j in ET.parse(path).getroot().findall("joint") if j.find("mimic") is not None}
    assert followers and not followers & set(entry["joints"]) and set(entry["joints"]) < moving
    assert entry["nq"] == entry["nv"] == len(entry["joints"])


def test_show_lists_every_snapped_number_with_its_text(tmp_path):
    """`derive show` on the Panda: each snapped number is the text at that field of the file,
    within the stated tolerance (relative to max(1, |value|)) of the rational multiple of pi it was
    taken as."""
    import sympy as sp

    path = published("panda_description/urdf/panda.urdf")  # written by a program: pi/2 as 1.5707963267948966
    run = subprocess.run([sys.executable, "-m", "derive", "show", str(path)], cwd=ROOT, capture_output=True,
                         text=True)
    assert run.returncode == 0, run.stderr
    lines = run.stdout.splitlines()
    (k,) = [i for i, x in enumerate(lines) if x.strip().startswith("snapped: ")]
    head = re.match(r"\s*snapped: (\d+) numbers? within (\S+) \(relative\) of", lines[k])
    count, tolerance = int(head[1]), float(head[2])
    entries = [x.strip() for x in lines[k + 1:k + 1 + count]]
    assert len(entries) == count > 0
    root = ET.parse(path).getroot()
    for entry in entries:
        where, _, rest = entry.partition(": ")
        text, _, value = rest.partition(" -> ")
        element_path, attribute, index, _ = snapped_field(where)
        element = root.find(element_path)
        assert element is not None, entry
        assert element.get(attribute).split()[index] == text, entry
        exact = sp.sympify(value)
        assert (exact / sp.pi).is_Rational, entry
        assert abs(float(text) - float(exact)) <= tolerance * max(1.0, abs(float(exact))), entry
