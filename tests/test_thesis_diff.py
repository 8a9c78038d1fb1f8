"""The thesis diff: every transcribed formula checked, generated/thesis/ consistent with it.

The checker runs once per test session (``outputs.results`` is cached; the
staleness test of generated/ shares the run).  Mismatch differences and match
claims are re-examined here from the generated JSON with an independent reading
of the notation (C1 = cos(theta1), s12 = sin(theta1 + theta2)), not by asking
the checker again.
"""

from __future__ import annotations

import json
import math
import random
import re
from collections import Counter
from pathlib import Path

import pytest
import sympy as sp

from derive import cli
from derive.algebra.expr import ExpressionError, parse_expression, symbol
from derive.thesis import check, outputs, prose
from derive.thesis.algebra import NotationError, Quat, as_matrix, compare, evaluate, quaternion_env

ROOT = Path(__file__).resolve().parents[1]
GENERATED = ROOT / "generated" / "thesis"
ENTRIES = check.load_entries()


@pytest.fixture(scope="module")
def results():
    return outputs.results()


@pytest.fixture(scope="module")
def diff():
    return json.loads((GENERATED / "diff.json").read_text(encoding="utf-8"))


# --- the registry ----------------------------------------------------------------------

def test_every_entry_has_exactly_one_check():
    registry = check.registry()
    assert sorted(registry) == sorted(e["id"] for e in ENTRIES)


def test_run_refuses_a_missing_or_unknown_check():
    entries = ENTRIES[:2]
    with pytest.raises(KeyError, match="no thesis check"):
        check.run(entries, {entries[0]["id"]: check.not_checkable()})
    with pytest.raises(KeyError, match="not in the transcription"):
        check.run(entries[:1], {entries[0]["id"]: check.not_checkable(), "nope": check.not_checkable()})


def test_a_check_that_raises_is_a_checker_failure():
    def broken(entry):
        raise ZeroDivisionError("bug")
    with pytest.raises(RuntimeError, match="failed"):
        check.run(ENTRIES[:1], {ENTRIES[0]["id"]: broken})


def test_a_mismatch_without_explanation_is_refused():
    verdict = check.verdict_of(compare(sp.Symbol("x"), 0), 0)
    assert verdict.status == "mismatch"
    with pytest.raises(AssertionError, match="explanation"):
        check.with_prose("an entry without texts", verdict, None)
    with pytest.raises(RuntimeError, match="needs an explanation"):
        check.run(ENTRIES[:1], {ENTRIES[0]["id"]: lambda entry: verdict}, texts={})


def test_a_check_that_writes_its_own_prose_is_refused():
    verdict = check.Verdict("match", 0, explanation="words in the code")
    with pytest.raises(ValueError, match="own prose"):
        check.with_prose(ENTRIES[0]["id"], verdict, None)


# --- the comparison itself ----------------------------------------------------------------

def test_compare_proves_trig_identities_and_finds_witnesses():
    a, b = symbol("a"), symbol("b")
    same = compare(sp.sin(a + b), sp.sin(a) * sp.cos(b) + sp.cos(a) * sp.sin(b))
    assert same.equal and same.method == "exact"
    other = compare(sp.sin(a + b), sp.sin(a) * sp.cos(b) - sp.cos(a) * sp.sin(b))
    assert not other.equal and other.method == "witness"
    w = {symbol(k): v for k, v in other.witness.items()}
    assert abs(float(other.difference_value.subs(w))) > 1e-3


def test_compare_refuses_different_shapes():
    with pytest.raises(NotationError):
        compare(sp.Matrix([1, 2]), sp.Matrix([1, 2, 3]))


def test_notation_quaternions_follow_hamilton():
    env = quaternion_env()
    assert evaluate("qmul(i, j)", env) == env["k"]
    assert evaluate("qmul(j, i)", env) == -env["k"]
    assert evaluate("i*j*k", env) == Quat.of(-1)


def test_notation_calls_are_a_whitelist():
    for bad in ("__import__('os')", "open('x')", "x.real", "eval('1')", "T.__class__"):
        with pytest.raises(NotationError):
            evaluate(bad, {})


# --- diff.json ----------------------------------------------------------------------

def test_diff_json_has_one_record_per_entry_in_order(diff):
    assert [r["id"] for r in diff] == [e["id"] for e in ENTRIES]
    assert [r["section"] for r in diff] == [e["section"] for e in ENTRIES]
    for r in diff:
        assert r["status"] in ("match", "mismatch", "not-checkable"), r["id"]
        assert {"id", "section", "status", "thesis", "derived"} <= set(r), r["id"]
        if r["status"] == "mismatch":
            assert r["explanation"].strip() and r["consequence"].strip(), r["id"]
            assert r["category"] in ("formula", "text"), r["id"]
            assert r["difference"] not in (None, "", "0"), r["id"]
        elif r["status"] == "not-checkable":
            assert r["explanation"].strip(), r["id"]
        else:
            assert "difference" not in r, r["id"]


