"""URDF import: our generated C against Pinocchio on our fixtures and on published URDFs.

For each robot, `derive emit` writes C for fk, tau, M, g; the compiled functions
and the pose of every URDF link are compared with Pinocchio's
(`buildModelFromUrdf` on the same file) at 100 random states.
"""

from __future__ import annotations

import ctypes
import json
import subprocess
import sys
from importlib import metadata
from pathlib import Path

import numpy as np
import pytest
import sympy as sp

from derive import cli
from derive import kinematics as kin
from derive.algebra import quaternion as quat
from derive.algebra.trig import trig_equal
from derive.kinematics.forward import link_poses
from derive.models.loader import load
from derive.models.model import ModelError
from derive.models.urdf import load_urdf

pin = pytest.importorskip("pinocchio")

ROOT = Path(__file__).resolve().parents[1]
FIXTURES = ROOT / "tests" / "fixtures" / "urdf"
STATES = 100
TOLERANCE = 1e-9


def _published(relative: str) -> Path:
    """A URDF of the example-robot-data package (a test dependency)."""
    for f in metadata.files("example-robot-data") or []:
        if str(f).endswith(relative):
            return Path(f.locate())
    pytest.skip(f"example-robot-data has no {relative}")


ROBOTS = {
    "fixed_joints": (lambda: FIXTURES / "fixed_joints.urdf", "tool"),
    "prismatic": (lambda: FIXTURES / "prismatic.urdf", None),
    "rpy_inertia": (lambda: FIXTURES / "rpy_inertia.urdf", None),
    "double_pendulum": (lambda: _published("double_pendulum_description/urdf/double_pendulum.urdf"), None),
    "ur5": (lambda: _published("ur_description/urdf/ur5_robot.urdf"), "tool0"),
    "xarm7": (lambda: _published("xarm_description/urdf/xarm7.urdf"), None),
}


def _relative(a, b) -> float:
    a, b = np.asarray(a, float), np.asarray(b, float)
    return float(np.max(np.abs(a - b)) / max(1.0, float(np.max(np.abs(b)))))


# xarm7 (7 joints) is the long variant of the published ur5: make test only.
@pytest.fixture(scope="module", params=[pytest.param(name, marks=pytest.mark.slow) if name == "xarm7" else name
                                        for name in sorted(ROBOTS)])
def robot(request, tmp_path_factory):
    """(name, URDF path, chain, compiled generated C, manifest entries, Pinocchio model)."""
    make_path, tip = ROBOTS[request.param]
    path = make_path()
    out = tmp_path_factory.mktemp(request.param) / "out"
    args = ["emit", str(path), "--out", str(out), "--quantities", "fk,frames,tau,M,g", "--id", request.param]
    if tip:
        args += ["--tip", tip]
    assert cli.main(args) == 0
    manifest = json.loads((out / "manifest.json").read_text())
    sources = [str(out / e["c"]["source"]) for e in manifest["functions"]]
    lib = out / "librobot.so"
    subprocess.run(["gcc", "-std=c99", "-O2", "-Wall", "-Wextra", "-Werror", "-fPIC", "-shared", *sources,
                    "-o", str(lib), "-lm"], check=True, capture_output=True)
    chain = load_urdf(path, tip=tip, model_id=request.param)
    return request.param, path, chain, ctypes.CDLL(str(lib)), {e["quantity"]: e for e in manifest["functions"]}, \
        pin.buildModelFromUrdf(str(path))


def _call(dll, entry, *inputs):
    fn = getattr(dll, entry["c"]["symbol"])
    fn.restype = ctypes.c_int
    ins = [np.ascontiguousarray(x, dtype=np.float64) for x in inputs]
    outs = [np.zeros(o["shape"][0] * o["shape"][1]) for o in entry["outputs"]]
    assert fn(*[a.ctypes.data_as(ctypes.POINTER(ctypes.c_double)) for a in ins + outs]) == 0
    return [o.reshape(e["shape"]) for o, e in zip(outs, entry["outputs"])]


