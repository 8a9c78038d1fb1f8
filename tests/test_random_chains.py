"""Random serial chains (random axes, offsets, home rotations, R and P joints).

Every forward-kinematics form must agree with every other one symbolically
(exact geometry, all joint values), and with an independent numpy
implementation from the raw table numbers (tests/reference/fk.py).
"""

import math
import warnings

import numpy as np
import pytest
import sympy as sp
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from derive import kinematics as kin
from derive.algebra import quaternion as quat
from derive.algebra.trig import trig_equal
from derive.models.loader import load_model_text
from reference.fk import dh_fk, local_fk

AXES = [(1, 0, 0), (0, 1, 0), (0, 0, 1), (0, 0, -1), ("3/5", "4/5", 0), (0, "3/5", "-4/5"),
        ("2/3", "1/3", "2/3"), ("-2/7", "3/7", "6/7")]
ANGLES = ["0", "pi/2", "-pi/2", "pi", "pi/3", "-pi/6"]
HALVES = st.integers(-4, 4).map(lambda k: f"{k}/2")

joint_local = st.fixed_dictionaries({
    "type": st.sampled_from(["revolute", "prismatic"]),
    "axis": st.sampled_from(AXES),
    "xyz": st.lists(HALVES, min_size=3, max_size=3),
    "rpy": st.lists(st.sampled_from(ANGLES), min_size=3, max_size=3),
})
joint_dh = st.fixed_dictionaries({
    "type": st.sampled_from(["revolute", "prismatic"]),
    "a": HALVES, "d": HALVES, "alpha": st.sampled_from(ANGLES), "theta": st.sampled_from(ANGLES),
})


def _toml_list(xs) -> str:
    return "[" + ", ".join(f'"{x}"' for x in xs) + "]"


def local_chain_text(joints) -> str:
    lines = ['id = "random_local"']
    for i, j in enumerate(joints):
        lines += ["[[joints]]", f'name = "j{i}"', f'type = "{j["type"]}"',
                  f'local = {{ axis = {_toml_list(j["axis"])}, xyz = {_toml_list(j["xyz"])}, '
                  f'rpy = {_toml_list(j["rpy"])} }}']
    return "\n".join(lines) + "\n"


def dh_chain_text(joints, convention) -> str:
    lines = ['id = "random_dh"']
    for i, j in enumerate(joints):
        lines += ["[[joints]]", f'name = "j{i}"', f'type = "{j["type"]}"',
                  f'dh = {{ convention = "{convention}", a = "{j["a"]}", alpha = "{j["alpha"]}", '
                  f'd = "{j["d"]}", theta = "{j["theta"]}" }}']
    return "\n".join(lines) + "\n"


def _numeric_agreement(model, expr, reference, rng, points=100):
    f = sp.lambdify([model.q], expr, "numpy", cse=True)
    for _ in range(points):
        q = rng.uniform(-math.pi, math.pi, model.dof)
        np.testing.assert_allclose(np.asarray(f(q), float), reference(q), atol=1e-12, rtol=1e-12)


SYMBOLIC = settings(max_examples=12, deadline=None, suppress_health_check=[HealthCheck.too_slow])
NUMERIC = settings(max_examples=10, deadline=None, suppress_health_check=[HealthCheck.too_slow])


@pytest.mark.slow
@SYMBOLIC
@given(st.lists(joint_local, min_size=2, max_size=4))
def test_local_chain_all_forms_agree_symbolically(joints):
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # exact unit axes: nothing to normalise
        model = load_model_text(local_chain_text(joints))
    Kl = kin.Kl(model)
    assert trig_equal(kin.Ke(model) * kin.home_pose(model), Kl)
    assert trig_equal(kin.poe_space(model), Kl)
    assert trig_equal(kin.poe_local(model), Kl)
    assert trig_equal(kin.Kq_dual(model).to_matrix(), Kl)
    x, y, z = sp.symbols("x y z", real=True)
    point, q_total = kin.Kq(model, (x, y, z))
    assert trig_equal(point, (Kl * sp.Matrix([x, y, z, 1]))[:3, 0])
    assert trig_equal(quat.to_matrix(q_total), Kl[:3, :3])


@NUMERIC
@given(st.lists(joint_local, min_size=2, max_size=6), st.integers(0, 2**31 - 1))
def test_local_chain_matches_independent_numpy(joints, seed):
    model = load_model_text(local_chain_text(joints))
    rng = np.random.default_rng(seed)
    _numeric_agreement(model, kin.Kl(model), lambda q: local_fk(joints, q), rng)


@SYMBOLIC
@given(st.lists(joint_dh, min_size=2, max_size=4), st.sampled_from(["standard", "modified"]))
def test_dh_chain_agrees_with_local_form_symbolically(joints, convention):
    model = load_model_text(dh_chain_text(joints, convention))
    T_dh = kin.dh_fk(model)
    assert trig_equal(T_dh, kin.fk(model))
    assert trig_equal(kin.poe_space(model) * sp.Matrix(model.tool), T_dh)
    assert trig_equal(kin.Ke(model) * kin.home_pose(model) * sp.Matrix(model.tool), T_dh)


@NUMERIC
@given(st.lists(joint_dh, min_size=2, max_size=7), st.sampled_from(["standard", "modified"]),
       st.integers(0, 2**31 - 1))
def test_dh_chain_matches_independent_numpy(joints, convention, seed):
    model = load_model_text(dh_chain_text(joints, convention))
    rng = np.random.default_rng(seed)
    _numeric_agreement(model, kin.fk(model), lambda q: dh_fk(joints, q, convention), rng)

