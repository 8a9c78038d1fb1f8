"""Tests of derive.algebra.expr: exact numbers, the whitelist, and hostile input."""

from __future__ import annotations

import builtins
import string
import time
from decimal import Decimal
from fractions import Fraction

import pytest
import sympy as sp
from hypothesis import given, settings, strategies as st

from derive.algebra.expr import CONSTANTS, FUNCTIONS, ExpressionError, parse_expression, symbol

x, y, L2, D4 = (symbol(n) for n in ("x", "y", "L2", "D4"))
SYMS = {"x": x, "y": y, "L2": L2, "D4": D4}


# --- numbers -------------------------------------------------------------------

@pytest.mark.parametrize("value, expected", [
    (0.5, sp.Rational(1, 2)),
    (0.1, sp.Rational(1, 10)),
    (3, sp.Integer(3)),
    (-7, sp.Integer(-7)),
    (1e-5, sp.Rational(1, 100000)),
    (Decimal("0.25"), sp.Rational(1, 4)),
    (Decimal("1.10"), sp.Rational(11, 10)),
    ("9.81", sp.Rational(981, 100)),
    ("1e-3", sp.Rational(1, 1000)),
    ("2.5E2", sp.Integer(250)),
    ("1_000.5", sp.Rational(2001, 2)),
    ("0.1 + 0.2", sp.Rational(3, 10)),
    ("0x10", sp.Integer(16)),
    ("-sqrt(2)/2", -sp.sqrt(2) / 2),
    ("pi/2", sp.pi / 2),
])
def test_numbers_are_exact(value, expected):
    result = parse_expression(value)
    assert result == expected
    assert not result.has(sp.Float)


@pytest.mark.parametrize("value", [
    float("inf"), float("-inf"), float("nan"), Decimal("NaN"), Decimal("Infinity"),
    "1e999", "-1e999", 10**40, "1" * 31, Decimal("1e-999999"),
])
def test_non_finite_or_oversized_numbers_are_rejected(value):
    with pytest.raises(ExpressionError):
        parse_expression(value)


@pytest.mark.parametrize("value", [True, False, None, [1], {"a": 1}, (1,), b"1", 1j])
def test_non_number_values_are_rejected(value):
    with pytest.raises(ExpressionError, match="expected a number or an expression string"):
        parse_expression(value)


# --- names, functions, arithmetic -------------------------------------------------

def test_symbols_and_constants():
    assert parse_expression("L2 + D4", SYMS) == L2 + D4
    assert parse_expression("pi", SYMS) is sp.pi
    assert CONSTANTS["pi"] is sp.pi
    # the caller's symbols come before the built-in constants
    assert parse_expression("pi", {"pi": x}) == x
    assert parse_expression("2*L", {"L": sp.Rational(1, 2)}) == 1
    assert parse_expression("2*L", {"L": 0.25}) == sp.Rational(1, 2)


@pytest.mark.parametrize("name", sorted(FUNCTIONS))
def test_every_function(name):
    function, arity = FUNCTIONS[name]
    text = f"{name}(y, x)" if arity == 2 else f"{name}(x)"
    expected = function(y, x) if arity == 2 else function(x)
    assert parse_expression(text, SYMS) == expected


def test_function_table():
    assert FUNCTIONS["abs"] == (sp.Abs, 1)
    assert FUNCTIONS["atan2"] == (sp.atan2, 2)
    assert parse_expression("atan2(1, 1)") == sp.pi / 4
    assert parse_expression("abs(-3)") == 3


@pytest.mark.parametrize("text, fragment", [
    ("atan2(x)", r"atan2\(\) takes 2 arguments, got 1"),
    ("atan2(x, y, 1)", "takes 2 arguments, got 3"),
    ("sin(x, y)", r"sin\(\) takes 1 argument, got 2"),
    ("sin()", "got 0"),
    ("sin(x=1)", "keyword"),
    ("sin(*x)", "starred"),
    ("sin", "is not called"),
])
def test_call_shape_errors(text, fragment):
    with pytest.raises(ExpressionError, match=fragment):
        parse_expression(text, SYMS)


@pytest.mark.parametrize("text, expected", [
    ("-x**2", -(x**2)),
    ("(-x)**2", x**2),
    ("2*x - x", x),
    ("+x", x),
    ("--x", x),
    ("2**3**2", sp.Integer(512)),
    ("2**-1", sp.Rational(1, 2)),
    ("1 - 2 - 3", sp.Integer(-4)),
    ("8/4/2", sp.Integer(1)),
    ("(1 + 2)*3", sp.Integer(9)),
    ("1 + 2*3", sp.Integer(7)),
    ("x**0.5", sp.sqrt(x)),
    ("  L2 + D4\t", L2 + D4),
])
def test_arithmetic_and_precedence(text, expected):
    assert parse_expression(text, SYMS) == expected


