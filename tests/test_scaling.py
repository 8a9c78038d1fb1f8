"""The scaling study: the op count of τ grows linearly with the number of joints.

Reads generated/scaling.csv (the staleness test proves it is what `make derive`
writes) and re-derives a few rows from scratch; the emitted τ of the study's
chains is checked against the independent numpy recursion.
"""

import csv

import numpy as np
import pytest

from derive.algebra.program import Program, lambdify
from derive.catalog import functions_for
from derive.codegen.passes import lower
from derive.reports import scaling
from reference.rnea import rnea_np
from reference.serial_chain import num_chain


@pytest.fixture(scope="module")
def table(repo_root):
    with open(repo_root / "generated" / "scaling.csv", newline="") as f:
        return list(csv.DictReader(f))


def test_columns_and_rows(table):
    assert list(table[0]) == scaling.COLUMNS
    assert [int(r["n"]) for r in table] == list(range(2, 13))
    for r in table:
        assert len(r["joints"]) == int(r["n"]) and set(r["joints"]) <= {"R", "P"}
        for q in scaling.QUANTITIES:
            assert int(r[f"{q}_ops"]) == int(r[f"{q}_mul"]) + int(r[f"{q}_add"])
    assert "P" in table[-1]["joints"] and "R" in table[-1]["joints"]


def test_each_chain_extends_the_previous_one():
    texts = [scaling.chain_text(n) for n in (5, 6)]
    assert texts[1].startswith(texts[0].replace('id = "random5"', 'id = "random6"'))


def test_tau_op_count_is_linear_in_n(table):
    n = np.array([int(r["n"]) for r in table], float)
    ops = np.array([int(r["tau_ops"]) for r in table], float)
    # a straight line explains the counts; no upward (quadratic) curvature
    b, a = np.polyfit(n, ops, 1)
    residual = ops - (a + b * n)
    assert np.max(np.abs(residual)) < 0.1 * ops[-1], residual
    c2 = np.polyfit(n, ops, 2)[0]
    assert c2 * 12**2 < 0.05 * ops[-1], f"quadratic term {c2:.2f} per n²"
    steps = np.diff(ops)
    assert np.all(steps > 0) and steps.max() < 3 * np.median(steps), steps
    print(f"\n  tau ops ≈ {a:.0f} + {b:.1f} n  (max residual {np.max(np.abs(residual)):.0f})")


def test_rows_rederived(table):
    for n in (3, 7):
        row = scaling.counts(scaling.chain(n), functions_for)
        assert {k: str(v) for k, v in row.items()} == table[n - 2]


def test_emitted_tau_of_a_study_chain_is_the_independent_recursion():
    model = scaling.chain(7)
    fn = functions_for(model, ("tau",))[0]
    low = lower(fn)
    program = Program()
    program.assignments.extend(low.temporaries)
    f = lambdify(program, [list(i.symbols) for i in fn.inputs], low.outputs[0])
    ch = num_chain(model)
    rng = np.random.default_rng(7)
    worst = 0.0
    for _ in range(100):
        q, qd, qdd = (rng.uniform(-2, 2, 7) for _ in range(3))
        got = np.asarray(f(q, qd, qdd), float).ravel()
        want = rnea_np(ch, q, qd, qdd)
        worst = max(worst, np.max(np.abs(got - want)) / max(1.0, np.max(np.abs(want))))
    assert worst < 1e-10, worst
