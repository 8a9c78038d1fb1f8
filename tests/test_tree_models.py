"""Trees written as model files (joints with ``parent =``), checked against a Pinocchio model built
joint by joint from the same numbers in code (no file in common), and the file's refusals."""

from __future__ import annotations

import numpy as np
import pytest
import sympy as sp

from derive.algebra.program import Program, lambdify
from derive.dynamics import tree as dt
from derive.kinematics import tree as kt
from derive.models.loader import load_model_text
from derive.models.model import ModelError, numeric
from derive.models.selection import Selection, SelectionError, select

pin = pytest.importorskip("pinocchio")

Y_TREE = '''
id = "ytree"
[[joints]]
name = "hip"
type = "revolute"
local = { axis = [0, 0, 1], xyz = [0, 0, 0.1] }
link = { mass = 2, com = [0, 0, 0.2], inertia = { ixx = 0.1, iyy = 0.1, izz = 0.05 } }
[[joints]]
name = "left"
type = "revolute"
parent = "hip"
local = { axis = [0, 1, 0], xyz = [0, 0.2, 0.3], rpy = [0, 0, "pi/2"] }
link = { mass = 1, com = [0.3, 0, 0.01], inertia = { ixx = 0.01, iyy = 0.02, izz = 0.02, ixy = 0.001 } }
[[joints]]
name = "right"
type = "prismatic"
parent = "hip"
local = { axis = [0.6, 0, 0.8], xyz = [0, -0.2, 0.3], rpy = ["pi/3", 0, 0] }
link = { mass = 0.5, com = [0.1, 0, 0], inertia = { ixx = 0.01, iyy = 0.01, izz = 0.01, iyz = 0.002 } }
[[joints]]
name = "toe"
type = "revolute"
parent = "left"
local = { axis = [1, 0, 0], xyz = [0.4, 0, 0] }
link = { mass = 0.2, com = [0.05, 0.01, 0], inertia = { ixx = 0.001, iyy = 0.001, izz = 0.001 } }
'''

# the same robot, for Pinocchio: (parent, axis, xyz, rpy, revolute, mass, com, inertia about the com)
JOINTS = [
    (0, (0, 0, 1), (0, 0, 0.1), (0, 0, 0), True, 2, (0, 0, 0.2), np.diag([0.1, 0.1, 0.05])),
    (1, (0, 1, 0), (0, 0.2, 0.3), (0, 0, np.pi / 2), True, 1, (0.3, 0, 0.01),
     np.array([[0.01, 0.001, 0], [0.001, 0.02, 0], [0, 0, 0.02]])),
    (1, (0.6, 0, 0.8), (0, -0.2, 0.3), (np.pi / 3, 0, 0), False, 0.5, (0.1, 0, 0),
     np.array([[0.01, 0, 0], [0, 0.01, 0.002], [0, 0.002, 0.01]])),
    (2, (1, 0, 0), (0.4, 0, 0), (0, 0, 0), True, 0.2, (0.05, 0.01, 0), np.diag([0.001] * 3)),
]


def _pinocchio(kind: str):
    model = pin.Model()
    root = 0
    if kind == "free":
        root = model.addJoint(0, pin.JointModelFreeFlyer(), pin.SE3.Identity(), "root")
    for k, (parent, axis, xyz, rpy, revolute, m, c, I) in enumerate(JOINTS):
        placement = pin.SE3(pin.rpy.rpyToMatrix(*rpy), np.array(xyz, float))
        joint = (pin.JointModelRevoluteUnaligned if revolute else pin.JointModelPrismaticUnaligned)(
            np.array(axis, float))
        jid = model.addJoint(parent + root if parent else root, joint, placement, f"j{k}")
        model.appendBodyToJoint(jid, pin.Inertia(m, np.array(c, float), I), pin.SE3.Identity())
        model.addBodyFrame(f"b{k}", jid, pin.SE3.Identity(), 0)
    return model


def _loaded(kind: str, tmp_path):
    path = tmp_path / "ytree.toml"
    path.write_text(Y_TREE)
    return numeric(select(path, Selection(base_joint=kind)).model)


