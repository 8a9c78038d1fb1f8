"""Property-based tests over random serial chains (hypothesis): 2–7 joints, random axes
(aligned and not), offsets, home rotations, revolute and prismatic joints, random
physical inertias.

For every chain, at a random state, with our derivation code evaluated at that
state (the same functions that build the symbolic formulas), against the
independent numpy implementations of tests/test_dynamics_reference.py:

- Ke · home ≡ Kl ≡ POE (space and local) ≡ Kq (point and quaternion) ≡ numpy FK;
  standard and modified DH tables: DH ≡ Kl ≡ numpy FK;
- Newton–Euler (emitted classical form and the thesis's Ad/ad/ad* form) ≡ numpy RNEA
  ≡ Lagrange (the Euler–Lagrange equations evaluated from the kinetic and potential
  energies, by central differences, in numpy);
- M symmetric positive definite and equal to the numpy CRBA.

Ṁ − 2C skew and the emitted C of random chains are in tests/test_properties_c.py
(a file of its own, so that the two halves run on two cores).
"""

from __future__ import annotations

import numpy as np
import pytest
import sympy as sp
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from derive import kinematics as kin
from derive.dynamics import mass_matrix
from derive.models.loader import load_model_text
from derive.algebra.exact import substitute
from derive.dynamics.chain import Chain
from derive.dynamics.newton_euler import CLASSICAL, newton_euler
from test_dynamics_reference import crba_np, fk_np, num_chain, rnea_np

AXES = [(1, 0, 0), (0, 1, 0), (0, 0, 1), (0, 0, -1), ("3/5", "4/5", 0), (0, "3/5", "-4/5"),
        ("2/3", "1/3", "2/3"), ("-2/7", "3/7", "6/7")]
ANGLES = ["0", "pi/2", "-pi/2", "pi", "pi/3", "-pi/6"]
TENTHS = st.integers(-5, 5).map(lambda k: f"{k}/10")

inertial = st.fixed_dictionaries({
    "mass": st.integers(1, 40).map(lambda k: f"{k}/4"),
    "com": st.lists(TENTHS, min_size=3, max_size=3),
    # principal moments a, b and c within [|a - b|, a + b], small products of inertia
    "ab": st.tuples(st.integers(2, 20), st.integers(2, 20)),
    "c": st.floats(0.05, 0.95),
    "off": st.lists(st.integers(-3, 3), min_size=3, max_size=3),
})
joint = st.fixed_dictionaries({
    "type": st.sampled_from(["revolute", "revolute", "revolute", "prismatic"]),
    "axis": st.sampled_from(AXES),
    "xyz": st.lists(TENTHS, min_size=3, max_size=3),
    "rpy": st.lists(st.sampled_from(ANGLES), min_size=3, max_size=3),
    "link": inertial,
})
chains = st.lists(joint, min_size=2, max_size=7)
state = st.integers(0, 2**32 - 1)
PROPS = settings(max_examples=200, deadline=None, suppress_health_check=[HealthCheck.too_slow])


def _q(xs) -> str:
    return "[" + ", ".join(f'"{x}"' for x in xs) + "]"


def _link_toml(i: int, link: dict) -> str:
    a, b = link["ab"]
    lo, hi = abs(a - b) + 1, a + b - 1
    c = lo + round(link["c"] * (hi - lo))
    ox, oy, oz = (k / 1000 for k in link["off"])
    return (f'link = {{ name = "l{i}", mass = "{link["mass"]}", com = {_q(link["com"])}, inertia = {{ '
            f'ixx = "{a}/100", iyy = "{b}/100", izz = "{c}/100", ixy = {ox}, ixz = {oy}, iyz = {oz} }} }}')


def chain_text(joints, gravity=("0", "0", "-981/100")) -> str:
    lines = ['id = "random"', f"gravity = {_q(gravity)}"]
    for i, j in enumerate(joints):
        lines += ["[[joints]]", f'name = "j{i}"', f'type = "{j["type"]}"',
                  f'local = {{ axis = {_q(j["axis"])}, xyz = {_q(j["xyz"])}, rpy = {_q(j["rpy"])} }}',
                  _link_toml(i, j["link"])]
    return "\n".join(lines) + "\n"


def floated(obj, mapping: dict):
    """``obj`` with ``mapping`` substituted and every constant a 17-digit Float: our derivation
    code evaluated at one state, without exact irrationals (√3, …) piling up."""
    return substitute(obj, mapping, digits=17)


def _states(seed: int, n: int):
    rng = np.random.default_rng(seed)
    return rng.uniform(-np.pi, np.pi, n), rng.uniform(-2, 2, n), rng.uniform(-3, 3, n)


def _f(M) -> np.ndarray:
    return np.array(sp.Matrix(M).evalf(), dtype=float)


def _rel(a, b) -> float:
    a, b = np.asarray(a, float), np.asarray(b, float)
    return float(np.max(np.abs(a - b)) / max(1.0, float(np.max(np.abs(b)))))


