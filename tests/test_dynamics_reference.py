"""Inverse dynamics, mass matrix and gravity torques checked against references.

Our symbolic τ (derive.dynamics / derive.dynamics.newton_euler), M and G are lambdified and
compared at random states with

1. the independent plain-numpy references of tests/reference/, written from the
   textbooks (Luh–Walker–Paul vector recursive Newton–Euler in body frames,
   reference/rnea.py; Featherstone's composite-rigid-body algorithm for M,
   reference/crba.py; G as the gradient of the potential energy through the
   geometric Jacobian, reference/gravity.py), fed only with the float numbers of
   the model description (home poses, axes, joint types, link data, tool,
   gravity; reference/serial_chain.py);
2. Pinocchio, with a ``pinocchio.Model`` built from the same model description
   (joint placements, joint axes, link inertias and gravity of our Model;
   reference/pinocchio.py).

Models: the PUMA 560 (standard DH, link data in DH frames), the Siciliano
two-link arm without motors, and seeded random 6- and 7-DOF chains (mixed
revolute/prismatic, exact unit axes, rational offsets, rpy home rotations,
physical box inertias in rotated axes, random centres of mass, tool frames),
written as TOML text and loaded with ``load_model_text``.

Finally the 60-parameter symbolic PUMA: τ is linear in the ten inertial
parameters of every link and reproduces the numeric τ with the values put back.
"""

from __future__ import annotations

import math
import zlib
from dataclasses import dataclass, field

import numpy as np
import pytest
import sympy as sp

from derive import dynamics
from derive import kinematics
from derive.algebra.program import Program, as_identifiers
from derive.models.loader import load, load_model_text
from derive.models.model import Model, inertial_symbols, numeric, symbolic_inertia
from sympy.printing.numpy import NumPyPrinter
from derive.dynamics.newton_euler import rnea
from reference.chains import random_dh_chain, random_local_chain
from reference.compare import rel_err
from reference.crba import crba_np
from reference.gravity import gravity_np
from reference.pinocchio import needs_pinocchio, pin, pin_mass_matrix, pin_tau_wrench, pinocchio_model
from reference.rnea import rnea_np
from reference.serial_chain import NumChain, num_chain, skew, to_float

TOL = 1e-9
STATES = 100
RESULTS: dict[tuple[str, str, str], float] = {}  # (model, quantity, reference) -> max relative error


def _record(model: str, quantity: str, reference: str, errors: list[float]) -> float:
    worst = max(errors)
    key = (model, quantity, reference)
    RESULTS[key] = max(worst, RESULTS.get(key, 0.0))
    return worst


RANDOM = {"random6a": (random_local_chain, 11, 6), "random7a": (random_local_chain, 13, 7),
          "random7b": (random_local_chain, 14, 7), "random_dh6": (random_dh_chain, 15, 6)}
MODELS = ["puma560", "siciliano_planar2", *RANDOM]
# The two 7-joint chains are long variants of random6a (local form) and random_dh6: make test only.
CASES = [pytest.param(name, marks=pytest.mark.slow) if name in ("random7a", "random7b") else name for name in MODELS]


def model_by_name(name: str) -> Model:
    if name in RANDOM:
        make, seed, dof = RANDOM[name]
        return load_model_text(make(seed, dof), f"<{name}>")
    return numeric(load(name))


def fast_lambdify(args, expr, program: Program | None = None):
    """``sp.lambdify(args, expr, cse=True)``, printed without sorting the terms of every sum
    (``order="none"``: about three times faster to print, same numbers).  With a
    ``program``, its assignments serve as the common subexpressions."""
    printer = NumPyPrinter({"fully_qualified_modules": False, "inline": True, "allow_unknown_functions": True,
                            "user_functions": {}, "order": "none"})
    cse = True if program is None else (lambda exprs: as_identifiers(program, exprs, needed_only=False))
    return sp.lambdify(args, expr, "numpy", printer=printer, cse=cse)


