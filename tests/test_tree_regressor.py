"""The regressor of trees: τ = Y(q, v, a) π, ten standard parameters per body, and the base parameters.

Proved symbolically on a small branching tree (revolute and prismatic joints, rpy origins, products
of inertia) on every kind of root; checked against Pinocchio's ``computeJointTorqueRegressor`` and
``rnea`` on Solo12, on a free and a fixed root; base parameters counted against the numeric rank of
Pinocchio's regressor stacked over random states, with Y_b β = τ.
"""

from __future__ import annotations

import dataclasses
import time
from importlib import metadata
from pathlib import Path

import numpy as np
import pytest
import sympy as sp

from derive import catalog
from derive.algebra.program import Program, lambdify
from derive.dynamics import tree as dt
from derive.dynamics.base_parameters import Inexact, base_parameters
from derive.dynamics.regressor import NAMES
from derive.models.model import Friction, tree_coupling
from derive.models.tree import load_urdf_tree

pin = pytest.importorskip("pinocchio")

# Pinocchio's ten per body (m, mx, my, mz, Ixx, Ixy, Iyy, Ixz, Iyz, Izz) as indices into ours (Khalil's)
PINOCCHIO_ORDER = [9, 6, 7, 8, 0, 1, 3, 2, 4, 5]
STATES = 50

# two branches on the base: a revolute hip carrying a slider, and a revolute arm carrying an elbow on an
# oblique axis; rpy origins, inertial frames turned and offset, products of inertia everywhere
SMALL = """<robot name="small">
  <link name="base"><inertial><origin xyz="0.02 -0.01 0.03" rpy="0.1 0 0"/><mass value="2"/>
    <inertia ixx="0.05" ixy="0.004" ixz="-0.003" iyy="0.06" iyz="0.002" izz="0.07"/></inertial></link>
  <link name="thigh"><inertial><origin xyz="0.1 0.02 -0.05" rpy="0 0.2 0.1"/><mass value="0.8"/>
    <inertia ixx="0.01" ixy="0.001" ixz="0.002" iyy="0.012" iyz="-0.001" izz="0.009"/></inertial></link>
  <link name="rail"><inertial><origin xyz="0.03 0 0.01"/><mass value="0.3"/>
    <inertia ixx="0.002" ixy="-0.0003" ixz="0.0001" iyy="0.003" iyz="0.0002" izz="0.0025"/></inertial></link>
  <link name="upper"><inertial><origin xyz="0 0.15 0.02" rpy="0.3 0 0"/><mass value="1.1"/>
    <inertia ixx="0.02" ixy="0.002" ixz="-0.001" iyy="0.018" iyz="0.003" izz="0.021"/></inertial></link>
  <link name="fore"><inertial><origin xyz="0.05 0.1 0"/><mass value="0.5"/>
    <inertia ixx="0.004" ixy="0.0005" ixz="0.0004" iyy="0.005" iyz="-0.0002" izz="0.006"/></inertial></link>
  <joint name="a_hip" type="revolute"><parent link="base"/><child link="thigh"/>
    <origin xyz="0.2 0.1 0" rpy="0.3 0 0.2"/><axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
  <joint name="a_slide" type="prismatic"><parent link="thigh"/><child link="rail"/>
    <origin xyz="0.3 0 -0.1" rpy="0 0.4 0"/><axis xyz="1 0 0"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
  <joint name="b_arm" type="revolute"><parent link="base"/><child link="upper"/>
    <origin xyz="-0.2 0.1 0.05" rpy="0 0.5 0"/><axis xyz="0 1 0"/>
    <limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
  <joint name="b_elbow" type="revolute"><parent link="upper"/><child link="fore"/>
    <origin xyz="0 0.3 0" rpy="0 0 0.3"/><axis xyz="0 0.6 0.8"/>
    <limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
</robot>
"""


@pytest.fixture
def small(tmp_path):
    path = tmp_path / "small.urdf"
    path.write_text(SMALL)
    return path


def _published(relative: str) -> Path:
    for f in metadata.files("example-robot-data") or []:
        if str(f).endswith(relative):
            return Path(f.locate())
    pytest.skip(f"example-robot-data has no {relative}")


