"""The chain selection of every command: locked joints, gravity, joint friction and a payload.

Each option is checked against what it must mean physically, derived independently:

- a joint locked at v: the chain's τ and M are the full chain's at q_k = v, q̇_k = q̈_k = 0, with
  row and column k left out (the locked joint's torque is the constraint's) — proved symbolically
  on the RPR chain (a slider, motors, products of inertia), for each joint;
- gravity: τ with g0 symbolic, at g0 = the model's gravity, is the model's τ, exactly; numbers
  are checked against the numpy recursion of tests/reference with that gravity;
- friction: τ − τ_rigid = Fv q̇ + Fc sign(q̇) + τoff exactly, Y π = τ with the friction columns
  exactly, ∂τ/∂q̇ gains Fv on the diagonal, and q̈ solves M q̈ + h + τ_f = τ;
- payload: the numpy recursion with the payload added to the last link by hand (parallel
  axes in numpy), and the symbolic payload at those numbers, exactly.
"""

from __future__ import annotations

import dataclasses
import json
import subprocess
import sys

import numpy as np
import pytest
import sympy as sp

from derive import dynamics as dyn
from derive import kinematics as kin
from derive.algebra.program import Program, lambdify
from derive.dynamics.derivatives import dtau_dqd
from derive.dynamics.regressor import parametrised, regressor
from derive.models.loader import load, load_model_text
from derive.models.model import Friction
from derive.models.selection import (Payload, Selection, SelectionError, lock_joints, parse_gravity, parse_lock,
                                     parse_payload, select, with_friction, with_gravity, with_payload)
from reference.chains import RPR
from reference.compare import rel_err
from reference.rnea import rnea_np
from reference.serial_chain import num_chain, to_float

POINTS = 100


@pytest.fixture(scope="module")
def rpr():
    return load_model_text(RPR, "rpr.toml")


def _state(model, values):
    """Substitution of q, q̇, q̈ of ``model`` by ``values`` (three sequences)."""
    return dict(zip(model.q + model.qd + model.qdd, [v for seq in values for v in seq]))


def _vanishes(M) -> bool:
    return all(sp.simplify(sp.expand(e)) == 0 for e in sp.Matrix(M))


# --- locking ---------------------------------------------------------------------------------


@pytest.mark.parametrize("k, value", [(0, sp.pi / 3), (1, sp.Rational(1, 5)), (2, -sp.pi / 4)],
                         ids=["revolute-first", "prismatic-middle", "revolute-last"])
def test_a_locked_joint_leaves_the_full_chains_dynamics_at_its_value(rpr, k, value):
    locked = lock_joints(rpr, {rpr.joints[k].name: value})
    assert locked.dof == 2 and [j.name for j in locked.joints] == [j.name for i, j in enumerate(rpr.joints) if i != k]
    keep = [i for i in range(3) if i != k]
    at = {rpr.q[k]: value, rpr.qd[k]: 0, rpr.qdd[k]: 0}
    full_tau = dyn.tau(rpr).xreplace(at)
    assert _vanishes(dyn.tau(locked) - sp.Matrix([full_tau[i] for i in keep]))
    full_M = dyn.mass_matrix(rpr).xreplace(at)
    assert _vanishes(dyn.mass_matrix(locked) - full_M.extract(keep, keep))
    assert _vanishes(kin.fk(locked) - kin.fk(rpr).xreplace(at))


def test_locking_refuses_unknown_joints_and_every_joint(rpr):
    with pytest.raises(SelectionError, match="no joint 'nope' in model rpr; joints: j1, j2, j3"):
        lock_joints(rpr, {"nope": 0})
    with pytest.raises(SelectionError, match="every joint of rpr would be locked"):
        lock_joints(rpr, {"j1": 0, "j2": 0, "j3": 0})


def test_lock_values_parse_as_exact_numbers_and_refuse_the_rest():
    assert parse_lock("j1=pi/4, j3 = -0.5") == (("j1", sp.pi / 4), ("j3", sp.Rational(-1, 2)))
    for text, message in (("j1", "expected NAME=VALUE"), ("j1=x", "unknown symbol .x."),
                          ("j1=1,j1=2", "given twice"), ("j1=__import__('os')", "function '__import__' is not allowed")):
        with pytest.raises(SelectionError, match=message):
            parse_lock(text)