def _pin_configuration(pm, chain, q) -> np.ndarray:
    """Our joint values as Pinocchio's configuration (cos, sin for a continuous joint)."""
    config = pin.neutral(pm)
    for joint, value in zip(chain.model.joints, q):
        j = pm.joints[pm.getJointId(joint.name)]
        config[j.idx_q:j.idx_q + j.nq] = [np.cos(value), np.sin(value)] if j.nq == 2 else [value]
    return config


def _velocity(pm, chain, v) -> np.ndarray:
    out = np.zeros(pm.nv)
    for joint, value in zip(chain.model.joints, v):
        out[pm.joints[pm.getJointId(joint.name)].idx_v] = value
    return out


def _order(pm, chain) -> list[int]:
    return [pm.joints[pm.getJointId(j.name)].idx_v for j in chain.model.joints]


def test_generated_c_matches_pinocchio(robot):
    name, _, chain, dll, fns, pm = robot
    data = pm.createData()
    n = chain.model.dof
    assert pm.nv == n, "the chain should be the whole URDF for this test"
    order = _order(pm, chain)
    tip = chain.model.source.rsplit("-> ", 1)[1]
    rng = np.random.default_rng(7)
    worst = dict.fromkeys(("fk", "tau", "M", "g"), 0.0)
    for _ in range(STATES):
        q, qd, qdd = (rng.uniform(-2, 2, n) for _ in range(3))
        cq, cv, ca = _pin_configuration(pm, chain, q), _velocity(pm, chain, qd), _velocity(pm, chain, qdd)
        tau = pin.rnea(pm, data, cq, cv, ca)[order]
        M = pin.crba(pm, data, cq)
        M = (np.triu(M) + np.triu(M, 1).T)[np.ix_(order, order)]
        g = pin.computeGeneralizedGravity(pm, data, cq)[order]
        pin.forwardKinematics(pm, data, cq)
        pin.updateFramePlacements(pm, data)
        T = data.oMf[pm.getFrameId(tip, pin.BODY)].homogeneous
        worst["fk"] = max(worst["fk"], _relative(_call(dll, fns["fk"], q)[0], T))
        worst["tau"] = max(worst["tau"], _relative(_call(dll, fns["tau"], q, qd, qdd)[0].ravel(), tau))
        worst["M"] = max(worst["M"], _relative(_call(dll, fns["M"], q)[0], M))
        worst["g"] = max(worst["g"], _relative(_call(dll, fns["g"], q)[0].ravel(), g))
    print(f"\n  {name:<16} vs pinocchio: " + ", ".join(f"{k} {v:.2e}" for k, v in worst.items()))
    assert max(worst.values()) <= TOLERANCE, worst


def test_every_link_frame_matches_pinocchio(robot):
    """Every URDF link: the generated joint frames times the link's fixed pose in its joint frame."""
    _, _, chain, dll, fns, pm = robot
    data = pm.createData()
    fixed = {name: np.array(pose.evalf(30).tolist(), float) for name, (_, pose) in chain.links.items()}
    rng = np.random.default_rng(8)
    worst = 0.0
    for _ in range(STATES):
        q = rng.uniform(-2, 2, chain.model.dof)
        frames = [np.eye(4)] + list(_call(dll, fns["frames"], q)[0].reshape(-1, 4, 4))
        pin.forwardKinematics(pm, data, _pin_configuration(pm, chain, q))
        pin.updateFramePlacements(pm, data)
        for link, (k, _) in chain.links.items():
            ref = data.oMf[pm.getFrameId(link, pin.BODY)].homogeneous
            worst = max(worst, _relative(frames[k] @ fixed[link], ref))
    print(f"\n  {robot[0]:<16} {len(chain.links)} link frames vs pinocchio: {worst:.2e}")
    assert worst <= TOLERANCE, worst


def test_link_poses_are_the_generated_frames(robot):
    _, _, chain, dll, fns, _ = robot
    poses = link_poses(chain)
    f = sp.lambdify([list(chain.model.q)], [poses[k] for k in sorted(poses)], "numpy")
    q = np.linspace(-1.1, 1.3, chain.model.dof)
    frames = [np.eye(4)] + list(_call(dll, fns["frames"], q)[0].reshape(-1, 4, 4))
    fixed = {name: np.array(pose.evalf(30).tolist(), float) for name, (_, pose) in chain.links.items()}
    for link, T in zip(sorted(poses), f(q)):
        k = chain.links[link][0]
        assert _relative(np.asarray(T, float), frames[k] @ fixed[link]) <= 1e-12, link


