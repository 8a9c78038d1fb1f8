"""No exponential cost: the 24-joint generic chain (reference/chains.py, as bench/cost.py) through the command line.

A guard against blow-ups, not a speed test: `show`, `fk` (every method) and
`emit --quantities fk,tau` must finish within TIMEOUT seconds together, each in a fresh
process.  Before the recorded products and the floating-point home poses, `show` alone took
more than a minute at 6 joints and doubled per joint.  The outputs are checked too: the
pose printed by `fk`, the emitted C of fk and tau compiled and evaluated, all against an
independent numpy forward kinematics and recursion at one state.
"""

from __future__ import annotations

import ast
import ctypes
import math
import operator
import json
import re
import subprocess
import sys
import time
import warnings
from pathlib import Path

import numpy as np
import pytest

from derive.kinematics.forward import entries
from derive.models.loader import load_model_text
from reference.chains import generic_chain_text
from reference.fk import fk_np
from reference.rnea import rnea_np
from reference.serial_chain import num_chain

ROOT = Path(__file__).resolve().parents[1]

N = 24
TIMEOUT = 120.0  # seconds for the three commands together; they take a fraction of it


_OPS = {ast.Add: operator.add, ast.Sub: operator.sub, ast.Mult: operator.mul, ast.Div: operator.truediv,
        ast.Pow: operator.pow}
_FUNCS = {"sqrt": math.sqrt, "sin": math.sin, "cos": math.cos}


def _evaluate(node, names: dict[str, float]) -> float:
    """A printed arithmetic expression as a float: numbers, names, + - * / **, sqrt, sin, cos."""
    if isinstance(node, ast.Constant):
        return float(node.value)
    if isinstance(node, ast.Name):
        return names[node.id]
    if isinstance(node, ast.UnaryOp) and isinstance(node.op, ast.USub):
        return -_evaluate(node.operand, names)
    if isinstance(node, ast.BinOp):
        return _OPS[type(node.op)](_evaluate(node.left, names), _evaluate(node.right, names))
    if isinstance(node, ast.Call) and node.func.id in _FUNCS:
        return _FUNCS[node.func.id](*(_evaluate(a, names) for a in node.args))
    raise ValueError(f"unexpected {ast.dump(node)}")


def _derive(*argv, timeout: float) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "derive", *map(str, argv)], capture_output=True, text=True,
                          timeout=timeout, cwd=ROOT)


@pytest.mark.slow
def test_generic_24_joint_chain_show_fk_emit_within_the_guard(tmp_path):
    path = tmp_path / f"generic{N}.toml"
    path.write_text(generic_chain_text(N))
    out = tmp_path / "out"
    start = time.perf_counter()
    runs = {}
    for name, argv in (("show", ("show", path)), ("fk", ("fk", path)),
                       ("emit", ("emit", path, "--quantities", "fk,tau", "--out", out))):
        left = TIMEOUT - (time.perf_counter() - start)
        assert left > 0, f"{name} not reached within {TIMEOUT} s"
        runs[name] = run = _derive(*argv, timeout=left)
        assert run.returncode == 0, (name, run.stderr[-2000:])
    assert f"{N}. j{N} (" in runs["show"].stdout

    with warnings.catch_warnings():  # the random axes are normalised on load, with a warning each
        warnings.simplefilter("ignore")
        model = load_model_text(path.read_text(), str(path))
    ch = num_chain(model)
    # fk prints every method; the T of `fk` comes as recorded steps k0' = ... and T(i,j) = ...
    q = np.zeros(N)
    _, T_home = fk_np(ch, q)
    text = runs["fk"].stdout
    block = text[text.index("\nT:\n"):].split("\n", 2)[2]
    values: dict[str, float] = {}
    T = np.zeros((4, 4))
    for line in block.splitlines():
        if not line.startswith("  "):
            break
        # step names carry the mark of internal symbols (k0'), which no model symbol can: read as k0_
        label, expr = (part.replace("'", "_") for part in line.strip().split(" = ", 1))
        # at q = 0: C_j = 1, S_j = 0 (cos and sin of sums of joint variables likewise)
        expr = re.sub(r"\bC\d+\b", "1", re.sub(r"\bS\d+\b", "0", expr))
        expr = re.sub(r"\bq\d+\b", "0", expr)
        value = _evaluate(ast.parse(expr, mode="eval").body, values)
        m = re.fullmatch(r"T\((\d),(\d)\)", label)
        if m:
            T[int(m[1]) - 1, int(m[2]) - 1] = value
        else:
            values[label] = value
    np.testing.assert_allclose(T, T_home, atol=1e-9)

    manifest = json.loads((out / "manifest.json").read_text())
    lib = tmp_path / "libgeneric.so"
    subprocess.run(["gcc", "-std=c99", "-O1", "-shared", "-fPIC", *[str(out / e["c"]["source"])
                    for e in manifest["functions"]], "-o", str(lib), "-lm"], check=True, capture_output=True)
    c = ctypes.CDLL(str(lib))
    rng = np.random.default_rng(24)
    q, qd, qdd = (rng.uniform(-1.5, 1.5, N) for _ in range(3))

    def call(name, inputs, size):
        fn = getattr(c, name)
        fn.restype = ctypes.c_int
        arrays = [np.ascontiguousarray(x, dtype=np.float64) for x in inputs] + [np.zeros(size)]
        assert fn(*[a.ctypes.data_as(ctypes.POINTER(ctypes.c_double)) for a in arrays]) == 0
        return arrays[-1]

    _, T_q = fk_np(ch, q)
    np.testing.assert_allclose(call(f"generic{N}_fk", (q,), 16).reshape(4, 4), T_q, atol=1e-9)
    tau = rnea_np(ch, q, qd, qdd)
    np.testing.assert_allclose(call(f"generic{N}_tau", (q, qd, qdd), N), tau,
                               atol=1e-9 * max(1.0, float(np.max(np.abs(tau)))))


@pytest.mark.parametrize("method", ["Ke", "Kl", "fk", "poe_space", "dh_fk", "Kq", "jacobian", "frames"])
def test_recorded_steps_equal_the_closed_form(method):
    """What a long chain prints and emits instead of its closed form is the same matrix:
    with a budget of 0 every chain takes the recorded form (constants folded to floats);
    its steps substituted back must equal the exact closed form at random joint values."""
    import sympy as sp

    from derive import kinematics as kin
    from derive.models.loader import load

    model = load("puma560" if method == "dh_fk" else "thesis_puma")  # symbolic lengths; puma560 has DH
    point = sp.symbols("x y z", real=True)
    builds = {"Kq": (kin.Kq, (point,)), "frames": (lambda m, program=None: sp.Matrix.vstack(
        *kin.frames(m, program)), ())}
    build, args = builds.get(method, (getattr(kin, method), ()))
    recorded, steps = kin.structured(build, model, *args, budget=0)
    closed, none = kin.structured(build, model, *args)
    assert steps and not none
    values: dict = {}
    for s, e in steps:
        values[s] = e.xreplace(values)
    rng = np.random.default_rng(7)
    symbols = sorted(set().union(*(sp.sympify(e).free_symbols for e in entries(closed))), key=str)
    for _ in range(5):
        at = {s: sp.Float(rng.uniform(-2, 2)) for s in symbols}
        got = np.array([float(sp.sympify(e).xreplace(values).xreplace(at)) for e in entries(recorded)])
        want = np.array([float(sp.sympify(e).xreplace(at)) for e in entries(closed)])
        np.testing.assert_allclose(got, want, rtol=1e-12, atol=1e-12)
