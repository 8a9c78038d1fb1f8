"""URDF chains: locked branches, mimic joints, the default tip, <dynamics> friction and snapping.

The fixture is a small tree written here: an arm (three revolute joints, one of them with limits
that exclude 0) with a gripper of two prismatic fingers, the second a mimic of the first
(multiplier −1, offset 0.01), and a tool-centre frame through fixed joints.  What a locked
branch must give is derived independently: the URDF with the locked joints rewritten as fixed
joints at their values (by text, so through derive's fixed-joint path, which tests/test_urdf.py
checks against Pinocchio) and, for the whole chain, Pinocchio's reduced model.
"""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest
import sympy as sp

from derive import dynamics as dyn
from derive import kinematics as kin
from derive.algebra.program import Program, lambdify
from derive.models.model import ModelError, numeric
from derive.models.selection import Selection, select
from derive.models.urdf import SNAP, load_urdf, snapped
from reference.compare import rel_err

pin = pytest.importorskip("pinocchio")

INERTIAL = '<inertial><origin xyz="{c}"/><mass value="{m}"/><inertia ixx="{i}" iyy="{i}" izz="{i}" ixy="0" ' \
           'ixz="0" iyz="0"/></inertial>'


def _link(name, m="1", c="0.01 0.02 0.1", i="0.01"):
    return f'<link name="{name}">{INERTIAL.format(m=m, c=c, i=i)}</link>'


def _joint(name, kind, parent, child, xyz="0 0 0.3", rpy="0 0 0", axis="0 0 1", extra=""):
    return (f'<joint name="{name}" type="{kind}"><parent link="{parent}"/><child link="{child}"/>'
            f'<origin xyz="{xyz}" rpy="{rpy}"/><axis xyz="{axis}"/>{extra}</joint>')


def arm(finger2_extra='<mimic joint="finger1" multiplier="-1" offset="0.01"/>'):
    return "".join([
        '<robot name="gripper_arm">', _link("base"), _link("l1"), _link("l2", c="0.2 0 0"), _link("l3"),
        _link("hand", m="0.5"), _link("left", m="0.1"), _link("right", m="0.1"), '<link name="tcp"/>',
        _joint("j1", "continuous", "base", "l1", extra='<dynamics damping="0.5" friction="0.25"/>'),
        _joint("j2", "revolute", "l1", "l2", xyz="0 0.1 0.2", rpy="1.5707963267948966 0 0", axis="0 1 0",
               extra='<limit lower="-1" upper="1" effort="1" velocity="1"/>'),
        _joint("j3", "revolute", "l2", "l3", xyz="0.4 0 0", axis="1 0 0",
               extra='<limit lower="-2" upper="2" effort="1" velocity="1"/><dynamics damping="0.1"/>'),
        _joint("hand_joint", "fixed", "l3", "hand", xyz="0 0 0.1", rpy="0 0 -0.7853981633974483"),
        _joint("finger1", "prismatic", "hand", "left", xyz="0 0.02 0.05", axis="0 1 0",
               extra='<limit lower="0.005" upper="0.04" effort="1" velocity="1"/>'),
        _joint("finger2", "prismatic", "hand", "right", xyz="0 -0.02 0.05", axis="0 -1 0",
               extra='<limit lower="-0.04" upper="0.04" effort="1" velocity="1"/>' + finger2_extra),
        _joint("tcp_joint", "fixed", "hand", "tcp", xyz="0 0 0.1"),
        "</robot>"])


@pytest.fixture()
def urdf(tmp_path):
    def write(text, name="arm.urdf"):
        path = tmp_path / name
        path.write_text(text)
        return path
    return write


def test_the_default_tip_is_the_tool_centre_and_the_fingers_are_locked(urdf):
    chain = load_urdf(urdf(arm()))
    assert chain.tip == "tcp" and [j.name for j in chain.model.joints] == ["j1", "j2", "j3"]
    # finger1 at its limit closest to 0; finger2 follows it: -1 * 0.005 + 0.01
    assert chain.locked == (("finger1", sp.Rational(1, 200)), ("finger2", sp.Rational(1, 200)))


def _as_fixed(text: str, values: dict[str, str]) -> str:
    """The URDF with each joint of ``values`` fixed at that value, written out by hand: a revolute
    joint about z turned by the value in its rpy yaw, a prismatic one moved along its axis."""
    for name, (xyz, rpy) in values.items():
        start = text.index(f'<joint name="{name}"')
        end = text.index("</joint>", start) + len("</joint>")
        parent = text[start:end].split('<parent link="')[1].split('"')[0]
        child = text[start:end].split('<child link="')[1].split('"')[0]
        text = text[:start] + _joint(name, "fixed", parent, child, xyz=xyz, rpy=rpy) + text[end:]
    return text


