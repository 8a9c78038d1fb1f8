"""Links without mass: emitted C stays finite and right, and qdd reports a singular M.

Two 4-joint chains (revolute, prismatic, revolute, revolute; generic axes, offsets and home
rotations).  In ``middle`` link 2 has no mass and no inertia: M stays positive definite.
In ``tip`` links 3 and 4 carry nothing, so joints 3 and 4 move no mass at all: rows and
columns 3, 4 of M are zero for every q.  For both, the C of ``derive emit`` is compiled and
τ, M and g are compared with the plain-numpy references of tests/reference/ (written
from the textbook, fed with the float numbers of the model); qdd returns 0 and M⁻¹(τ − h)
for ``middle``, and the code of the first zero pivot (3) for ``tip``.
"""

from __future__ import annotations

import ctypes
import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from derive.models.loader import load_model_text
from reference.crba import crba_np
from reference.gravity import gravity_np
from reference.rnea import rnea_np
from reference.serial_chain import num_chain

ROOT = Path(__file__).resolve().parents[1]
STRICT = ["-std=c99", "-O1", "-Wall", "-Wextra", "-Werror", "-Wno-unused-parameter", "-pedantic"]
BODY = 'mass = 2.5, com = [0.05, -0.1, 0.2], inertia = { ixx = 0.05, iyy = 0.04, izz = 0.07, ixy = 0.002 }'
JOINTS = [  # type, axis, xyz, rpy
    ("revolute", "[0.6, 0, 0.8]", "[0, 0, 0.3]", "[0.3, -0.2, 0.7]"),
    ("prismatic", "[0, 1, 0]", "[0.25, 0.1, 0]", "[1.1, 0.4, -0.6]"),
    ("revolute", "[0, 0.28, 0.96]", "[0, 0.4, 0.05]", "[-0.5, 0.3, 0.2]"),
    ("revolute", "[1, 0, 0]", "[0.3, 0, -0.1]", "[0.2, 0.9, 0.1]"),
]
MASSLESS = {"middle": (1,), "tip": (2, 3)}


def chain_text(case: str) -> str:
    lines = [f'id = "zero_{case}"']
    for j, (kind, axis, xyz, rpy) in enumerate(JOINTS):
        link = "mass = 0" if j in MASSLESS[case] else BODY
        lines += ["[[joints]]", f'name = "j{j + 1}"', f'type = "{kind}"',
                  f"local = {{ axis = {axis}, xyz = {xyz}, rpy = {rpy} }}", f"link = {{ {link} }}"]
    return "\n".join(lines) + "\n"


@pytest.fixture(scope="module", params=sorted(MASSLESS))
def emitted(request, tmp_path_factory):
    case = request.param
    tmp = tmp_path_factory.mktemp(case)
    path = tmp / f"zero_{case}.toml"
    path.write_text(chain_text(case))
    out = tmp / "out"
    subprocess.run([sys.executable, "-m", "derive", "emit", str(path), "--out", str(out),
                    "--quantities", "tau,M,g,qdd"], check=True, capture_output=True, cwd=tmp, timeout=600)
    manifest = json.loads((out / "manifest.json").read_text())
    sources = [str(out / e["c"]["source"]) for e in manifest["functions"]]
    lib = tmp / "libzero.so"
    subprocess.run(["gcc", *STRICT, "-shared", "-fPIC", *sources, "-o", str(lib), "-lm"], check=True,
                   capture_output=True)
    texts = {e["quantity"]: (out / e["c"]["source"]).read_text() for e in manifest["functions"]}
    return case, ctypes.CDLL(str(lib)), texts, num_chain(load_model_text(path.read_text(), str(path)))


def _call(lib, name: str, inputs, size: int) -> tuple[int, np.ndarray]:
    fn = getattr(lib, name)
    fn.restype = ctypes.c_int
    arrays = [np.ascontiguousarray(x, dtype=np.float64) for x in inputs] + [np.zeros(size)]
    code = fn(*[a.ctypes.data_as(ctypes.POINTER(ctypes.c_double)) for a in arrays])
    return code, arrays[-1]


def _states(n: int, count: int = 25):
    rng = np.random.default_rng(16)
    for _ in range(count):
        yield rng.uniform(-2, 2, n), rng.uniform(-2, 2, n), rng.uniform(-2, 2, n)


def test_emitted_code_has_no_nan_or_infinity(emitted):
    _, _, texts, _ = emitted
    for quantity, text in texts.items():
        for word in ("nan", "NAN", "INFINITY", "HUGE_VAL", "zoo", "1.0/0"):
            assert word not in text, (quantity, word)


def test_tau_M_g_are_finite_and_equal_the_numpy_recursion(emitted):
    case, lib, _, ch = emitted
    n = ch.n
    for q, qd, qdd in _states(n):
        code, tau = _call(lib, f"zero_{case}_tau", (q, qd, qdd), n)
        assert code == 0 and np.all(np.isfinite(tau))
        np.testing.assert_allclose(tau, rnea_np(ch, q, qd, qdd), rtol=1e-9, atol=1e-9)
        code, M = _call(lib, f"zero_{case}_m", (q,), n * n)
        assert code == 0 and np.all(np.isfinite(M))
        np.testing.assert_allclose(M.reshape(n, n), crba_np(ch, q), rtol=1e-9, atol=1e-9)
        code, g = _call(lib, f"zero_{case}_g", (q,), n)
        assert code == 0 and np.all(np.isfinite(g))
        np.testing.assert_allclose(g, gravity_np(ch, q), rtol=1e-9, atol=1e-9)
    if case == "tip":  # nothing moves with joints 3 and 4: their rows of M are zero
        assert np.all(M.reshape(n, n)[2:, :] == 0) and np.all(g[2:] == 0)


def test_forward_dynamics_solves_or_reports_the_singular_pivot(emitted):
    case, lib, _, ch = emitted
    n = ch.n
    for q, qd, applied in _states(n):
        code, qdd = _call(lib, f"zero_{case}_qdd", (q, qd, applied), n)
        if case == "tip":
            assert code == 3  # the first pivot that is zero: joint 3
            continue
        assert code == 0 and np.all(np.isfinite(qdd))
        bias = rnea_np(ch, q, qd, np.zeros(n))
        np.testing.assert_allclose(crba_np(ch, q) @ qdd, applied - bias, rtol=1e-8, atol=1e-8)
