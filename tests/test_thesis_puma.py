"""The thesis's 6R arm (chapter 3.1): Ke, Kl and Kq proved to agree for all angles.

Expected matrices below are the thesis's printed ones (3.1.2, 3.1.3, 3.1.4),
typed in from the text; our derivation reads only the two parameter tables.
"""

import pytest
import sympy as sp

from derive import kinematics as kin
from derive.algebra import quaternion as quat
from derive.algebra.geometry import translation
from derive.algebra.trig import trig_equal
from derive.models.loader import load

PI = sp.pi


@pytest.fixture(scope="module")
def puma():
    return load("thesis_puma")


@pytest.fixture(scope="module")
def sym(puma):
    D3, d3, L2, D4 = puma.parameters
    th = puma.q
    c = [sp.cos(t) for t in th]
    s = [sp.sin(t) for t in th]
    return dict(D3=D3, d3=d3, L2=L2, D4=D4, th=th, c=c, s=s)


@pytest.fixture(scope="module")
def example(puma):
    """The worked example's angles θ = (π/2, π/2, 0, −π/2, π/2, π/2)."""
    return dict(zip(puma.q, [PI / 2, PI / 2, 0, -PI / 2, PI / 2, PI / 2]))


def test_parameters_and_joint_variables(puma):
    assert [p.name for p in puma.parameters] == ["D3", "d3", "L2", "D4"]
    assert [q.name for q in puma.q] == [f"theta{i}" for i in range(1, 7)]
    assert all(j.given == ("base", "local") for j in puma.joints)