@dataclass
class Case:
    """One model with its derived, lambdified symbolic dynamics and its references."""

    name: str
    model: Model
    ch: NumChain
    tau_f: object  # τ(q, q̇, q̈)
    M_f: object  # M(q)
    G_f: object  # G(q)
    tau_wrench_f: object  # τ(q, 0, 0) from an end-effector wrench, no gravity
    frames_f: object  # [T_01, …, T_0n, T_0,tool](q)
    states: list[tuple[np.ndarray, np.ndarray, np.ndarray]]
    wrenches: list[np.ndarray]
    _pin: object = None
    _cache: dict = field(default_factory=dict)

    def _memo(self, key, compute):
        if key not in self._cache:
            self._cache[key] = compute()
        return self._cache[key]

    # our values at the states, computed once and shared by the numpy and Pinocchio tests
    def tau(self):
        return self._memo("tau", lambda: [np.asarray(self.tau_f(*s), float).ravel() for s in self.states])

    def M(self):
        return self._memo("M", lambda: [np.asarray(self.M_f(s[0]), float) for s in self.states])

    def G(self):
        return self._memo("G", lambda: [np.asarray(self.G_f(s[0]), float).ravel() for s in self.states])

    def tau_wrench(self):
        return self._memo("tw", lambda: [np.asarray(self.tau_wrench_f(s[0], w), float).ravel()
                                         for s, w in zip(self.states, self.wrenches)])

    def frames(self):
        return self._memo("frames", lambda: [[np.asarray(T, float) for T in self.frames_f(s[0])]
                                             for s in self.states])

    def pin(self):
        if self._pin is None:
            self._pin = pinocchio_model(self.model)
        return self._pin


def derive_case(name: str) -> Case:
    """Derive τ, M, G, the wrench torques and the frames of one model and lambdify them.

    PUMA and Siciliano: closed-form expressions, ``sp.lambdify(..., cse=True)``.
    Random chains: their generic geometry (axes such as (3/5, 4/5, 0), rotated
    home frames) makes the closed forms grow exponentially with the number of
    links (SymPy distributes every rational coefficient over the sums: about
    4·10⁵ operations at 4 DOF), so the recursion is recorded as a straight-line
    :class:`~derive.algebra.program.Program` whose assignments are the lambdified
    code's common subexpressions, as :func:`derive.algebra.program.lambdify` does (the
    same recursion, with named intermediates).
    """
    model = model_by_name(name)
    assert not any(e.free_symbols - set(model.q) for j in model.joints for e in
                   (*j.local.home, *j.link.inertia_origin, *j.link.first_moment, j.link.mass)), "not numeric"
    n, q, qd, qdd = model.dof, list(model.q), list(model.qd), list(model.qdd)
    zero = [0] * n
    w = sp.symbols("w_ext0:6", real=True)
    closed = name not in RANDOM

    def derived(make, args):
        if closed:
            return fast_lambdify(args, make(None))
        prog = Program()
        return fast_lambdify(args, make(prog), prog)

    tau = derived(lambda p: dynamics.tau(model, motors=False, program=p), [q, qd, qdd])
    M = derived(lambda p: dynamics.mass_matrix(model, motors=False, program=p), [q])
    G = derived(lambda p: dynamics.gravity_vector(model, motors=False, program=p), [q])
    tw = derived(lambda p: rnea(model, qd=zero, qdd=zero, gravity=(0, 0, 0), f_ext=w, motors=False,
                                program=p).tau, [q, list(w)])
    frames = fast_lambdify([q], [*kinematics.frames(model), kinematics.fk(model)])  # joint frames, tool
    rng = np.random.default_rng(zlib.crc32(name.encode()))
    states = [(rng.uniform(-math.pi, math.pi, n), rng.uniform(-2, 2, n), rng.uniform(-3, 3, n))
              for _ in range(STATES)]
    return Case(name, model, num_chain(model), tau, M, G, tw, frames,
                states, [rng.uniform(-5, 5, 6) for _ in range(STATES)])