# --- gravity ---------------------------------------------------------------------------------


def test_symbolic_gravity_is_an_input_and_gives_the_models_tau_at_its_gravity(rpr):
    sym = with_gravity(rpr, "symbolic")
    (name, g0), = sym.inputs
    assert name == "g0" and [s.name for s in g0] == ["gx", "gy", "gz"]
    tau = dyn.tau(sym)
    assert set(g0) <= tau.free_symbols
    assert _vanishes(tau.xreplace(dict(zip(g0, rpr.gravity))) - dyn.tau(rpr))
    assert _vanishes(dyn.mass_matrix(sym) - dyn.mass_matrix(rpr))  # M does not see gravity


def test_numeric_gravity_against_the_numpy_recursion(rpr, rng):
    g = (sp.Rational(3, 2), sp.Rational(-7, 4), sp.Rational(9, 2))
    model = with_gravity(rpr, g)
    program = Program()
    f = lambdify(program, [list(model.q), list(model.qd), list(model.qdd)], [dyn.tau(model, program=program)])
    ch = num_chain(dataclasses.replace(rpr, gravity=sp.ImmutableMatrix(g)))
    unmotored = lambdify(Program(), [list(model.q), list(model.qd), list(model.qdd)],
                         [dyn.tau(model, motors=False)])
    for _ in range(POINTS):
        q, qd, qdd = rng.uniform(-2, 2, (3, 3))
        assert rel_err(np.ravel(unmotored(q, qd, qdd)[0]), rnea_np(ch, q, qd, qdd, gravity=to_float(
            sp.Matrix(g)).ravel())) <= 1e-12
        assert np.all(np.isfinite(f(q, qd, qdd)[0]))
    with pytest.raises(SelectionError, match="expected gx,gy,gz or symbolic"):
        parse_gravity("1,2")
    assert parse_gravity("0, 0, -9.81") == (0, 0, sp.Rational(-981, 100)) and parse_gravity("symbolic") == "symbolic"


# --- friction --------------------------------------------------------------------------------

FRICTION = [Friction(sp.Rational(3, 10), sp.Rational(1, 2), sp.Rational(-1, 20)),
            Friction(sp.Rational(2), sp.Rational(4, 5), sp.Integer(0)),
            Friction(sp.Rational(1, 100), sp.Integer(0), sp.Rational(1, 7))]


@pytest.fixture(scope="module")
def rough(rpr):
    joints = tuple(dataclasses.replace(j, friction=f) for j, f in zip(rpr.joints, FRICTION))
    return with_friction(dataclasses.replace(rpr, joints=joints), "full")


def test_friction_adds_viscous_coulomb_and_offset_to_tau_only(rpr, rough):
    law = sp.Matrix([f.viscous * qd + f.coulomb * sp.sign(qd) + f.offset for f, qd in zip(FRICTION, rpr.qd)])
    assert sp.expand(dyn.tau(rough) - dyn.tau(rpr) - law) == sp.zeros(3, 1)
    assert dyn.mass_matrix(rough) == dyn.mass_matrix(rpr) and dyn.gravity_vector(rough) == dyn.gravity_vector(rpr)
    only_viscous = with_friction(rough, "viscous")
    assert sp.expand(dyn.tau(only_viscous) - dyn.tau(rpr)) == sp.Matrix([f.viscous * qd
                                                                        for f, qd in zip(FRICTION, rpr.qd)])
    assert with_friction(rough, "none").friction == ()


def test_friction_columns_of_the_regressor_and_the_derivative(rpr, rough):
    Y, pi = regressor(rough)
    names = [s.name for s in pi]
    assert names[-9:] == ["FV1", "FC1", "OFF1", "FV2", "FC2", "OFF2", "FV3", "FC3", "OFF3"]
    assert names[:-9] == [s.name for s in regressor(rpr)[1]]  # the rigid-body columns stay as they are
    _, _, values = parametrised(rough)
    assert sp.expand(Y * sp.Matrix([values[s] for s in pi]) - dyn.tau(rough)) == sp.zeros(3, 1)
    assert sp.expand(dtau_dqd(rough) - dtau_dqd(rpr)) == sp.diag(*[f.viscous for f in FRICTION])


