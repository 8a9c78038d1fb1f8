"""Checks of derive/thesis/transcription.toml, the transcription of the thesis formulas.

The file is data: it records what the 2012 thesis prints, errors included, so these
tests check its form (every entry complete, every formula parseable, ids unique,
the required formulas present, `printed` copied verbatim), never whether a
formula is right.

derive.algebra.expr.parse_expression only calls the functions of derive.algebra.expr.FUNCTIONS;
its `symbols` mapping supplies values for names and cannot add callable names.
The notation calls of the transcription (qmul, skew, Ad, ...) are therefore
checked with ``ast.parse(s, mode="eval")`` and a whitelist walk (nothing is
evaluated); strings that use none of them also go through parse_expression.
"""

from __future__ import annotations

import ast
import os
import re
import tomllib
from collections import Counter
from pathlib import Path

import pytest
import sympy as sp

from derive.algebra.expr import FUNCTIONS, ExpressionError, parse_expression

DATA = Path(__file__).resolve().parents[1] / "derive" / "thesis" / "transcription.toml"
# The thesis text lives in shared/ beside the repository (not redistributed with it).
THESIS = Path(os.environ.get("DERIVE_THESIS_TEXT", Path(__file__).resolve().parents[2] / "shared" / "thesis"
                             / "000_fd245c8b180771dd.txt"))
PAPER_HEADING = "## Methodological and Comparative Study"  # the appended English paper

# the notation calls of the transcription (see the header of the TOML file)
FUNCS = {name: sp.Function(name) for name in (
    "qmul", "cross", "dot", "skew", "T", "inv", "Q", "W", "K", "Ad", "ad", "Adstar", "adstar",
    "diff", "Sum",
    # beyond the list: rotation R(angle, axis), translation t(axis, d) of 2.1.2 (6),
    # det, column vectors, quaternions [s, v], the norm ||q|| and A(theta) of 3.1.2
    "R", "t", "det", "vec", "quat", "norm", "A",
)}
CALLABLE = set(FUNCTIONS) | set(FUNCS)
KINDS = {"expression", "matrix", "vector", "equation", "statement", "table-row"}
REQUIRED = {"expression": ("text",), "matrix": ("rows",), "vector": ("items",),
            "equation": ("lhs", "rhs"), "statement": ("claim",), "table-row": ("fields",)}


def load() -> list[dict]:
    with DATA.open("rb") as handle:
        return tomllib.load(handle)["entry"]


ENTRIES = load()


def formula_strings(entry: dict):
    """Every expression string of an entry, with the field it comes from."""
    for key in ("text", "lhs", "rhs"):
        if key in entry:
            yield key, entry[key]
    for key in ("items", "times"):
        for n, value in enumerate(entry.get(key, [])):
            yield f"{key}[{n}]", value
    for i, row in enumerate(entry.get("rows", [])):
        for j, value in enumerate(row):
            yield f"rows[{i}][{j}]", value
    for name, value in entry.get("fields", {}).items():
        yield f"fields.{name}", value


STRINGS = [(e["id"], where, s) for e in ENTRIES for where, s in formula_strings(e)]


def whitelist_problems(text: str) -> list[str]:
    """What in ``text`` is outside the transcription syntax (empty list: all fine)."""
    try:
        tree = ast.parse(text.strip(), mode="eval")
    except SyntaxError as exc:
        return [f"syntax error: {exc.msg}"]
    problems = []
    for node in ast.walk(tree.body):
        if isinstance(node, (ast.operator, ast.unaryop, ast.expr_context)):
            continue
        if isinstance(node, ast.BinOp):
            if not isinstance(node.op, (ast.Add, ast.Sub, ast.Mult, ast.Div, ast.Pow)):
                problems.append(f"operator {type(node.op).__name__}")
        elif isinstance(node, ast.UnaryOp):
            if not isinstance(node.op, (ast.UAdd, ast.USub)):
                problems.append(f"unary operator {type(node.op).__name__}")
        elif isinstance(node, ast.Call):
            if not isinstance(node.func, ast.Name):
                problems.append("call of something other than a name")
            elif node.func.id not in CALLABLE:
                problems.append(f"call of unknown function {node.func.id!r}")
            elif node.func.id in FUNCTIONS and len(node.args) != FUNCTIONS[node.func.id][1]:
                problems.append(f"{node.func.id}() with {len(node.args)} arguments")
            if node.keywords or any(isinstance(a, ast.Starred) for a in node.args):
                problems.append("keyword or starred arguments")
        elif isinstance(node, ast.Name):
            if node.id.startswith("__"):
                problems.append(f"name {node.id!r}")
        elif isinstance(node, ast.Constant):
            if isinstance(node.value, bool) or not isinstance(node.value, (int, float)):
                problems.append(f"constant {node.value!r}")
        else:
            problems.append(type(node).__name__)
    return problems


def calls(text: str) -> set[str]:
    return {n.func.id for n in ast.walk(ast.parse(text.strip(), mode="eval"))
            if isinstance(n, ast.Call) and isinstance(n.func, ast.Name)}


# --- form ------------------------------------------------------------------------

def test_file_parses_and_has_entries():
    assert isinstance(ENTRIES, list) and len(ENTRIES) > 100


def test_ids_are_unique():
    counts = Counter(e.get("id") for e in ENTRIES)
    assert [i for i, c in counts.items() if c > 1] == []


