"""Newton–Euler (thesis 2.3.2) against Lagrange (2.3.3), proved exactly, and the
structural properties of the equations of motion.

Exact proofs use derive.algebra.trig (reduction modulo cos² + sin² − 1).  Expected
closed forms are the thesis's printed ones (3.2.1, 3.2.2) and Siciliano's
(7.3.2), typed in; the numeric checks of 6- and 7-DOF chains use a Lagrangian
built with CasADi's automatic differentiation from the raw model numbers
(tests/reference/lagrange.py).
"""

import numpy as np
import pytest
import sympy as sp
from hypothesis import HealthCheck, Phase, given, settings
from hypothesis import strategies as st

from derive import dynamics as dyn
from derive import kinematics as kin
from derive.algebra.expr import parse_expression
from derive.algebra.program import Program, lambdify
from derive.algebra.trig import trig_equal, trig_is_zero
from derive.dynamics.lagrange import lagrange
from derive.dynamics.newton_euler import rnea
from derive.models.loader import load, load_model_text
from derive.models.model import numeric
from reference.compare import rel_err
from reference.finite_differences import directional_derivative
from reference.lagrange import lagrange_casadi


def thesis_names(model):
    """The thesis's abbreviations as SymPy expressions: c1, s12, ε1 (epsilon1), ω1 …"""
    names = {s.name: s for s in model.parameters + model.q + model.qd + model.qdd}
    names.update({s.name: s for s, _ in model.values})
    t1, t2 = model.q
    names.update(c1=sp.cos(t1), s1=sp.sin(t1), c2=sp.cos(t2), s2=sp.sin(t2),
                 c12=sp.cos(t1 + t2), s12=sp.sin(t1 + t2))
    return names


# Thesis 3.2.1 (Newton–Euler) and 3.2.2 (Lagrange) print the same τ1, τ2.
THESIS_TAU1 = ("(epsilon1 + epsilon2)*(Izz2 + m2*a2**2 + m2*a2*L1*c2) + epsilon1*(Izz1 + m1*a1**2 + m2*a2*L1*c2"
               " + m2*L1**2) - m2*a2*L1*s2*(2*omega1*omega2 + omega2**2) + m2*g*(a2*c12 + L1*c1) + m1*a1*g*c1")
THESIS_TAU2 = "(epsilon1 + epsilon2)*(Izz2 + m2*a2**2) + m2*a2*L1*(c2*epsilon1 + s2*omega1**2) + m2*a2*g*c12"
THESIS_FORCES = {
    "f1x": "-(epsilon1 + epsilon2)*m2*a2*s2 + m2*g*s1 - m2*a2*c2*(omega1 + omega2)**2"
           " - (m2*L1 + m1*a1)*omega1**2 + m1*g*s1",
    "f1y": "(epsilon1 + epsilon2)*m2*a2*c2 + (m2*L1 + m1*a1)*epsilon1 + m2*g*c1"
           " - m2*a2*s2*(omega1 + omega2)**2 + m1*g*c1",
    "f2x": "m2*(L1*s2*epsilon1 + g*s12) - m2*a2*(omega1 + omega2)**2",
    "f2y": "m2*a2*(epsilon1 + epsilon2) + m2*L1*(c2*epsilon1 + s2*omega1**2) + m2*g*c12",
}


@pytest.fixture(scope="module")
def planar():
    m = load("thesis_planar2")
    return m, rnea(m), lagrange(m)


def test_planar_newton_euler_equals_lagrange_exactly(planar):
    m, ne, lg = planar
    assert trig_equal(ne.tau, lg.tau)
    assert trig_equal(dyn.mass_matrix(m), lg.M)
    assert trig_equal(dyn.coriolis_matrix(m), lg.C)
    assert trig_equal(dyn.gravity_vector(m), lg.G)


def test_planar_tau_is_the_printed_tau(planar):
    m, ne, _ = planar
    names = thesis_names(m)
    assert trig_equal(ne.tau[0], parse_expression(THESIS_TAU1, names))
    assert trig_equal(ne.tau[1], parse_expression(THESIS_TAU2, names))