def _quat_matrix(qt) -> np.ndarray:
    w, x, y, z = qt
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
                     [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
                     [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)]])


@pytest.mark.slow
@PROPS
@given(chains, state)
def test_every_kinematics_form_agrees_with_numpy(joints, seed):
    model = load_model_text(chain_text(joints), "<random>")
    q, _, _ = _states(seed, model.dof)
    at = floated(model, {s: sp.Float(v, 17) for s, v in zip(model.q, q)})
    want = fk_np(num_chain(model), q)[0][-1]
    Kl = _f(kin.Kl(at))
    assert _rel(Kl, want) < 1e-12
    assert _rel(_f(kin.Ke(at)) @ _f(kin.home_pose(at)), want) < 1e-12
    assert _rel(_f(kin.poe_space(at)), want) < 1e-12
    assert _rel(_f(kin.poe_local(at)), want) < 1e-12
    point = np.array([0.3, -0.2, 0.1])
    p, quat = kin.Kq(at, tuple(sp.Float(x) for x in point))
    assert _rel(_f(p).ravel(), want[:3, :3] @ point + want[:3, 3]) < 1e-12
    assert _rel(_quat_matrix(_f(quat).ravel()), want[:3, :3]) < 1e-12


dh_joint = st.fixed_dictionaries({
    "type": st.sampled_from(["revolute", "revolute", "prismatic"]),
    "a": TENTHS, "d": TENTHS, "alpha": st.sampled_from(ANGLES), "theta": st.sampled_from(ANGLES),
})


@settings(max_examples=100, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.lists(dh_joint, min_size=2, max_size=7), st.sampled_from(["standard", "modified"]), state)
def test_dh_tables_agree_with_the_local_chain_and_numpy(joints, convention, seed):
    lines = ['id = "random_dh"']
    for i, j in enumerate(joints):
        lines += ["[[joints]]", f'name = "j{i}"', f'type = "{j["type"]}"',
                  f'dh = {{ convention = "{convention}", a = "{j["a"]}", alpha = "{j["alpha"]}", '
                  f'd = "{j["d"]}", theta = "{j["theta"]}" }}']
    model = load_model_text("\n".join(lines) + "\n", "<random dh>")
    q, _, _ = _states(seed, model.dof)
    at = floated(model, {s: sp.Float(v, 17) for s, v in zip(model.q, q)})
    dh = _f(kin.dh_fk(at))
    assert _rel(dh, _f(kin.fk(at))) < 1e-12
    assert _rel(dh, fk_np(num_chain(model), q)[1]) < 1e-12


def _lagrange_np(ch, q, qd, qdd, h=1e-5) -> np.ndarray:
    """τ = d/dt ∂T/∂q̇ − ∂T/∂q + ∂U/∂q from T = ½ q̇ᵀ M(q) q̇ and U = −Σ m gᵀ c, by central differences."""
    n = len(q)

    def potential(x):
        frames = fk_np(ch, x)[0]
        return -sum(ch.mass[i] * ch.gravity @ (F[:3, :3] @ (ch.h[i] / ch.mass[i]) + F[:3, 3])
                    for i, F in enumerate(frames))

    M = crba_np(ch, q)
    dM = [(crba_np(ch, q + h * e) - crba_np(ch, q - h * e)) / (2 * h) for e in np.eye(n)]
    Mdot = sum(dMk * qdk for dMk, qdk in zip(dM, qd))
    dT = np.array([0.5 * qd @ dMk @ qd for dMk in dM])
    dU = np.array([(potential(q + h * e) - potential(q - h * e)) / (2 * h) for e in np.eye(n)])
    return M @ qdd + Mdot @ qd - dT + dU


@pytest.mark.slow
@PROPS
@given(chains, state)
def test_dynamics_properties(joints, seed):
    model = load_model_text(chain_text(joints), "<random>")
    n = model.dof
    q, qd, qdd = _states(seed, n)
    ch = num_chain(model)
    model = floated(model, {})
    chain = Chain.of(model, [sp.Float(v, 17) for v in q])
    F = lambda xs: [sp.Float(v, 17) for v in xs]  # noqa: E731
    tau = _f(newton_euler(chain, F(qd), F(qdd), arrangement=CLASSICAL).tau).ravel()
    want = rnea_np(ch, q, qd, qdd)
    assert _rel(tau, want) < 1e-11
    assert _rel(_f(newton_euler(chain, F(qd), F(qdd)).tau).ravel(), want) < 1e-11
    assert _rel(tau, _lagrange_np(ch, q, qd, qdd)) < 1e-6
    M = _f(mass_matrix(model, q=F(q), both_triangles=True))
    assert np.allclose(M, M.T, rtol=0, atol=1e-12 * max(1.0, np.abs(M).max()))
    assert np.linalg.eigvalsh((M + M.T) / 2).min() > 0
    assert _rel(M, crba_np(ch, q)) < 1e-11