@pytest.fixture(scope="module")
def cases():
    cache: dict[str, Case] = {}

    def get(name: str) -> Case:
        if name not in cache:
            cache[name] = derive_case(name)
        return cache[name]

    return get


def _vec_of(x) -> np.ndarray:
    return np.asarray(x, float).ravel()


# =============================================================================
# The reference implementations agree with each other
# =============================================================================

@pytest.mark.parametrize("name", CASES)
def test_numpy_ten_parameters_match_com_and_inertia(cases, name):
    """The ten parameters moved into the joint frame agree with the com/inertia as written."""
    c = cases(name)
    for i, j in enumerate(c.model.joints):
        F = to_float(j.link.frame)
        Rf, pf = F[:3, :3], F[:3, 3]
        m = to_float(j.link.mass)
        com = Rf @ to_float(j.link.com).ravel() + pf
        K = skew(com)
        I_o = Rf @ to_float(j.link.inertia) @ Rf.T - m * K @ K
        assert rel_err(c.ch.h[i], m * com) <= 1e-12
        assert rel_err(c.ch.I_o[i], I_o) <= 1e-12


@pytest.mark.parametrize("name", CASES)
def test_numpy_rnea_crba_and_potential_gradient_agree(cases, name):
    """τ(q, q̇, q̈) − τ(q, q̇, 0) = M_crba q̈ and τ(q, 0, 0) = ∂U/∂q, all in numpy."""
    c = cases(name)
    z = np.zeros(c.model.dof)
    for q, qd, qdd in c.states[:30]:
        lhs = rnea_np(c.ch, q, qd, qdd) - rnea_np(c.ch, q, qd, z)
        assert rel_err(lhs, crba_np(c.ch, q) @ qdd) <= 1e-11
        assert rel_err(rnea_np(c.ch, q, z, z), gravity_np(c.ch, q)) <= 1e-11


# =============================================================================
# Our symbolic dynamics against the numpy reference
# =============================================================================

@pytest.mark.parametrize("name", CASES)
def test_tau_matches_numpy(cases, name):
    c = cases(name)
    errs = [rel_err(t, rnea_np(c.ch, *s)) for t, s in zip(c.tau(), c.states)]
    worst = _record(name, "tau", "numpy", errs)
    assert worst <= TOL, f"{name}: τ differs from numpy RNEA by {worst:.3e}"


@pytest.mark.parametrize("name", CASES)
def test_mass_matrix_matches_numpy_crba(cases, name):
    c = cases(name)
    errs = [rel_err(M, crba_np(c.ch, s[0])) for M, s in zip(c.M(), c.states)]
    worst = _record(name, "M", "numpy", errs)
    assert worst <= TOL, f"{name}: M differs from numpy CRBA by {worst:.3e}"


@pytest.mark.parametrize("name", CASES)
def test_gravity_matches_numpy_potential_gradient(cases, name):
    c = cases(name)
    errs = [rel_err(G, gravity_np(c.ch, s[0])) for G, s in zip(c.G(), c.states)]
    worst = _record(name, "G", "numpy", errs)
    assert worst <= TOL, f"{name}: G differs from numpy ∂U/∂q by {worst:.3e}"


@pytest.mark.parametrize("name", CASES)
def test_end_effector_wrench_matches_numpy(cases, name):
    c = cases(name)
    z = np.zeros(c.model.dof)
    errs = [rel_err(t, rnea_np(c.ch, s[0], z, z, gravity=np.zeros(3), wrench_tool=w))
            for t, s, w in zip(c.tau_wrench(), c.states, c.wrenches)]
    worst = _record(name, "tau(f_ext)", "numpy", errs)
    assert worst <= TOL, f"{name}: end-effector wrench torques differ from numpy by {worst:.3e}"


# =============================================================================
# Our symbolic dynamics against Pinocchio
# =============================================================================

