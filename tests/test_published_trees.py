"""Whole trees of published robots through `derive emit` against Pinocchio (tests/reference/trees.py).

Every quantity a tree has (fk and jacobian per frame, tau, M, nle, g, qdd, com, jacobian_com,
centroidal) in C, at 100 random states, within 1e-11 (relative to max(1, max|b|)) of Pinocchio's
model of the same URDF, and the manifest's layout equal to Pinocchio's.  Fast: Solo12 on a free
flyer (its Octave and CasADi too), Solo12 with --frames naming two links, Solo12 on a fixed root
with --gravity 1,2,-3, and a two-finger tree whose right finger mimics the left one (the
independent coordinates: Pinocchio's model projected on them by hand).  Slow: Solo12 on a planar
and a fixed root, ANYmal C (links named as joints) and Unitree Go1 (snapped numbers) free, TALOS
reduced free (32 joints), Baxter on its fixed pedestal (both arms and the head; two grippers
whose right finger mimics the left one).
"""

from __future__ import annotations

import pytest

from reference.trees import TOLERANCE, TreeCase, build, check_every_quantity, check_manifest, measure_casadi, \
    measure_octave, summary

SOLO = "solo_description/robots/solo12.urdf"
# the edit loop's case: the quantities of the recursions (kinematics, RNEA, CRBA, centroidal); every
# quantity of Solo12 on a free root is the slow case below, and walker4 (generated/) runs them all
SOLO_FREE = TreeCase("solo12_free", SOLO, "free", quantities=("fk", "jacobian", "tau", "M", "com", "centroidal"))
SOLO_FRAMES = TreeCase("solo12_frames", SOLO, "free", frames=("FL_FOOT", "base_link"), quantities=("fk", "jacobian"))
BAXTER = TreeCase("baxter_fixed", "baxter_description/urdf/baxter.urdf", "fixed")

CASES = [
    SOLO_FREE,
    SOLO_FRAMES,
    # on a fixed root gravity is given in the world frame (the root link's)
    TreeCase("solo12_gravity", SOLO, "fixed", gravity=(1.0, 2.0, -3.0), quantities=("tau", "g")),
    pytest.param(TreeCase("solo12_free_all", SOLO, "free"), marks=pytest.mark.slow),
    pytest.param(TreeCase("solo12_gravity_all", SOLO, "fixed", gravity=(1.0, 2.0, -3.0),
                          quantities=("tau", "nle", "g", "qdd")), marks=pytest.mark.slow),
    pytest.param(TreeCase("solo12_planar", SOLO, "planar"), marks=pytest.mark.slow),
    pytest.param(TreeCase("solo12_fixed", SOLO, "fixed"), marks=pytest.mark.slow),
    pytest.param(TreeCase("anymal_c_free", "anymal_c_simple_description/urdf/anymal.urdf"), marks=pytest.mark.slow),
    pytest.param(TreeCase("go1_free", "go1_description/urdf/go1.urdf"), marks=pytest.mark.slow),
    pytest.param(TreeCase("talos_free", "talos_data/robots/talos_reduced.urdf"), marks=pytest.mark.slow),
    pytest.param(BAXTER, marks=pytest.mark.slow),
]

_built: dict[str, object] = {}


def _build(case: TreeCase, tmp_path_factory):
    if case.name not in _built:
        _built[case.name] = build(case, tmp_path_factory.mktemp(case.name))
    return _built[case.name]


@pytest.fixture(scope="module", params=CASES, ids=lambda c: c.name)
def built(request, tmp_path_factory):
    return _build(request.param, tmp_path_factory)


@pytest.fixture(scope="module")
def solo_free(tmp_path_factory):
    return _build(SOLO_FREE, tmp_path_factory)


@pytest.fixture(scope="module")
def solo_frames(tmp_path_factory):
    return _build(SOLO_FRAMES, tmp_path_factory)


@pytest.fixture(scope="module")
def baxter(tmp_path_factory):
    return _build(BAXTER, tmp_path_factory)


