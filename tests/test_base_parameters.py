"""Base parameters and the base regressor: τ = Y π = Y_b β.

Proved symbolically for the planar arms (the grouping holds for every π, and
with the model's own data Y_b β is τ); for the PUMA 560 and a chain with a
slider and motors, checked at random states.  The count is compared with the
numeric rank of stacked regressors — ours and Pinocchio's, an independent
implementation — and with the 36 published for the standard-DH PUMA 560.
"""

import json
from pathlib import Path

import numpy as np
import pytest
import sympy as sp

from derive import dynamics as dyn
from derive.algebra.program import Program, lambdify
from derive.algebra.trig import trig_equal
from derive.dynamics.base_parameters import base_parameters, base_regressor
from derive.dynamics.regressor import parametrised, regressor
from derive.models.loader import load, load_model_text
from derive.models.model import numeric
from derive.reports.base_parameters import formula_text, markdown
from reference.chains import RPR, random_dh_chain, random_local_chain
from reference.pinocchio import pinocchio_model
from reference.rnea import rnea_np
from reference.serial_chain import num_chain

ROOT = Path(__file__).resolve().parents[1]


def _model(which):
    return load_model_text(RPR, "<rpr>") if which == "rpr" else numeric(load(which))


@pytest.fixture(scope="module")
def puma(shipped):
    """The numeric PUMA 560 and its base parameters, found once for the tests that read them."""
    model = shipped("puma560", numbers=True)
    return model, base_parameters(model)


def _svd_rank(W) -> int:
    """Numeric rank, columns scaled to unit norm; columns at rounding level (1e-12 of the largest) are zero."""
    norms = np.linalg.norm(W, axis=0)
    keep = norms > 1e-12 * norms.max()
    s = np.linalg.svd(W[:, keep] / norms[keep], compute_uv=False)
    return int(np.sum(s > 1e-9 * s[0]))


@pytest.mark.parametrize("model_id", ["thesis_planar2", "siciliano_planar2"])
def test_grouping_is_an_identity_and_base_regressor_gives_tau(model_id):
    model = numeric(load(model_id))
    Y, pi = regressor(model)
    Yb, bp = base_regressor(model)
    # for every value of π: Y π = Y_b β(π)
    assert trig_equal(Y * sp.Matrix(pi), Yb * sp.Matrix(bp.formulas))
    # with the model's own data, Y_b β is the τ of the recursion
    _, _, values = parametrised(model)
    beta = bp.values(values)
    assert trig_equal(Yb * sp.Matrix([beta[b] for b in bp.base]), dyn.tau(model))
    # the retained columns are independent: no nonzero β gives Y_b β ≡ 0 (Y_b has full column rank)
    assert Yb.shape[1] == bp.count and not (Yb.free_symbols & set(pi))


KHALIL_NAMED_LENGTH = """id = "xx"
parameters = ["XX1", "M2"]
gravity = [0, 0, -9.81]
[[joints]]
name = "j1"
type = "revolute"
local = { axis = [0, 0, 1], xyz = [0, 0, 0] }
link = { name = "l1", mass = 2, com = ["XX1", 0, 0], inertia = { ixx = 1, iyy = 1, izz = 1 } }
[[joints]]
name = "j2"
type = "revolute"
local = { axis = [0, 1, 0], xyz = ["XX1", 0, 0] }
link = { name = "l2", mass = "M2", com = [0.3, 0, 0], inertia = { ixx = 1, iyy = 2, izz = 2 } }
"""


def test_a_model_symbol_named_like_a_standard_parameter_stays_apart():
    """A length called XX1 and a mass called M2: π takes XX1_pi, M2_pi, and every identity still holds."""
    model = load_model_text(KHALIL_NAMED_LENGTH, "xx.toml")
    Y, pi = regressor(model)
    assert {"XX1_pi", "M2_pi"} <= {p.name for p in pi} and not set(pi) & set(model.parameters)
    Yb, bp = base_regressor(model)
    assert trig_equal(Y * sp.Matrix(pi), Yb * sp.Matrix(bp.formulas))
    _, _, values = parametrised(model)
    beta = bp.values(values)
    assert trig_equal(Yb * sp.Matrix([beta[b] for b in bp.base]), dyn.tau(model))
    assert "XX1**2*M2_pi" in markdown(model)  # the length squared times link 2's mass, kept apart


