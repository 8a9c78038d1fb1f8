"""Property-based tests over random serial chains (hypothesis): 2–7 joints, random axes
(aligned and not), offsets, home rotations, revolute and prismatic joints, random
physical inertias.

For every chain, at a random state, with our derivation code evaluated at that
state (the same functions that build the symbolic formulas), against the
independent numpy references of tests/reference/:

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
from derive.dynamics.chain import Chain
from derive.dynamics.newton_euler import CLASSICAL, newton_euler
from derive.models.loader import load_model_text
from reference.compare import rel_err
from reference.crba import crba_np
from reference.fk import fk_np
from reference.lagrange import lagrange_np
from reference.rnea import rnea_np
from reference.serial_chain import num_chain, to_float
from reference.strategies import ANGLES, TENTHS, chain_text, chains, floated, state, states

PROPS = settings(max_examples=200, deadline=None, suppress_health_check=[HealthCheck.too_slow])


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
    q, _, _ = states(seed, model.dof)
    at = floated(model, {s: sp.Float(v, 17) for s, v in zip(model.q, q)})
    want = fk_np(num_chain(model), q)[0][-1]
    Kl = to_float(kin.Kl(at))
    assert rel_err(Kl, want) < 1e-12
    assert rel_err(to_float(kin.Ke(at)) @ to_float(kin.home_pose(at)), want) < 1e-12
    assert rel_err(to_float(kin.poe_space(at)), want) < 1e-12
    assert rel_err(to_float(kin.poe_local(at)), want) < 1e-12
    point = np.array([0.3, -0.2, 0.1])
    p, quat = kin.Kq(at, tuple(sp.Float(x) for x in point))
    assert rel_err(to_float(p).ravel(), want[:3, :3] @ point + want[:3, 3]) < 1e-12
    assert rel_err(_quat_matrix(to_float(quat).ravel()), want[:3, :3]) < 1e-12


dh_joint = st.fixed_dictionaries({
    "type": st.sampled_from(["revolute", "revolute", "prismatic"]),
    "a": TENTHS, "d": TENTHS, "alpha": st.sampled_from(ANGLES), "theta": st.sampled_from(ANGLES),
})


# The long variant of tests/test_random_chains.py's DH cases (DH ≡ local form symbolically, DH ≡ numpy FK),
# which make test-fast runs; here 100 tables of up to 7 joints, evaluated through the derivation code.
@pytest.mark.slow
@settings(max_examples=100, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.lists(dh_joint, min_size=2, max_size=7), st.sampled_from(["standard", "modified"]), state)
def test_dh_tables_agree_with_the_local_chain_and_numpy(joints, convention, seed):
    lines = ['id = "random_dh"']
    for i, j in enumerate(joints):
        lines += ["[[joints]]", f'name = "j{i}"', f'type = "{j["type"]}"',
                  f'dh = {{ convention = "{convention}", a = "{j["a"]}", alpha = "{j["alpha"]}", '
                  f'd = "{j["d"]}", theta = "{j["theta"]}" }}']
    model = load_model_text("\n".join(lines) + "\n", "<random dh>")
    q, _, _ = states(seed, model.dof)
    at = floated(model, {s: sp.Float(v, 17) for s, v in zip(model.q, q)})
    dh = to_float(kin.dh_fk(at))
    assert rel_err(dh, to_float(kin.fk(at))) < 1e-12
    assert rel_err(dh, fk_np(num_chain(model), q)[1]) < 1e-12


@pytest.mark.slow
@PROPS
@given(chains, state)
def test_dynamics_properties(joints, seed):
    model = load_model_text(chain_text(joints), "<random>")
    n = model.dof
    q, qd, qdd = states(seed, n)
    ch = num_chain(model)
    model = floated(model, {})
    chain = Chain.of(model, [sp.Float(v, 17) for v in q])
    F = lambda xs: [sp.Float(v, 17) for v in xs]  # noqa: E731
    tau = to_float(newton_euler(chain, F(qd), F(qdd), arrangement=CLASSICAL).tau).ravel()
    want = rnea_np(ch, q, qd, qdd)
    assert rel_err(tau, want) < 1e-11
    assert rel_err(to_float(newton_euler(chain, F(qd), F(qdd)).tau).ravel(), want) < 1e-11
    assert rel_err(tau, lagrange_np(ch, q, qd, qdd)) < 1e-6
    M = to_float(mass_matrix(model, q=F(q), both_triangles=True))
    assert np.allclose(M, M.T, rtol=0, atol=1e-12 * max(1.0, np.abs(M).max()))
    assert np.linalg.eigvalsh((M + M.T) / 2).min() > 0
    assert rel_err(M, crba_np(ch, q)) < 1e-11