def test_forward_dynamics_with_friction_solves_the_equation_of_motion(rough, rng):
    applied = sp.symbols("u1:4", real=True)
    args = [list(rough.q), list(rough.qd), list(applied)]
    program = Program()
    qdd = lambdify(program, args, [dyn.forward_dynamics(rough, applied, program=program)])
    inverse = lambdify(Program(), [list(rough.q), list(rough.qd), list(rough.qdd)], [dyn.tau(rough)])
    for k in range(POINTS):
        q, qd, u = rng.uniform(-2, 2, (3, 3))
        qd[k % 3] = 0.0  # at rest a joint carries no Coulomb torque: sign(0) = 0
        acc = np.ravel(qdd(q, qd, u)[0])
        assert rel_err(np.ravel(inverse(q, qd, acc)[0]), u) <= 1e-10


def test_a_model_file_declares_friction_and_the_option_overrides_it(tmp_path):
    text = RPR.replace('name = "j1"', 'name = "j1"\nfriction = { viscous = "3/10", coulomb = "1/2" }')
    path = tmp_path / "rough.toml"
    path.write_text(text)
    model = select(path).model
    assert model.friction == ("viscous", "coulomb") and model.joints[0].friction.viscous == sp.Rational(3, 10)
    assert select(path, Selection(friction="none")).model.friction == ()
    path.write_text(RPR.replace('name = "j1"', 'name = "j1"\nfriction = { viscous = -1 }'))
    with pytest.raises(Exception, match=r"joints\[0\] \(j1\)\.friction\.viscous: must be non-negative"):
        select(path)


# --- payload ---------------------------------------------------------------------------------


def test_a_numeric_payload_is_a_body_on_the_tool_frame(rpr, rng):
    payload = parse_payload("m=1.5,c=0.1,-0.05,0.2,I=0.02,0.001,0,0.03,0,0.025")
    assert payload == Payload(sp.Rational(3, 2), sp.ImmutableMatrix([sp.Rational(1, 10), sp.Rational(-1, 20),
                                                                      sp.Rational(1, 5)]),
                              sp.ImmutableMatrix([[sp.Rational(1, 50), sp.Rational(1, 1000), 0],
                                                  [sp.Rational(1, 1000), sp.Rational(3, 100), 0],
                                                  [0, 0, sp.Rational(1, 40)]]))
    model = with_payload(rpr, payload)
    # the same body added to the last link by hand: centre of mass and inertia moved into frame n
    ch = num_chain(rpr)
    T = to_float(rpr.tool)
    m, c, Ic = 1.5, T[:3, :3] @ np.array([0.1, -0.05, 0.2]) + T[:3, 3], to_float(payload.inertia)
    ch.mass[-1] += m
    ch.h[-1] = ch.h[-1] + m * c
    ch.I_o[-1] = ch.I_o[-1] + T[:3, :3] @ Ic @ T[:3, :3].T + m * (c @ c * np.eye(3) - np.outer(c, c))
    f = lambdify(Program(), [list(model.q), list(model.qd), list(model.qdd)], [dyn.tau(model, motors=False)])
    for _ in range(POINTS):
        q, qd, qdd = rng.uniform(-2, 2, (3, 3))
        assert rel_err(np.ravel(f(q, qd, qdd)[0]), rnea_np(ch, q, qd, qdd)) <= 1e-12


def test_a_symbolic_payload_is_an_input_and_equals_the_numbers(rpr):
    payload = parse_payload("m=2,c=0,0,0.1,I=0.01,0.02,0.03")
    sym = with_payload(rpr, "symbolic")
    (name, p), = sym.inputs
    assert name == "payload" and [s.name for s in p] == ["XXP", "XYP", "XZP", "YYP", "YZP", "ZZP", "MXP", "MYP",
                                                          "MZP", "MP"]
    # the ten parameters about the tool-frame origin (parallel axes), independently of derive
    m, c = payload.mass, sp.Matrix(payload.com)
    I_o = sp.Matrix(payload.inertia) + m * (c.dot(c) * sp.eye(3) - c * c.T)
    values = dict(zip(p, [I_o[0, 0], I_o[0, 1], I_o[0, 2], I_o[1, 1], I_o[1, 2], I_o[2, 2], *(m * c), m]))
    numeric = with_payload(rpr, payload)
    for build in (dyn.tau, dyn.mass_matrix, dyn.gravity_vector):
        assert set(p) & build(sym).free_symbols
        assert sp.expand(build(sym).xreplace(values) - build(numeric)) == sp.zeros(*build(numeric).shape)