def test_dh_table_and_urdf_of_the_same_arm_have_identical_symbolic_fk():
    dh = load(FIXTURES / "dh_arm.toml")
    urdf = load_urdf(FIXTURES / "dh_arm.urdf").model
    a = kin.Kl(dh)
    b = kin.Kl(urdf).xreplace(dict(zip(urdf.q, dh.q)))
    assert trig_equal(a, b)
    assert not a.has(sp.Float) and not b.has(sp.Float)  # 1.5707963267948966 is taken as exactly pi/2


def test_fixed_joints_are_merged_into_the_moving_link():
    chain = load_urdf(FIXTURES / "fixed_joints.urdf", tip="tool")
    link1 = chain.model.joints[0].link
    assert link1.mass == sp.Rational(32, 10)  # link1 2.5 kg + flange1 0.7 kg
    assert chain.links["flange1"][0] == 1 and chain.links["sensor"][0] == 2 and chain.links["mount"][0] == 0
    assert chain.model.joints[1].link.mass == sp.Rational(21, 10)  # link2 + sensor


# --- bad files -----------------------------------------------------------------------

ROBOT = """<robot name="r"><link name="a"/><link name="b"/>
<joint name="j" type="{type}"><parent link="a"/><child link="b"/><axis xyz="{axis}"/></joint>{extra}</robot>"""


def _write(tmp_path, text: str, name: str = "bad.urdf") -> Path:
    path = tmp_path / name
    path.write_text(text, encoding="utf-8")
    return path


@pytest.mark.parametrize("text, message", [
    ("<robot", "malformed XML"),
    ("<robot><link name='a'/>", "malformed XML"),
    ('<?xml version="1.0"?><!DOCTYPE r [<!ENTITY a "aaaaaaaaaa"><!ENTITY b "&a;&a;&a;&a;&a;&a;&a;&a;">]>'
     "<robot name='&b;'/>", "entities and DTDs are not allowed"),
    ('<?xml version="1.0"?><!DOCTYPE r [<!ENTITY x SYSTEM "file:///etc/passwd">]><robot name="&x;"/>',
     "entities and DTDs are not allowed"),
    ("<model/>", "expected <robot>"),
    (ROBOT.format(type="floating", axis="0 0 1", extra=""), "joint 'j': type 'floating' is not supported"),
    (ROBOT.format(type="planar", axis="0 0 1", extra=""), "joint 'j': type 'planar' is not supported"),
    (ROBOT.format(type="screw", axis="0 0 1", extra=""), "joint 'j'.type: unknown joint type"),
    (ROBOT.format(type="revolute", axis="0 0 0", extra=""), "joint 'j'.axis.xyz: zero-length axis"),
    (ROBOT.format(type="revolute", axis="0 0 x", extra=""), "joint 'j'.axis.xyz[2]: expected a number"),
    (ROBOT.format(type="revolute", axis="0 0 1", extra='<joint name="k" type="revolute"><parent link="b"/>'
                  '<child link="a"/></joint>'), "the joints 'k', 'j' form a closed loop"),
    (ROBOT.format(type="revolute", axis="0 0 1", extra='<link name="c"/><joint name="k" type="revolute">'
                  '<parent link="c"/><child link="b"/></joint>'), "joint 'k': link 'b' already has parent"),
    (ROBOT.format(type="revolute", axis="0 0 1", extra='<joint name="k" type="revolute"><parent link="b"/>'
                  '<child link="zz"/></joint>'), "refers to link 'zz', which is not defined"),
    (ROBOT.format(type="fixed", axis="0 0 1", extra=""), "no moving joint"),
    ('<robot name="r"><link name="a"/><link name="b"><inertial><mass value="-1"/></inertial></link>'
     '<joint name="j" type="revolute"><parent link="a"/><child link="b"/></joint></robot>', "negative mass"),
    ('<robot name="r"><link name="a"/><link name="b"><inertial><mass value="1"/><inertia ixx="1" iyy="1" '
     'izz="-1"/></inertial></link><joint name="j" type="revolute"><parent link="a"/><child link="b"/></joint>'
     '</robot>', "not positive semi-definite"),
    ('<robot name="r"><link name="a"/><link name="b"/><link name="c"/><joint name="j" type="revolute">'
     '<parent link="a"/><child link="b"/></joint><joint name="k" type="revolute"><parent link="b"/>'
     '<child link="c"/><mimic joint="k"/></joint></robot>', "joint 'k'.mimic: the joint follows itself"),
])
def test_bad_urdf_gets_a_clear_error_naming_file_and_field(tmp_path, text, message):
    path = _write(tmp_path, text)
    with pytest.raises(ModelError) as info:
        load_urdf(path)
    assert str(path) in str(info.value) and message in str(info.value)


