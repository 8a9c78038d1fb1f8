"""The command line on trees (docs/trees.md), run in process: `derive show` draws the tree, the
selection options refuse what a tree cannot take with one error line, and `derive emit` puts a model
file's chain on a free-flyer root in Pinocchio's layout.

Each case reads a URDF of example-robot-data (a test dependency) or a few lines written here, and
derives nothing beyond one small function, so the module runs in seconds.
"""

from __future__ import annotations

import json
import re
from importlib import metadata
from pathlib import Path

import pytest

from derive.cli import main

SOLO_JOINTS = [f"{leg}_{joint}" for leg in ("FL", "FR", "HL", "HR") for joint in ("HAA", "HFE", "KFE")]
# "  3. name (revolute, axis [0, 1, 0], q=q3) body ..." : indentation, number, name, type, axis, q
JOINT_LINE = re.compile(r"^(\s+)(\d+)\. (\S+) \((revolute|prismatic), axis (\[[^]]*\]), q=(\S+)\)(.*)$", re.M)


def robot(relative: str) -> Path:
    """A URDF of the example-robot-data package."""
    found = [f for f in metadata.files("example-robot-data") or () if str(f).endswith(relative)]
    if not found:
        pytest.skip(f"example-robot-data has no {relative}")
    return Path(found[0].locate())


def run(capsys, *argv) -> tuple[int, str, str]:
    code = main([str(a) for a in argv])
    out = capsys.readouterr()
    return code, out.out, out.err


def one_error_line(code: int, err: str) -> str:
    assert code == 2, err
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: ") and "Traceback" not in err, err
    return lines[0]