def test_every_section_is_checked(diff):
    counts = Counter(r["section"] for r in diff)
    checked = Counter(r["section"] for r in diff if r["status"] != "not-checkable")
    for section, n in counts.items():
        assert checked[section] >= n / 2, f"section {section}: only {checked[section]} of {n} checked"


def test_mismatch_differences_are_really_non_zero(results):
    for r in results:
        v = r.verdict
        if v.status != "mismatch" or r.entry["kind"] == "statement":
            continue
        if isinstance(v.difference, str):
            assert v.difference.strip(), r.entry["id"]
            continue
        d = as_matrix(v.difference)
        point = {s: sp.Float(v.witness.get(s.name, 0.731), 30) for s in d.free_symbols}
        size = max(abs(complex(sp.N(e.xreplace(point), 20))) for e in d)
        assert size > 1e-9, (r.entry["id"], d, point)


# --- matches, re-read from the JSON ------------------------------------------------

def _scalar_env(text: str) -> dict:
    """C1 / S1 / c12 / s12 as cos / sin of the thesis's joint angles (sums for c12);
    theta1dot, theta1ddot as omega1, epsilon1 (3.2.1: the thesis's own names of the rates)."""
    env = {}
    for n, dots in re.findall(r"\btheta(\d)(d+ot)\b", text):
        env[f"theta{n}{dots}"] = symbol(("omega" if dots == "dot" else "epsilon") + n)
    for name in set(re.findall(r"\b[CScs]\d+\b", text)):
        angle = sum((symbol(f"theta{d}") for d in name[1:]), sp.Integer(0))
        env[name] = (sp.cos if name[0] in "Cc" else sp.sin)(angle)
    return env


def _plain(text: str):
    try:
        return parse_expression(text, _scalar_env(text), allow_unknown=True)
    except ExpressionError:
        return None


def _numerically_equal(a: sp.Expr, b: sp.Expr) -> bool:
    free = sorted((a - b).free_symbols, key=lambda s: s.name)
    f = sp.lambdify(free, a - b, modules="math")
    rng = random.Random(7)
    for _ in range(20):
        try:
            value = f(*(rng.uniform(-1.5, 1.5) for _ in free))
        except (ValueError, ZeroDivisionError):
            continue
        if not math.isclose(value, 0, abs_tol=1e-8):
            return False
    return True


def _pairs(record: dict):
    """(printed text, derived text) pairs of a record whose values are plain scalar formulas."""
    thesis, derived = record["thesis"], record["derived"]
    if isinstance(thesis, str) and isinstance(derived, str) and " = " not in thesis:
        yield thesis, derived
    elif isinstance(thesis, list) and isinstance(derived, list) and len(thesis) == len(derived):
        for a, b in zip(thesis, derived):
            if isinstance(a, list) and isinstance(b, list) and len(a) == len(b):
                yield from zip(a, b)
            elif isinstance(a, str) and isinstance(b, str):
                yield a, b


def test_matches_are_really_equal_when_read_back_from_the_json(diff):
    checked = 0
    for r in diff:
        if r["status"] != "match" or not r["section"].startswith(("3.1.2", "3.1.3", "3.2", "3.3")):
            continue
        for a, b in _pairs(r):
            pa, pb = _plain(a), _plain(b)
            if pa is None or pb is None or (pa.is_Symbol and pa != pb):
                continue  # not a plain formula, or a name printed for a formula given elsewhere (f1x)
            assert _numerically_equal(pa, pb), (r["id"], a, b)
            checked += 1
    assert checked >= 100


def test_ke_and_kl_entries_read_back_from_the_json(diff):
    by_id = {r["id"]: r for r in diff}
    for name in ("Ke", "KL"):
        for i in range(1, 5):
            for j in range(1, 5):
                r = by_id[f"{name}({i},{j})"]
                same = _numerically_equal(_plain(r["thesis"]), _plain(r["derived"]))
                assert same == (r["status"] == "match"), r["id"]


# --- findings that the issue names ------------------------------------------------------

@pytest.mark.parametrize("ident", ["Ke(1,3)", "Ke(2,3)"])
def test_known_ke_misprints_are_found(results, ident):
    v = {r.entry["id"]: r.verdict for r in results}[ident]
    assert v.status == "mismatch"
    assert "S4" in v.explanation