def test_thesis_arm_groups_as_in_the_textbooks():
    """The planar 2R arm has 6 base parameters: the second link's mass moves into link 1 at L1
    (Khalil & Dombre's regrouping of M2 into ZZ1 and MX1)."""
    model = numeric(load("thesis_planar2"))
    bp = base_parameters(model)
    L1, M2, ZZ1, MX1 = sp.symbols("L1 M2 ZZ1 MX1", real=True)
    got = dict(zip((b.name for b in bp.base), bp.formulas))
    assert sp.expand(got["ZZR1"] - (ZZ1 + L1 ** 2 * M2)) == 0
    assert sp.expand(got["MXR1"] - (MX1 + L1 * M2)) == 0
    assert [b.name for b in bp.base] == ["ZZR1", "MXR1", "MY1", "ZZ2", "MX2", "MY2"]


@pytest.mark.slow
@pytest.mark.parametrize("which", ["puma560", "rpr"])
def test_base_regressor_at_random_states(which):
    model = _model(which)
    program = Program()
    Yb, bp = base_regressor(model, program)
    Pr = Program()
    Y, pi = regressor(model, Pr)
    _, _, values = parametrised(model)
    args = list(model.q) + list(model.qd) + list(model.qdd)
    fb, fy = lambdify(program, args, Yb), lambdify(Pr, args, Y)
    tau = lambdify(Program(), args, dyn.tau(model))
    beta = bp.values(values)
    b = np.array([float(beta[s]) for s in bp.base])
    grouping = sp.lambdify([pi], list(bp.formulas))
    rng = np.random.default_rng(5)
    worst = 0.0
    for _ in range(100):
        x = rng.uniform(-2, 2, len(args))
        want = np.asarray(tau(*x), float).ravel()
        worst = max(worst, np.max(np.abs(np.asarray(fb(*x), float) @ b - want)) / max(1.0, np.max(np.abs(want))))
        p = rng.normal(size=len(pi))  # any π, physical or not: Y π = Y_b β(π)
        lhs, rhs = np.asarray(fy(*x), float) @ p, np.asarray(fb(*x), float) @ np.asarray(grouping(p), float)
        worst = max(worst, np.max(np.abs(lhs - rhs)) / max(1.0, np.max(np.abs(lhs))))
    assert worst < 1e-10, worst


# Expected counts: the planar 2R arm's 6 (ZZR1, MXR1, MY1, ZZ2, MX2, MY2: Khalil & Dombre's regrouping,
# see test_thesis_arm_groups_as_in_the_textbooks); Siciliano's arm with motors 7, one more for the rotor
# inertia IA2 of motor 2, whose spin q̇1 + kr2 q̇2 no link parameter carries (IA1 groups into ZZR1 with
# kr1²); the PUMA 560's 36, the rank of Pinocchio's regressor (test below).  The PUMA's rank is the long
# variant: its count is checked against Pinocchio's regressor in make test-fast too.
@pytest.mark.parametrize("which, expected", [("thesis_planar2", 6), ("siciliano_planar2", 7),
                                             pytest.param("puma560", 36, marks=pytest.mark.slow), ("rpr", None)])
def test_count_is_the_rank_of_a_stacked_regressor(which, expected):
    model = _model(which)
    bp = base_parameters(model)
    program = Program()
    Y, pi = regressor(model, program)
    args = list(model.q) + list(model.qd) + list(model.qdd)
    used = set().union(Y.free_symbols, *(e.free_symbols for _, e in program.assignments))
    free = sorted(used - set(args) - {s for s, _ in program.assignments}, key=str)
    f = lambdify(program, args + free, Y)
    rng = np.random.default_rng(6)
    geometry = rng.uniform(0.5, 1.5, len(free))  # L1, g of the thesis arm: generic values
    W = np.vstack([np.asarray(f(*rng.uniform(-np.pi, np.pi, len(args)), *geometry), float) for _ in range(200)])
    assert _svd_rank(W) == bp.count
    assert _svd_rank(W[:, list(bp.columns)]) == bp.count  # Y_b: full column rank
    if expected is not None:
        assert bp.count == expected