def test_Ke_factors_are_the_printed_A1_to_A6(puma, sym):
    """Thesis 3.1.2: A1…A6 of the conjugation method, as printed."""
    c, s, L2, D3, D4 = sym["c"], sym["s"], sym["L2"], sym["D3"], sym["D4"]
    printed = [
        sp.Matrix([[c[0], -s[0], 0, 0], [s[0], c[0], 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]),
        sp.Matrix([[1, 0, 0, 0], [0, c[1], -s[1], 0], [0, s[1], c[1], 0], [0, 0, 0, 1]]),
        sp.Matrix([[1, 0, 0, 0], [0, c[2], -s[2], L2 * s[2]], [0, s[2], c[2], L2 * (1 - c[2])], [0, 0, 0, 1]]),
        sp.Matrix([[c[3], -s[3], 0, (1 - c[3]) * D3], [s[3], c[3], 0, -s[3] * D3], [0, 0, 1, 0], [0, 0, 0, 1]]),
        sp.Matrix([[1, 0, 0, 0], [0, c[4], -s[4], (L2 + D4) * s[4]],
                   [0, s[4], c[4], (L2 + D4) * (1 - c[4])], [0, 0, 0, 1]]),
        sp.Matrix([[c[5], -s[5], 0, (1 - c[5]) * D3], [s[5], c[5], 0, -s[5] * D3], [0, 0, 1, 0], [0, 0, 0, 1]]),
    ]
    for ours, theirs in zip(kin.base_transforms(puma), printed):
        assert sp.expand(ours - theirs) == sp.zeros(4, 4)


def test_Kl_factors_are_the_printed_A1_to_A6(puma, sym):
    """Thesis 3.1.3: A1…A6 of the local-frame method, as printed."""
    c, s = sym["c"], sym["s"]
    D3, d3, L2, D4 = sym["D3"], sym["d3"], sym["L2"], sym["D4"]

    def rz(i, t):
        return sp.Matrix([[c[i], -s[i], 0, t[0]], [s[i], c[i], 0, t[1]], [0, 0, 1, t[2]], [0, 0, 0, 1]])

    def rx(i, t):
        return sp.Matrix([[1, 0, 0, t[0]], [0, c[i], -s[i], t[1]], [0, s[i], c[i], t[2]], [0, 0, 0, 1]])

    printed = [rz(0, (0, 0, 0)), rx(1, (D3 + d3, 0, 0)), rx(2, (-d3, 0, L2)),
               rz(3, (0, 0, D4)), rx(4, (0, 0, 0)), rz(5, (0, 0, 0))]
    for ours, theirs in zip(kin.local_transforms(puma), printed):
        assert sp.expand(ours - theirs) == sp.zeros(4, 4)


def test_relation_of_3_1_5_holds_for_all_angles(puma, sym):
    """Kl·(x, y, z, 1) = Ke·(x + D3, y, L2 + D4 + z, 1), proved symbolically.

    The thesis writes it with 3-vectors, which does not type-check against 4×4
    matrices; it holds exactly in homogeneous coordinates, equivalently
    Kl = Ke · Trans(D3, 0, L2 + D4) (d3 cancels: O6 is at (D3, 0, L2 + D4)).
    """
    x, y, z = sp.symbols("x y z", real=True)
    D3, L2, D4 = sym["D3"], sym["L2"], sym["D4"]
    Kl, Ke = kin.Kl(puma), kin.Ke(puma)
    lhs = Kl * sp.Matrix([x, y, z, 1])
    rhs = Ke * sp.Matrix([x + D3, y, L2 + D4 + z, 1])
    assert trig_equal(lhs, rhs)
    assert trig_equal(Kl, Ke * translation((D3, 0, L2 + D4)))
    # And it is a real constraint: a wrong offset breaks it.
    assert not trig_equal(lhs, Ke * sp.Matrix([x + D3, y, L2 + z, 1]))


def test_rotation_parts_identical(puma):
    """Rotation parts of Ke, Kl and Kq are the same matrix for all angles (3.1.5 remark 3)."""
    Kl, Ke = kin.Kl(puma), kin.Ke(puma)
    _, q_total = kin.Kq(puma, (0, 0, 0))
    assert trig_equal(Kl[:3, :3], Ke[:3, :3])
    assert trig_equal(quat.to_matrix(q_total), Kl[:3, :3])
    assert trig_equal(quat.norm2(q_total), 1)


def test_Kq_step_by_step_equals_Kl_on_points(puma):
    x, y, z = sp.symbols("x y z", real=True)
    point, _ = kin.Kq(puma, (x, y, z))
    assert trig_equal(point, (kin.Kl(puma) * sp.Matrix([x, y, z, 1]))[:3, 0])


def test_Kq_one_line_form_rotates_directions_only(puma, sym):
    """The printed one-line form q1*…*q6*V*q6⁻¹*…*q1⁻¹ has no translations.

    It equals the rotation part of Kl applied to V, which is the image of a
    direction, not of a point; the worked example needs the step-by-step form.
    """
    x, y, z = sp.symbols("x y z", real=True)
    V = sp.Matrix([x, y, z])
    one_line = kin.Kq_one_line(puma, V)
    Kl = kin.Kl(puma)
    assert trig_equal(one_line, Kl[:3, :3] * V)
    assert not trig_equal(one_line, (Kl * sp.Matrix([x, y, z, 1]))[:3, 0])


def test_dual_quaternion_chain_equals_Kl(puma):
    assert trig_equal(kin.Kq_dual(puma).to_matrix(), kin.Kl(puma))


def test_products_of_exponentials_equal_Kl(puma):
    Kl = kin.Kl(puma)
    assert trig_equal(kin.poe_space(puma), Kl)
    assert trig_equal(kin.poe_local(puma), Kl)


def test_worked_example_matrices(puma, sym, example):
    """Both printed K matrices at θ = (π/2, π/2, 0, −π/2, π/2, π/2)."""
    D3, L2, D4 = sym["D3"], sym["L2"], sym["D4"]
    printed_Ke = sp.Matrix([[1, 0, 0, L2 - D3 + D4], [0, 0, -1, L2 + D3 + D4], [0, 1, 0, 0], [0, 0, 0, 1]])
    printed_Kl = sp.Matrix([[1, 0, 0, L2 + D4], [0, 0, -1, D3], [0, 1, 0, 0], [0, 0, 0, 1]])
    assert sp.expand(kin.Ke(puma).subs(example) - printed_Ke) == sp.zeros(4, 4)
    assert sp.expand(kin.Kl(puma).subs(example) - printed_Kl) == sp.zeros(4, 4)
    # Remark 3: the total rotation is π/2 about the fixed x axis.
    _, q_total = kin.Kq(puma, (0, 0, 0))
    q_total = sp.Matrix([sp.nsimplify(sp.expand(e)) for e in q_total.subs(example)])
    assert q_total == quat.from_axis_angle((1, 0, 0), PI / 2)


def test_worked_example_point_by_all_three_methods(puma, sym, example):
    """p′ = (L2 − D3 + D4, D3, 0) from p = (0, 0, L2 + D4) at home / (−D3, 0, 0) in R6."""
    D3, L2, D4 = sym["D3"], sym["L2"], sym["D4"]
    expected = sp.Matrix([L2 - D3 + D4, D3, 0])
    by_Ke = (kin.Ke(puma) * sp.Matrix([0, 0, L2 + D4, 1]))[:3, 0].subs(example)
    by_Kl = (kin.Kl(puma) * sp.Matrix([-D3, 0, 0, 1]))[:3, 0].subs(example)
    by_Kq, _ = kin.Kq(puma, (-D3, 0, 0))
    for p in (by_Ke, by_Kl, by_Kq.subs(example)):
        assert sp.expand(p - expected) == sp.zeros(3, 1)


def test_worked_example_intermediate_vectors(puma, sym, example):
    """Every intermediate V and V′ of the 3.1.4 example, last joint first."""
    D3, d3, L2, D4 = sym["D3"], sym["d3"], sym["L2"], sym["D4"]
    printed = {  # joint: (V to rotate, V′ = q V q⁻¹)
        6: ((-D3, 0, 0), (0, -D3, 0)),
        5: ((0, -D3, 0), (0, 0, -D3)),
        4: ((0, 0, -D3), (0, 0, -D3)),
        3: ((0, 0, D4 - D3), (0, 0, D4 - D3)),
        2: ((-d3, 0, L2 + D4 - D3), (-d3, -(L2 + D4 - D3), 0)),
        1: ((D3 + d3 - d3, -(L2 + D4 - D3), 0), (L2 + D4 - D3, D3, 0)),
    }
    steps = kin.Kq_steps(puma, (-D3, 0, 0))
    assert [s.joint for s in steps] == [6, 5, 4, 3, 2, 1]
    for step in steps:
        V, V_rotated = printed[step.joint]
        assert sp.expand(step.V.subs(example) - sp.Matrix(V)) == sp.zeros(3, 1)
        assert sp.expand(step.V_rotated.subs(example) - sp.Matrix(V_rotated)) == sp.zeros(3, 1)


def test_worked_example_quaternions(puma, example):
    """q_j = [cos(θj/2), sin(θj/2) n_j] of each step (θ1 step: the thesis prints −sin but uses +sin)."""
    r = sp.sqrt(2) / 2
    printed = {6: (r, 0, 0, r), 5: (r, r, 0, 0), 4: (r, 0, 0, -r), 3: (1, 0, 0, 0), 2: (r, r, 0, 0),
               1: (r, 0, 0, r)}
    for step in kin.Kq_steps(puma, (0, 0, 0)):
        assert step.q.subs(example) == sp.Matrix(printed[step.joint])
