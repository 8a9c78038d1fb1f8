"""The emitted recursion is the thesis's: classical Newton–Euler ≡ Ad/ad/ad* form, proved.

``derive.dynamics`` emits the classical arrangement (ω, ω̇, classical
acceleration, U = [ω̇] + [ω]², inertia terms through U).  Here it is proved
equal to algorithm 2.3.2 as written in the thesis (``derive.dynamics.newton_euler.newton_euler``):
piece by piece with generic symbols (one body, one step), then for whole arms
symbolically, then numerically at random states for the PUMA 560 and random
chains with prismatic joints and motors.  The structured transforms, the
joint-frame inertial parameters, the lower-triangle M and the factoring pass
are checked against their plain definitions.
"""

import random

import pytest
import sympy as sp

from derive import dynamics as dyn
from derive.algebra.geometry import homogeneous, inverse_transform, rot
from derive.algebra.program import Program
from derive.algebra.spatial import Ad, ad_star, link_inertia, twist_to_child, wrench_to_parent
from derive.algebra.trig import trig_equal
from derive.codegen.passes import _Factoring, count_ops
from derive.dynamics.chain import Chain, Rotor
from derive.dynamics.newton_euler import CLASSICAL, body_wrench, newton_euler, velocity_matrix
from derive.models.loader import load, load_model_text
from derive.models.model import Link, joint_frame_link, numeric
from reference.chains import RPR


def _vec(name):
    return sp.Matrix(sp.symbols(f"{name}x {name}y {name}z", real=True))


def _generic_inertia():
    Ixx, Ixy, Ixz, Iyy, Iyz, Izz, m = sp.symbols("Ixx Ixy Ixz Iyy Iyz Izz m", real=True)
    h = _vec("h")
    I = sp.Matrix([[Ixx, Ixy, Ixz], [Ixy, Iyy, Iyz], [Ixz, Iyz, Izz]])
    K = sp.Matrix([[0, -h[2], h[1]], [h[2], 0, -h[0]], [-h[1], h[0], 0]])
    return sp.Matrix.vstack(sp.Matrix.hstack(I, K), sp.Matrix.hstack(-K, m * sp.eye(3)))


def test_body_wrench_is_the_spatial_one_for_a_generic_body():
    """(n, f) from ω, ω̇, a equals J V̇ − ad*(V) J V with V̇ = (ω̇, a − ω × v), any v."""
    J = _generic_inertia()
    w, wd, a, v = _vec("w"), _vec("wd"), _vec("a"), _vec("v")
    V = sp.Matrix.vstack(w, v)
    Vdot = sp.Matrix.vstack(wd, a - w.cross(v))
    spatial = J * Vdot - ad_star(V) * (J * V)
    assert sp.expand(body_wrench(J, w, wd, a) - spatial) == sp.zeros(6, 1)


def test_velocity_matrix_moves_accelerations():
    """U r = ω̇ × r + ω × (ω × r)."""
    w, wd, r = _vec("w"), _vec("wd"), _vec("r")
    assert sp.expand(velocity_matrix(w, wd) * r - (wd.cross(r) + w.cross(w.cross(r)))) == sp.zeros(3, 1)


@pytest.mark.parametrize("axis", [(0, 0, 1), (1, 0, 0), (sp.Rational(3, 5), sp.Rational(4, 5), 0)])
def test_structured_transforms_are_the_adjoints(axis):
    q = sp.Symbol("q", real=True)
    t1, t2 = _vec("t"), _vec("u")
    R1 = rot((0, 1, 0), sp.pi / 2)
    steps = ((R1, t1), (rot(axis, q), t2))
    T = homogeneous(R1, t1) * homogeneous(rot(axis, q), t2)
    X = Ad(inverse_transform(T))
    V, F = sp.Matrix(sp.symbols("V0:6", real=True)), sp.Matrix(sp.symbols("F0:6", real=True))
    assert trig_equal(twist_to_child(steps, V), X * V)
    assert trig_equal(wrench_to_parent(steps, F), X.T * F)


@pytest.mark.parametrize("model_id", ["thesis_planar2", "siciliano_planar2"])
def test_classical_recursion_is_algorithm_232_symbolically(model_id):
    model = load(model_id)
    chain = Chain.of(model)
    f_ext = sp.symbols("fe0:6", real=True)
    lie, classical = newton_euler(chain, f_ext=f_ext), newton_euler(chain, f_ext=f_ext, arrangement=CLASSICAL)
    assert trig_equal(classical.tau, lie.tau)
    for a, b in zip(classical.F, lie.F):
        assert trig_equal(a, b)


def test_classical_recursion_is_algorithm_232_for_a_prismatic_chain_with_motors():
    model = load_model_text(RPR, "<rpr>")
    chain = Chain.of(model)
    f_ext = sp.symbols("fe0:6", real=True)
    lie, classical = newton_euler(chain, f_ext=f_ext), newton_euler(chain, f_ext=f_ext, arrangement=CLASSICAL)
    assert trig_equal(classical.tau, lie.tau)