def test_branching_trees_need_a_tip(tmp_path):
    text = ('<robot name="r"><link name="a"/><link name="b"/><link name="c"/>'
            '<joint name="j" type="revolute"><parent link="a"/><child link="b"/></joint>'
            '<joint name="k" type="revolute"><parent link="a"/><child link="c"/></joint></robot>')
    path = _write(tmp_path, text)
    with pytest.raises(ModelError, match=r"the tree branches at 'a' before any moving joint; choose the tip link "
                       r"\(--tip\) among the leaves: b, c"):
        load_urdf(path)
    chain = load_urdf(path, tip="b")  # the other branch is locked at 0
    assert chain.model.dof == 1 and chain.locked == (("k", 0),)


def test_huge_file_is_refused_before_parsing(tmp_path, monkeypatch):
    from derive.models import urdf
    monkeypatch.setattr(urdf, "MAX_FILE_BYTES", 100)
    path = _write(tmp_path, ROBOT.format(type="revolute", axis="0 0 1", extra=" " * 200))
    with pytest.raises(ModelError, match="over the 100-byte limit"):
        load_urdf(path)


def test_emit_cli_exits_2_on_a_bad_file_and_leaves_the_output_alone(tmp_path):
    out = tmp_path / "out"
    out.mkdir()
    (out / "keep.txt").write_text("previous\n")
    bad = _write(tmp_path, ROBOT.format(type="floating", axis="0 0 1", extra=""))
    run = subprocess.run([sys.executable, "-m", "derive", "emit", str(bad), "--out", str(out)],
                         cwd=ROOT, capture_output=True, text=True)
    assert run.returncode == 2
    assert "joint 'j'" in run.stderr and str(bad) in run.stderr and "Traceback" not in run.stderr
    assert sorted(p.name for p in out.iterdir()) == ["keep.txt"]


def test_emit_cli_writes_all_three_targets_with_progress(tmp_path):
    out = tmp_path / "out"
    run = subprocess.run([sys.executable, "-m", "derive", "emit", str(FIXTURES / "prismatic.urdf"), "--out",
                          str(out)], cwd=ROOT, capture_output=True, text=True)
    assert run.returncode == 0, run.stderr
    assert "deriving tau" in run.stderr and "wrote" in run.stderr
    manifest = json.loads((out / "manifest.json").read_text())
    quantities = [e["quantity"] for e in manifest["functions"]]
    assert quantities == ["fk", "jacobian", "tau", "M", "C", "g", "qdd"]
    for e in manifest["functions"]:
        for key in (e["c"]["header"], e["c"]["source"], e["matlab"]["file"], e["casadi"]["module"]):
            assert (out / key).is_file(), key


def test_show_and_fk_commands_read_urdf_files(capsys):
    assert cli.main(["show", str(FIXTURES / "prismatic.urdf")]) == 0
    out = capsys.readouterr().out
    assert "lift (prismatic" in out and "URDF prismatic.urdf, base -> wrist" in out
    assert cli.main(["fk", str(FIXTURES / "dh_arm.urdf"), "--method", "fk"]) == 0
    assert "T(1,1) = C1*C2*C3 - C1*S2*S3" in capsys.readouterr().out