def drawn(out: str) -> list[tuple[int, int, str, str, str, str, str]]:
    """The joint lines of a drawn tree: (depth, number, name, type, axis, q, rest of the line)."""
    base = min(len(m.group(1)) for m in JOINT_LINE.finditer(out))
    return [((len(m.group(1)) - base) // 2, int(m.group(2)), *m.group(3, 4, 5, 6, 7)) for m in JOINT_LINE.finditer(out)]


@pytest.fixture(scope="module")
def solo12() -> Path:
    return robot("solo_description/robots/solo12.urdf")


# --- derive show draws the tree ------------------------------------------------------------------


@pytest.mark.parametrize("base_joint, nq, nv", [("free", 19, 18), ("fixed", 12, 12)])
def test_show_draws_solo12_in_pinocchios_order(capsys, solo12, base_joint, nq, nv):
    code, out, err = run(capsys, "show", solo12, "--base-joint", base_joint)
    assert code == 0, err
    joints = drawn(out)
    assert [name for _, _, name, *_ in joints] == SOLO_JOINTS
    assert [n for _, n, *_ in joints] == list(range(1, 13))
    assert [depth for depth, *_ in joints] == [0, 1, 2] * 4  # each leg hangs from the root: HAA, HFE, KFE
    assert [q for *_, q, _ in joints] == [f"q{k}" for k in range(1, 13)]
    assert {axis for _, _, name, _, axis, *_ in joints if name.endswith("HAA")} == {"[1, 0, 0]"}
    (root,) = [line for line in out.splitlines() if line.startswith("  root: ")]
    assert f"nq {nq}, nv {nv}" in root
    if base_joint == "free":
        assert "free flyer" in root and "q (x, y, z, qx, qy, qz, qw), v (vx, vy, vz, wx, wy, wz)" in root
    else:
        assert root.startswith("  root: fixed") and "q (" not in root
    frames = re.findall(r"^    (\w+) on (\d+)\. (\w+): (\w+), (\w+)$", out, re.M)
    assert frames == [(f"{leg}_FOOT", str(k), f"{leg}_KFE", f"T_{leg}_FOOT", f"J_{leg}_FOOT")
                      for leg, k in (("FL", 3), ("FR", 6), ("HL", 9), ("HR", 12))]
    assert "tool:" not in out and "forms:" not in out  # the chain's summary is not printed for a tree


def test_show_lists_the_joints_locked_on_a_tree(capsys, solo12):
    code, out, err = run(capsys, "show", solo12, "--lock", "FL_KFE=pi/2")
    assert code == 0, err
    assert [name for _, _, name, *_ in drawn(out)] == [j for j in SOLO_JOINTS if j != "FL_KFE"]
    assert "nq 11, nv 11" in out and "  locked: FL_KFE = pi/2" in out
    assert "FL_FOOT on 2. FL_HFE:" in out  # the foot rides on the joint above the locked knee
    assert "derive: locked 1 joint: FL_KFE=pi/2" in err


def test_show_marks_baxters_mimic_joints(capsys):
    code, out, err = run(capsys, "show", robot("baxter_description/urdf/baxter.urdf"))
    assert code == 0, err
    joints = {name: (depth, n, q, rest) for depth, n, name, _, _, q, rest in drawn(out)}
    assert len(joints) == 19 and joints["head_pan"][:2] == (0, 1) and joints["left_w2"][0] == 6
    for side in ("l", "r"):
        leader, follower = joints[f"{side}_gripper_l_finger_joint"], joints[f"{side}_gripper_r_finger_joint"]
        assert follower[3].strip().endswith(f"[mimic of {side}_gripper_l_finger_joint ×-1]")
        assert "mimic" not in leader[3] and leader[0] == follower[0]  # the fingers are siblings
    assert "nq 17, nv 17 (17 joint coordinates, 2 mimic joints with none)" in out


URDF = """<?xml version="1.0"?>
<robot name="{robot}">
  <link name="base"><inertial><mass value="1"/><inertia ixx="1" iyy="1" izz="1" ixy="0" ixz="0" iyz="0"/></inertial></link>
{body}
</robot>
"""


def link(name: str) -> str:
    return (f'  <link name="{name}"><inertial><mass value="0.5"/>'
            '<inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial></link>\n')


def joint(name: str, parent: str, child: str, kind: str = "revolute", extra: str = "") -> str:
    return (f'  <joint name="{name}" type="{kind}"><parent link="{parent}"/><child link="{child}"/>'
            f'<origin xyz="0.1 0 0"/><axis xyz="0 0 1"/>{extra}</joint>\n')


def test_show_takes_child_joints_in_the_order_of_their_names_not_of_the_file(capsys, tmp_path):
    # the file gives z_arm first, then a_arm (whose own children come as y, then b)
    body = (link("z") + link("a") + link("y") + link("b")
            + joint("z_arm", "base", "z") + joint("a_arm", "base", "a")
            + joint("y_hand", "a", "y") + joint("b_hand", "a", "b", "prismatic"))
    path = tmp_path / "fork.urdf"
    path.write_text(URDF.format(robot="fork", body=body), encoding="utf-8")
    code, out, err = run(capsys, "show", path)
    assert code == 0, err
    assert [(depth, n, name, kind) for depth, n, name, kind, *_ in drawn(out)] == [
        (0, 1, "a_arm", "revolute"), (1, 2, "b_hand", "prismatic"), (1, 3, "y_hand", "revolute"),
        (0, 4, "z_arm", "revolute")]
    assert re.findall(r"^    (\w+) on (.+):", out, re.M) == [("b", "2. b_hand"), ("y", "3. y_hand"), ("z", "4. z_arm")]


def test_show_escapes_the_names_of_a_tree(capsys, tmp_path):
    body = (link("a&#10;b") + link("c") + joint("j&#10;1", "base", "a&#10;b") + joint("k\\2", "base", "c")
            + link("d") + joint("m", "c", "d", extra='<mimic joint="j&#10;1" multiplier="0.5" offset="-0.1"/>'))
    path = tmp_path / "names.urdf"
    path.write_text(URDF.format(robot="names", body=body), encoding="utf-8")
    code, out, err = run(capsys, "show", path)
    assert code == 0, err
    assert "1. j\\n1 (revolute" in out and "body a\\nb m=" in out and "2. k\\\\2 (revolute" in out
    assert "[mimic of j\\n1 ×1/2 -1/10]" in out
    assert "    a\\nb on 1. j\\n1: T_a_b, J_a_b" in out
    assert all(ch == "\n" or ch.isprintable() for ch in out) and out.count("\n") == len(out.splitlines())


# --- what a tree refuses ---------------------------------------------------------------------


def test_tip_with_a_free_base_joint_is_one_error(capsys, solo12):
    line = one_error_line(*run(capsys, "show", solo12, "--tip", "FL_FOOT", "--base-joint", "free")[::2])
    assert "--tip" in line and "tree" in line


def test_an_unknown_frame_is_one_error_naming_it(capsys, solo12):
    line = one_error_line(*run(capsys, "show", solo12, "--frames", "nosuchlink")[::2])
    assert "frames" in line and "'nosuchlink'" in line


def test_an_unknown_frame_of_a_urdf_names_the_option(capsys, solo12):
    line = one_error_line(*run(capsys, "show", solo12, "--frames", "nosuchlink")[::2])
    assert "--frames" in line


def test_an_unknown_frame_of_a_model_file_names_the_option(capsys):
    line = one_error_line(*run(capsys, "show", "thesis_planar2", "--frames", "nosuchlink")[::2])
    assert "--frames 'nosuchlink'" in line and "tool, link1, link2" in line


def test_an_unknown_base_joint_is_refused_by_the_parser(capsys, solo12):
    with pytest.raises(SystemExit) as exc:
        main(["show", str(solo12), "--base-joint", "wobbly"])
    assert exc.value.code == 2
    line = one_error_line(2, capsys.readouterr().err)
    assert "--base-joint" in line and "'wobbly'" in line


def test_a_payload_on_a_tree_is_one_error(capsys, solo12):
    line = one_error_line(*run(capsys, "show", solo12, "--payload", "m=1")[::2])
    assert "--payload" in line and "serial chains only" in line


def test_emit_of_a_chain_only_quantity_on_a_tree_writes_nothing(capsys, solo12, tmp_path):
    out = tmp_path / "out"
    line = one_error_line(*run(capsys, "emit", solo12, "--quantities", "C", "--out", out)[::2])
    assert "C not offered for a tree" in line and "nle" in line
    assert not out.exists()


# --- a model file's chain on a free-flyer root ---------------------------------------------------


def test_a_model_file_chain_on_a_free_root_emits_pinocchios_layout(capsys, tmp_path):
    code, out, err = run(capsys, "show", "thesis_planar2", "--base-joint", "free")
    assert code == 0, err
    assert [(depth, name) for depth, _, name, *_ in drawn(out)] == [(0, "J1"), (1, "J2")]
    assert "nq 9, nv 8" in out and "    tool on 2. J2: T_tool, J_tool" in out
    code, _, err = run(capsys, "emit", "thesis_planar2", "--base-joint", "free", "--quantities", "tau",
                       "--out", tmp_path / "out")
    assert code == 0, err
    (fn,) = json.loads((tmp_path / "out" / "manifest.json").read_text())["functions"]
    n = 2
    assert (fn["quantity"], fn["joints"], fn["nq"], fn["nv"]) == ("tau", ["J1", "J2"], 7 + n, 6 + n)
    inputs = {i["name"]: i["symbols"] for i in fn["inputs"]}
    assert list(inputs)[:3] == ["q", "v", "a"]
    assert inputs["q"] == ["base_x", "base_y", "base_z", "base_qx", "base_qy", "base_qz", "base_qw", "theta1", "theta2"]
    assert len(inputs["v"]) == len(inputs["a"]) == 6 + n and inputs["v"][:6] == [
        "base_vx", "base_vy", "base_vz", "base_wx", "base_wy", "base_wz"]
    assert fn["outputs"] == [{"name": "tau", "shape": [6 + n, 1]}]


def test_quantities_table_says_what_trees_get(capsys):
    code, out, _ = run(capsys, "quantities")
    assert code == 0
    rows = {line.split(" | ")[0].strip("| `"): line.split(" | ") for line in out.splitlines() if line.startswith("| `")}
    assert "outputs (trees)" in out.splitlines()[0]
    assert rows["C"][4] == "chains only" and rows["C"][5].strip(" |") == "default on chains"
    assert rows["nle"][3] == "trees only" and rows["nle"][4] == "`nle` nv x 1"
    assert rows["jacobian"][4] == "`J_<frame>` 6 x nv per frame" and rows["tau"][5].strip(" |") == "default"
