"""generated/ops.md: every emitted function's counts, and the thesis's Ke / KL / Kq cost table."""

import json
import re
from pathlib import Path

from derive.codegen.passes import lower
from derive.reports.ops import KINDS, thesis_method_functions

ROOT = Path(__file__).resolve().parents[1]
OPS = (ROOT / "generated" / "ops.md").read_text(encoding="utf-8")
MANIFEST = json.loads((ROOT / "generated" / "manifest.json").read_text(encoding="utf-8"))


def test_every_manifest_function_is_listed_with_its_counts():
    for e in MANIFEST["functions"]:
        row = f"| `{e['name']}` | {e['model']} | {e['quantity']} | " + " | ".join(str(e["ops"][k]) for k in KINDS)
        assert row in OPS, e["name"]


def test_thesis_method_table_counts_the_three_methods():
    rows = re.findall(r"^\| (full transform|tool point) \| (K\w+) [^|]*\| (.*) \|$", OPS, re.M)
    assert [m for _, m, _ in rows] == ["Ke", "KL", "Kq", "Ke", "KL", "Kq"]
    for (what, _, counts), (_, _, fn) in zip(rows, thesis_method_functions()):
        ops = lower(fn).ops
        assert counts.split(" | ") == [str(ops[k]) for k in KINDS[:5]], what


def test_symbolic_puma_tau_meets_the_op_count_target():
    """60 symbolic inertial parameters: mul + add <= 630 (the best Python peer needs 512 + 454)."""
    ops = next(e["ops"] for e in MANIFEST["functions"] if e["name"] == "puma560_sym_tau")
    assert ops["mul"] + ops["add"] <= 630, ops


def test_numeric_puma_tau_is_cheaper_than_the_symbolic_one():
    num = next(e["ops"] for e in MANIFEST["functions"] if e["name"] == "puma560_tau")
    sym = next(e["ops"] for e in MANIFEST["functions"] if e["name"] == "puma560_sym_tau")
    assert num["mul"] + num["add"] < sym["mul"] + sym["add"]


def test_factoring_ends_on_float_coefficients():
    """Rotations folded into floats (a long URDF chain) give sums whose terms share a Float
    coefficient; dividing by it leaves Float(1.0), which SymPy does not equal 1: a unit all the same."""
    import sympy as sp

    from derive.codegen.ir import Function, Input, Output

    x, y, z = sp.symbols("x y z", real=True)
    value = sp.Float(2.0) * x + sp.Float(2.0) * y + sp.Float(0.5) * x * z + sp.Float(0.5) * y * z
    fn = Function("f", "m", "fk", "doc", (Input("q", (x, y, z)),), (Output("T", sp.ImmutableMatrix([value])),))
    low = lower(fn)  # recursed without end before
    expr = low.outputs[0][0]
    for s, e in reversed(low.temporaries):
        expr = expr.xreplace({s: e})
    assert sp.expand(expr - value) == 0
