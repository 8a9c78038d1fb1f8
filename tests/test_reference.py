"""The references themselves, checked before anything is checked against them.

The numpy references of tests/reference/ are checked here without any of derive's
derivations: against Pinocchio (an external implementation built from the same model
description), against each other (RNEA against CRBA, the potential gradient and Lagrange;
the three readings of forward kinematics), and the finite differences against derivatives
known in closed form.  A failure here means a reference is wrong, not derive.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from derive.models.loader import load_model_text
from reference.chains import RPR, random_dh_chain, random_local_chain
from reference.compare import rel_err
from reference.crba import crba_np
from reference.finite_differences import derivative, directional_derivative, jacobian, second_derivative
from reference.fk import dh_fk, fk_np, literal, local_fk
from reference.gravity import gravity_np
from reference.lagrange import lagrange_casadi, lagrange_np
from reference.pinocchio import needs_pinocchio, pin, pin_mass_matrix, pinocchio_model
from reference.rnea import rnea_np
from reference.serial_chain import num_chain, rodrigues, skew
from reference.strategies import states

CHAINS = {"local6": lambda: random_local_chain(21, 6), "local7": lambda: random_local_chain(22, 7),
          "dh6": lambda: random_dh_chain(23, 6)}


@pytest.fixture(scope="module")
def chain_models(shipped):
    """The random chains, and the PUMA 560 (standard DH: link data in DH frames, moved by num_chain)."""
    models = {name: load_model_text(make(), f"<{name}>") for name, make in CHAINS.items()}
    models["puma560"] = shipped("puma560", numbers=True)
    return models


def test_rel_err_is_absolute_below_one_and_relative_above():
    assert rel_err([1e-3], [0.0]) == pytest.approx(1e-3)
    assert rel_err([101.0], [100.0]) == pytest.approx(1e-2)
    assert rel_err(np.eye(2), np.eye(2)) == 0.0


def test_rodrigues_is_a_rotation_about_its_axis():
    axis = np.array([2.0, -3.0, 6.0]) / 7.0
    R = rodrigues(axis, 0.7)
    assert np.allclose(R @ R.T, np.eye(3), atol=1e-15) and np.isclose(np.linalg.det(R), 1.0)
    assert np.allclose(R @ axis, axis, atol=1e-15)
    assert np.isclose(np.trace(R), 1 + 2 * math.cos(0.7))  # the angle of a rotation from its trace
    assert np.allclose(skew(axis) @ np.array([1.0, 2.0, 3.0]), np.cross(axis, [1.0, 2.0, 3.0]))


@pytest.mark.parametrize("text, value", [("0", 0.0), ("0.25", 0.25), ("3/5", 0.6), ("-2/7", -2 / 7), ("pi", math.pi),
                                         ("-pi/6", -math.pi / 6), ("2*pi/3", 2 * math.pi / 3), (-1, -1.0)])
def test_literals_are_read_like_python_arithmetic(text, value):
    assert literal(text) == value


@pytest.mark.parametrize("name", CHAINS)
def test_rnea_crba_gravity_and_lagrange_agree(chain_models, name):
    """τ(q, q̇, q̈) − τ(q, q̇, 0) = M q̈, τ(q, 0, 0) = G(q), and τ = d/dt ∂L/∂q̇ − ∂L/∂q."""
    ch = num_chain(chain_models[name])
    z = np.zeros(ch.n)
    for seed in range(10):
        q, qd, qdd = states(seed, ch.n)
        assert rel_err(rnea_np(ch, q, qd, qdd) - rnea_np(ch, q, qd, z), crba_np(ch, q) @ qdd) < 1e-11
        assert rel_err(rnea_np(ch, q, z, z), gravity_np(ch, q)) < 1e-11
        assert rel_err(lagrange_np(ch, q, qd, qdd), rnea_np(ch, q, qd, qdd)) < 1e-6
        M = crba_np(ch, q)
        assert np.array_equal(M, M.T) and np.linalg.eigvalsh(M).min() > 0


def test_casadi_lagrangian_is_the_recursion_without_motors_and_adds_the_rotors():
    """Without motors the AD Lagrangian is the numpy RNEA (a random chain, and the R-P-R chain
    with its motor lines taken out); with them, it differs by the rotors' torques."""
    model = load_model_text(random_local_chain(24, 5), "<local5>")
    tau, ch = lagrange_casadi(model), num_chain(model)
    for seed in range(10):
        q, qd, qdd = states(seed, model.dof)
        assert rel_err(np.asarray(tau(q, qd, qdd)).ravel(), rnea_np(ch, q, qd, qdd)) < 1e-10
    with_motors = load_model_text(RPR, "<rpr>")
    without = load_model_text("\n".join(line for line in RPR.splitlines() if not line.startswith("motor")), "<rp>")
    q, qd, qdd = states(3, 3)
    t_m, t_0 = (np.asarray(lagrange_casadi(m)(q, qd, qdd)).ravel() for m in (with_motors, without))
    assert rel_err(t_0, rnea_np(num_chain(without), q, qd, qdd)) < 1e-10
    assert rel_err(t_m, t_0) > 1e-3  # the rotors of a 50:1 and a 200:1 gear are not negligible


