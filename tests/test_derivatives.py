"""Closed-form ∂τ/∂q, ∂τ/∂q̇ and J̇.

Proved equal to SymPy's derivative of the closed-form τ and J for the planar
arms; checked against central differences of the independent numpy recursion
(and of τ with motors), and against Pinocchio's computeRNEADerivatives and
frame Jacobian time variation for the PUMA 560.
"""

import numpy as np
import pytest
import sympy as sp

from derive import dynamics as dyn
from derive import kinematics as kin
from derive.algebra.exact import substitute
from derive.algebra.program import Program, lambdify
from derive.algebra.trig import trig_equal
from derive.dynamics.derivatives import dtau_dq, dtau_dqd, tau_derivatives
from derive.kinematics.derivatives import jacobian_dot
from derive.models.loader import load, load_model_text
from derive.models.model import numeric
from reference.chains import RPR
from reference.finite_differences import directional_derivative, jacobian
from reference.pinocchio import pinocchio_model
from reference.rnea import rnea_np
from reference.serial_chain import num_chain


def _model(which):
    return load_model_text(RPR, "<rpr>") if which == "rpr" else numeric(load(which))


@pytest.mark.parametrize("model_id", ["thesis_planar2", "siciliano_planar2"])
def test_closed_forms_are_the_derivatives_symbolically(model_id):
    model = numeric(load(model_id))
    tau = dyn.tau(model)
    program = Program()
    A, B = tau_derivatives(model, program=program)
    assert trig_equal(program.inline(A), tau.jacobian(list(model.q)))
    assert trig_equal(program.inline(B), tau.jacobian(list(model.qd)))
    # ∂τ/∂q̈ is M
    assert trig_equal(tau.jacobian(list(model.qdd)), dyn.mass_matrix(model))
    P = Program()
    Jd = P.inline(jacobian_dot(model, P))
    J = kin.jacobian(model)
    assert trig_equal(Jd, sum((J.diff(q) * v for q, v in zip(model.q, model.qd)), sp.zeros(*J.shape)))


# The PUMA is the long variant: its derivatives are checked against Pinocchio's below, in make test-fast too.
@pytest.mark.parametrize("which", [pytest.param("puma560", marks=pytest.mark.slow), "siciliano_planar2", "rpr"])
def test_derivatives_match_central_differences(which):
    model = _model(which)
    n = model.dof
    args = list(model.q) + list(model.qd) + list(model.qdd)
    program = Program()
    A, B = tau_derivatives(model, program=program)
    f = lambdify(program, args, [A, B])
    if which == "puma560":  # the independent numpy recursion (no motors in this model)
        ch = num_chain(model)
        tau = lambda x: rnea_np(ch, x[:n], x[n:2 * n], x[2 * n:])  # noqa: E731
    else:  # with motors: our τ, differenced
        P = Program()
        t = lambdify(P, args, dyn.tau(model, program=P))
        tau = lambda x: np.asarray(t(*x), float).ravel()  # noqa: E731
    rng = np.random.default_rng(11)
    worst = 0.0
    for _ in range(30):
        x = rng.uniform(-2, 2, 3 * n)
        got = np.hstack([np.asarray(m, float) for m in f(*x)])
        want = jacobian(tau, x, h=1e-6)[:, :2 * n]
        worst = max(worst, np.max(np.abs(got - want)) / max(1.0, np.max(np.abs(want))))
    assert worst < 1e-7, worst


def test_derivatives_match_pinocchio():
    """computeRNEADerivatives (gravity included) at 100 states: ≤ 1e-7 relative, entry by entry
    against the largest entry."""
    pin = pytest.importorskip("pinocchio")
    model = numeric(load("puma560"))
    pm = pinocchio_model(model)
    data = pm.createData()
    program = Program()
    A, B = tau_derivatives(model, program=program)
    f = lambdify(program, [list(model.q), list(model.qd), list(model.qdd)], [A, B])
    rng = np.random.default_rng(12)
    worst = 0.0
    for _ in range(100):
        q, v, a = (rng.uniform(-2, 2, 6) for _ in range(3))
        dq, dv = (np.asarray(m, float) for m in f(q, v, a))
        pin.computeRNEADerivatives(pm, data, q, v, a)
        for ours, theirs in ((dq, np.array(data.dtau_dq)), (dv, np.array(data.dtau_dv))):
            worst = max(worst, np.max(np.abs(ours - theirs)) / max(1.0, np.max(np.abs(theirs))))
    assert worst <= 1e-7, worst