def _solo12() -> Path:
    return _published("solo_description/robots/solo12.urdf")


def _arguments(model):
    r = model.root
    return list(r.q) + list(model.q) + list(r.v) + list(model.qd) + list(r.a) + list(model.qdd)


def _pinocchio(path: Path, kind: str):
    root = {"free": (pin.JointModelFreeFlyer(),), "planar": (pin.JointModelPlanar(),), "fixed": ()}[kind]
    model = pin.buildModelFromUrdf(str(path), *root)
    return model, model.createData()


def _states(pm, kind: str, rng, count=STATES):
    """(q, v, a) in Pinocchio's layout (ours): joint coordinates uniform in [-pi, pi]; the root's position
    normal, its orientation a unit quaternion (free) or (cos θ, sin θ) (planar); v, a normal."""
    n = pm.nv - {"free": 6, "planar": 3, "fixed": 0}[kind]
    for _ in range(count):
        if kind == "free":
            turn = rng.normal(size=4)
            root = [*rng.normal(size=3), *(turn / np.linalg.norm(turn))]
        elif kind == "planar":
            theta = rng.uniform(-np.pi, np.pi)
            root = [*rng.normal(size=2), np.cos(theta), np.sin(theta)]
        else:
            root = []
        q = np.array(root + list(rng.uniform(-np.pi, np.pi, n)))
        yield q, rng.normal(size=pm.nv), rng.normal(size=pm.nv)


def _relative(got, want) -> float:
    return float(np.max(np.abs(np.asarray(got) - np.asarray(want))) / max(1.0, np.max(np.abs(want))))


# --- names, layout, structure ---------------------------------------------------------------------


@pytest.mark.parametrize("kind", ["fixed", "free", pytest.param("planar", marks=pytest.mark.slow)])
def test_parameters_names_order_and_shape(small, kind):
    model = load_urdf_tree(small, root_joint=kind).model
    tree = dt.Tree.of(model)
    Y, pi = dt.regressor(tree)
    bodies = [0] * (kind != "fixed") + [1, 2, 3, 4]
    assert [s.name for s in pi] == [f"{n}{j}" for j in bodies for n in NAMES]
    assert Y.shape == (tree.nv, 10 * len(bodies))
    assert not (Y.free_symbols & set(pi))


def test_a_body_acts_on_its_ancestors_rows_only(small):
    """Body i's columns are exact zeros in the rows of joints off its path to the root (a joint's
    rows of the other branch are never computed)."""
    model = load_urdf_tree(small, root_joint="free").model
    tree = dt.Tree.of(model)
    Y, _ = dt.regressor(tree)
    ancestors = {0: {0}, 1: {0, 1}, 2: {2}, 3: {2, 3}}
    for i in range(4):
        for j in range(4):
            block = Y[tree.nr + j, 10 + 10 * i:20 + 10 * i]
            assert (block == sp.zeros(1, 10)) == (j not in ancestors[i]), (i, j)
        assert any(e != 0 for e in Y[:tree.nr, 10 + 10 * i:20 + 10 * i])  # the root feels every body
    assert Y[tree.nr:, :10] == sp.zeros(4, 10)  # the root body moves no joint


def test_a_clash_with_a_model_symbol_takes_the_suffix(small):
    model = load_urdf_tree(small, root_joint="free").model
    taken = (sp.Symbol("XX0", real=True), sp.Symbol("MZ3", real=True))
    model = dataclasses.replace(model, parameters=taken)
    names = [s.name for s in dt.parameter_symbols(dt.Tree.of(model))]
    assert names[0] == "XX0_pi" and names[10 + 28] == "MZ3_pi" and "XX0" not in names and "MZ3" not in names