def test_every_quantity_in_c_matches_pinocchio(built):
    check_every_quantity(built)


def test_manifest_gives_pinocchios_layout(built):
    check_manifest(built)


def test_frames_named_are_the_outputs_in_their_order(solo_frames):
    """--frames FL_FOOT,base_link: fk and jacobian give exactly those two, in that order (the
    root link's pose is the free flyer's; the values are checked with every case)."""
    for quantity, prefix in (("fk", "T_"), ("jacobian", "J_")):
        entry = solo_frames.emitted.entries[quantity]
        assert entry["frames"] == ["FL_FOOT", "base_link"]
        assert [o["name"] for o in entry["outputs"]] == [prefix + "FL_FOOT", prefix + "base_link"]


@pytest.mark.slow
def test_mimic_followers_are_no_inputs(baxter):
    """Baxter: each gripper's r_finger joint follows its l_finger joint; the manifest's joints
    are Pinocchio's (mimic=True) coordinates, without the followers."""
    assert set(baxter.ref.coupling) == {"l_gripper_r_finger_joint", "r_gripper_r_finger_joint"}
    for entry in baxter.emitted.entries.values():
        assert not set(baxter.ref.coupling) & set(entry["joints"])
        assert len(entry["joints"]) == baxter.ref.layout.nv == baxter.ref.model.nv - 2


def test_octave_matches_pinocchio_and_the_c(solo_free, tmp_path):
    worst = measure_octave(solo_free, 5, tmp_path)
    print("\n  octave: " + ", ".join(f"{k} {v:.1e}" for k, v in summary(worst).items()))
    assert len(worst) == 2 * len(solo_free.worst)
    assert max(worst.values()) <= TOLERANCE, {k: v for k, v in worst.items() if v > TOLERANCE}


def test_casadi_matches_pinocchio_and_the_c(solo_free):
    worst = measure_casadi(solo_free, 20)
    print("\n  casadi: " + ", ".join(f"{k} {v:.1e}" for k, v in summary(worst).items()))
    assert len(worst) == 2 * len(solo_free.worst)
    assert max(worst.values()) <= TOLERANCE, {k: v for k, v in worst.items() if v > TOLERANCE}


PINCER = """<robot name="pincer">
  <link name="palm"><inertial><mass value="0.5"/><inertia ixx="1e-3" iyy="1e-3" izz="1e-3" ixy="0" ixz="0" iyz="0"/>
  </inertial></link>
  <link name="left"><inertial><origin xyz="0.03 0 0"/><mass value="0.1"/>
    <inertia ixx="1e-4" iyy="2e-4" izz="2e-4" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <link name="right"><inertial><origin xyz="0.03 0 0"/><mass value="0.1"/>
    <inertia ixx="1e-4" iyy="2e-4" izz="2e-4" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <joint name="left_finger" type="revolute"><parent link="palm"/><child link="left"/><origin xyz="0 0.02 0"/>
    <axis xyz="0 1 0"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
  <joint name="right_finger" type="revolute"><parent link="palm"/><child link="right"/><origin xyz="0 -0.02 0"/>
    <axis xyz="0 1 0"/><limit lower="-1" upper="1" effort="1" velocity="1"/><mimic joint="left_finger" multiplier="-1"/>
  </joint>
</robot>
"""


def test_a_tree_with_a_mimic_joint_is_emitted_in_its_independent_coordinates(tmp_path):
    """The smallest tree with a <mimic>: two fingers on a fixed palm, the right one following the
    left; one input joint, every quantity as Pinocchio's model projected on it (q = G q_c, tau_c =
    Gᵀ tau, M_c = Gᵀ M G, J_c = J G).  Baxter (slow) is the published case of the same."""
    path = tmp_path / "pincer.urdf"
    path.write_text(PINCER)
    b = build(TreeCase("pincer", str(path), "fixed"), tmp_path / "work")
    assert b.emitted.entries["tau"]["joints"] == ["left_finger"]
    check_manifest(b)
    check_every_quantity(b)