def test_a_locked_branch_rides_on_the_chain_as_fixed_joints_would(urdf):
    # finger1 at 0.005 along +y from (0, 0.02, 0.05); finger2 at 0.005 along -y from (0, -0.02, 0.05)
    fixed = _as_fixed(arm(), {"finger1": ("0 0.025 0.05", "0 0 0"), "finger2": ("0 -0.025 0.05", "0 0 0")})
    locked, reference = load_urdf(urdf(arm())).model, load_urdf(urdf(fixed, "fixed.urdf"), tip="tcp").model
    assert dyn.tau(locked) == dyn.tau(reference) and kin.fk(locked) == kin.fk(reference)


def test_a_lock_on_the_chain_removes_the_joint(urdf):
    path = urdf(arm())
    chain = load_urdf(path, lock={"j2": sp.pi / 6})
    assert [j.name for j in chain.model.joints] == ["j1", "j3"] and ("j2", sp.pi / 6) in chain.locked
    full = load_urdf(path).model
    at = {full.q[1]: sp.pi / 6, full.qd[1]: 0, full.qdd[1]: 0}
    rename = dict(zip(chain.model.q + chain.model.qd + chain.model.qdd,
                      (full.q[0], full.q[2], full.qd[0], full.qd[2], full.qdd[0], full.qdd[2])))
    tau_full = dyn.tau(full).xreplace(at)
    difference = dyn.tau(chain.model).xreplace(rename) - sp.Matrix([tau_full[0], tau_full[2]])
    assert all(sp.simplify(e) == 0 for e in difference)


@pytest.mark.parametrize("text, lock, message", [
    (arm().replace('<limit lower="0.005"', '<mimic joint="finger2"/><limit lower="0.005"'),
     {}, "the mimic joints 'finger1', 'finger2' follow each other in a cycle"),
    (arm('<mimic joint="nothing"/>'), {}, "joint='nothing' is no moving joint of the file"),
    (arm('<mimic joint="j1"/>'), {}, "off the chain, it follows the free joint 'j1' of the chain"),
    (arm(), {"j2": sp.Integer(2)}, "--lock 'j2': 2 is outside the joint's limits [-1, 1]"),
    (arm(), {"finger2": sp.Integer(0)}, "the joint follows 'finger1' (mimic); lock that joint instead"),
    (arm(), {"hand_joint": sp.Integer(0)}, "no moving joint of that name (it is fixed)"),
])
def test_locks_and_mimic_joints_that_cannot_be_honoured_are_refused(urdf, text, lock, message):
    with pytest.raises(ModelError) as info:
        load_urdf(urdf(text), lock=lock)
    assert message in str(info.value)


def test_a_mimic_joint_on_the_chain_follows_a_locked_leader(urdf):
    chain = load_urdf(urdf(arm()), tip="right")  # finger2 on the chain, its leader finger1 locked
    assert [j.name for j in chain.model.joints] == ["j1", "j2", "j3"] and ("finger2", sp.Rational(1, 200)) in \
        chain.locked
    # finger1 on the chain and free: finger2, off the chain, would move with it
    with pytest.raises(ModelError, match="off the chain, it follows the free joint 'finger1' of the chain"):
        load_urdf(urdf(arm()), tip="left")
    chain = load_urdf(urdf(arm()), tip="left", lock={"finger1": sp.Rational(1, 50)})
    assert chain.model.dof == 3 and ("finger2", sp.Rational(-1, 100)) in chain.locked


def test_several_leaves_through_fixed_joints_need_a_tip(urdf):
    text = arm().replace("</robot>", '<link name="camera"/>' + _joint("camera_joint", "fixed", "l3", "camera") +
                         "</robot>")
    with pytest.raises(ModelError, match="lead to several links; choose the tip link .--tip. among: camera, tcp"):
        load_urdf(urdf(text))


def test_dynamics_friction_is_read_and_acts_only_when_asked(urdf):
    path = urdf(arm())
    plain = select(path).model
    assert plain.friction == () and dyn.tau(plain) == dyn.tau(numeric(plain))
    rough = select(path, Selection(friction="full")).model
    assert [(j.friction.viscous, j.friction.coulomb) for j in rough.joints] == [
        (sp.Rational(1, 2), sp.Rational(1, 4)), (0, 0), (sp.Rational(1, 10), 0)]
    law = sp.Matrix([j.friction.viscous * qd + j.friction.coulomb * sp.sign(qd) for j, qd in zip(rough.joints,
                                                                                                  rough.qd)])
    assert sp.expand(dyn.tau(rough) - dyn.tau(plain) - law) == sp.zeros(3, 1)