@pytest.mark.parametrize("entry", ENTRIES, ids=lambda e: str(e.get("id")))
def test_entry_is_complete(entry):
    for key in ("id", "section", "kind", "printed"):
        assert isinstance(entry.get(key), str) and entry[key].strip(), f"missing {key}"
    assert re.fullmatch(r"[23](\.\d+)*", entry["section"]), entry["section"]
    assert entry["kind"] in KINDS
    for key in REQUIRED[entry["kind"]]:
        assert key in entry, f"{entry['kind']} entry without {key}"
    if entry["kind"] == "matrix":
        rows = entry["rows"]
        assert rows and all(isinstance(r, list) and len(r) == len(rows[0]) > 0 for r in rows)
    if entry["kind"] == "vector":
        assert entry["items"]
    if entry["kind"] == "table-row":
        assert entry["fields"] and all(isinstance(v, str) for v in entry["fields"].values())
    if entry["kind"] == "statement":
        assert isinstance(entry["claim"], str) and entry["claim"].strip()
    if "note" in entry:
        assert isinstance(entry["note"], str) and entry["note"].strip()
    # an id that names a section starts with that section
    if re.match(r"\d", entry["id"]):
        assert entry["id"].startswith(entry["section"]), (entry["id"], entry["section"])
    for _, value in formula_strings(entry):
        assert isinstance(value, str) and value.strip()


# --- formulas --------------------------------------------------------------------

@pytest.mark.parametrize("ident, where, text", STRINGS, ids=[f"{i}:{w}" for i, w, _ in STRINGS])
def test_formula_is_in_the_transcription_syntax(ident, where, text):
    assert whitelist_problems(text) == []


def test_whitelist_rejects_what_it_should():
    for bad in ("x.y", "x[0]", "lambda: 1", "a < b", "'s'", "f(x)", "sin(x, y)", "a % b",
                "a ^ b", "x if y else z", "qmul(a, b=c)", "(a, b)", "[a]", "__x"):
        assert whitelist_problems(bad), bad
    assert whitelist_problems("qmul(quat(cos(pi/4), vec(0, 0, sin(pi/4))), V) - 2*x**2") == []


def test_plain_formulas_parse_with_the_project_parser():
    """Strings without notation calls go through derive.algebra.expr.parse_expression."""
    checked = 0
    for ident, where, text in STRINGS:
        if calls(text) - set(FUNCTIONS):
            continue
        try:
            result = parse_expression(text, allow_unknown=True, where=f"{ident}: {where}")
        except ExpressionError as exc:  # only the parser's size limits may refuse a formula
            assert "too large" in str(exc) or "longer than" in str(exc), str(exc)
            continue
        assert isinstance(result, sp.Basic)
        checked += 1
    assert checked > 500


# --- coverage --------------------------------------------------------------------

def ids_in(section: str) -> set[str]:
    return {e["id"] for e in ENTRIES if e["section"] == section}


def test_section_counts():
    ids = {e["id"] for e in ENTRIES}
    grid = {(i, j) for i in range(1, 5) for j in range(1, 5)}
    for name in ("Ke", "KL"):
        found = {tuple(map(int, m.groups())) for i in ids if (m := re.fullmatch(rf"{name}\((\d),(\d)\)", i))}
        assert found == grid, name
    assert all(e["section"] == "3.1.2" for e in ENTRIES if e["id"].startswith("Ke("))
    assert all(e["section"] == "3.1.3" for e in ENTRIES if e["id"].startswith("KL("))
    assert len(ids_in("2.1.4")) >= 27
    assert len(ids_in("3.2.1")) >= 20


@pytest.mark.parametrize("section, numbers", [
    ("2.1.1", range(1, 6)), ("2.1.2", [6]), ("2.1.4", range(1, 28)), ("2.3.1", range(1, 11)),
    ("2.3.2", range(1, 3)), ("2.3.3", range(1, 9)),
])
def test_every_numbered_equation_is_present(section, numbers):
    assert [n for n in numbers if f"{section} ({n})" not in ids_in(section)] == []


def test_named_formulas_are_present():
    ids = {e["id"] for e in ENTRIES}
    wanted = {"tau1", "tau2", "f1x", "f1y", "f2x", "f2y", "3.3 (a)", "3.3 (b)", "3.3 k",
              "3.1.2 A3", "3.1.3 A2", "3.1.2 example K", "3.1.4 step theta6 q", "3.2.1 V2",
              "3.2.1 J1", "3.2.2 tau1", "3.2.2 T2", "table 3.1 J4", "2.1.1 R(Phi,k)",
              "3.2.2 tau2", "3.3 J", "3.1.5 (C = D)", "3.4 app2 y(t)"}
    wanted |= {f"table 3.1 J{n}" for n in range(1, 7)}
    wanted |= {f"3.1.{s} A{n}" for s in (2, 3) for n in range(1, 7)}
    for step in ("theta6", "theta5", "theta4", "theta3", "theta2", "theta1"):
        wanted |= {f"3.1.4 step {step} {part}" for part in ("q", "V", "V'", "V' product")}
    assert sorted(wanted - ids) == []


# --- fidelity --------------------------------------------------------------------

@pytest.fixture(scope="module")
def thesis_text():
    if not THESIS.is_file():
        pytest.skip(f"thesis text not available at {THESIS}")
    return THESIS.read_text(encoding="utf-8")


def test_printed_is_verbatim_from_chapters_2_and_3(thesis_text):
    start = thesis_text.index("#### 2.1.1.")
    end = thesis_text.index(PAPER_HEADING)
    body = thesis_text[start:end]
    missing = [e["id"] for e in ENTRIES if e["printed"] not in body]
    assert missing == []