def test_planar_joint_forces_and_the_f2x_misprint(planar):
    """f1x, f1y, f2y are as printed; the printed f2x misses −m2 L1 c2 ω1².

    Who is right is settled independently: m2 (a_G2 − g) from differentiating
    the position of the centre of mass twice, written in frame 2.
    """
    m, ne, _ = planar
    names = thesis_names(m)
    F1, F2 = ne.F
    ours = {"f1x": F1[3], "f1y": F1[4], "f2x": F2[3], "f2y": F2[4]}
    for label in ("f1x", "f1y", "f2y"):
        assert trig_equal(ours[label], parse_expression(THESIS_FORCES[label], names)), label
    missing = -names["m2"] * names["L1"] * names["c2"] * names["omega1"] ** 2
    assert not trig_equal(ours["f2x"], parse_expression(THESIS_FORCES["f2x"], names))
    assert trig_equal(ours["f2x"], parse_expression(THESIS_FORCES["f2x"], names) + missing)
    # Independent: Newton's law for link 2 (no wrench beyond it).
    t = sp.Symbol("t", real=True)
    q_t = [sp.Function(f"q{i}", real=True)(t) for i in (1, 2)]
    T02 = kin.frames(m)[1].xreplace(dict(zip(m.q, q_t)))
    a2 = names["a2"]
    p_G2 = (T02 * sp.Matrix([a2, 0, 0, 1]))[:3, 0]
    acc = p_G2.diff(t, 2)
    back = {}
    for qi, qf, wi, ei in zip(m.q, q_t, m.qd, m.qdd):
        back.update({qf.diff(t, 2): ei, qf.diff(t): wi})
    acc = acc.xreplace(back).xreplace(dict(zip(q_t, m.q)))
    R02 = kin.frames(m)[1][:3, :3]
    f2 = names["m2"] * R02.T * (acc - sp.Matrix(m.gravity))
    assert trig_equal(f2, F2[3:, 0])


def test_planar_moments_tau_and_joint_moment(planar):
    """The moment parts of F_i about z are τ_i, and the in-plane force on z is 0."""
    _, ne, _ = planar
    for F, tau in zip(ne.F, ne.tau):
        assert sp.expand(F[2] - tau) == 0
        assert sp.expand(F[5]) == 0


# -- properties, proved exactly ---------------------------------------------------
def _properties_hold(model):
    M = dyn.mass_matrix(model)
    C = dyn.coriolis_matrix(model)
    G = dyn.gravity_vector(model)
    lg = lagrange(model)
    q, qd, qdd = model.q, sp.Matrix(model.qd), sp.Matrix(model.qdd)
    both = dyn.mass_matrix(model, both_triangles=True)
    assert trig_equal(both, both.T), "the recursion's M is not symmetric"
    assert trig_equal(M, both), "the lower triangle is not the recursion's M"
    Mdot = sum((M.diff(qk) * qdk for qk, qdk in zip(q, qd)), sp.zeros(model.dof))
    assert trig_is_zero((Mdot - 2 * C) + (Mdot - 2 * C).T), "Ṁ − 2C is not skew-symmetric"
    tau = dyn.tau(model)
    assert trig_equal(tau, M * qdd + C * qd + G), "τ ≠ M q̈ + C q̇ + G"
    at_rest = {**{v: 0 for v in model.qd}, **{a: 0 for a in model.qdd}}
    assert trig_equal(tau.xreplace(at_rest), G), "τ(q, 0, 0) ≠ G(q)"
    assert trig_equal(G, sp.Matrix([sp.diff(lg.U, qk) for qk in q])), "G ≠ ∂U/∂q"
    E = lg.T + lg.U
    dE = sum((sp.diff(E, qk) * qdk + sp.diff(E, qdk) * qddk for qk, qdk, qddk in zip(q, qd, qdd)),
             sp.Integer(0))
    assert trig_equal((tau.T * qd)[0], dE), "power τ·q̇ ≠ dE/dt"
    assert trig_equal(tau, lg.tau), "Newton–Euler ≠ Lagrange"


@pytest.mark.parametrize("model_id", ["thesis_planar2", "siciliano_planar2"])
def test_structural_properties_exact(model_id):
    _properties_hold(load(model_id))


AXES = [(1, 0, 0), (0, 1, 0), (0, 0, 1), ("3/5", "4/5", 0), ("2/3", "1/3", "2/3")]
joint3 = st.fixed_dictionaries({
    "type": st.sampled_from(["revolute", "prismatic"]),
    "axis": st.sampled_from(AXES),
    "xyz": st.lists(st.integers(-2, 2), min_size=3, max_size=3),
    "rpy": st.sampled_from(["[0, 0, 0]", '["pi/2", 0, 0]', '[0, "pi/2", "pi"]']),
    "mass": st.integers(1, 5),
    "com": st.lists(st.integers(-2, 2), min_size=3, max_size=3),
    "moments": st.tuples(st.integers(1, 3), st.integers(1, 3)),
    "motor": st.booleans(),
})