def test_puma_count_matches_pinocchio_regressor_rank(puma):
    """Pinocchio's computeJointTorqueRegressor, stacked at 200 states: its rank is our count (36)."""
    pin = pytest.importorskip("pinocchio")
    model, bp = puma
    pm = pinocchio_model(model)
    data = pm.createData()
    rng = np.random.default_rng(7)
    W = np.vstack([pin.computeJointTorqueRegressor(pm, data, *(rng.uniform(-np.pi, np.pi, 6) for _ in range(3)))
                   for _ in range(200)])
    assert _svd_rank(W) == bp.count == 36


@pytest.mark.slow
@pytest.mark.parametrize("which", ["siciliano_planar2", "puma560"])
def test_numeric_route_agrees_with_the_exact_one(which):
    """Models with irrational constants take the floating-point route: on models that have both,
    the same columns, zero columns and coefficients (to 1e-9)."""
    model = _model(which)
    exact, approx = base_parameters(model), base_parameters(model, method="numeric")
    assert exact.exact and not approx.exact
    assert exact.columns == approx.columns and exact.unidentifiable == approx.unidentifiable
    for te, ta in zip(exact.terms, approx.terms):
        assert [p for p, _ in te] == [p for p, _ in ta]
        assert all(abs(float(ce) - float(ca)) <= 1e-9 * max(1.0, abs(float(ce))) for (_, ce), (_, ca) in zip(te, ta))


def test_urdf_with_rpy_takes_the_numeric_route(tmp_path):
    from derive.models.urdf import load_urdf

    urdf = """<robot name="r"><link name="b"/>
      <link name="l1"><inertial><mass value="1.5"/><origin xyz="0.1 0.02 0"/>
        <inertia ixx="0.02" iyy="0.03" izz="0.04" ixy="0" ixz="0" iyz="0"/></inertial></link>
      <link name="l2"><inertial><mass value="0.7"/><origin xyz="0.2 0 0.01"/>
        <inertia ixx="0.01" iyy="0.012" izz="0.015" ixy="0" ixz="0" iyz="0"/></inertial></link>
      <joint name="j1" type="revolute"><parent link="b"/><child link="l1"/><axis xyz="0 0 1"/>
        <limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
      <joint name="j2" type="revolute"><parent link="l1"/><child link="l2"/><axis xyz="0 0 1"/>
        <origin xyz="0.3 0 0" rpy="0.3 0 0"/><limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
    </robot>"""
    (tmp_path / "r.urdf").write_text(urdf)
    model = numeric(load_urdf(tmp_path / "r.urdf").model)
    bp = base_parameters(model)
    assert not bp.exact
    program = Program()
    Y, _ = regressor(model, program)
    args = list(model.q) + list(model.qd) + list(model.qdd)
    f = lambdify(program, args, Y)
    rng = np.random.default_rng(8)
    W = np.vstack([np.asarray(f(*rng.uniform(-np.pi, np.pi, 6)), float) for _ in range(100)])
    assert _svd_rank(W) == bp.count
    with pytest.raises(ValueError):
        base_parameters(model, method="exact")


def test_formula_text_and_report(puma):
    model, bp = puma
    text = {b.name: formula_text(bp, k) for k, b in enumerate(bp.base)}
    # a2 = 0.4318 m (the PUMA's DH table, derive/models/puma560.toml: Corke & Armstrong-Hélouvry 1994)
    # moves M3..M6 into link 2 at a2: coefficient a2² = 0.18645124, exact decimals
    assert text["MXR2"] == "MX2 + 0.4318*M3 + 0.4318*M4 + 0.4318*M5 + 0.4318*M6"
    assert "0.18645124*M3" in text["ZZR2"]
    md = markdown(model, bp)
    assert "36 base parameters of the 60 standard parameters" in md


def test_generated_base_parameters_files():
    md = (ROOT / "generated" / "thesis_planar2" / "base_parameters.md").read_text()
    # β in the thesis's own notation (3.2: I_zz1, m1, a1, L1)
    assert "| ZZR1 | Izz1 + L1**2*m2 + a1**2*m1 |" in md
    assert "| MXR1 | L1*m2 + a1*m1 |" in md
    assert "I_{zz1}" in md and "tau2 = " in md
    for model_id in ("siciliano_planar2", "puma560"):
        assert (ROOT / "generated" / model_id / "base_parameters.md").exists()