def _star(legs: int, depth: int) -> str:
    """A URDF of ``legs`` chains of ``depth`` revolute joints on one base."""
    inertial = ('<inertial><origin xyz="0.1 0.02 0"/><mass value="1"/>'
                '<inertia ixx="0.1" ixy="0.01" ixz="0" iyy="0.1" iyz="0" izz="0.1"/></inertial>')
    links, joints = [f'<link name="base">{inertial}</link>'], []
    for b in range(legs):
        parent = "base"
        for d in range(depth):
            links.append(f'<link name="l{b}_{d}">{inertial}</link>')
            joints.append(f'<joint name="j{b}_{d}" type="revolute"><parent link="{parent}"/><child link="l{b}_{d}"/>'
                          f'<origin xyz="0.1 {b / 10} 0.2" rpy="0.3 0 {b / 10}"/><axis xyz="0 {d % 2} {1 - d % 2}"/>'
                          '<limit lower="-1" upper="1" effort="1" velocity="1"/></joint>')
            parent = f"l{b}_{d}"
    return '<robot name="star">' + "".join(links + joints) + "</robot>"


def test_the_cost_grows_with_the_branches_linearly(tmp_path):
    """Twice the legs, twice the recorded values (within 5 %): each body is carried up its own path only."""
    sizes = []
    for legs in (3, 6):
        path = tmp_path / f"star{legs}.urdf"
        path.write_text(_star(legs, 2))
        program = Program()
        dt.regressor(dt.Tree.of(load_urdf_tree(path, root_joint="free").model), program)
        sizes.append(len(program.assignments))
    assert sizes[1] <= 2.05 * sizes[0], sizes


def test_the_regressor_records_inverse_dynamics_motion(small):
    """The regressor's outward pass is inverse_dynamics' own: recorded first, alike in both, so that in
    one program τ after Y names no motion value again."""
    model = load_urdf_tree(small, root_joint="free").model
    tree = dt.Tree.of(model)
    v, a = dt.velocities(model)
    motion, alone, shared = Program(), Program(), Program()
    dt.outward_pass(tree, v, a, None, motion)
    dt.inverse_dynamics(tree, program=alone)
    dt.regressor(tree, shared)
    assert alone.assignments[:len(motion.assignments)] == motion.assignments
    assert shared.assignments[:len(motion.assignments)] == motion.assignments
    before = len(shared.assignments)
    dt.inverse_dynamics(tree, program=shared)
    assert len(shared.assignments) - before <= len(alone.assignments) - len(motion.assignments)


# --- τ = Y π --------------------------------------------------------------------------------------


def _symbolic(tree: dt.Tree, pi) -> dt.Tree:
    """The same tree with every body's ten parameters the symbols π (Khalil's order)."""
    bodies = []
    for k in range(0, len(pi) - len(pi) % 10, 10):
        xx, xy, xz, yy, yz, zz, mx, my, mz, m = pi[k:k + 10]
        bodies.append(dt.Body(m, sp.Matrix([mx, my, mz]), sp.Matrix([[xx, xy, xz], [xy, yy, yz], [xz, yz, zz]])))
    if tree.nr:
        return dataclasses.replace(tree, root_body=bodies[0], bodies=tuple(bodies[1:]))
    return dataclasses.replace(tree, bodies=tuple(bodies))


@pytest.mark.parametrize("kind,motion", [("free", "named"), pytest.param("planar", "named", marks=pytest.mark.slow),
                                         ("fixed", "named"), ("fixed", "closed")])
def test_regressor_times_parameters_is_tau_symbolically(small, kind, motion):
    """Y π − τ expands to exactly 0 for symbolic π (every body's ten parameters symbols).  Both are
    recorded in one program after the same outward pass (its values named alike, see the test above);
    ``named``: those values stay symbols, so the identity holds whatever the motion (the closed forms in
    the free root's quaternion would take minutes to expand); ``closed``: everything in closed form, in
    q, v, a and the sin and cos of the joint and rpy angles."""
    start = time.perf_counter()
    model = load_urdf_tree(small, root_joint=kind).model
    tree = dt.Tree.of(model)
    program = Program()
    Y, pi = dt.regressor(tree, program)
    v, a = dt.velocities(model)
    outward = Program()
    dt.outward_pass(tree, v, a, None, outward)
    tau = dt.inverse_dynamics(_symbolic(tree, pi), program=program)
    assert program.assignments[:len(outward.assignments)] == outward.assignments
    kept = 0 if motion == "closed" else len(outward.assignments)
    closed: dict = {}
    for s, e in program.assignments[kept:]:
        closed[s] = e.xreplace(closed)
    difference = (Y * sp.Matrix(pi) - tau).xreplace(closed)
    assert all(sp.expand(e) == 0 for e in difference)
    assert time.perf_counter() - start < 10