@pytest.mark.parametrize("kind", ["fixed", "free"])
def test_a_model_file_tree_matches_pinocchio(kind, tmp_path, rng):
    model = _loaded(kind, tmp_path)
    assert model.parents == (-1, 0, 0, 1) and [f.name for f in model.frames] == ["right_link", "toe_link"]
    tree = dt.Tree.of(model)
    program = Program()
    outputs = [dt.inverse_dynamics(tree, program=program), dt.mass_matrix(tree, program),
               dt.com(tree, program), dt.centroidal_map(tree, program)] + kt.frame_transforms(model, program)
    v, a = dt.velocities(model)
    fn = lambdify(program, list(model.root.q) + list(model.q) + v + a, outputs)
    ref = _pinocchio(kind)
    data = ref.createData()
    frames = [ref.getFrameId("b2"), ref.getFrameId("b3")]
    for _ in range(20):
        q = pin.randomConfiguration(ref, -np.ones(ref.nq), np.ones(ref.nq))
        qd, qdd = rng.standard_normal(ref.nv), rng.standard_normal(ref.nv)
        tau, M, com, Ag, *T = (np.array(x, float) for x in fn(*q, *qd, *qdd))
        pin.framesForwardKinematics(ref, data, q)
        # M by columns of Pinocchio's RNEA (its crba leaves entries of a model built in code at 0)
        M_ref = np.array([pin.rnea(ref, data, q, np.zeros(ref.nv), e) for e in np.eye(ref.nv)]).T \
            - pin.rnea(ref, data, q, np.zeros(ref.nv), np.zeros(ref.nv))[:, None]
        expected = [pin.rnea(ref, data, q, qd, qdd), M_ref,
                    pin.centerOfMass(ref, data, q), pin.computeCentroidalMap(ref, data, q)]
        expected += [data.oMf[f].homogeneous for f in frames]
        for ours, theirs in zip([tau, M, com, Ag, *T], expected):
            assert np.max(np.abs(ours.reshape(theirs.shape) - theirs)) < 1e-12


@pytest.mark.parametrize("change, field", [
    ('parent = "hip"\n', "parent"),  # the first joint's parent is no joint before it
    ("", None),
])
def test_a_parent_must_come_first(change, field):
    text = Y_TREE.replace('name = "hip"\ntype = "revolute"\n', 'name = "hip"\ntype = "revolute"\n' + change, 1)
    if field is None:
        assert load_model_text(text).parents == (-1, 0, 0, 1)
        return
    with pytest.raises(ModelError, match=r"joints\[0\] \(hip\)\.parent"):
        load_model_text(text)


@pytest.mark.parametrize("extra, field", [
    ('tool = { xyz = [0, 0, 1] }\n', "tool"),
])
def test_a_tree_has_no_tool(extra, field):
    with pytest.raises(ModelError, match=field):
        load_model_text(extra + Y_TREE)


def test_tree_joints_take_the_local_form_only():
    text = Y_TREE.replace('parent = "left"\nlocal = { axis = [1, 0, 0], xyz = [0.4, 0, 0] }',
                          'parent = "left"\nbase = { axis = [1, 0, 0], point = [0.4, 0, 0] }')
    with pytest.raises(ModelError, match=r"toe\)\.base.*local form"):
        load_model_text(text)


def test_frames_of_a_model_file_tree(tmp_path):
    path = tmp_path / "ytree.toml"
    path.write_text(Y_TREE)
    model = select(path, Selection(frames=("hip_link", "toe_link"))).model
    assert [(f.name, f.joint) for f in model.frames] == [("hip_link", 0), ("toe_link", 3)]
    with pytest.raises(SelectionError, match="--frames 'nope'"):
        select(path, Selection(frames=("nope",)))


def test_a_chain_model_file_on_a_free_root_reports_its_tool():
    model = select("thesis_planar2", Selection(base_joint="free")).model
    assert model.is_tree and model.root.nq == 7 and [f.name for f in model.frames] == ["tool"]
    assert sp.Matrix(model.frames[0].pose) == sp.Matrix(model.tool)