def test_octave_and_casadi_outputs_of_a_urdf_robot_match_pinocchio(tmp_path):
    """The other two targets of `derive emit`, for the fixed-joint fixture (continuous joint included)."""
    import importlib.util
    import shutil

    path = FIXTURES / "fixed_joints.urdf"
    out = tmp_path / "out"
    assert cli.main(["emit", str(path), "--tip", "tool", "--out", str(out), "--quantities", "tau,M"]) == 0
    manifest = {e["quantity"]: e for e in json.loads((out / "manifest.json").read_text())["functions"]}
    chain = load_urdf(path, tip="tool")
    pm = pin.buildModelFromUrdf(str(path))
    data = pm.createData()
    order = _order(pm, chain)
    rng = np.random.default_rng(9)
    states = [tuple(rng.uniform(-2, 2, 3) for _ in range(3)) for _ in range(10)]
    want_tau, want_M = [], []
    for q, qd, qdd in states:
        cq, cv, ca = _pin_configuration(pm, chain, q), _velocity(pm, chain, qd), _velocity(pm, chain, qdd)
        want_tau.append(pin.rnea(pm, data, cq, cv, ca)[order])
        M = pin.crba(pm, data, cq)
        want_M.append((np.triu(M) + np.triu(M, 1).T)[np.ix_(order, order)])
    spec = importlib.util.spec_from_file_location("tau_mod", out / manifest["tau"]["casadi"]["module"])
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    F = getattr(module, manifest["tau"]["casadi"]["attribute"])
    for (q, qd, qdd), want in zip(states, want_tau):
        assert _relative(np.array(F(q, qd, qdd)).ravel(), want) <= TOLERANCE
    assert shutil.which("octave-cli"), "octave-cli is missing: `make test` installs Debian's octave"
    inputs = tmp_path / "states.txt"
    np.savetxt(inputs, np.array([np.concatenate(s) for s in states]), fmt="%.17g")
    tau_fn, M_fn = manifest["tau"]["matlab"]["function"], manifest["M"]["matlab"]["function"]
    script = [f"addpath('{(out / manifest['tau']['matlab']['file']).parent}');", f"X = load('{inputs}');",
              "for k = 1:rows(X)", f"  t = {tau_fn}(X(k,1:3)', X(k,4:6)', X(k,7:9)');",
              f"  M = {M_fn}(X(k,1:3)');", "  printf('%.17g ', t', M');", "  printf('\\n');", "end"]
    driver = tmp_path / "driver.m"
    driver.write_text("\n".join(script) + "\n")
    run = subprocess.run(["octave-cli", "--no-gui", "--quiet", str(driver)], capture_output=True, text=True,
                         timeout=300)
    assert run.returncode == 0, run.stderr
    rows = [np.array(line.split(), float) for line in run.stdout.strip().splitlines()]
    assert len(rows) == len(states)
    for row, tau, M in zip(rows, want_tau, want_M):
        assert _relative(row[:3], tau) <= TOLERANCE and _relative(row[3:].reshape(3, 3), M) <= TOLERANCE


@pytest.mark.slow
def test_emit_identification_and_derivatives_of_a_urdf_robot(tmp_path):
    """`derive emit --quantities base_regressor,dtau_dq,dtau_dqd,jacobian_dot` on a URDF with rpy
    (the floating-point route to the base parameters): Yb β = τ and the derivatives against central
    differences of τ, through the emitted CasADi functions; base_parameters.md is written."""
    import importlib.util

    from derive.dynamics.base_parameters import base_parameters
    from derive.models.model import numeric
    from derive.dynamics.regressor import parametrised

    path = FIXTURES / "rpy_inertia.urdf"
    out = tmp_path / "out"
    wanted = "tau,jacobian,base_regressor,dtau_dq,dtau_dqd,jacobian_dot"
    assert cli.main(["emit", str(path), "--out", str(out), "--quantities", wanted]) == 0
    entries = {e["quantity"]: e for e in json.loads((out / "manifest.json").read_text())["functions"]}

    def casadi_fn(quantity):
        e = entries[quantity]
        spec = importlib.util.spec_from_file_location(e["name"], out / e["casadi"]["module"])
        module = importlib.util.module_from_spec(spec)
        spec.loader.exec_module(module)
        F = getattr(module, e["casadi"]["attribute"])
        return lambda *x: np.array(F(*x)).astype(float)

    model = numeric(load_urdf(path).model)
    bp = base_parameters(model)
    assert not bp.exact and f"{bp.count} base parameters" in (out / "base_parameters.md").read_text()
    _, _, values = parametrised(model)
    beta = bp.values(values)
    beta = np.array([float(beta[b]) for b in bp.base])
    tau, Yb, dq, dqd = (casadi_fn(k) for k in ("tau", "base_regressor", "dtau_dq", "dtau_dqd"))
    J, Jdot = casadi_fn("jacobian"), casadi_fn("jacobian_dot")
    n, h = model.dof, 1e-6
    rng = np.random.default_rng(21)
    for _ in range(10):
        q, v, a = (rng.uniform(-2, 2, n) for _ in range(3))
        t = tau(q, v, a).ravel()
        assert np.allclose(Yb(q, v, a) @ beta, t, rtol=1e-10, atol=1e-10)
        for k in range(n):
            e = np.eye(n)[k] * h
            assert np.allclose(dq(q, v, a)[:, k], (tau(q + e, v, a) - tau(q - e, v, a)).ravel() / (2 * h),
                               rtol=1e-6, atol=1e-6)
            assert np.allclose(dqd(q, v, a)[:, k], (tau(q, v + e, a) - tau(q, v - e, a)).ravel() / (2 * h),
                               rtol=1e-6, atol=1e-6)
        assert np.allclose(Jdot(q, v), (J(q + h * v) - J(q - h * v)) / (2 * h), rtol=1e-6, atol=1e-6)