def chain_text(joints):
    lines = ['id = "random3"']
    for i, j in enumerate(joints):
        a, b = j["moments"]
        axis = ", ".join(f'"{x}"' for x in j["axis"])
        com = ", ".join(f'"{c}/4"' for c in j["com"])
        lines += ["[[joints]]", f'name = "j{i}"', f'type = "{j["type"]}"',
                  f'local = {{ axis = [{axis}], xyz = {j["xyz"]}, rpy = {j["rpy"]} }}',
                  f'link = {{ mass = {j["mass"]}, com = [{com}], '
                  f'inertia = {{ ixx = {a + b}, iyy = {a + b + 1}, izz = {a + b}, ixy = "1/2" }} }}']
        if j["motor"]:
            lines.append('motor = { gear_ratio = 30, rotor_inertia = "1/100", mass = 1 }')
    return "\n".join(lines) + "\n"


# Symbolic proofs are too slow to shrink a failure: report it as generated.
@settings(max_examples=3, deadline=None, suppress_health_check=[HealthCheck.too_slow],
          phases=[Phase.explicit, Phase.reuse, Phase.generate])
@pytest.mark.slow
@given(st.lists(joint3, min_size=3, max_size=3))
def test_random_3dof_chains_newton_euler_equals_lagrange_exactly(joints):
    model = load_model_text(chain_text(joints))
    lg = lagrange(model)
    assert trig_equal(dyn.tau(model), lg.tau)
    assert trig_equal(dyn.coriolis_matrix(model), lg.C)


def test_program_inlines_to_the_closed_form(planar):
    m, ne, _ = planar
    P = Program()
    recorded = rnea(m, program=P).tau
    assert len(P.assignments) > 0
    assert trig_equal(P.inline(recorded), ne.tau)


def test_external_wrench_adds_jacobian_transpose_times_force():
    """τ(f_ext) − τ(0) = Jᵀ f for a force f at the tool point (virtual work)."""
    m = load("thesis_planar2")
    fx, fy = sp.symbols("fx fy", real=True)
    T = kin.fk(m)
    R = T[:3, :3]
    f_tool = R.T * sp.Matrix([fx, fy, 0])  # the force, given in the tool frame
    wrench = sp.Matrix([0, 0, 0, *f_tool])
    d = rnea(m, f_ext=wrench).tau - rnea(m).tau
    p = T[:3, 3]
    J = p.jacobian(m.q)
    assert trig_equal(d, J.T * sp.Matrix([fx, fy, 0]))


# -- Siciliano's arm -------------------------------------------------------------
def test_siciliano_without_motors_is_the_thesis_tau_at_those_values():
    m = load("siciliano_planar2")
    names = thesis_names(m)
    values = m.value_map()
    tau = dyn.tau(m, motors=False).xreplace(values)
    assert trig_equal(tau[0], parse_expression(THESIS_TAU1, names).xreplace(values))
    assert trig_equal(tau[1], parse_expression(THESIS_TAU2, names).xreplace(values))


def test_siciliano_with_motors_is_the_book_model():
    """Siciliano et al. 2009, sec. 7.3.2: B(q) and g(q) of the two-link arm with motors.

    Book notation: a_i link lengths, l_i centre-of-mass distances, m_li, I_li,
    m_mi, I_mi, k_ri; here a1 = L1, l_i = a_i.
    """
    m = load("siciliano_planar2")
    v = {s.name: val for s, val in m.values}
    c2 = sp.cos(m.q[1])
    a1, l1, l2 = v["L1"], v["a1"], v["a2"]
    b11 = (v["Izz1"] + v["m1"] * l1**2 + v["kr1"] ** 2 * v["Im1"] + v["Izz2"]
           + v["m2"] * (a1**2 + l2**2 + 2 * a1 * l2 * c2) + v["Im2"] + v["mm2"] * a1**2)
    b12 = v["Izz2"] + v["m2"] * (l2**2 + a1 * l2 * c2) + v["kr2"] * v["Im2"]
    b22 = v["Izz2"] + v["m2"] * l2**2 + v["kr2"] ** 2 * v["Im2"]
    c1, c12 = sp.cos(m.q[0]), sp.cos(m.q[0] + m.q[1])
    g1 = (v["m1"] * l1 + v["mm2"] * a1 + v["m2"] * a1) * v["g"] * c1 + v["m2"] * l2 * v["g"] * c12
    g2 = v["m2"] * l2 * v["g"] * c12
    values = m.value_map()
    assert trig_equal(dyn.mass_matrix(m).xreplace(values), sp.Matrix([[b11, b12], [b12, b22]]))
    assert trig_equal(dyn.gravity_vector(m).xreplace(values), sp.Matrix([g1, g2]))
    # And the motors change only B and nothing else of the link model.
    diff = (dyn.tau(m) - dyn.tau(m, motors=False)).xreplace(values)
    e1, e2 = m.qdd
    motor_only = sp.Matrix([(v["kr1"] ** 2 * v["Im1"] + v["Im2"] + v["mm2"] * a1**2) * e1 + v["kr2"] * v["Im2"] * e2
                            + v["mm2"] * a1 * v["g"] * c1,
                            v["kr2"] * v["Im2"] * e1 + v["kr2"] ** 2 * v["Im2"] * e2])
    assert trig_equal(diff, motor_only)