def test_emitted_identification_functions_are_in_the_manifest():
    manifest = {e["name"]: e for e in json.loads((ROOT / "generated" / "manifest.json").read_text())["functions"]}
    for model_id, n, nb in (("thesis_planar2", 2, 6), ("siciliano_planar2", 2, 7), ("puma560", 6, 36)):
        e = manifest[f"{model_id}_base_regressor"]
        assert e["quantity"] == "base_regressor" and e["outputs"] == [{"name": "Yb", "shape": [n, nb]}]
        assert [i["name"] for i in e["inputs"]][:3] == ["q", "qd", "qdd"]
        for quantity in ("dtau_dq", "dtau_dqd"):
            e = manifest[f"{model_id}_{quantity}"]
            assert e["quantity"] == quantity and e["outputs"] == [{"name": quantity, "shape": [n, n]}]
            assert [i["name"] for i in e["inputs"]][:3] == ["q", "qd", "qdd"]
        e = manifest[f"{model_id}_jacobian_dot"]
        assert e["quantity"] == "jacobian_dot" and e["outputs"] == [{"name": "Jdot", "shape": [6, n]}]
        assert [i["name"] for i in e["inputs"]][:2] == ["q", "qd"]


KHALIL_3R = """
id = "khalil_3r"
title = "3R arm in Khalil's modified DH, symbolic lengths"
parameters = ["a2", "d2", "a3", "d3"]
[dh_table]
convention = "modified"
columns = ["alpha", "a", "d", "theta"]
rows = [[0, 0, 0, 0], ["pi/2", "a2", "d2", 0], ["-pi/2", "a3", "d3", 0]]
"""


def _khalil_rule(pi_of, j, alpha, a, d):
    """Gautier and Khalil's regrouping of revolute joint j into link j - 1 (Khalil & Dombre,
    *Modeling, Identification and Control of Robots*, 2002, ch. 12; their d_j, r_j are our a, d):
    {dependent parameter: {parameter it moves into: coefficient}}."""
    S, C = sp.sin(alpha), sp.cos(alpha)
    p = lambda name, k: pi_of[f"{name}{k}"]  # noqa: E731
    i = j - 1
    return {
        p("YY", j): {p("XX", j): -1, p("XX", i): 1, p("YY", i): C ** 2, p("YZ", i): C * S, p("ZZ", i): S ** 2},
        p("MZ", j): {p("XX", i): 2 * d, p("XY", i): a * S, p("XZ", i): -a * C, p("YY", i): 2 * d * C ** 2,
                     p("YZ", i): 2 * d * C * S, p("ZZ", i): 2 * d * S ** 2, p("MY", i): -S, p("MZ", i): C},
        p("M", j): {p("XX", i): d ** 2, p("XY", i): a * d * S, p("XZ", i): -a * d * C,
                    p("YY", i): d ** 2 * C ** 2 + a ** 2, p("YZ", i): d ** 2 * C * S,
                    p("ZZ", i): d ** 2 * S ** 2 + a ** 2, p("MX", i): a, p("MY", i): -d * S, p("MZ", i): d * C,
                    p("M", i): 1},
    }


def test_khalil_regrouping_rules_hold_for_our_regressor():
    """The published symbolic rules, as identities of our regressor's columns for symbolic lengths:
    column(YYj) = −column(XXj) + …, column(MZj), column(Mj) = Σ coefficient · column(link j − 1)."""
    model = numeric(load_model_text(KHALIL_3R, "<khalil_3r>"))
    Y, pi = regressor(model)
    pi_of = {s.name: s for s in pi}
    col = {s: Y[:, k] for k, s in enumerate(pi)}
    a2, d2, a3, d3 = sp.symbols("a2 d2 a3 d3", real=True)
    for j, alpha, a, d in ((2, sp.pi / 2, a2, d2), (3, -sp.pi / 2, a3, d3)):
        for dependent, into in _khalil_rule(pi_of, j, alpha, a, d).items():
            combination = sum((c * col[t] for t, c in into.items()), sp.zeros(Y.rows, 1))
            assert trig_equal(col[dependent], combination), (j, dependent)