@needs_pinocchio
@pytest.mark.parametrize("name", CASES)
def test_frames_match_pinocchio_forward_kinematics(cases, name):
    c = cases(name)
    pm = c.pin()
    data = pm.createData()
    tool_id = pm.getFrameId("tool")
    errs = []
    for ours, (q, _, _) in zip(c.frames(), c.states):
        pin.forwardKinematics(pm, data, q)
        pin.updateFramePlacements(pm, data)
        for k in range(c.model.dof):
            errs.append(rel_err(ours[k], data.oMi[k + 1].homogeneous))
        errs.append(rel_err(ours[-1], data.oMf[tool_id].homogeneous))
    worst = _record(name, "frames", "pinocchio", errs)
    assert worst <= TOL, f"{name}: joint/tool frames differ from Pinocchio by {worst:.3e}"


@needs_pinocchio
@pytest.mark.parametrize("name", CASES)
def test_tau_matches_pinocchio_rnea(cases, name):
    c = cases(name)
    pm = c.pin()
    data = pm.createData()
    errs = [rel_err(t, pin.rnea(pm, data, *s)) for t, s in zip(c.tau(), c.states)]
    worst = _record(name, "tau", "pinocchio", errs)
    assert worst <= TOL, f"{name}: τ differs from pinocchio.rnea by {worst:.3e}"


@needs_pinocchio
@pytest.mark.parametrize("name", CASES)
def test_mass_matrix_matches_pinocchio_crba(cases, name):
    c = cases(name)
    pm = c.pin()
    data = pm.createData()
    errs = [rel_err(M, pin_mass_matrix(pm, data, s[0])) for M, s in zip(c.M(), c.states)]
    worst = _record(name, "M", "pinocchio", errs)
    assert worst <= TOL, f"{name}: M differs from pinocchio.crba by {worst:.3e}"


@needs_pinocchio
@pytest.mark.parametrize("name", CASES)
def test_gravity_matches_pinocchio(cases, name):
    c = cases(name)
    pm = c.pin()
    data = pm.createData()
    errs = [rel_err(G, pin.computeGeneralizedGravity(pm, data, s[0])) for G, s in zip(c.G(), c.states)]
    worst = _record(name, "G", "pinocchio", errs)
    assert worst <= TOL, f"{name}: G differs from pinocchio.computeGeneralizedGravity by {worst:.3e}"


@needs_pinocchio
@pytest.mark.parametrize("name", CASES)
def test_end_effector_wrench_matches_pinocchio(cases, name):
    c = cases(name)
    pm = c.pin()
    data = pm.createData()
    Rt, pt = c.ch.tool[:3, :3], c.ch.tool[:3, 3]
    errs = []
    for t, (q, _, _), w in zip(c.tau_wrench(), c.states, c.wrenches):
        force = Rt @ w[3:]
        w_n = np.concatenate([Rt @ w[:3] + np.cross(pt, force), force])  # tool frame -> frame n
        errs.append(rel_err(t, pin_tau_wrench(pm, data, q, w_n)))
    worst = _record(name, "tau(f_ext)", "pinocchio", errs)
    assert worst <= TOL, f"{name}: end-effector wrench torques differ from Pinocchio by {worst:.3e}"


# =============================================================================
# The 60-parameter symbolic PUMA
# =============================================================================

def param_degree(expr: sp.Expr, params: frozenset) -> float:
    """Upper bound of the polynomial degree of ``expr`` in ``params`` read off the
    expression DAG (memoised, so shared subexpressions are visited once); ``inf``
    when a parameter sits inside a function, a denominator or a symbolic power."""
    memo: dict[sp.Basic, float] = {}

    def deg(e) -> float:
        hit = memo.get(e)
        if hit is not None:
            return hit
        if e.is_Symbol:
            d = 1.0 if e in params else 0.0
        elif e.is_Atom:
            d = 0.0
        elif e.is_Add:
            d = max(deg(a) for a in e.args)
        elif e.is_Mul:
            d = sum(deg(a) for a in e.args)
        elif e.is_Pow:
            b, x = deg(e.base), deg(e.exp)
            if x > 0:
                d = math.inf
            elif b == 0:
                d = 0.0
            elif e.exp.is_Integer and e.exp > 0:
                d = b * int(e.exp)
            else:
                d = math.inf
        else:  # sin, cos, …: parameter-free arguments only
            d = 0.0 if all(deg(a) == 0 for a in e.args) else math.inf
        memo[e] = d
        return d

    return deg(expr)