# -- 6- and 7-DOF chains, numerically, against an AD Lagrangian -------------------
def _random_chain_text(rng, n):
    axes = ["[1, 0, 0]", "[0, 1, 0]", "[0, 0, 1]", '["3/5", "4/5", 0]', '["2/3", "-1/3", "2/3"]']
    angles = ['"pi/2"', '"-pi/2"', '"pi/3"', "0"]
    lines = [f'id = "random{n}"']
    for i in range(n):
        sx, sy, sz = rng.uniform(0.1, 0.6, 3)
        mass = rng.uniform(0.5, 5)
        ixx, iyy, izz = mass * (sy**2 + sz**2) / 12, mass * (sx**2 + sz**2) / 12, mass * (sx**2 + sy**2) / 12
        xyz = ", ".join(f"{x:.3f}" for x in rng.uniform(-0.5, 0.5, 3))
        com = ", ".join(f"{x:.3f}" for x in rng.uniform(-0.2, 0.2, 3))
        rpy = ", ".join(rng.choice(angles) for _ in range(3))
        lines += ["[[joints]]", f'name = "j{i}"',
                  f'type = "{"prismatic" if rng.uniform() < 0.25 else "revolute"}"',
                  f"local = {{ axis = {rng.choice(axes)}, xyz = [{xyz}], rpy = [{rpy}] }}",
                  f"link = {{ mass = {mass:.4f}, com = [{com}], inertia = {{ ixx = {ixx:.6f}, iyy = {iyy:.6f}, "
                  f"izz = {izz:.6f} }} }}"]
        if rng.uniform() < 0.3:
            lines.append('motor = { gear_ratio = 50, rotor_inertia = 0.0002, mass = 0.3 }')
    return "\n".join(lines) + "\n"


@pytest.mark.parametrize("n, seed", [(6, 1), (7, 2)])
def test_newton_euler_equals_ad_lagrangian_numerically(n, seed):
    rng = np.random.default_rng(seed)
    model = load_model_text(_random_chain_text(rng, n))
    P = Program()
    ours = lambdify(P, [model.q, model.qd, model.qdd], dyn.tau(model, program=P))
    reference = lagrange_casadi(model)
    worst = 0.0
    for _ in range(100):
        q, qd, qdd = rng.uniform(-np.pi, np.pi, n), rng.uniform(-2, 2, n), rng.uniform(-3, 3, n)
        a = np.asarray(ours(q, qd, qdd), float).ravel()
        b = np.asarray(reference(q, qd, qdd)).ravel()
        worst = max(worst, rel_err(a, b))
    assert worst < 1e-9, worst


def test_puma560_properties_numerically():
    m = numeric(load("puma560"))
    P = Program()
    M = lambdify(P, [m.q], dyn.mass_matrix(m, program=P))
    C = lambdify(P, [m.q, m.qd], dyn.coriolis_matrix(m, program=P))
    G = lambdify(P, [m.q], dyn.gravity_vector(m, program=P))
    tau = lambdify(P, [m.q, m.qd, m.qdd], dyn.tau(m, program=P))
    reference = lagrange_casadi(m)
    rng = np.random.default_rng(7)
    for _ in range(100):
        q, qd, qdd = rng.uniform(-np.pi, np.pi, 6), rng.uniform(-2, 2, 6), rng.uniform(-3, 3, 6)
        Mq = np.asarray(M(q), float)
        assert np.allclose(Mq, Mq.T, atol=1e-12)
        assert np.linalg.eigvalsh(Mq).min() > 0
        Mdot = directional_derivative(M, q, qd, h=1e-6)
        N = Mdot - 2 * np.asarray(C(q, qd), float)
        assert np.max(np.abs(N + N.T)) < 1e-7
        t = np.asarray(tau(q, qd, qdd), float).ravel()
        assert rel_err(t, Mq @ qdd + np.asarray(C(q, qd), float) @ qd + np.asarray(G(q), float).ravel()) < 1e-12
        assert rel_err(t, np.asarray(reference(q, qd, qdd)).ravel()) < 1e-9