def test_rows_of_fixed_joints_with_generic_rpy_fold_in_linear_time(tmp_path):
    """Fixed joints whose rpy are no multiples of pi/2 compose exactly to exponentially large
    expressions; where two such rotations meet they are rounded to an exactly orthonormal
    rational rotation.  The folded home pose agrees with numpy's product of the transforms,
    and 40 fixed joints take about as long per joint as 10."""
    import time

    rng = np.random.default_rng(3)

    def rot(r, p, y):
        cr, sr, cp, sp_, cy, sy = np.cos(r), np.sin(r), np.cos(p), np.sin(p), np.cos(y), np.sin(y)
        Rz = np.array([[cy, -sy, 0], [sy, cy, 0], [0, 0, 1]])
        Ry = np.array([[cp, 0, sp_], [0, 1, 0], [-sp_, 0, cp]])
        Rx = np.array([[1, 0, 0], [0, cr, -sr], [0, sr, cr]])
        return Rz @ Ry @ Rx

    seconds = {}
    for n in (10, 40):
        origins = [(rng.uniform(-1, 1, 3).round(3), rng.uniform(-3, 3, 3).round(3)) for _ in range(n + 1)]
        body = "".join(f'<link name="l{i}"/>' for i in range(n + 2))
        for i, (xyz, rpy) in enumerate(origins):
            kind = "fixed" if i < n else "revolute"
            body += (f'<joint name="f{i}" type="{kind}"><parent link="l{i}"/><child link="l{i + 1}"/>'
                     f'<origin xyz="{" ".join(map(str, xyz))}" rpy="{" ".join(map(str, rpy))}"/>'
                     '<axis xyz="0 0 1"/></joint>')
        path = _write(tmp_path, f'<robot name="fold">{body}</robot>', f"fold{n}.urdf")
        start = time.perf_counter()
        chain = load_urdf(path)
        seconds[n] = time.perf_counter() - start
        want = np.eye(4)
        for xyz, rpy in origins:
            T = np.eye(4)
            T[:3, :3], T[:3, 3] = rot(*rpy), xyz
            want = want @ T
        local = chain.model.joints[0].local
        R = np.array(local.rotation.evalf(20).tolist(), float)
        assert np.abs(R - want[:3, :3]).max() < 1e-13 and np.abs(R @ R.T - np.eye(3)).max() < 1e-15
        assert np.abs(np.array(local.xyz.evalf(20).tolist(), float).ravel() - want[:3, 3]).max() < 1e-13
        # rounded fold (rationals) times the moving joint's own exact rotation: small, whatever n
        assert sp.count_ops(local.rotation) < 600, sp.count_ops(local.rotation)
        R_q = np.array(quat.to_matrix(local.quaternion).evalf(20).tolist(), float)
        assert np.abs(R_q - R).max() < 1e-15  # the quaternion is that of the rounded rotation
    assert seconds[40] < 8 * seconds[10] + 2, seconds
