"""Spatial algebra of thesis 2.3.1 and the intermediate results of its example 3.2.1."""

import numpy as np
import sympy as sp

from derive.algebra import geometry as g
from derive.algebra.spatial import Ad, Ad_star, ad, ad_star, inverse_transform, link_inertia, spatial_inertia, twist
from derive.algebra.trig import trig_equal
from derive.dynamics.newton_euler import rnea
from derive.models.loader import load


def hat(V):
    """The 4×4 se(3) matrix of a twist (ω, v)."""
    V = sp.Matrix(V)
    out = sp.zeros(4, 4)
    out[:3, :3], out[:3, 3] = g.skew(V[:3, 0]), V[3:, 0]
    return out


def _symbols(prefix, n):
    return sp.Matrix(sp.symbols(f"{prefix}0:{n}", real=True))


def _pose(angle, axis, t):
    return g.homogeneous(g.rot(axis, angle), t)


def test_Ad_is_conjugation():
    """Thesis 2.3.1 (1)–(2): Ad_G(h) = G h G⁻¹, as a 6×6 matrix on (ω, v)."""
    th = sp.Symbol("th", real=True)
    G = _pose(th, (sp.Rational(3, 5), sp.Rational(4, 5), 0), _symbols("b", 3))
    V = _symbols("v", 6)
    lhs = hat(Ad(G) * V)
    rhs = G * hat(V) * inverse_transform(G)
    assert sp.simplify(lhs - rhs) == sp.zeros(4, 4)


def test_Ad_is_a_homomorphism_and_Ad_star_its_transpose():
    a, b = sp.symbols("a b", real=True)
    G1 = _pose(a, (0, 0, 1), (1, 2, 3))
    G2 = _pose(b, (1, 0, 0), (0, -1, 2))
    assert sp.simplify(Ad(G1 * G2) - Ad(G1) * Ad(G2)) == sp.zeros(6, 6)
    assert sp.simplify(Ad(inverse_transform(G1)) - Ad(G1).inv()) == sp.zeros(6, 6)
    assert Ad_star(G1) == Ad(G1).T
    # Power is invariant: ⟨Ad*(G) F, V⟩ = ⟨F, Ad(G) V⟩.
    F, V = _symbols("f", 6), _symbols("v", 6)
    assert sp.expand((Ad_star(G1) * F).dot(V) - F.dot(Ad(G1) * V)) == 0


def test_ad_is_the_lie_bracket():
    """Thesis 2.3.1 (5)–(6): ad_g(h) = [g, h] = g h − h g."""
    X, Y = _symbols("x", 6), _symbols("y", 6)
    assert sp.expand(hat(ad(X) * Y) - (hat(X) * hat(Y) - hat(Y) * hat(X))) == sp.zeros(4, 4)
    assert ad_star(X) == ad(X).T
    assert sp.expand(ad(X) * X) == sp.zeros(6, 1)


def test_exp_twist_closed_form_is_the_matrix_exponential():
    """The e^{Sq} of 3.2.1 equals the exponential series of the 4×4 twist matrix."""
    rng = np.random.default_rng(3)
    for w, v in [((0, 0, 1), (0, 0, 0)), ((sp.Rational(2, 3), sp.Rational(1, 3), sp.Rational(2, 3)), (1, -2, 3)),
                 ((0, 0, 0), (sp.Rational(3, 5), 0, sp.Rational(4, 5)))]:
        q = float(rng.uniform(-3, 3))
        closed = np.array(g.exp_twist(w, v, q).evalf(), dtype=float)
        A = np.array(hat(twist(w, v)).evalf(), dtype=float) * q
        series, term = np.eye(4), np.eye(4)
        for k in range(1, 40):
            term = term @ A / k
            series = series + term
        np.testing.assert_allclose(closed, series, atol=1e-12)


def test_spatial_inertia_matches_link_parameters():
    m, a = sp.symbols("m a", positive=True)
    I = sp.diag(1, 2, 3)
    J = spatial_inertia(m, (a, 0, 0), I)
    assert J == J.T
    model = load("thesis_planar2")
    m1, a1, Izz1 = (sp.Symbol(n, real=True) for n in ("m1", "a1", "Izz1"))
    # Thesis 3.2.1, J1 as printed.
    printed_J1 = sp.Matrix([[0, 0, 0, 0, 0, 0], [0, m1 * a1**2, 0, 0, 0, -m1 * a1],
                            [0, 0, Izz1 + m1 * a1**2, 0, m1 * a1, 0], [0, 0, 0, m1, 0, 0],
                            [0, 0, m1 * a1, 0, m1, 0], [0, -m1 * a1, 0, 0, 0, m1]])
    assert sp.expand(link_inertia(model.joints[0].link) - printed_J1) == sp.zeros(6, 6)


def test_thesis_3_2_1_velocities_and_accelerations():
    """V1, V2, a1, a2, V̇1 of the worked Newton–Euler example, as printed."""
    m = load("thesis_planar2")
    t1, t2 = m.q
    w1, w2 = m.qd
    e1, e2 = m.qdd
    L1, gg = sp.Symbol("L1", real=True), sp.Symbol("g", real=True)
    s1, c1, s2, c2 = sp.sin(t1), sp.cos(t1), sp.sin(t2), sp.cos(t2)
    ne = rnea(m)
    assert ne.V[0] == sp.Matrix([0, 0, w1, 0, 0, 0])
    assert sp.expand(ne.V[1] - sp.Matrix([0, 0, w1 + w2, L1 * s2 * w1, L1 * c2 * w1, 0])) == sp.zeros(6, 1)
    assert ne.a[0] == sp.zeros(6, 1)
    assert sp.expand(ne.a[1] - sp.Matrix([0, 0, 0, L1 * c2 * w1 * w2, -L1 * s2 * w1 * w2, 0])) == sp.zeros(6, 1)
    assert sp.expand(ne.Vdot[0] - sp.Matrix([0, 0, e1, gg * s1, gg * c1, 0])) == sp.zeros(6, 1)
    # Ad*(T_{1,2}⁻¹) as printed in 3.2.1 (the thesis labels it Ad*_{T_{1,2}}).
    printed = sp.Matrix([[c2, -s2, 0, 0, 0, 0], [s2, c2, 0, 0, 0, -L1], [0, 0, 1, L1 * s2, L1 * c2, 0],
                         [0, 0, 0, c2, -s2, 0], [0, 0, 0, s2, c2, 0], [0, 0, 0, 0, 0, 1]])
    assert trig_equal(Ad_star(inverse_transform(ne.T[1])), printed)