@pytest.mark.parametrize("text, message", [
    ("m=-1", "negative mass"), ("c=1,2,3", "m=MASS .one number. is required"), ("1,2", "expected symbolic or m="), ("m=1,c=1,2", "expected three numbers"),
    ("m=1,I=1,2", "expected six numbers"), ("m=1,I=1,2,3,4,5,6,7,8,9", "not symmetric"), ("m=1,I=1,1,5", "no inertia of a real body"), ("m=1,m=2", "at most once")])
def test_bad_payloads_are_refused_by_field(text, message):
    with pytest.raises(SelectionError, match=message):
        parse_payload(text)


# --- the command line --------------------------------------------------------------------------


def _derive(*args, cwd=None):
    return subprocess.run([sys.executable, "-m", "derive", *args], capture_output=True, text=True, cwd=cwd)


class _Run:
    """What a command line gave, run in this process (the exit status, stdout, stderr)."""

    def __init__(self, capsys, *args):
        from derive import cli

        try:
            self.returncode = cli.main(list(args))
        except SystemExit as stop:  # --help, and argparse's errors
            self.returncode = stop.code
        self.stdout, self.stderr = capsys.readouterr()


def test_every_command_takes_the_same_selection(capsys):
    for command in ("show", "fk", "dynamics", "base-parameters", "emit"):
        run = _Run(capsys, command, "--help")
        for option in ("--base", "--tip", "--lock", "--gravity", "--friction", "--payload"):
            assert option in run.stdout, (command, option)
    run = _Run(capsys, "dynamics", "thesis_planar2", "--lock", "J2=0", "--quantity", "M")
    assert run.returncode == 0 and "derive: locked 1 joint: J2=0" in run.stderr, run.stderr
    # one joint left: M is its M11 at theta2 = 0, whose cos(theta2) term became 2 L1 a2 m2
    assert "M1 = Izz1 + Izz2 + L1**2*m2 + 2*L1*a2*m2 + a1**2*m1 + a2**2*m2" in run.stdout, run.stdout


def test_the_cli_applies_the_selection_and_emits_the_new_arguments(tmp_path):
    out = tmp_path / "out"
    run = _derive("emit", "siciliano_planar2", "--out", str(out), "--quantities", "tau,M,g,qdd,regressor",
                  "--lock", "J2=pi/2", "--gravity", "symbolic", "--payload", "symbolic", "--friction", "full")
    assert run.returncode == 0, run.stderr
    assert "derive: locked 1 joint: J2=pi/2" in run.stderr
    entries = {e["quantity"]: e for e in json.loads((out / "manifest.json").read_text())["functions"]}
    names = {q: [i["name"] for i in e["inputs"]] for q, e in entries.items()}
    # emit puts the model's named values in: no p
    assert names == {"tau": ["q", "qd", "qdd", "g0", "payload"], "M": ["q", "payload"],
                     "g": ["q", "g0", "payload"], "qdd": ["q", "qd", "tau", "g0", "payload"],
                     "regressor": ["q", "qd", "qdd", "g0"]}
    assert entries["tau"]["inputs"][0]["symbols"] == ["theta1"]
    assert entries["regressor"]["outputs"][0]["shape"][1] == 10 + 2 + 3  # one link, one motor, FV1 FC1 OFF1
    assert "sign(0) = 0" in (out / entries["tau"]["c"]["header"]).read_text()


@pytest.mark.parametrize("args, message", [
    (["--lock", "J9=1"], "--lock: no joint 'J9' in model siciliano_planar2"),
    (["--lock", "J1=x"], "--lock J1: unknown symbol"),
    (["--gravity", "1,2"], "--gravity: expected gx,gy,gz or symbolic"),
    (["--payload", "m=-2"], "--payload m: negative mass"),
    (["--friction", "dry"], "invalid choice: 'dry'"),
    (["--base", "link1"], "--base and --tip apply to URDF files only"),
])
def test_bad_selections_exit_2_with_one_line_and_write_nothing(tmp_path, capsys, args, message):
    out = tmp_path / "out"
    run = _Run(capsys, "emit", "siciliano_planar2", "--out", str(out), *args)
    assert run.returncode == 2 and message in run.stderr and run.stderr.count("\n") == 1, run.stderr
    assert not out.exists()


