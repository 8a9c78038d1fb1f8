"""The planar arms of thesis 3.2–3.3: every form agrees, and FK is the printed one."""

import sympy as sp

from derive import kinematics as kin
from derive.algebra.trig import trig_equal
from derive.models.loader import load


def test_thesis_planar2_dh_and_local_forms_agree():
    m = load("thesis_planar2")
    assert all(j.given == ("local", "dh") for j in m.joints)
    assert trig_equal(kin.dh_fk(m), kin.Kl(m))
    assert trig_equal(kin.poe_space(m), kin.Kl(m))
    assert trig_equal(kin.Ke(m) * kin.home_pose(m), kin.Kl(m))


def test_thesis_planar2_T01_T12_are_the_printed_ones():
    """Thesis 3.2.1: T_{0,1} = M1 e^{S1 θ1}, T_{1,2} = M2 e^{S2 θ2} with M2 = Tx(L1)."""
    m = load("thesis_planar2")
    (t1, t2), L1 = m.q, sp.Symbol("L1", real=True)
    c1, s1, c2, s2 = sp.cos(t1), sp.sin(t1), sp.cos(t2), sp.sin(t2)
    T01 = sp.Matrix([[c1, -s1, 0, 0], [s1, c1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]])
    T12 = sp.Matrix([[c2, -s2, 0, L1], [s2, c2, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]])
    for ours, printed in zip(kin.local_transforms(m), (T01, T12)):
        assert sp.expand(ours - printed) == sp.zeros(4, 4)


def test_planar_fk_is_the_direct_geometric_model_of_3_3():
    """X = l1 cos θ1 + l2 cos(θ1 + θ2), Y = l1 sin θ1 + l2 sin(θ1 + θ2) (thesis 3.3 a)."""
    m = load("thesis_planar2")
    (t1, t2) = m.q
    L1, L2 = sp.symbols("L1 L2", real=True)
    T = kin.fk(m)
    assert trig_equal(T[0, 3], L1 * sp.cos(t1) + L2 * sp.cos(t1 + t2))
    assert trig_equal(T[1, 3], L1 * sp.sin(t1) + L2 * sp.sin(t1 + t2))
    assert T[2, 3] == 0


def test_siciliano_standard_dh_equals_local_chain_with_tool():
    m = load("siciliano_planar2")
    (t1, t2) = m.q
    assert trig_equal(kin.dh_fk(m), kin.fk(m))
    L1, L2 = sp.symbols("L1 L2", real=True)
    T = kin.fk(m)
    assert trig_equal(T[0, 3], L1 * sp.cos(t1) + L2 * sp.cos(t1 + t2))
    assert trig_equal(T[1, 3], L1 * sp.sin(t1) + L2 * sp.sin(t1 + t2))
    values = m.value_map()
    assert T[0, 3].subs(values).subs({t1: 0, t2: 0}) == 2