def test_last_link_groups_as_khalil():
    """For the last link only XXj is regrouped (XXR3 = XX3 − YY3), and YY3, MZ3, M3 move into link 2
    with the rules' coefficients where link 2's parameter is itself a base parameter."""
    model = numeric(load_model_text(KHALIL_3R, "<khalil_3r>"))
    bp = base_parameters(model)
    got = {b.name: dict(t) for b, t in zip(bp.base, bp.terms)}
    pi_of = {s.name: s for s in bp.pi}
    assert got["XXR3"] == {pi_of["XX3"]: 1, pi_of["YY3"]: -1}
    for name in ("XY3", "XZ3", "YZ3", "ZZ3", "MX3", "MY3"):
        assert got[name] == {pi_of[name]: 1}
    a3, d3 = sp.symbols("a3 d3", real=True)
    rules = _khalil_rule(pi_of, 3, -sp.pi / 2, a3, d3)
    by_column = {bp.pi[c]: dict(t) for c, t in zip(bp.columns, bp.terms)}
    for target in ("XY2", "XZ2", "MX2"):  # link-2 base parameters that only the rules of joint 3 feed
        beta = by_column[pi_of[target]]
        for dependent, into in rules.items():
            want = into.get(pi_of[target], 0)
            assert sp.simplify(beta.get(dependent, 0) - want) == 0, (target, dependent)


# Seeds 2 and 5 are the 4-joint chains: long variants of the 2- and 3-joint ones (both routes, both forms).
@pytest.mark.parametrize("seed", [pytest.param(s, marks=pytest.mark.slow) if s in (2, 5) else s for s in range(8)])
def test_random_chains(seed):
    """Random chains of 2-4 R and P joints, random axes and home rotations (rational ones take the
    exact route, π/3 or π/4 the floating-point one): the count is the rank of 150 stacked
    regressors and Y π = Y_b β(π) for random π at random states."""
    make = random_local_chain if seed % 2 == 0 else random_dh_chain
    model = load_model_text(make(100 + seed, 2 + seed % 3), f"<random {seed}>")
    program = Program()
    Y, pi = regressor(model, program)
    bp = base_parameters(model, derived=(Y, pi, program))
    args = list(model.q) + list(model.qd) + list(model.qdd)
    f = lambdify(program, args, Y)
    grouping = sp.lambdify([pi], list(bp.formulas))
    rng = np.random.default_rng(seed)
    W = np.vstack([np.asarray(f(*rng.uniform(-np.pi, np.pi, len(args))), float) for _ in range(150)])
    assert _svd_rank(W) == bp.count
    worst = 0.0
    for _ in range(20):
        Yx = np.asarray(f(*rng.uniform(-np.pi, np.pi, len(args))), float)
        p = rng.normal(size=len(pi))
        lhs, rhs = Yx @ p, Yx[:, list(bp.columns)] @ np.asarray(grouping(p), float)
        worst = max(worst, np.max(np.abs(lhs - rhs)) / max(1.0, np.max(np.abs(lhs))))
    assert worst < 1e-9, (worst, bp.exact)


def test_identification_recovers_the_base_parameters(puma):
    """What the base regressor is for: torques of the PUMA 560 at 300 random states, from the
    independent numpy recursion, identify β by least squares through Y_b — exactly without noise,
    and within the noise's statistics with 1 % torque noise (the standard parameters could not be:
    the full Y has rank 36 of 60)."""
    model, found = puma
    program = Program()
    Yb, bp = base_regressor(model, program, bp=found)
    args = list(model.q) + list(model.qd) + list(model.qdd)
    f = lambdify(program, args, Yb)
    ch = num_chain(model)
    _, _, values = parametrised(model)
    truth = bp.values(values)
    beta = np.array([float(truth[b]) for b in bp.base])
    rng = np.random.default_rng(31)
    rows, taus = [], []
    for _ in range(300):
        x = rng.uniform(-np.pi, np.pi, len(args))
        rows.append(np.asarray(f(*x), float))
        taus.append(rnea_np(ch, x[:6], x[6:12], x[12:]))
    W, t = np.vstack(rows), np.concatenate(taus)
    exact, *_ = np.linalg.lstsq(W, t, rcond=None)
    assert np.max(np.abs(exact - beta)) < 1e-9 * max(1.0, np.max(np.abs(beta)))
    sigma = 0.01 * np.abs(t).mean()
    noisy, *_ = np.linalg.lstsq(W, t + rng.normal(0, sigma, t.shape), rcond=None)
    # the estimate's standard deviations from the normal equations: no component beyond 5 of them
    std = sigma * np.sqrt(np.diag(np.linalg.inv(W.T @ W)))
    assert np.all(np.abs(noisy - beta) < 5 * std)
