"""The dynamic regressor: τ = Y(q, q̇, q̈) π, Y from our Newton–Euler with unit parameters.

Proved symbolically for the planar arms (with and without motors), checked at
random states for the PUMA 560 and a random R-P-R chain with motors, and
against Pinocchio's own regressor for the PUMA 560.  The emitted functions
are checked like every other (tests/test_emit.py, tests/test_hardened_c.py).
"""

import json
from pathlib import Path

import numpy as np
import pytest
import sympy as sp

from derive import dynamics as dyn
from derive.algebra.program import Program
from derive.algebra.trig import trig_equal
from derive.dynamics.regressor import NAMES, parameter_symbols, parametrised, regressor
from derive.models.loader import load, load_model_text
from derive.models.model import numeric
from reference.chains import RPR
from reference.pinocchio import pinocchio_model

ROOT = Path(__file__).resolve().parents[1]


@pytest.mark.parametrize("model_id", ["thesis_planar2", "siciliano_planar2"])
def test_regressor_times_parameters_is_tau_symbolically(model_id):
    model = numeric(load(model_id))
    Y, pi = regressor(model)
    _, _, values = parametrised(model)
    assert trig_equal(Y * sp.Matrix([values[p] for p in pi]), dyn.tau(model))
    # Y does not depend on the inertial parameters at all
    assert not (Y.free_symbols & set(pi))


def test_parameter_names_and_order():
    m = load("siciliano_planar2")
    names = [s.name for s in parameter_symbols(m)]
    assert names[:10] == [f"{n}1" for n in NAMES] and names[10:20] == [f"{n}2" for n in NAMES]
    assert names[20:] == ["IA1", "MA1", "IA2", "MA2"]


@pytest.mark.slow
@pytest.mark.parametrize("which", ["puma560", "rpr"])
def test_regressor_times_parameters_is_tau_at_random_states(which):
    model = numeric(load("puma560")) if which == "puma560" else load_model_text(RPR, "<rpr>")
    program = Program()
    Y, pi = regressor(model, program)
    _, _, values = parametrised(model)
    args = list(model.q) + list(model.qd) + list(model.qdd)
    from derive.algebra.program import lambdify
    f = lambdify(program, args, Y)
    tau = sp.lambdify(args, dyn.tau(model))
    p = np.array([float(values[s]) for s in pi])
    rng = np.random.default_rng(3)
    for _ in range(100):
        x = rng.uniform(-2, 2, len(args))
        got = np.asarray(f(*x), float) @ p
        want = np.asarray(tau(*x), float).ravel()
        assert np.max(np.abs(got - want)) <= 1e-11 * max(1.0, np.max(np.abs(want)))


def test_puma_regressor_matches_pinocchio():
    """Pinocchio's computeJointTorqueRegressor uses the same ten parameters per link, in the joint
    frame (m, m c, inertia about the joint origin), ordered m, mc, Ixx, Ixy, Iyy, Ixz, Iyz, Izz."""
    pin = pytest.importorskip("pinocchio")

    model = numeric(load("puma560"))
    program = Program()
    Y, pi = regressor(model, program)
    from derive.algebra.program import lambdify
    f = lambdify(program, [list(model.q), list(model.qd), list(model.qdd)], Y)
    pm = pinocchio_model(model)
    data = pm.createData()
    # our column order per link: XX XY XZ YY YZ ZZ MX MY MZ M; Pinocchio: M MX MY MZ XX XY YY XZ YZ ZZ
    order = [9, 6, 7, 8, 0, 1, 3, 2, 4, 5]
    rng = np.random.default_rng(4)
    worst = 0.0
    for _ in range(20):
        q, v, a = (rng.uniform(-2, 2, 6) for _ in range(3))
        ours = np.asarray(f(q, v, a), float)
        theirs = pin.computeJointTorqueRegressor(pm, data, q, v, a)
        ours_in_pin_order = np.hstack([ours[:, 10 * j:10 * j + 10][:, order] for j in range(6)])
        worst = max(worst, np.max(np.abs(ours_in_pin_order - theirs)) / max(1.0, np.max(np.abs(theirs))))
    assert worst < 1e-10, worst


def test_emitted_regressors_are_in_the_manifest():
    manifest = {e["name"]: e for e in json.loads((ROOT / "generated" / "manifest.json").read_text())["functions"]}
    for name, rows, cols in (("thesis_planar2_regressor", 2, 20), ("siciliano_planar2_regressor", 2, 24),
                             ("puma560_regressor", 6, 60)):
        e = manifest[name]
        assert e["quantity"] == "regressor" and e["outputs"] == [{"name": "Y", "shape": [rows, cols]}]
        assert [i["name"] for i in e["inputs"]][:3] == ["q", "qd", "qdd"]