@pytest.mark.parametrize("name", CHAINS)
def test_wrench_at_the_tool_is_the_jacobian_transpose(chain_models, name):
    """τ of a wrench w the end effector exerts, at rest and without gravity, is Jᵀ w (virtual
    work), J the body Jacobian of the tool by central differences of the numpy forward kinematics."""
    ch = num_chain(chain_models[name])
    z = np.zeros(ch.n)
    q, _, _ = states(5, ch.n)
    w_tool = np.array([0.3, -1.2, 0.5, 4.0, -2.0, 1.5])  # (moment, force) in the tool frame
    tool = lambda x: fk_np(ch, x)[1]  # noqa: E731
    T = tool(q)
    R = T[:3, :3]
    dT = [directional_derivative(tool, q, e) for e in np.eye(ch.n)]
    # the tool's twist per unit q̇_k in the tool frame: ω = vee(Rᵀ ∂R/∂q_k), v = Rᵀ ∂p/∂q_k
    J = np.array([[*(lambda W: (W[2, 1], W[0, 2], W[1, 0]))(R.T @ d[:3, :3]), *(R.T @ d[:3, 3])] for d in dT]).T
    got = rnea_np(ch, q, z, z, gravity=np.zeros(3), wrench_tool=w_tool)
    assert rel_err(got, J.T @ w_tool) < 1e-8


@pytest.mark.filterwarnings("ignore:.*normalised to unit length")  # the axis (0, 0, 2), on purpose
@pytest.mark.parametrize("convention", ["standard", "modified"])
def test_the_three_readings_of_forward_kinematics_agree(convention):
    """A DH table and the same chain as a loaded model; a local table and the loaded model."""
    rows = [{"type": "revolute", "a": "3/10", "d": "1/10", "alpha": "pi/2", "theta": "0"},
            {"type": "prismatic", "a": "0", "d": "1/5", "alpha": "-pi/6", "theta": "pi/3"},
            {"type": "revolute", "a": "-1/2", "d": "0", "alpha": "2*pi/3", "theta": "-pi/2"}]
    text = 'id = "dh"\n' + "".join(
        f'[[joints]]\nname = "j{i}"\ntype = "{r["type"]}"\ndh = {{ convention = "{convention}", a = "{r["a"]}", '
        f'alpha = "{r["alpha"]}", d = "{r["d"]}", theta = "{r["theta"]}" }}\n' for i, r in enumerate(rows))
    ch = num_chain(load_model_text(text, "<dh>"))
    joints = [{"type": "revolute", "axis": ("3/5", "4/5", 0), "xyz": ("1/2", 0, "-1/10"), "rpy": ("pi/2", 0, "-pi/6")},
              {"type": "prismatic", "axis": (0, 0, 2), "xyz": (0, "3/10", 0), "rpy": (0, "pi/3", 0)}]
    local = 'id = "local"\n' + "".join(
        f'[[joints]]\nname = "j{i}"\ntype = "{j["type"]}"\nlocal = {{ axis = {list(map(str, j["axis"]))}, '
        f'xyz = {list(map(str, j["xyz"]))}, rpy = {list(map(str, j["rpy"]))} }}\n'.replace("'", '"')
        for i, j in enumerate(joints))
    ch_local = num_chain(load_model_text(local, "<local>"))
    for seed in range(5):
        q = states(seed, 3)[0]
        assert rel_err(fk_np(ch, q)[1], dh_fk(rows, q, convention)) < 1e-12
        assert rel_err(fk_np(ch_local, q[:2])[1], local_fk(joints, q[:2])) < 1e-12


def test_finite_differences_of_known_functions(rng):
    f = lambda x: np.array([math.sin(x[0]) * x[1], x[1] ** 3])  # noqa: E731
    for _ in range(20):
        x, v = rng.uniform(-2, 2, 2), rng.uniform(-2, 2, 2)
        exact = np.array([[math.cos(x[0]) * x[1], math.sin(x[0])], [0.0, 3 * x[1] ** 2]])
        assert np.allclose(jacobian(f, x), exact, rtol=0, atol=1e-8)
        assert np.allclose(directional_derivative(f, x, v), exact @ v, rtol=0, atol=1e-8)
        t = x[0]
        assert math.isclose(derivative(math.exp, t), math.exp(t), rel_tol=1e-9)
        assert math.isclose(second_derivative(math.sin, t), -math.sin(t), rel_tol=0, abs_tol=1e-7)


@needs_pinocchio
@pytest.mark.parametrize("name", [*CHAINS, "puma560"])
def test_references_match_pinocchio(chain_models, name):
    """RNEA, CRBA, G and the joint and tool frames against Pinocchio at 20 states."""
    model = chain_models[name]
    ch, pm = num_chain(model), pinocchio_model(model)
    data = pm.createData()
    tool = pm.getFrameId("tool")
    for seed in range(20):
        q, qd, qdd = states(seed, ch.n)
        assert rel_err(rnea_np(ch, q, qd, qdd), pin.rnea(pm, data, q, qd, qdd)) < 1e-11
        assert rel_err(crba_np(ch, q), pin_mass_matrix(pm, data, q)) < 1e-11
        assert rel_err(gravity_np(ch, q), pin.computeGeneralizedGravity(pm, data, q)) < 1e-11
        pin.forwardKinematics(pm, data, q)
        pin.updateFramePlacements(pm, data)
        frames, T_tool = fk_np(ch, q)
        for k, T in enumerate(frames):
            assert rel_err(T, data.oMi[k + 1].homogeneous) < 1e-12
        assert rel_err(T_tool, data.oMf[tool].homogeneous) < 1e-12