def test_all_kl_entries_and_the_worked_examples_match(results):
    v = {r.entry["id"]: r.verdict for r in results}
    for i in range(1, 5):
        for j in range(1, 5):
            assert v[f"KL({i},{j})"].status == "match"
    for ident in ("3.1.2 example K", "3.1.2 example p'", "3.1.3 example K", "3.1.3 example p'",
                  "3.1.5 C - D", "3.1.5 result P"):
        assert v[ident].status == "match", ident


# --- generated files and the command -----------------------------------------------

@pytest.mark.slow
def test_generated_thesis_files_are_current(results):
    for name, text in outputs.products().items():
        path = ROOT / "generated" / name
        assert path.read_text(encoding="utf-8") == text, f"{name} is stale: run `make derive`"


def test_errata_lists_every_mismatch(results):
    errata = (GENERATED / "ERRATA.md").read_text(encoding="utf-8")
    wrong = [r.entry["id"] for r in results if r.verdict.status == "mismatch"]
    assert wrong
    for ident in wrong:
        assert f"### {ident} (section" in errata, ident
    assert errata.count("\n### ") == len(wrong)
    for category, title in (("formula", "## Errors in formulas"), ("text", "## Errors in the text")):
        n = sum(r.verdict.category == category for r in results if r.verdict.status == "mismatch")
        assert re.search(rf"^{title}.*\({n}\)$", errata, re.M), title


def test_formulas_txt_lists_ke_kl_tau_and_forces():
    text = (GENERATED / "formulas.txt").read_text(encoding="utf-8")
    for label in ["Ke(1,1)", "Ke(4,4)", "KL(3,4)", "tau1", "tau2", "f1x", "f1y", "f2x", "f2y"]:
        assert re.search(rf"^{re.escape(label)} = ", text, re.M), label
    tex = (GENERATED / "formulas.tex").read_text(encoding="utf-8")
    assert r"\tau_{1} &=" in tex and "Ke(1,1) &=" in tex and r"\begin{align*}" in tex


def test_formulas_txt_agrees_with_the_transcription_where_the_thesis_is_right(diff):
    text = (GENERATED / "formulas.txt").read_text(encoding="utf-8")
    ours = dict(re.findall(r"^(\S+) = (.+)$", text, re.M))
    by_id = {r["id"]: r for r in diff}
    for label, formula in ours.items():
        if label in by_id and by_id[label]["section"].startswith("3.1"):
            same = _numerically_equal(_plain(formula), _plain(by_id[label]["thesis"]))
            assert same == (by_id[label]["status"] == "match"), label


def test_cli_prints_the_summary_and_exits_zero_despite_thesis_errors(capsys, monkeypatch, results):
    monkeypatch.setattr(outputs, "results", lambda: results)  # this module's run: the CLI prints it
    assert cli.main(["thesis-diff", "--list", "mismatch"]) == 0
    out = capsys.readouterr().out
    total = [line for line in out.splitlines() if line.startswith("all ")]
    n_wrong = sum(r.verdict.status == "mismatch" for r in results)
    assert total and total[0].split()[1:] == [str(len(results)),
                                              str(sum(r.verdict.status == "match" for r in results)),
                                              str(n_wrong),
                                              str(sum(r.verdict.status == "not-checkable" for r in results))]
    assert out.count("\nmismatch ") + out.startswith("mismatch ") == n_wrong


def test_cli_exits_non_zero_when_a_check_fails(monkeypatch, capsys):
    def broken():
        raise RuntimeError("thesis check 'x' failed: bug")
    monkeypatch.setattr(outputs, "results", broken)
    assert cli.main(["thesis-diff"]) == 1
    assert "checker failed" in capsys.readouterr().err


# --- the words of every verdict (derive/thesis/sections_*.toml), over the same run -------------

def test_every_verdict_that_needs_words_has_them(results):
    by_id = check.prose_by_id()
    for r in results:
        key, v = r.entry["id"], r.verdict
        if v.status != "match":
            assert key in by_id and v.explanation.strip(), key
        if v.status == "mismatch":
            assert v.consequence.strip(), key
            assert v.derived is not None and v.difference is not None, key


def test_every_placeholder_of_every_entry_is_a_value_of_its_check(results):
    by_id = check.prose_by_id()
    missing = {}
    for r in results:
        key = r.entry["id"]
        if key in by_id:
            found = prose.unfilled(key, by_id[key], r.verdict.values)
            if found:
                missing[key] = found
    assert not missing
    assert sum(bool(r.verdict.values) for r in results) >= 20  # the computed sentences are there


def test_no_filled_text_keeps_a_placeholder(results):
    for r in results:
        v = r.verdict
        for text in (v.explanation, v.consequence, v.derived, v.difference):
            if isinstance(text, str):
                assert "${" not in text, r.entry["id"]
