"""Closed-form IK of the planar arm (thesis 3.3 a): FK round trip, branches, reach."""

import numpy as np
import pytest
import sympy as sp

from derive import kinematics as kin
from derive.kinematics.ik import BRANCHES, planar_ik
from derive.models.loader import load


@pytest.mark.parametrize("branch", BRANCHES)
def test_fk_of_ik_is_the_point(branch):
    m = load("thesis_planar2")
    x, y = sp.symbols("x y", real=True)
    q, reach = planar_ik(m, x, y, branch)
    L1, L2 = sp.symbols("L1 L2", real=True)
    args = [x, y, L1, L2]
    ik = sp.lambdify(args, q)
    ok = sp.lambdify(args, reach)
    fk = sp.lambdify([m.q, L1, L2], kin.fk(m)[:2, 3])
    rng = np.random.default_rng(5)
    tested = 0
    for _ in range(300):
        l1, l2 = rng.uniform(0.5, 1.5, 2)
        px, py = rng.uniform(-3, 3, 2)
        inside = abs(l1 - l2) < np.hypot(px, py) < l1 + l2
        assert (ok(px, py, l1, l2) >= 0) == inside
        if not inside:
            continue
        t = np.asarray(ik(px, py, l1, l2), float).ravel()
        assert (t[1] > 0) == (branch == "elbow_down")
        np.testing.assert_allclose(np.asarray(fk(t, l1, l2), float).ravel(), [px, py], atol=1e-12)
        tested += 1
    assert tested > 50


def test_ik_rejects_arms_it_does_not_cover():
    with pytest.raises(ValueError, match="planar IK"):
        planar_ik(load("thesis_puma"), 0, 0, "elbow_up")
    with pytest.raises(ValueError, match="branch"):
        planar_ik(load("thesis_planar2"), 0, 0, "sideways")