@pytest.mark.slow
@pytest.mark.parametrize("model_id", ["puma560"])
def test_classical_recursion_is_algorithm_232_at_random_states(model_id):
    model = numeric(load(model_id))
    chain = Chain.of(model)
    f_ext = sp.symbols("fe0:6", real=True)
    lie, classical = newton_euler(chain, f_ext=f_ext), newton_euler(chain, f_ext=f_ext, arrangement=CLASSICAL)
    args = list(model.q) + list(model.qd) + list(model.qdd) + list(f_ext)
    diff = sp.lambdify(args, list(lie.tau - classical.tau))
    scale = sp.lambdify(args, list(lie.tau))
    rng = random.Random(5)
    for _ in range(100):
        x = [rng.uniform(-2, 2) for _ in args]
        assert max(abs(d) for d in diff(*x)) <= 1e-11 * max(1.0, max(abs(s) for s in scale(*x)))


def test_chain_records_rotors_and_steps_as_typed_records():
    """Chain.of keeps each motor as a Rotor of the joint's data, and T_{i−1,i} = home · motion."""
    model = load_model_text(RPR, "<rpr>")
    chain = Chain.of(model)
    for joint, rotor, steps, T in zip(model.joints, chain.rotor, chain.steps, chain.T):
        if joint.motor is None:
            assert rotor is None
            continue
        assert isinstance(rotor, Rotor) and rotor.gear_ratio == joint.motor.gear_ratio
        assert rotor.home == steps.home and rotor.screw == sp.Matrix([*joint.local.axis, 0, 0, 0])
        assert trig_equal(homogeneous(*steps.home) * homogeneous(*steps.motion), T)
    assert all(r is None for r in Chain.of(model, motors=False).rotor)


def test_a_prepared_chain_gives_the_same_recorded_program():
    """chain= reuses one Chain for several quantities: same values and names as preparing it each time."""
    model = load("siciliano_planar2")
    chain = Chain.of(model)
    for derive_with in (dyn.mass_matrix, dyn.coriolis_matrix, dyn.gravity_vector, dyn.tau):
        fresh, reused = Program(), Program()
        assert derive_with(model, program=fresh) == derive_with(model, program=reused, chain=chain)
        assert fresh.assignments == reused.assignments
    with pytest.raises(ValueError, match="another model"):
        dyn.tau(load("thesis_planar2"), chain=chain)
    with pytest.raises(ValueError, match="not both"):
        dyn.mass_matrix(model, q=[0, 0], chain=chain)


def test_classical_arrangement_refuses_the_bilinear_form():
    chain = Chain.of(load("thesis_planar2"))
    with pytest.raises(ValueError, match="no bilinear form"):
        newton_euler(chain, qd_right=[1, 0], arrangement=CLASSICAL)


def test_joint_frame_parameters_are_the_same_body():
    """J in the joint frame of the moved parameters equals Ad(F⁻¹)ᵀ J_F Ad(F⁻¹) of the written ones."""
    m = sp.Rational(7, 2)
    com, inertia = sp.Matrix([sp.Rational(1, 10), -sp.Rational(1, 5), sp.Rational(3, 10)]), sp.Matrix(
        [[sp.Rational(1, 5), sp.Rational(1, 50), 0], [sp.Rational(1, 50), sp.Rational(1, 4), -sp.Rational(1, 40)],
         [0, -sp.Rational(1, 40), sp.Rational(3, 10)]])
    F = homogeneous(rot((1, 0, 0), sp.pi / 2) * rot((0, 0, 1), -sp.pi / 2), (sp.Rational(-2, 5), 0, sp.Rational(1, 8)))
    link = Link.from_com("l", m, com, inertia)
    link = Link(link.name, link.mass, link.first_moment, link.inertia_origin, link.com, link.inertia, F)
    moved = joint_frame_link(link)
    assert moved.frame == sp.eye(4)
    assert sp.simplify(link_inertia(moved) - link_inertia(link)) == sp.zeros(6, 6)
    # and the centre of mass moved with it
    assert sp.Matrix(moved.com) == (F * sp.Matrix([*com, 1]))[:3, 0]


def test_lower_triangle_mass_matrix_is_the_recursions():
    model = load("thesis_planar2")
    assert trig_equal(dyn.mass_matrix(model), dyn.mass_matrix(model, both_triangles=True))


def test_factoring_takes_out_shared_factors_and_reuses_temporaries():
    x, y, z, a, t = sp.symbols("x y z a t")
    f = _Factoring({t: x + y})
    e = sp.Rational(3, 7) * x + sp.Rational(3, 7) * y + z
    out = f(e)
    assert out == sp.Rational(3, 7) * t + z  # the inner sum is the existing temporary
    g = _Factoring({})
    out = g(a * x - a * y + a * z * x)
    closed = out.xreplace(g.defs).xreplace(g.defs)
    assert sp.expand(closed - (a * x - a * y + a * z * x)) == 0
    assert count_ops([out, *g.defs.values()])["mul"] < count_ops([a * x - a * y + a * z * x])["mul"]