# --- rejection of hostile or broken input -------------------------------------------

@pytest.mark.parametrize("text, fragment", [
    ("__import__('os').system('echo hi')", "attribute access is not allowed"),
    ("__import__('os')", "function '__import__' is not allowed; allowed: abs"),
    ("().__class__", "attribute access is not allowed"),
    ("lambda: 1", "lambda is not allowed"),
    ("x.real", "attribute access is not allowed"),
    ("a[0]", "subscripting is not allowed"),
    ("'text'", "string literal is not allowed"),
    ("f'{x}'", "f-string is not allowed"),
    ("(x:=1)", "assignment expression"),
    ("eval('1')", "function 'eval' is not allowed; allowed: "),
    ("open('f')", "function 'open' is not allowed"),
    ("getattr(x, 'real')", "function 'getattr' is not allowed"),
    ("x if y else z", "conditional expression is not allowed"),
    ("x < y", "comparison is not allowed"),
    ("x and y", "'and'/'or' is not allowed"),
    ("[x for x in y]", "not allowed"),
    ("(1, 2)", "not allowed"),
    ("1j", "complex literal is not allowed"),
    ("x % 2", "operator '%' is not allowed"),
    ("not x", "operator 'not' is not allowed"),
    ("2^3", r"use \*\* for powers"),
    ("(x+1)(2)", "only named functions can be called"),
    ("__x", "'__x' is not allowed"),
    ("9**9**9", "exponent 387420489 is too large"),
    ("x**65", "exponent 65 is too large"),
    ("(2**64)**64", "more than 512 bits"),
    ("1/0", "division by zero or undefined value"),
    ("1/(2-2)", "division by zero or undefined value"),
    ("log(0)", "division by zero or undefined value"),
    ("0**-1", "division by zero or undefined value"),
    ("atan2(0, 0)", "division by zero or undefined value"),
    ("(" * 200 + "1" + ")" * 200, "nested more than 40 deep"),
    ("-" * 60 + "1", "nested at most 40 deep"),
    ("+".join(["x"] * 150), "at most 200 parts"),
    ("1+" * 600 + "1", "longer than 1000 characters"),
    ("exp(10**29*log(2))", "too large"),
    ("exp(10**20*log(1 + 10**-20))", "exponent 100000000000000000000 is too large"),
    ("exp(exp(exp(100)))", "too large"),
    ("", "not a valid expression"),
    ("1 +", "not a valid expression"),
    ("x = 1", "not a valid expression"),
    ("import os", "not a valid expression"),
    ("\x00", "not a valid expression"),
])
def test_rejected(text, fragment):
    with pytest.raises(ExpressionError, match=fragment) as info:
        parse_expression(text, SYMS)
    # the offending text is always quoted (long texts in a truncated form)
    assert repr(text)[:60] in str(info.value)


def test_denial_of_service_inputs_are_rejected_fast():
    start = time.perf_counter()
    for text in ["9**9**9", "(x**64)**64**64", "sqrt(2**511 + 1)", "10**29**64",
                 "exp(1)**(10**20*log(3))", "sinh(sinh(exp(100)))", "2**exp(exp(exp(9)))",
                 "cos(pi/2**400)", "(2*exp(1000))**64"]:
        with pytest.raises(ExpressionError):
            parse_expression(text, SYMS)
    assert time.perf_counter() - start < 1


def test_hostile_payload_never_runs(tmp_path, monkeypatch):
    target = tmp_path / "pwned"
    calls = []

    def forbidden(*args, **kwargs):
        calls.append(args)
        raise AssertionError("text was evaluated")

    for module, name in [(builtins, "eval"), (builtins, "exec"), (sp, "sympify"),
                         (sp, "parse_expr")]:
        monkeypatch.setattr(module, name, forbidden)
    payloads = [
        f"open({str(target)!r}, 'w').write('x')",
        f"__import__('os').system('touch {target}')",
        f"__import__('pathlib').Path({str(target)!r}).touch()",
        f"exec(\"open({str(target)!r}, 'w')\")",
        f"eval(\"open({str(target)!r}, 'w')\")",
        "[c for c in ().__class__.__base__.__subclasses__()]",
        f"(lambda: open({str(target)!r}, 'w'))()",
    ]
    for payload in payloads:
        with pytest.raises(ExpressionError):
            parse_expression(payload, allow_unknown=True)
    assert parse_expression("L2 + sin(pi/2)", SYMS) == L2 + 1
    assert not target.exists()
    assert calls == []


# --- unknown names, symbol(), messages ---------------------------------------------