def test_regressor_times_the_models_parameters_is_its_tau(small):
    """With the model's own π (parameter_values: its bodies' data, exact), Y π is τ in closed form."""
    model = load_urdf_tree(small, root_joint="fixed").model
    tree = dt.Tree.of(model)
    program = Program()
    Y, pi = dt.regressor(tree, program)
    values = dt.parameter_values(tree)
    assert all(not e.free_symbols for e in values.values())
    difference = program.inline(Y * sp.Matrix([values[s] for s in pi]) - dt.inverse_dynamics(tree, program=program))
    assert all(sp.expand(e) == 0 for e in difference)


@pytest.mark.parametrize("kind", ["free", "fixed"])
def test_solo12_regressor_matches_pinocchio(kind):
    """Column by column against computeJointTorqueRegressor (our joint frames are Pinocchio's: the URDF
    joint frames, fixed links merged), and Y π against rnea, at STATES random states."""
    path = _solo12()
    model = load_urdf_tree(path, root_joint=kind).model
    tree = dt.Tree.of(model)
    program = Program()
    Y, pi = dt.regressor(tree, program)
    f = lambdify(program, _arguments(model), Y)
    values = dt.parameter_values(tree)
    p = np.array([float(values[s]) for s in pi])
    pm, data = _pinocchio(path, kind)
    assert [pm.names[i] for i in range(1 + tree.nr // 6, pm.njoints)] == [j.name for j in model.joints]
    columns = [10 * b + k for b in range(len(pi) // 10) for k in PINOCCHIO_ORDER]
    worst_Y = worst_tau = 0.0
    for q, v, a in _states(pm, kind, np.random.default_rng(12)):
        Yv = np.asarray(f(*q, *v, *a), float)
        Y_pin = np.asarray(pin.computeJointTorqueRegressor(pm, data, q, v, a))
        worst_Y = max(worst_Y, _relative(Yv[:, columns], Y_pin))
        worst_tau = max(worst_tau, _relative(Yv @ p, pin.rnea(pm, data, q, v, a)))
    print(f"\n  solo12 {kind}: Y vs Pinocchio {worst_Y:.1e}, Y pi vs rnea {worst_tau:.1e}")
    assert worst_Y <= 1e-11 and worst_tau <= 1e-11


# --- base parameters ------------------------------------------------------------------------------


def _rank(Y: np.ndarray) -> int:
    s = np.linalg.svd(Y, compute_uv=False)
    return int(np.sum(s > 1e-9 * s[0]))


def _pinocchio_rank(path: Path, kind: str) -> int:
    pm, data = _pinocchio(path, kind)
    return _rank(np.vstack([pin.computeJointTorqueRegressor(pm, data, q, v, a)
                            for q, v, a in _states(pm, kind, np.random.default_rng(5))]))


def _check_base(ws: catalog.Workspace, path: Path, kind: str):
    """The Workspace's base parameters: as many as the rank of Pinocchio's stacked regressor, and the
    emitted Y_b times β (for the model's data) is τ at random states."""
    bp = ws.base_parameters
    rank = _pinocchio_rank(path, kind)
    print(f"\n  {path.stem} {kind}: {bp.count} base parameters of {len(bp.pi)}, Pinocchio's rank {rank}")
    assert bp.count == rank and not bp.exact
    (fn,) = catalog.functions_of(ws, ["base_regressor"])
    (Yb,) = (o.matrix for o in fn.outputs)
    assert Yb.shape == (ws.tree.nv, bp.count)
    f = lambdify(_program(fn), _arguments(ws.model), Yb)
    beta = bp.values(dt.parameter_values(ws.tree))
    b = np.array([float(beta[s]) for s in bp.base])
    pm, data = _pinocchio(path, kind)
    worst = max(_relative(np.asarray(f(*q, *v, *a), float) @ b, pin.rnea(pm, data, q, v, a))
                for q, v, a in _states(pm, kind, np.random.default_rng(8), 20))
    print(f"  Yb beta vs rnea {worst:.1e}")
    assert worst <= 1e-9
    return bp


@pytest.fixture(scope="module")
def workspaces(tmp_path_factory):
    """``get(kind)``: the small tree's (path, Workspace) on that root, made once for the module (its base
    parameters take seconds)."""
    path = tmp_path_factory.mktemp("small") / "small.urdf"
    path.write_text(SMALL)
    made: dict = {}

    def get(kind):
        if kind not in made:
            made[kind] = path, catalog.Workspace(load_urdf_tree(path, root_joint=kind).model, "small")
        return made[kind]
    return get


@pytest.mark.parametrize("kind", [pytest.param("free", marks=pytest.mark.slow),
                                  pytest.param("planar", marks=pytest.mark.slow), "fixed"])
def test_base_parameters_of_a_small_tree(workspaces, kind):
    """(the free root's numeric route takes ~10 s: slow; the planar one covers a moving root)"""
    path, ws = workspaces(kind)
    _check_base(ws, path, kind)


@pytest.mark.parametrize("kind", ["free", "planar"])
def test_the_root_orientation_is_drawn_on_its_manifold(small, kind):
    """The numeric route's states give a free root a unit quaternion and a planar one a point (cos θ,
    sin θ) of the circle, as the regressor assumes: a column that is |quaternion|² − 1 (c² + s² − 1)
    is found to be zero at every state, beside one of the root's velocity.  (The counts of the regressors
    here would come out the same from other values, the small tree's does: R enters Y only through
    gravity in the root frame, Rᵀ g, which the root's own linear acceleration can match; but such rows
    are those of no state.)"""
    model = load_urdf_tree(small, root_joint=kind).model
    orientation = model.root.q[3:] if kind == "free" else model.root.q[2:]
    column = sum((x**2 for x in orientation), sp.Integer(-1))
    a, b = sp.symbols("a b", real=True)
    bp = base_parameters(model, derived=(sp.Matrix([[column, model.root.v[0]]]), (a, b), Program()),
                         method="numeric")
    assert bp.unidentifiable == (a,) and bp.base == (b,)


def test_the_exact_route_leaves_a_moving_root_to_the_numeric_one(small):
    model = load_urdf_tree(small, root_joint="planar").model
    program = Program()
    Y, pi = dt.regressor(dt.Tree.of(model), program)
    with pytest.raises(Inexact, match="planar root"):
        base_parameters(model, derived=(Y, pi, program), method="exact")


@pytest.mark.slow
@pytest.mark.parametrize("kind,count", [("free", 94), ("fixed", 68)])
def test_base_parameters_of_solo12(kind, count):
    """94 on a free root, 68 on a fixed one (the numeric route takes ~90 s and ~20 s here)."""
    path = _solo12()
    bp = _check_base(catalog.Workspace(load_urdf_tree(path, root_joint=kind).model, "solo12"), path, kind)
    assert bp.count == count


# --- the catalog ----------------------------------------------------------------------------------


@pytest.mark.parametrize("kind", ["planar", "fixed"])
def test_catalog_offers_both_on_trees(workspaces, kind):
    _, ws = workspaces(kind)
    model = ws.model
    assert {"regressor", "base_regressor"} <= set(catalog.TREE_OFFERED)
    Y_fn, Yb_fn = catalog.functions_of(ws, ["regressor", "base_regressor"])
    names = {"planar": ["q", "v", "a"], "fixed": ["q", "qd", "qdd"]}[kind]
    assert [i.name for i in Y_fn.inputs] == names and [i.name for i in Yb_fn.inputs] == names
    nv = ws.tree.nv
    assert Y_fn.outputs[0].matrix.shape == (nv, 10 * (4 + (kind != "fixed")))
    assert Yb_fn.outputs[0].matrix.shape == (nv, ws.base_parameters.count)
    assert Y_fn.nv == nv and Y_fn.nq == model.root.nq + 4


@pytest.mark.slow  # the published pincer of test_published_trees covers mimic joints on trees in the fast set
def test_mimic_joints_take_the_rows_rule(tmp_path):
    """b_elbow follows b_arm: Y and Y_b are functions of the independent coordinates, and Gᵀ τ = (Gᵀ Y) π
    = Y_b β at random states."""
    path = tmp_path / "mimic.urdf"
    path.write_text(SMALL.replace('<axis xyz="0 0.6 0.8"/>',
                                  '<axis xyz="0 0.6 0.8"/><mimic joint="b_arm" multiplier="0.5" offset="0.1"/>'))
    model = load_urdf_tree(path, root_joint="planar").model
    ws = catalog.Workspace(model, "mimic")
    fns = catalog.functions_of(ws, ["regressor", "base_regressor"])
    inputs = [i.symbols for i in fns[0].inputs]
    assert [len(s) for s in inputs] == [4 + 3, 3 + 3, 3 + 3] and [i.symbols for i in fns[1].inputs] == inputs
    args = [s for group in inputs for s in group]
    G, follow = tree_coupling(model)
    recorded, followed = Program(), Program()
    torques = G.T * dt.inverse_dynamics(ws.tree, program=recorded).xreplace(follow)
    followed.assignments.extend((s, e.xreplace(follow)) for s, e in recorded.assignments)
    tau = lambdify(followed, args, torques)
    Y, Yb = (lambdify(_program(fn), args, fn.outputs[0].matrix) for fn in fns)
    values = dt.parameter_values(ws.tree)
    bp = ws.base_parameters
    assert Yb(*[0.1] * len(args)).shape == (6, bp.count)
    p = np.array([float(values[s]) for s in bp.pi])
    beta = bp.values(values)
    b = np.array([float(beta[s]) for s in bp.base])
    rng = np.random.default_rng(6)
    for _ in range(10):
        x = rng.normal(size=len(args))
        x[2:4] = [np.cos(x[2]), np.sin(x[2])]
        want = np.asarray(tau(*x), float).ravel()
        assert _relative(np.asarray(Y(*x), float) @ p, want) <= 1e-12
        assert _relative(np.asarray(Yb(*x), float) @ b, want) <= 1e-9


def _program(fn) -> Program:
    program = Program()
    program.assignments.extend(fn.assignments)
    return program


def test_friction_columns_follow_the_bodies(small):
    """FVj, FCj, OFFj after the bodies' columns, in joint j's row only: Y π = τ with the friction in."""
    model = load_urdf_tree(small, root_joint="free").model
    joints = tuple(dataclasses.replace(j, friction=Friction(sp.Rational(k + 1, 10), sp.Rational(k + 2, 7),
                                                            sp.Rational(-k, 9)))
                   for k, j in enumerate(model.joints))
    model = dataclasses.replace(model, joints=joints, friction=("viscous", "coulomb", "offset"))
    tree = dt.Tree.of(model)
    program, recorded = Program(), Program()
    Y, pi = dt.regressor(tree, program)
    assert [s.name for s in pi[50:]] == [f"{t}{j}" for j in range(1, 5) for t in ("FV", "FC", "OFF")]
    assert Y[:, 50:] == sp.Matrix.vstack(sp.zeros(6, 12), sp.Matrix(sp.BlockDiagMatrix(
        *[sp.Matrix([[j.qd, sp.sign(j.qd), 1]]) for j in model.joints])))
    tau = lambdify(recorded, _arguments(model), dt.inverse_dynamics(tree, program=recorded))
    f = lambdify(program, _arguments(model), Y)
    values = dt.parameter_values(tree)
    p = np.array([float(values[s]) for s in pi])
    for q, v, a in _states(_pinocchio(small, "free")[0], "free", np.random.default_rng(2), 5):
        x = [*q, *v, *a]
        assert _relative(np.asarray(f(*x), float) @ p, np.asarray(tau(*x), float).ravel()) <= 1e-12