# --- the emitted code of the new terms, in the three targets -------------------------------------

STRICT = ["gcc", "-std=c99", "-Wall", "-Wextra", "-Werror", "-pedantic", "-Wconversion", "-Wshadow"]


def test_emitted_friction_gravity_and_payload_match_lambdify_in_c_octave_and_casadi(tmp_path, rng):
    """sign(0) = 0 in every target: a third of the velocities are exactly 0."""
    from derive.catalog import functions_for
    from derive.models.model import numeric
    from reference.emitted import c_library, call_c, casadi_function, octave_script, relative, run_octave

    text = RPR.replace('name = "j1"', 'name = "j1"\nfriction = { viscous = "3/10", coulomb = "1/2", offset = "1/20" }')
    text = text.replace('name = "j3"', 'name = "j3"\nfriction = { coulomb = "2/5" }')
    path = tmp_path / "rough.toml"
    path.write_text(text)
    out = tmp_path / "out"
    quantities = "tau,M,C,qdd,g,dtau_dq,dtau_dqd,regressor"
    run = _derive("emit", str(path), "--out", str(out), "--quantities", quantities, "--gravity", "symbolic",
                  "--payload", "symbolic")
    assert run.returncode == 0, run.stderr
    entries = {e["quantity"]: e for e in json.loads((out / "manifest.json").read_text())["functions"]}
    model = numeric(select(path, Selection(gravity="symbolic", payload="symbolic")).model)
    assert model.friction == ("viscous", "coulomb", "offset")
    reference = {}
    for fn in functions_for(model, quantities.split(",")):
        program = Program()
        program.assignments.extend(fn.assignments)
        evaluate = lambdify(program, [list(i.symbols) for i in fn.inputs], [sp.Matrix(o.matrix) for o in fn.outputs])
        points = []
        for _ in range(POINTS):
            point = [rng.uniform(-2, 2, len(i.symbols)) for i in fn.inputs]
            for i, values in zip(fn.inputs, point):
                if i.name == "qd":
                    values[rng.random(len(values)) < 1 / 3] = 0.0
                if i.name == "payload":  # a physical body: mass, centre of mass, inertia about the origin
                    m, c, Ic = rng.uniform(0.5, 1.5), rng.uniform(-0.1, 0.1, 3), np.diag(rng.uniform(0.01, 0.02, 3))
                    I_o = Ic + m * (c @ c * np.eye(3) - np.outer(c, c))
                    values[:] = [I_o[0, 0], I_o[0, 1], I_o[0, 2], I_o[1, 1], I_o[1, 2], I_o[2, 2], *(m * c), m]
            points.append(point)
        reference[fn.quantity] = (fn, evaluate, points)
    assert set(reference) == set(entries)
    (tmp_path / "build").mkdir()
    lib = c_library(out, entries, STRICT, tmp_path / "build")
    script = []
    for quantity, (fn, evaluate, points) in reference.items():
        e = entries[quantity]
        assert [i["name"] for i in e["inputs"]] == [i.name for i in fn.inputs]
        F = casadi_function(out, e)
        for point in points:
            want = [np.asarray(w, float) for w in evaluate(*point)]
            code, got = call_c(lib, e, point)
            assert code == 0, quantity
            for g_, w in zip(got, want):
                assert relative(g_, w.ravel()) <= 1e-10, ("c", quantity)
            got = F(*point)
            for g_, w in zip(got if isinstance(got, (list, tuple)) else [got], want):
                assert relative(np.asarray(g_.full()), w) <= 1e-10, ("casadi", quantity)
        script += octave_script(out, e, points, tmp_path / f"{quantity}.in", tmp_path / f"{quantity}.out")
    run_octave(script, tmp_path / "driver.m")
    for quantity, (fn, evaluate, points) in reference.items():
        rows = np.loadtxt(tmp_path / f"{quantity}.out", ndmin=2)
        for row, point in zip(rows, points):
            want = np.concatenate([np.asarray(w, float).ravel() for w in evaluate(*point)])
            assert relative(row, want) <= 1e-10, ("octave", quantity)