def test_one_snapping_rule_and_show_lists_what_it_snapped(urdf):
    assert snapped(sp.Rational("1.5707963267948966")) == sp.pi / 2
    assert snapped(sp.Rational("-0.7853981633974483")) == -sp.pi / 4
    assert snapped(sp.Rational("0.6981317007977318")) == 2 * sp.pi / 9
    assert snapped(sp.Rational("0.7071067811865476")) == sp.sqrt(2) / 2
    assert snapped(sp.Rational("1e-16")) == 0 and snapped(sp.Rational("1e-13")) == sp.Rational("1e-13")
    assert snapped(sp.Rational("1.570796326794897")) == sp.pi / 2  # a neighbouring double of pi/2
    # a rounded angle is a different number: taken as written (1.5708 is 3.7e-6 from pi/2, and
    # 3.14159265359 2e-13 from pi, enough to move a 6-joint arm's tau by 1e-12)
    for text in ("1.5708", "0.7854", "3.1415", "0.26242", "0.7071", "3.14159265359", "1.57079632679"):
        assert snapped(sp.Rational(text)) == sp.Rational(text)
    assert SNAP == 1e-15
    run = subprocess.run([sys.executable, "-m", "derive", "show", str(urdf(arm()))], capture_output=True, text=True)
    assert run.returncode == 0, run.stderr
    assert "snapped: 2 numbers within 1e-15 (relative) of an exact value" in run.stdout
    assert "joint 'j2'.origin.rpy[0]: 1.5707963267948966 -> pi/2" in run.stdout
    assert "joint 'hand_joint'.origin.rpy[2]: -0.7853981633974483 -> -pi/4" in run.stdout
    assert "derive: locked 2 joints: finger1=1/200, finger2=1/200" in run.stderr


def test_the_locked_arm_against_pinocchios_reduced_model(urdf, rng):
    path = urdf(arm())
    chain = load_urdf(path)
    model = numeric(chain.model)
    full = pin.buildModelFromUrdf(str(path))
    q_ref = pin.neutral(full)
    for name, value in chain.locked:
        q_ref[full.joints[full.getJointId(name)].idx_q] = float(value)
    reduced = pin.buildReducedModel(full, [full.getJointId(n) for n, _ in chain.locked], q_ref)
    assert list(reduced.names)[1:] == ["j1", "j2", "j3"]
    data = reduced.createData()
    args = [list(model.q), list(model.qd), list(model.qdd)]
    program = Program()
    tau = lambdify(program, args, [dyn.tau(model, program=program)])
    fk = lambdify(Program(), [list(model.q)], [kin.fk(model)])
    tcp = reduced.getFrameId("tcp")
    worst = 0.0
    for _ in range(100):
        q, qd, qdd = rng.uniform(-1, 1, 3), rng.normal(size=3), rng.normal(size=3)
        q_pin = np.array([np.cos(q[0]), np.sin(q[0]), q[1], q[2]])  # a continuous joint is (cos, sin) there
        worst = max(worst, rel_err(np.ravel(tau(q, qd, qdd)[0]), pin.rnea(reduced, data, q_pin, qd, qdd)))
        pin.framesForwardKinematics(reduced, data, q_pin)
        worst = max(worst, rel_err(np.asarray(fk(q)[0], float), data.oMf[tcp].homogeneous))
    assert worst <= 1e-12, worst


# --- a mimic joint on the chain: the chain rule -------------------------------------------------


def _coupled_arm() -> str:
    """The arm with j3 following j2: q3 = 0.5 q2 + 0.1 (a coupled wrist, as in a linkage)."""
    text = arm()
    end = text.index("</joint>", text.index('<joint name="j3"'))
    return text[:end] + '<mimic joint="j2" multiplier="0.5" offset="0.1"/>' + text[end:]


def test_a_mimic_joint_on_the_chain_is_no_input(urdf):
    from derive.models.model import coordinates, coupling

    model = load_urdf(urdf(_coupled_arm())).model
    assert [j.name for j in model.joints] == ["j1", "j2", "j3"] and len(model.mimic) == 1
    G, follow = coupling(model)
    assert G == sp.Matrix([[1, 0], [0, 1], [0, sp.Rational(1, 2)]])
    assert follow[model.q[2]] == model.q[1] / 2 + sp.Rational(1, 10) and coordinates(model)[0] == model.q[:2]


