"""Trees on a fixed, free-flyer or planar root: the recursions of derive/dynamics/tree.py proved.

The tree of every test is :data:`BRANCHY`, written here as URDF text: a torso (the root link, with
a fixed head) carrying two branches, a1 (revolute) with the slider a2 and the revolute a3 (a fixed
tip on it) below it, and b1 (continuous, axis (3/5, 0, 4/5)); origins turned by multiples of π/2,
inertias with products, so that every number derive reads is exact.

- **Exact identities** (symbolic, on the free-flyer root): τ(q, v, a) = M(q) a + nle(q, v),
  g(q) = τ(q, 0, 0), M = Mᵀ, and the entries of M between joints on different branches are
  exact zeros that are never computed.  How "exact" is decided: :class:`Quotient`.
- **A chain seen as a tree** (``chain_as_tree``): on a fixed root its τ and M are the chain
  derivations' exactly; on a free root at rest (identity quaternion, zero position, v_root =
  a_root = 0) the joint rows of τ are the chain's τ.
- **LTDL**: ``ltdl_solve`` of random symmetric positive definite matrices with a tree's sparsity
  pattern solves M x = b to 1e-12, as recorded in a program and evaluated in numpy; its pivot
  checks fire on singular matrices (a zero pivot in floating point, a structurally zero one).
- **Numbers against tests/reference/urdf_trees.py** (the URDF text read with ``xml.etree``, poses in
  numpy, velocities by central differences of the poses along q ⊕ v t): ½ vᵀ M v is the kinetic
  energy of the links, J v of every frame its angular velocity and the velocity of its origin,
  the centre of mass is the links', Jcom v is the rate of derive's own centre of mass, and Ag v
  the links' linear and angular momentum (the linear part = total mass · Jcom v).
- **An expected failure** (strict): a generic URDF chain read as a tree should have the chain
  reader's joints; the tree reader's home poses in the root frame grow without bound instead.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
import sympy as sp
from sympy.polys.rings import ring

from derive.algebra.program import Program, lambdify
from derive.dynamics import tree as dt
from derive.dynamics.mass_matrix import mass_matrix as chain_mass_matrix
from derive.dynamics.newton_euler import tau as chain_tau
from derive.kinematics import tree as kt
from derive.models.loader import load, load_model_text
from derive.models.selection import chain_as_tree
from derive.models.tree import load_urdf_tree
from derive.models.urdf import load_urdf
from reference.chains import RPR
from reference.urdf_trees import (ROOT_SIZES, State, UrdfBodies, body_rates, centre_of_mass, centroidal_momentum,
                             humanoid_text, joint_xml, kinetic_energy, link_xml, random_root, urdf_text)

HALF_PI, PI = math.pi / 2, math.pi  # as a program writes them: derive snaps them to pi/2 and pi

BRANCHY = urdf_text("branchy", [
    link_xml("torso", 3, (0.01, 0.02, 0.1), (0.3, 0.01, 0.02, 0.25, 0.03, 0.2), (0, 0, HALF_PI)),
    link_xml("head", 1, (0, 0.01, 0.1), (0.01, 0.001, 0, 0.012, 0.002, 0.009)),
    link_xml("a1", 1.5, (0.1, 0, 0.05), (0.02, 0.001, 0.002, 0.03, 0.003, 0.025)),
    link_xml("a2", 0.5, (0.05, 0.01, 0.03), (0.01, 0.002, 0.001, 0.012, 0.0005, 0.011), (HALF_PI, 0, 0)),
    link_xml("a3", 0.7, (0, 0.04, 0.02), (0.015, 0.001, 0.0015, 0.014, 0.002, 0.013)),
    link_xml("a3_tip", 0.2, (0.02, 0, 0), (0.001, 0.0001, 0, 0.002, 0, 0.0015)),
    link_xml("b1", 1.2, (0.02, 0, -0.1), (0.03, 0.002, 0.001, 0.028, 0.001, 0.02)),
], [
    joint_xml("a1_joint", "revolute", "torso", "a1", (0.1, 0.2, 0.3), (0, 0, HALF_PI), (0, 0, 1)),
    joint_xml("a2_joint", "prismatic", "a1", "a2", (0.2, 0, 0), (HALF_PI, 0, 0), (1, 0, 0)),
    joint_xml("a3_joint", "revolute", "a1", "a3", (0, 0.1, 0), (0, HALF_PI, HALF_PI), (0, 1, 0)),
    joint_xml("a3_tip_joint", "fixed", "a3", "a3_tip", (0.1, 0, 0.05), (PI, 0, 0)),
    joint_xml("b1_joint", "continuous", "torso", "b1", (0, -0.2, 0.3), (-HALF_PI, 0, 0), (0.6, 0, 0.8)),
    joint_xml("head_joint", "fixed", "torso", "head", (0, 0, 0.5), (0, 0, PI)),
])
JOINTS = ("a1_joint", "a2_joint", "a3_joint", "b1_joint")  # Pinocchio's order: depth first, by name
STATES = 5


@pytest.fixture(scope="module")
def branchy_path(tmp_path_factory):
    path = tmp_path_factory.mktemp("trees") / "branchy.urdf"
    path.write_text(BRANCHY)
    return path


def branchy(path, kind: str):
    return load_urdf_tree(path, root_joint=kind).model


# --- exact: Q[sin, cos, quaternion, ...] modulo the unit circles and the unit quaternion -----------


class Quotient:
    """Exact zero tests of the expressions of a model's programs, sound and complete for trig and
    unit quaternions.

    Each sin q_k and cos q_k of a revolute joint becomes a generator s_k, c_k, and every other
    symbol (prismatic q, the root's coordinates, rates, accelerations, parameters) one of its own,
    of the polynomial ring over the rationals; the program is evaluated assignment by assignment in
    that ring (every derivation here is a polynomial in those generators), each value reduced to
    its normal form modulo the ideal I = (s_k² + c_k² − 1 for every k, qw² + qx² + qy² + qz² − 1).
    The leading monomials s_k² and qw² (lex order, s and qw first) are pairwise coprime, so these
    generators are a Gröbner basis and the normal form is unique: it is 0 exactly when the
    polynomial lies in I.  That is the simplest sound test: a polynomial in I vanishes wherever
    s_k = sin q_k, c_k = cos q_k and the quaternion is a unit one; and conversely (complete) a
    polynomial vanishing there reduces to 0, since a remainder r0 + r1·s (degree < 2 in s) that
    vanishes on the whole circle has r0 = r1 = 0.  No simplification heuristics, no numbers.
    τ = M a + nle needs only the unit circles (its quaternion terms agree as polynomials);
    the weight of the tree on the root needs the unit quaternion too.
    """

    def __init__(self, model, unit_quaternion: bool = True):
        self.revolute = [j.q for j in model.joints if j.revolute]
        S = [sp.Symbol(f"sin_{q.name}") for q in self.revolute]
        C = [sp.Symbol(f"cos_{q.name}") for q in self.revolute]
        r = model.root
        quat = list(r.q[3:7]) if r.kind == "free" else []
        gravity = sorted(sp.Matrix(model.gravity).free_symbols, key=str)
        rest = ([j.q for j in model.joints if not j.revolute] + [s for s in r.q if s not in quat] + list(r.v)
                + list(r.a) + list(model.qd) + list(model.qdd) + list(model.parameters)
                + [s for s in gravity if s not in model.parameters])
        gens = S + quat[3:] + C + quat[:3] + rest
        self.ring, *G = ring(gens, sp.QQ, order="lex")
        self.gen = dict(zip(gens, G))
        self.trig = {}
        for q, s, c in zip(self.revolute, S, C):
            self.trig[sp.sin(q)], self.trig[sp.cos(q)] = self.gen[s], self.gen[c]
        self.ideal = [self.gen[s] ** 2 + self.gen[c] ** 2 - 1 for s, c in zip(S, C)]
        if quat and unit_quaternion:
            self.ideal.append(sum((self.gen[x] ** 2 for x in quat), self.ring(0)) - 1)

    def run(self, program: Program, at=None):
        """The evaluator of expressions over ``program``'s names, with the symbols of ``at`` (symbol ->
        number) put in first: expression -> normal form."""
        values = {s: self.ring(sp.nsimplify(v)) for s, v in (at or {}).items()}
        for s, e in program.assignments:
            values[s] = self.reduce(self._eval(e, values))
        return lambda e: self.reduce(self._eval(sp.sympify(e), values))

    def reduce(self, p):
        return p.rem(self.ideal) if self.ideal else p

    def _eval(self, e, values):
        if e in values:
            return values[e]
        if e in self.trig:
            return self.trig[e]
        if e.is_Symbol:
            if e in self.revolute:
                raise ValueError(f"{e} outside sin and cos: not a polynomial in them")
            return self.gen[e]
        if e.is_Rational:
            return self.ring(e)
        if e.is_Add or e.is_Mul:
            parts = [self._eval(a, values) for a in e.args]
            out = parts[0]
            for p in parts[1:]:
                out = out + p if e.is_Add else out * p
            return out
        if e.is_Pow and e.exp.is_Integer and e.exp > 0:
            return self._eval(e.base, values) ** int(e.exp)
        raise ValueError(f"not a polynomial of the generators: {e}")


@pytest.fixture(scope="module")
def free_exact(branchy_path):
    """The branchy tree on a free flyer: τ, M, nle, g recorded in one program, and its evaluator."""
    model = branchy(branchy_path, "free")
    tree = dt.Tree.of(model)
    program = Program()
    out = {"tau": dt.inverse_dynamics(tree, program=program), "M": dt.mass_matrix(tree, program=program),
           "nle": dt.nonlinear_effects(tree, program=program), "g": dt.generalized_gravity(tree, program=program)}
    quotient = Quotient(model)
    return model, tree, program, out, quotient, quotient.run(program)


def test_the_branchy_tree_is_read_as_written(branchy_path):
    model = branchy(branchy_path, "free")
    assert tuple(j.name for j in model.joints) == JOINTS
    assert model.parents == (-1, 0, 0, -1)
    assert [(f.name, f.joint) for f in model.frames] == [("a2", 1), ("a3_tip", 2), ("b1", 3), ("head", -1)]
    assert [j.type for j in model.joints] == ["revolute", "prismatic", "revolute", "revolute"]
    assert all(e.is_Rational for j in model.joints for e in list(j.local.rotation) + list(j.link.inertia_origin))


def test_tau_is_M_a_plus_nle_exactly(free_exact):
    model, tree, _, out, quotient, exact = free_exact
    _, a = dt.velocities(model)
    tau, M, nle = out["tau"], out["M"], out["nle"]
    residual = tau - M * sp.Matrix(a) - nle
    assert all(exact(residual[i]) == 0 for i in range(tree.nv))
    # the test can fail: without the accelerations' terms τ is not nle
    assert any(exact(tau[i]) - exact(nle[i]) != 0 for i in range(tree.nv))


def test_gravity_is_tau_at_rest(free_exact):
    model, tree, program, out, quotient, exact = free_exact
    v, a = dt.velocities(model)
    at_rest = quotient.run(program, {s: 0 for s in v + a})
    assert all(at_rest(out["tau"][i]) == exact(out["g"][i]) for i in range(tree.nv))
    assert all(exact(out["g"][i]) != 0 for i in range(tree.nr))
    # the root's rows hold the tree's weight: the force is m_total g0 seen from the root, whose norm
    # is m_total |g0| for every unit quaternion (here the unit norm is needed)
    mass = sum((b.m for b in tree.bodies), tree.root_body.m)
    force, g0 = out["g"][:3, 0], sp.Matrix(model.gravity)
    assert exact((force.T * force)[0] - mass**2 * (g0.T * g0)[0]) == 0
    weight = -mass * kt.quaternion_rotation(*model.root.q[3:7]).T * g0
    assert all(exact(force[k] - weight[k]) == 0 for k in range(3))
    # without the unit norm it is (m_total |g0|)² |quaternion|⁴: the relation is needed, and used
    loose = Quotient(model, unit_quaternion=False).run(program)
    assert loose((force.T * force)[0] - mass**2 * (g0.T * g0)[0]) != 0


def test_mass_matrix_is_symmetric(free_exact):
    _, tree, _, out, _, exact = free_exact
    M = out["M"]
    assert all(exact(M[i, j] - M[j, i]) == 0 for i in range(tree.nv) for j in range(i))


def test_entries_between_branches_are_exact_zeros_never_computed(free_exact):
    model, tree, _, out, _, exact = free_exact
    M, nr = out["M"], tree.nr

    def path(i):
        return set(kt.ancestors(model, i))

    apart = [(i, j) for i in range(model.dof) for j in range(model.dof) if i not in path(j) and j not in path(i)]
    assert sorted(apart) == sorted([(1, 2), (2, 1), (0, 3), (3, 0), (1, 3), (3, 1), (2, 3), (3, 2)])
    for i, j in apart:
        assert M[nr + i, nr + j] is sp.S.Zero  # the zero M starts from: no value of the program
    # and the entries on one path are not zero here, so the pattern is the tree's, not the numbers'
    on_path = [(i, j) for i in range(model.dof) for j in range(model.dof) if (i, j) not in apart]
    assert all(exact(M[nr + i, nr + j]) != 0 for i, j in on_path)


# --- a chain seen as a tree ----------------------------------------------------------------------


def _chain(name: str, tmp_path):
    if name == "thesis_planar2":
        return load(name)
    model = load_model_text(RPR, str(tmp_path / "rpr.toml"))  # a slider and products of inertia; no motors
    return dataclasses.replace(model, joints=tuple(dataclasses.replace(j, motor=None) for j in model.joints))


@pytest.mark.parametrize("name", ["thesis_planar2", "rpr"])
def test_a_chain_on_a_fixed_root_is_the_chain(name, tmp_path):
    model = _chain(name, tmp_path)
    tree = dt.Tree.of(chain_as_tree(model, "fixed"))
    program, reference = Program(), Program()
    tau, M = dt.inverse_dynamics(tree, program=program), dt.mass_matrix(tree, program=program)
    tau_c = chain_tau(model, motors=False, program=reference)
    M_c = chain_mass_matrix(model, motors=False, program=reference)
    quotient = Quotient(model)
    ours, theirs = quotient.run(program), quotient.run(reference)
    n = model.dof
    assert tau.shape == (n, 1) and M.shape == (n, n)
    assert all(ours(tau[i]) == theirs(tau_c[i]) for i in range(n))
    assert all(ours(M[i, j]) == theirs(M_c[i, j]) for i in range(n) for j in range(n))


@pytest.mark.parametrize("name", ["thesis_planar2", "rpr"])
def test_a_chain_on_a_free_root_at_rest_has_the_chains_joint_torques(name, tmp_path):
    model = _chain(name, tmp_path)
    free = chain_as_tree(model, "free")
    tree = dt.Tree.of(free)
    program, reference = Program(), Program()
    tau = dt.inverse_dynamics(tree, program=program)
    tau_c = chain_tau(model, motors=False, program=reference)
    r = free.root
    rest = dict(zip(r.q, (0, 0, 0, 0, 0, 0, 1))) | {s: 0 for s in r.v + r.a}
    ours, theirs = Quotient(free).run(program, rest), Quotient(free).run(reference)
    assert all(ours(tau[6 + i]) == theirs(tau_c[i]) for i in range(model.dof))


def test_a_generic_urdf_chain_read_as_a_tree_has_the_chain_readers_joints(tmp_path):
    """The same file, one branch: the tree reader's joints are the chain reader's, home poses in the base
    frame included."""
    path = tmp_path / "arm.urdf"
    path.write_text(humanoid_text(4, limbs=("arm",)))
    tree, chain = load_urdf_tree(path).model, load_urdf(path).model
    assert [j.name for j in tree.joints] == [j.name for j in chain.joints]
    for form in ("local", "link", "base"):  # the names of the joints that differ (their forms are long)
        assert [a.name for a, b in zip(tree.joints, chain.joints) if getattr(a, form) != getattr(b, form)] == [], form


# --- LTDL ----------------------------------------------------------------------------------------


def _ancestors(parents, k):
    out = []
    while k >= 0:
        out.append(k)
        k = parents[k]
    return out


def _ltdl(parents):
    """ltdl_solve on a symbolic M with the tree pattern of ``parents`` (zeros off the paths), recorded
    and made a numpy function (M, b) -> (x, checks)."""
    n = len(parents)
    M = sp.zeros(n, n)
    symbols = {}
    for k in range(n):
        for i in _ancestors(parents, k):
            s = symbols.setdefault((k, i), sp.Symbol(f"m_{min(k, i)}_{max(k, i)}"))
            M[k, i] = M[i, k] = s
    b = sp.symbols(f"b0:{n}")
    program = Program()
    x, checks = dt.ltdl_solve(M, b, parents, [f"dof {k}" for k in range(n)], program)
    keys = sorted(symbols)
    f = lambdify(program, [symbols[key] for key in keys] + list(b), [list(x), [c for c, _ in checks]])

    def solve(A, rhs):
        with np.errstate(all="ignore"):  # a singular M divides by a zero pivot: the checks say so
            xs, cs = f(*[A[key] for key in keys], *rhs)
        return np.array(xs, float), np.array(cs, float)
    return solve


def _patterned_spd(parents, rng):
    """Σ_k J_kᵀ J_k + diag: J_k (6 × nv) nonzero on the columns of k and its ancestors only, as a
    body's Jacobian, so the pattern is the tree's; positive definite by the diagonal."""
    n = len(parents)
    M = np.zeros((n, n))
    for k in range(n):
        J = np.zeros((6, n))
        J[:, _ancestors(parents, k)] = rng.normal(size=(6, len(_ancestors(parents, k))))
        M += J.T @ J
    return M + np.diag(rng.uniform(0.1, 1.0, n))


TREES = {
    "branchy on a free flyer": None,  # the dof parents of the model
    "chain": list(range(-1, 11)),
    "random tree": [-1, 0, 1, 0, 3, 3, 5, -1, 7, 2, 9, 4, 11],
}


@pytest.mark.parametrize("name", list(TREES))
def test_ltdl_solves_tree_patterned_spd_systems(name, branchy_path, rng):
    parents = TREES[name] or dt.Tree.of(branchy(branchy_path, "free")).dof_parents()
    solve = _ltdl(parents)
    for _ in range(STATES):
        M = _patterned_spd(parents, rng)
        b = rng.normal(size=len(parents))
        x, checks = solve(M, b)
        assert np.max(np.abs(M @ x - b)) <= 1e-12 * max(1.0, np.max(np.abs(b)))
        assert np.all(checks > 0)


def test_ltdl_pivot_checks_fire_on_singular_matrices(rng):
    parents = TREES["random tree"]
    n = len(parents)
    solve = _ltdl(parents)
    for k in (0, 3, 5, n - 1):  # the root, inner dofs, a leaf
        L = np.eye(n)  # M = Lᵀ D L with L on the tree's pattern, one pivot zero: singular, the same pattern
        for i in range(n):
            for j in _ancestors(parents, i)[1:]:
                L[i, j] = rng.normal()
        D = rng.uniform(0.5, 2.0, n)
        D[k] = 0.0
        _, checks = solve(L.T @ np.diag(D) @ L, rng.normal(size=n))
        assert checks[k] < 0, k
    # a pivot that is zero for every value (a dof with no inertia below it): the check is -1
    M = sp.diag(*sp.symbols("d0:3"))
    M[2, 2] = 0
    _, checks = dt.ltdl_solve(M, [1, 2, 3], [-1, 0, 1], ["a", "b", "c"])
    assert checks[2][0] == -1 and "pivot 3" in checks[2][1] and "(c)" in checks[2][1]


def test_forward_dynamics_inverts_inverse_dynamics(branchy_path, rng):
    model = branchy(branchy_path, "free")
    tree = dt.Tree.of(model)
    program = Program()
    applied = sp.symbols(f"u0:{tree.nv}")
    qdd, checks = dt.forward_dynamics(tree, applied, program)
    tau = dt.inverse_dynamics(tree, program=program)
    qdd_of, tau_of = numeric(model, program, qdd, extra=applied), numeric(model, program, tau)
    for _ in range(STATES):
        s = draw(model, rng)
        u = rng.normal(size=tree.nv)
        a = qdd_of(s, extra=u).ravel()
        assert np.allclose(tau_of(s, a[:tree.nr], a[tree.nr:]).ravel(), u, rtol=0, atol=1e-10)


# --- numbers against the reference of tests/reference/urdf_trees.py -----------------------------------


def numeric(model, program, expr, extra=()):
    """expr (a matrix or a list of them) as a function of a drawn state, (root, joint) accelerations."""
    r = model.root
    args = list(r.q) + list(model.q) + list(r.v) + list(model.qd) + list(r.a) + list(model.qdd) + list(extra)
    f = lambdify(program, args, expr)
    zero = [0.0] * (len(r.a) + model.dof)

    def call(state, a_root=None, a=None, extra=()):
        acc = zero if a is None else list(a_root) + list(a)
        out = f(*state.q_root, *state.q, *state.v_root, *state.v, *acc, *extra)
        return [np.array(o, float) for o in out] if isinstance(expr, list) else np.array(out, float)
    return call


def draw(model, rng) -> State:
    kind = model.root.kind
    nv = ROOT_SIZES[kind][1]
    q = [rng.uniform(-0.5, 0.5) if not j.revolute else rng.uniform(-math.pi, math.pi) for j in model.joints]
    return State(kind, [j.name for j in model.joints], random_root(kind, rng), q, rng.normal(size=nv),
                 rng.normal(size=model.dof))


@pytest.fixture(scope="module")
def urdf():
    return UrdfBodies(BRANCHY)


def compiled(path, kind, *values):
    """The branchy tree on a ``kind`` root and numeric functions of ``values`` ((tree, program) -> matrix),
    all recorded in one program."""
    model = branchy(path, kind)
    tree = dt.Tree.of(model)
    program = Program()
    return model, tree, [numeric(model, program, value(tree, program)) for value in values]


@pytest.mark.parametrize("kind", ["free", "planar", "fixed"])
def test_kinetic_energy_is_the_links(kind, branchy_path, urdf, rng):
    model, _, (M,) = compiled(branchy_path, kind, dt.mass_matrix)
    for _ in range(STATES):
        s = draw(model, rng)
        ours, theirs = 0.5 * s.velocity @ M(s) @ s.velocity, kinetic_energy(urdf, s)
        assert abs(ours - theirs) <= 1e-8 * max(1.0, abs(theirs)), (ours, theirs)


@pytest.mark.parametrize("kind", ["free", "planar", "fixed"])
def test_frame_jacobians_give_the_rates_of_the_frames(kind, branchy_path, urdf, rng):
    model, _, (T, J) = compiled(branchy_path, kind, lambda tree, p: kt.frame_transforms(tree.model, p),
                                lambda tree, p: kt.frame_jacobians(tree.model, p))
    for _ in range(STATES):
        s = draw(model, rng)
        rates = body_rates(urdf, s)
        for frame, pose, jac in zip(model.frames, T(s), J(s)):
            R, p, w, vo, _, _ = rates[frame.name]
            assert np.allclose(pose[:3, :3], R, atol=1e-12) and np.allclose(pose[:3, 3], p, atol=1e-12)
            assert np.allclose(jac @ s.velocity, np.concatenate([w, vo]), rtol=0, atol=1e-8), frame.name


@pytest.mark.parametrize("kind", ["free", "planar"])
def test_com_jacobian_is_the_rate_of_the_centre_of_mass(kind, branchy_path, urdf, rng):
    model, _, (com, Jcom) = compiled(branchy_path, kind, dt.com, dt.com_jacobian)
    h = 1e-6
    for _ in range(STATES):
        s = draw(model, rng)
        assert np.allclose(com(s).ravel(), centre_of_mass(urdf, s), rtol=0, atol=1e-12)
        rate = (com(s.shifted(h)) - com(s.shifted(-h))).ravel() / (2 * h)
        assert np.allclose(Jcom(s) @ s.velocity, rate, rtol=0, atol=1e-8)


@pytest.mark.parametrize("kind", ["free", "planar", "fixed"])
def test_centroidal_map_gives_the_momentum(kind, branchy_path, urdf, rng):
    model, tree, (Ag, Jcom) = compiled(branchy_path, kind, dt.centroidal_map, dt.com_jacobian)
    mass = float(dt.total_mass(tree))
    for _ in range(STATES):
        s = draw(model, rng)
        h = Ag(s) @ s.velocity
        assert np.allclose(h[:3], mass * (Jcom(s) @ s.velocity), rtol=0, atol=1e-12)
        assert np.allclose(h, centroidal_momentum(urdf, s), rtol=0, atol=1e-8)