@pytest.mark.parametrize("which", ["puma560", "thesis_planar2", "rpr"])
def test_jacobian_dot_matches_central_differences(which):
    model = _model(which)
    n = model.dof
    free = sorted(kin.jacobian(model).free_symbols - set(model.q), key=str)  # L1, L2 of the thesis arm
    lengths = np.random.default_rng(13).uniform(0.5, 1.5, len(free))
    model = substitute(model, {s: sp.Float(v) for s, v in zip(free, lengths)})
    J = sp.lambdify(list(model.q), kin.jacobian(model))
    P = Program()
    Jd = lambdify(P, [list(model.q), list(model.qd)], jacobian_dot(model, P))
    rng = np.random.default_rng(14)
    worst = 0.0
    for _ in range(30):
        q, v = rng.uniform(-2, 2, n), rng.uniform(-2, 2, n)
        want = directional_derivative(lambda x: J(*x), q, v, h=1e-6)  # J̇ = Σ ∂J/∂q_k q̇_k
        got = np.asarray(Jd(q, v), float)
        worst = max(worst, np.max(np.abs(got - want)) / max(1.0, np.max(np.abs(want))))
    assert worst < 1e-7, worst


def test_jacobian_dot_matches_pinocchio():
    """Pinocchio's tool-frame Jacobian time variation, LOCAL_WORLD_ALIGNED, rows (v, ω) → (ω, v);
    and Jdot qd is the tool point's classical acceleration at q̈ = 0."""
    pin = pytest.importorskip("pinocchio")
    model = numeric(load("puma560"))
    pm = pinocchio_model(model)
    data = pm.createData()
    fid = pm.getFrameId("tool")
    P = Program()
    Jd = lambdify(P, [list(model.q), list(model.qd)], jacobian_dot(model, P))
    rng = np.random.default_rng(15)
    worst = 0.0
    for _ in range(50):
        q, v = rng.uniform(-2, 2, 6), rng.uniform(-2, 2, 6)
        ours = np.asarray(Jd(q, v), float)
        pin.computeJointJacobiansTimeVariation(pm, data, q, v)
        pin.updateFramePlacements(pm, data)
        theirs = np.array(pin.getFrameJacobianTimeVariation(pm, data, fid, pin.LOCAL_WORLD_ALIGNED))
        theirs = np.vstack([theirs[3:], theirs[:3]])
        worst = max(worst, np.max(np.abs(ours - theirs)) / max(1.0, np.max(np.abs(theirs))))
        pin.forwardKinematics(pm, data, q, v, np.zeros(6))
        a = pin.getFrameClassicalAcceleration(pm, data, fid, pin.LOCAL_WORLD_ALIGNED)
        want = np.concatenate([a.angular, a.linear])
        worst = max(worst, np.max(np.abs(ours @ v - want)) / max(1.0, np.max(np.abs(want))))
    assert worst < 1e-10, worst


def test_single_quantity_functions_agree_with_the_pair():
    model = numeric(load("siciliano_planar2"))
    P1, P2, P3 = Program(), Program(), Program()
    A, B = tau_derivatives(model, program=P1)
    assert trig_equal(P1.inline(A), P2.inline(dtau_dq(model, program=P2)))
    assert trig_equal(P1.inline(B), P3.inline(dtau_dqd(model, program=P3)))


def test_without_a_program_the_results_are_closed_forms():
    model = numeric(load("thesis_planar2"))
    state = set(model.q) | set(model.qd) | set(model.qdd) | set(model.parameters)
    for M in (*tau_derivatives(model), dtau_dq(model), dtau_dqd(model), jacobian_dot(model)):
        assert M.free_symbols <= state
    P = Program()
    assert trig_equal(dtau_dq(model), P.inline(dtau_dq(model, program=P)))