def test_unknown_symbol_is_named_with_known_ones():
    with pytest.raises(ExpressionError, match="unknown symbol 'L9'; known symbols: D4, L2, x, y"):
        parse_expression("L2 + L9", SYMS)
    with pytest.raises(ExpressionError, match="no symbols are defined"):
        parse_expression("q")
    many = {f"s{i:02d}": symbol(f"s{i:02d}") for i in range(25)}
    with pytest.raises(ExpressionError, match=r"s09, \.\.\. \(15 more\)"):
        parse_expression("q", many)


def test_allow_unknown_creates_real_symbols():
    result = parse_expression("q1 + 2*q2", allow_unknown=True)
    q1, q2 = sp.Symbol("q1", real=True), sp.Symbol("q2", real=True)
    assert result == q1 + 2 * q2
    assert all(s.is_real for s in result.free_symbols)
    assert parse_expression("q1", allow_unknown=True) == symbol("q1")
    for text in ["__class__", "sin", "θ"]:
        with pytest.raises(ExpressionError):
            parse_expression(text, allow_unknown=True)


def test_symbol_factory():
    q = symbol("q_1")
    assert q == sp.Symbol("q_1", real=True) and q.is_real
    for bad in ["", "1a", "a b", "x.y", "a-b", "__x", "__init__", "sin", "atan2", "pi",
                "lambda", "θ", 3, None]:
        with pytest.raises(ExpressionError):
            symbol(bad)


def test_where_prefix_and_offending_text():
    where = "models/puma.toml: joints[2].xyz[0]"
    for value in ["L2 + L9", "2^3", "eval('1')", "1/0", True, float("nan")]:
        with pytest.raises(ExpressionError) as info:
            parse_expression(value, SYMS, where=where)
        assert str(info.value).startswith(where + ": ")
        assert repr(value) in str(info.value)
    with pytest.raises(ExpressionError) as info:
        parse_expression("2^3")
    assert str(info.value).startswith("operator '^'")
    assert isinstance(info.value, ValueError)


# --- properties ------------------------------------------------------------------

VALUES = {"x": Fraction(3), "y": Fraction(-2), "L2": Fraction(1, 2), "D4": Fraction(7, 4)}


def _arithmetic():
    leaves = st.one_of(
        st.integers(0, 20).map(lambda n: (str(n), Fraction(n))),
        st.sampled_from(sorted(VALUES)).map(lambda n: (n, VALUES[n])),
    )

    def extend(children):
        def binary(op):
            def combine(pair):
                (ta, va), (tb, vb) = pair
                return f"({ta}) {op} ({tb})", (va, vb)
            return st.tuples(children, children).map(combine).map(
                lambda t: (t[0], _apply(op, *t[1])))
        negate = children.map(lambda c: (f"-({c[0]})", None if c[1] is None else -c[1]))
        power = st.tuples(children, st.integers(0, 3)).map(
            lambda c: (f"({c[0][0]})**{c[1]}", None if c[0][1] is None else c[0][1] ** c[1]))
        return st.one_of(*(binary(op) for op in "+-*/"), negate, power)

    return st.recursive(leaves, extend, max_leaves=12)


def _apply(op, a, b):
    # Python arithmetic on the numbers; None marks a division by zero on the way
    if a is None or b is None or (op == "/" and b == 0):
        return None
    return {"+": a + b, "-": a - b, "*": a * b}[op] if op != "/" else a / b


@settings(max_examples=60, deadline=None)
@given(_arithmetic())
def test_random_arithmetic_matches_python(case):
    text, value = case
    try:
        result = parse_expression(text, SYMS)
    except ExpressionError as exc:
        # refused only for a division by zero or for exceeding a size limit
        assert value is None or "bits" in str(exc) or "too large" in str(exc)
        return
    if value is None:
        return  # SymPy may cancel (y+2)/(y+2) before values are substituted
    numeric = result.subs({SYMS[n]: sp.Rational(v.numerator, v.denominator)
                           for n, v in VALUES.items()})
    assert numeric == sp.Rational(value.numerator, value.denominator)
    assert abs(float(numeric) - float(value)) <= 1e-9 * max(1.0, abs(float(value)))


TOKENS = st.sampled_from(list("0123456789xy+-*/()^., _'") + ["**", "pi", "sin", "atan2",
                                                               "e9", "__", "lambda", "[0]"])


@settings(max_examples=100, deadline=None)
@given(st.one_of(st.text(alphabet=string.printable, max_size=60),
                 st.lists(TOKENS, max_size=30).map("".join), st.text(max_size=30)))
def test_random_text_only_ever_raises_expression_error(text):
    for allow_unknown in (False, True):
        try:
            result = parse_expression(text, SYMS, allow_unknown=allow_unknown)
        except ExpressionError:
            continue
        assert isinstance(result, sp.Basic)