def test_the_coupled_arm_against_pinocchio(urdf, tmp_path, rng):
    """The emitted C of a chain with a mimic joint against Pinocchio twice: its own mimic joints
    (buildModelFromUrdf(mimic=True)), and the uncoupled model projected by hand, τ_c = Gᵀ τ(G q + o)."""
    import json

    from reference.emitted import c_library, call_c

    path = urdf(_coupled_arm())
    out = tmp_path / "out"
    quantities = "fk,jacobian,tau,M,g,qdd,regressor"
    run = subprocess.run([sys.executable, "-m", "derive", "emit", str(path), "--out", str(out), "--quantities",
                          quantities], capture_output=True, text=True)
    assert run.returncode == 0, run.stderr
    entries = {e["quantity"]: e for e in json.loads((out / "manifest.json").read_text())["functions"]}
    assert [i["symbols"] for i in entries["tau"]["inputs"]] == [["q1", "q2"], ["qd1", "qd2"], ["qdd1", "qdd2"]]
    (tmp_path / "build").mkdir()
    lib = c_library(out, entries, ["gcc", "-std=c99", "-Wall", "-Wextra", "-Werror"], tmp_path / "build")

    def c(quantity, *point):
        code, outs = call_c(lib, entries[quantity], [np.atleast_1d(np.asarray(x, float)) for x in point])
        assert code == 0, quantity
        return [o.reshape(e["shape"]) for o, e in zip(outs, entries[quantity]["outputs"])]

    locked = {"finger1": 0.005}  # finger2 follows it: locked too
    coupled = pin.buildModelFromUrdf(str(path), mimic=True)
    q_ref = pin.neutral(coupled)
    q_ref[coupled.joints[coupled.getJointId("finger1")].idx_q] = locked["finger1"]
    # locking a leader alone is refused there: its follower goes too
    reduced = pin.buildReducedModel(coupled, [coupled.getJointId("finger1"), coupled.getJointId("finger2")], q_ref)
    assert reduced.nv == 2
    free = pin.buildModelFromUrdf(str(path))
    f_ref = pin.neutral(free)
    for name in ("finger1", "finger2"):
        f_ref[free.joints[free.getJointId(name)].idx_q] = 0.005
    uncoupled = pin.buildReducedModel(free, [free.getJointId("finger1"), free.getJointId("finger2")], f_ref)
    G = np.array([[1.0, 0.0], [0.0, 1.0], [0.0, 0.5]])
    from derive.dynamics.regressor import parametrised
    _, pi, values = parametrised(numeric(load_urdf(path).model))
    pi = np.array([float(values[s]) for s in pi])  # the links' ten parameters each, in the joint frames
    rd, ud = reduced.createData(), uncoupled.createData()
    tcp = uncoupled.getFrameId("tcp")
    worst = 0.0
    for _ in range(100):
        q, qd, qdd = rng.uniform(-1, 1, 2), rng.normal(size=2), rng.normal(size=2)
        q_full = np.array([q[0], q[1], 0.5 * q[1] + 0.1])
        pq = np.array([np.cos(q[0]), np.sin(q[0]), q[1]])
        pq_full = np.array([np.cos(q[0]), np.sin(q[0]), q_full[1], q_full[2]])
        tau_u = G.T @ pin.rnea(uncoupled, ud, pq_full, G @ qd, G @ qdd)
        tau_r = pin.rnea(reduced, rd, pq, qd, qdd)
        M = G.T @ pin.crba(uncoupled, ud, pq_full) @ G
        M = np.triu(M) + np.triu(M, 1).T
        g = G.T @ pin.computeGeneralizedGravity(uncoupled, ud, pq_full)
        pin.computeJointJacobians(uncoupled, ud, pq_full)
        pin.framesForwardKinematics(uncoupled, ud, pq_full)
        J = pin.getFrameJacobian(uncoupled, ud, tcp, pin.LOCAL_WORLD_ALIGNED) @ G
        tau = c("tau", q, qd, qdd)[0].ravel()
        Y = c("regressor", q, qd, qdd)[0]
        errors = [rel_err(tau, tau_u), rel_err(tau, tau_r), rel_err(c("M", q)[0], M), rel_err(c("g", q)[0].ravel(), g),
                  rel_err(c("fk", q)[0], ud.oMf[tcp].homogeneous),
                  rel_err(c("jacobian", q)[0], np.vstack([J[3:], J[:3]])),
                  rel_err(c("qdd", q, qd, tau_u)[0].ravel(), qdd)]
        errors.append(rel_err(Y @ pi, tau_r))
        worst = max(worst, *errors)
    print(f"\n  coupled arm (q3 = q2/2 + 1/10) vs pinocchio (mimic and projected): {worst:.2e}")
    assert worst <= 1e-12, worst


def test_a_long_chain_of_mimic_joints_is_refused_quickly(urdf):
    """2000 fingers, each following the one before: refused at the first that is too deep, fast."""
    import time

    links = "".join(f'<link name="f{k}"/>' for k in range(2001))
    joints = "".join(_joint(f"m{k}", "prismatic", "hand", f"f{k}", axis="0 1 0",
                            extra=f'<mimic joint="m{k - 1}"/>' if k else "") for k in range(2001))
    text = arm().replace("</robot>", links + joints + "</robot>")
    start = time.perf_counter()
    with pytest.raises(ModelError, match="a chain of more than 16 mimic joints"):
        load_urdf(urdf(text), tip="tcp")
    assert time.perf_counter() - start < 20
