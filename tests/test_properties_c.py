"""Property-based tests over random serial chains, second half (see tests/test_properties.py):
Ṁ − 2C skew-symmetric for hypothesis chains, and a batch of random chains emitted as C,
compiled once with strict flags and checked against the independent numpy recursion.
"""

from __future__ import annotations

import ctypes
import random
import subprocess

import numpy as np
import pytest
import sympy as sp
from hypothesis import HealthCheck, given, settings

from derive.catalog import functions_for
from derive.codegen.emit import emit_c
from derive.codegen.passes import lower
from derive.dynamics import coriolis_matrix, mass_matrix
from derive.models.loader import load_model_text
from reference.compare import rel_err
from reference.crba import crba_np
from reference.finite_differences import directional_derivative
from reference.rnea import rnea_np
from reference.serial_chain import num_chain, to_float
from reference.strategies import ANGLES, AXES, chain_text, chains, floated, state, states


@pytest.mark.slow
@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(chains, state)
def test_mdot_minus_2c_is_skew(joints, seed):
    """Ṁ − 2C skew, Ṁ along q̇ by central differences of our M, C our Christoffel matrix."""
    model = floated(load_model_text(chain_text(joints), "<random>"), {})
    q, qd, _ = states(seed, model.dof)
    F = lambda xs: [sp.Float(v, 17) for v in xs]  # noqa: E731
    Mdot = directional_derivative(lambda x: to_float(mass_matrix(model, q=F(x))), q, qd, h=1e-6)
    C = to_float(coriolis_matrix(model, q=F(q), qd=F(qd)))
    S = Mdot - 2 * C
    assert np.abs(S + S.T).max() < 1e-5 * max(1.0, np.abs(S).max())


def _random_joints(rng: random.Random, n: int) -> list[dict]:
    out = []
    for _ in range(n):
        out.append({"type": rng.choice(["revolute", "revolute", "revolute", "prismatic"]),
                    "axis": rng.choice(AXES), "xyz": [f"{rng.randint(-5, 5)}/10" for _ in range(3)],
                    "rpy": [rng.choice(ANGLES) for _ in range(3)],
                    "link": {"mass": f"{rng.randint(1, 40)}/4", "com": [f"{rng.randint(-5, 5)}/10" for _ in range(3)],
                             "ab": (rng.randint(2, 20), rng.randint(2, 20)), "c": rng.random(),
                             "off": [rng.randint(-3, 3) for _ in range(3)]}})
    return out


EMITTED_CHAINS = 20


@pytest.mark.slow
def test_emitted_c_of_random_chains(tmp_path):
    """EMITTED_CHAINS chains of 2–7 joints: τ and M emitted as C (strict flags), one library, vs numpy."""
    rng = random.Random(2026)
    sources, entries = [], []
    for k in range(EMITTED_CHAINS):
        model = load_model_text(chain_text(_random_joints(rng, rng.randint(2, 7))).replace(
            'id = "random"', f'id = "chain{k}"'), f"<chain {k}>")
        for fn in functions_for(model, ("tau", "M"), prefix=f"chain{k}"):
            header, source = emit_c(lower(fn), f"{fn.name}.h")
            (tmp_path / f"{fn.name}.h").write_text(header)
            (tmp_path / f"{fn.name}.c").write_text(source)
            sources.append(str(tmp_path / f"{fn.name}.c"))
        entries.append(model)
    lib = tmp_path / "chains.so"
    subprocess.run(["gcc", "-std=c99", "-Wall", "-Wextra", "-Werror", "-pedantic", "-Wconversion", "-Wshadow",
                    "-O1", "-fPIC", "-shared", *sources, "-o", str(lib), "-lm"], check=True, capture_output=True)
    so = ctypes.CDLL(str(lib))
    P = ctypes.POINTER(ctypes.c_double)
    worst = 0.0
    for k, model in enumerate(entries):
        n, ch = model.dof, num_chain(model)
        for s in range(10):
            q, qd, qdd = states(1000 * k + s, n)
            tau, M = np.zeros(n), np.zeros(n * n)
            args = [np.ascontiguousarray(a) for a in (q, qd, qdd)]
            assert getattr(so, f"chain{k}_tau")(*[a.ctypes.data_as(P) for a in args], tau.ctypes.data_as(P)) == 0
            assert getattr(so, f"chain{k}_m")(args[0].ctypes.data_as(P), M.ctypes.data_as(P)) == 0
            worst = max(worst, rel_err(tau, rnea_np(ch, q, qd, qdd)), rel_err(M.reshape(n, n), crba_np(ch, q)))
    assert worst < 1e-11, worst
    print(f"\n  {EMITTED_CHAINS} random chains emitted as C: worst relative error vs numpy {worst:.1e}")