def test_param_degree_detects_nonlinearity():
    a, b, x = sp.symbols("a b x", real=True)
    P = frozenset({a, b})
    assert param_degree(3 * a * sp.sin(x) + b * x**2 - sp.cos(x), P) == 1
    assert param_degree(a * b, P) == 2
    assert param_degree(a**2 + b, P) == 2
    assert param_degree(x / a, P) == math.inf
    assert param_degree(sp.sin(a) * x, P) == math.inf
    assert param_degree(x**a, P) == math.inf


@pytest.fixture(scope="module")
def puma_symbolic():
    m = load("puma560")
    syms = inertial_symbols(m)
    s = numeric(symbolic_inertia(m), keep=syms)
    return m, s, syms, dynamics.tau(s)


def test_symbolic_puma_tau_is_linear_in_the_60_parameters(puma_symbolic):
    m, s, syms, tau = puma_symbolic
    assert len(syms) == 60 and set(syms) <= set(s.parameters)
    params = frozenset(syms)
    degrees = [param_degree(e, params) for e in tau]
    assert all(d <= 1 for d in degrees), f"τ is not linear in the inertial parameters: degrees {degrees}"
    # homogeneous: no parameter-free term (gravity too is carried by m and m c)
    at_zero = tau.xreplace({p: 0 for p in syms})
    assert all(sp.expand(e) == 0 for e in at_zero)
    # the free symbols are joint variables and inertial parameters only
    assert set().union(*(e.free_symbols for e in tau)) <= params | set(m.q) | set(m.qd) | set(m.qdd)


def test_symbolic_puma_with_values_is_the_numeric_puma(puma_symbolic, cases):
    m, s, syms, tau = puma_symbolic
    values = dict(s.values)
    assert set(values) == set(syms)
    f = fast_lambdify([list(m.q), list(m.qd), list(m.qdd)], tau.xreplace(values))
    c = cases("puma560")
    errs, errs_np = [], []
    for ours, (q, qd, qdd) in zip(c.tau(), c.states):
        got = _vec_of(f(q, qd, qdd))
        errs.append(rel_err(got, ours))
        errs_np.append(rel_err(got, rnea_np(c.ch, q, qd, qdd)))
    worst = _record("puma560 (60 symbols)", "tau", "numeric τ", errs)
    worst_np = _record("puma560 (60 symbols)", "tau", "numpy", errs_np)
    assert worst <= TOL and worst_np <= TOL, (worst, worst_np)


# =============================================================================
# Summary
# =============================================================================

@needs_pinocchio
def test_report_largest_discrepancies(cases, capsys):
    """Prints the largest relative discrepancies (vs Pinocchio for the PUMA 560 and
    every recorded comparison); the PUMA/Pinocchio numbers are computed here."""
    c = cases("puma560")
    pm = c.pin()
    data = pm.createData()
    worst = {
        "tau": max(rel_err(t, pin.rnea(pm, data, *s)) for t, s in zip(c.tau(), c.states)),
        "M": max(rel_err(M, pin_mass_matrix(pm, data, s[0])) for M, s in zip(c.M(), c.states)),
        "G": max(rel_err(G, pin.computeGeneralizedGravity(pm, data, s[0])) for G, s in zip(c.G(), c.states)),
    }
    lines = ["", "largest relative discrepancy, puma560 vs Pinocchio "
             f"({STATES} states): " + ", ".join(f"{k} {v:.2e}" for k, v in worst.items())]
    for (model, quantity, ref), err in sorted(RESULTS.items()):
        lines.append(f"  {model:22s} {quantity:11s} vs {ref:10s} {err:.2e}")
    with capsys.disabled():
        print("\n".join(lines))
    assert max(worst.values()) <= TOL, worst
