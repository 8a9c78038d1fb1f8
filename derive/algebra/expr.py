"""Safe conversion of numbers and expression text from model files into SymPy.

Model descriptions (TOML, URDF, DH tables) come from strangers and hold values
such as ``0.5``, ``"pi/2"``, ``"L2 + D4"`` or ``"-sqrt(2)/2"``.  ``eval``,
``sympify`` and ``parse_expr`` would execute such text, so it is only parsed
with ``ast.parse`` and the SymPy expression is built here from a whitelist of
node types.  Numbers become exact rationals, so derived kinematics stay exact,
and sizes are bounded so that a hostile file cannot keep SymPy busy for hours
(``9**9**9``) or exhaust memory.

Numbers, as written and as computed from a field's expression, must be finite,
at most ``MAX_NUMBER_TEXT`` (64) characters long, and either exactly 0 or of a
magnitude in [1e-100, 1e100].  Why this range: every quantity derived and
emitted (poses, Jacobians, M, C, g, tau, regressors) is a sum of terms each of
which multiplies at most three model numbers (a mass times two lengths, an
inertia times rotation entries of magnitude at most 1, a length times gravity),
so every such product stays within [1e-300, 1e300], inside the range of normal
doubles (2.2e-308 .. 1.8e308): nothing the derivation produces overflows to
inf or falls into the subnormals, where precision is lost.  Real robots use
numbers between about 1e-12 (small inertias) and 1e4 (masses).
"""

from __future__ import annotations

import ast
import keyword
import math
import operator
import re
import warnings
from dataclasses import dataclass
from decimal import Decimal, InvalidOperation
from fractions import Fraction
from types import MappingProxyType
from typing import Any, Mapping

import sympy as sp

from derive.algebra.messages import shown as _show

__all__ = ["ExpressionError", "symbol", "FUNCTIONS", "CONSTANTS", "NumberText", "parse_expression",
           "parse_number", "parse_notation", "MAX_NUMBER_TEXT", "SMALLEST", "LARGEST"]

MAX_TEXT, MAX_NODES, MAX_DEPTH, MAX_EXPONENT, MAX_DIGITS = 1000, 200, 40, 64, 30
MAX_NUMBER_TEXT = 64  # characters of one number as written
SMALLEST, LARGEST = Fraction(1, 10**100), Fraction(10**100)  # magnitudes of non-zero numbers (see above)
# SymPy factorises rational powers of numbers eagerly; beyond ~512 bits each
# costs tenths of a second, which a 200-node text could multiply.
MAX_BITS = 512
# exp/sinh/cosh of larger numbers would allow towers such as exp(exp(exp(100))),
# whose numeric evaluation (needed to bound exponents) does not finish.
MAX_GROWTH = 1000


class ExpressionError(ValueError):
    """A value from a model file is not an acceptable number or expression."""


class _Reject(Exception):
    """Internal: what is wrong and what was expected; the caller adds where and the text."""


FUNCTIONS: Mapping[str, tuple[Any, int]] = MappingProxyType({
    "sin": (sp.sin, 1), "cos": (sp.cos, 1), "tan": (sp.tan, 1), "asin": (sp.asin, 1),
    "acos": (sp.acos, 1), "atan": (sp.atan, 1), "atan2": (sp.atan2, 2),
    "sqrt": (sp.sqrt, 1), "exp": (sp.exp, 1), "log": (sp.log, 1), "abs": (sp.Abs, 1),
    "sinh": (sp.sinh, 1), "cosh": (sp.cosh, 1), "tanh": (sp.tanh, 1),
})
CONSTANTS: Mapping[str, sp.Expr] = MappingProxyType({"pi": sp.pi})

MAX_NAME = 48  # characters of a symbol name, as of a model id (see derive.models.loader.ID_PATTERN)
_IDENTIFIER = re.compile(r"[A-Za-z_][A-Za-z0-9_]*")
_ALLOWED = "allowed: " + ", ".join(sorted(FUNCTIONS))
_EXPECTED = "expected numbers, symbols, pi, + - * / ** and calls of " + _ALLOWED[9:]
_ARITHMETIC = {ast.Add: operator.add, ast.Sub: operator.sub, ast.Mult: operator.mul,
               ast.Div: operator.truediv, ast.Pow: operator.pow}
_OPERATORS = {ast.Mod: "%", ast.FloorDiv: "//", ast.MatMult: "@", ast.LShift: "<<",
              ast.RShift: ">>", ast.BitOr: "|", ast.BitAnd: "&", ast.BitXor: "^",
              ast.Not: "not", ast.Invert: "~"}
_CONSTRUCTS = {
    ast.Attribute: "attribute access", ast.Subscript: "subscripting", ast.Lambda: "lambda",
    ast.Compare: "comparison", ast.BoolOp: "'and'/'or'", ast.IfExp: "conditional expression",
    ast.NamedExpr: "assignment expression (:=)", ast.JoinedStr: "f-string",
    str: "string literal", bytes: "bytes literal", complex: "complex literal",
}


@dataclass(frozen=True)
class NumberText:
    """A number as written in a file (a TOML float), kept as its text: the length and the
    digits are checked before any conversion, and the decimal the author wrote is exact."""

    text: str

    def __repr__(self) -> str:
        return self.text


def symbol(name: str) -> sp.Symbol:
    """The project's one symbol factory: a real SymPy symbol with a checked name."""
    if not isinstance(name, str) or not _IDENTIFIER.fullmatch(name):
        raise ExpressionError(f"symbol name {_show(name)} is not a plain identifier; "
                              "expected [A-Za-z_][A-Za-z0-9_]*")
    if len(name) > MAX_NAME:
        raise ExpressionError(f"symbol name {_show(name)} is {len(name)} characters long; "
                              f"expected at most {MAX_NAME}")
    if name.startswith("__"):
        raise ExpressionError(f"symbol name {name!r} must not start with '__'")
    # such a symbol could never be referred to in an expression
    if name in FUNCTIONS or name in CONSTANTS or keyword.iskeyword(name):
        raise ExpressionError(f"symbol name {name!r} is reserved; expected another name")
    return sp.Symbol(name, real=True)


_RANGE = "expected 0 or a magnitude between 1e-100 and 1e100"


def _exact(value: int | float | Decimal, literal: str | None = None) -> sp.Rational:
    """The exact SymPy number; ``literal`` is the source text of a literal."""
    if literal is not None and len(literal) > MAX_NUMBER_TEXT:
        raise _Reject(f"number is {len(literal)} characters long; expected at most {MAX_NUMBER_TEXT}")
    if isinstance(value, int):
        if abs(value) >= 10**MAX_DIGITS:
            raise _Reject(f"integer has more than {MAX_DIGITS} digits")
        return _in_range(sp.Integer(value))
    # the decimal text, not the nearest binary float (inf for 1e399), is what the author meant
    if isinstance(value, float):
        if not (literal or math.isfinite(value)):
            raise _Reject("number is not finite")
        value = Decimal(literal.replace("_", "") if literal else repr(value))
    if not value.is_finite():
        raise _Reject("number is not finite")
    _, digits, _ = value.as_tuple()
    if len(digits) > MAX_DIGITS:
        raise _Reject(f"number has more than {MAX_DIGITS} digits")
    # 10**adjusted() <= |value| < 10**(adjusted() + 1): a cheap bound before the exact
    # conversion, which for 1e-999999999 would build a billion-digit integer
    if value and not -101 <= value.adjusted() <= 100:
        raise _Reject(f"number {value} is out of range; {_RANGE}")
    exact = Fraction(value)
    return _in_range(sp.Rational(exact.numerator, exact.denominator))


def _in_range(number: sp.Expr) -> sp.Expr:
    """``number`` if it is 0 or of a magnitude the derivation's doubles can carry (see the module doc)."""
    if number != 0 and not SMALLEST <= _magnitude(number) <= LARGEST:  # also refuses nan
        raise _Reject(f"value {_show(sp.N(number, 3), 40)} is out of range; {_RANGE}")
    return number


def parse_number(text: str, where: str = "") -> sp.Rational:
    """One decimal number written in a file (e.g. a URDF attribute) -> exact rational, bounded as above."""
    prefix = f"{where}: " if where else ""
    text = text.strip()
    if text == "0":  # most numbers of a URDF
        return sp.Integer(0)
    try:
        if len(text) > MAX_NUMBER_TEXT:  # before Decimal(), which would read a megabyte of digits
            raise _Reject(f"expected a number of at most {MAX_NUMBER_TEXT} characters")
        try:
            value = Decimal(text)
        except InvalidOperation:
            raise _Reject("expected a number") from None
        return _exact(value, text)
    except _Reject as exc:
        raise ExpressionError(f"{prefix}{exc}, got {_show(text)}") from None


def _magnitude(number: sp.Expr) -> float | Fraction:
    if number.is_Rational:
        return abs(Fraction(int(number.p), int(number.q)))
    try:
        return abs(complex(number.evalf(15)))
    except Exception:  # what cannot be bounded cheaply counts as unbounded
        return math.inf


def _bits(expr: sp.Basic) -> int:
    atoms = getattr(expr, "atoms", None)  # notation values without atoms() hold no numbers of their own
    return max((max(int(r.p).bit_length(), int(r.q).bit_length())
                for r in atoms(sp.Rational)), default=0) if atoms else 0


def parse_expression(value: Any, symbols: Mapping[str, sp.Expr] | None = None, *,
                     allow_unknown: bool = False, where: str = "") -> sp.Expr:
    """Convert a number or expression text from a model file into an exact SymPy expression.

    Names are looked up in ``symbols``, then in ``CONSTANTS``; unknown names are
    an error unless ``allow_unknown``, which makes them real symbols.  ``where``
    (e.g. ``"models/puma.toml: joints[2].xyz[0]"``) prefixes every message.
    """
    prefix = f"{where}: " if where else ""
    if isinstance(value, NumberText):
        return parse_number(value.text, where)
    try:
        if isinstance(value, str):
            result = _Builder(dict(symbols or {}), allow_unknown).parse(value)
            # what the expression computes must fit the doubles too, e.g. "1e-60 * 1e-60"
            return _in_range(result) if result.is_number else result
        if isinstance(value, (int, float, Decimal)) and not isinstance(value, bool):
            return _exact(value)
    except _Reject as exc:
        raise ExpressionError(f"{prefix}{exc} in {_show(value)}") from None
    raise ExpressionError(f"{prefix}expected a number or an expression string, "
                          f"got {type(value).__name__} {_show(value)}")


def parse_notation(text: str, names: Mapping[str, Any], functions: Mapping[str, tuple[Any, int | None]],
                   *, where: str = "", max_text: int = 4000, max_nodes: int = 2000) -> Any:
    """Parse formula text of a notation richer than model files (the thesis transcription).

    The same whitelist parser as :func:`parse_expression`, with unknown names made
    real symbols, plus ``functions``: name -> (callable, arity or None for any),
    callables written in this package that take and return SymPy objects,
    matrices or quaternions.  Values in ``names`` may be any such object.  Limits
    are larger because printed formulas (a 4x4 matrix entry) are long.
    """
    prefix = f"{where}: " if where else ""
    try:
        return _Builder(dict(names), True, dict(functions), max_text, max_nodes).parse(text)
    except _Reject as exc:
        raise ExpressionError(f"{prefix}{exc} in {_show(text)}") from None


class _Builder:
    def __init__(self, symbols: dict[str, Any], allow_unknown: bool,
                 functions: dict[str, tuple[Any, int | None]] | None = None,
                 max_text: int = MAX_TEXT, max_nodes: int = MAX_NODES):
        self.symbols, self.allow_unknown, self.text = symbols, allow_unknown, ""
        self.functions = {**FUNCTIONS, **(functions or {})}
        self.max_text, self.max_nodes = max_text, max_nodes

    def parse(self, text: str) -> sp.Expr:
        self.text = text = text.strip()  # eval mode takes leading blanks for an indent
        if len(text) > self.max_text:
            raise _Reject(f"text is longer than {self.max_text} characters")
        depth = 0
        for char in text:  # the parser itself recurses, so bound brackets before it runs
            depth += (char in "([{") - (char in ")]}")
            if depth > MAX_DEPTH:
                raise _Reject(f"brackets are nested more than {MAX_DEPTH} deep")
        try:
            with warnings.catch_warnings():  # e.g. invalid escapes in string literals
                warnings.simplefilter("ignore")
                tree = ast.parse(text, mode="eval")
        except (SyntaxError, ValueError, RecursionError, MemoryError) as exc:
            detail = getattr(exc, "msg", None) or type(exc).__name__
            raise _Reject(f"not a valid expression ({detail}); {_EXPECTED}") from None
        stack, count = [(tree.body, 1)], 0
        while stack:  # iterative, so that this check cannot overflow the stack itself
            node, depth = stack.pop()
            count += 1
            if count > self.max_nodes or depth > MAX_DEPTH:
                raise _Reject(f"expression is too large; expected at most {self.max_nodes} "
                              f"parts nested at most {MAX_DEPTH} deep")
            stack.extend((child, depth + 1) for child in ast.iter_child_nodes(node)
                         if isinstance(child, ast.expr))
        return self._build(tree.body)

    def _build(self, node: ast.AST) -> sp.Expr:
        if isinstance(node, ast.Constant):
            value = node.value
            if isinstance(value, (int, float)) and not isinstance(value, bool):
                return _exact(value, ast.get_source_segment(self.text, node))
            what = _CONSTRUCTS.get(type(value), f"literal {value!r}")
        elif isinstance(node, ast.Name):
            return self._name(node.id)
        elif isinstance(node, ast.UnaryOp) and isinstance(node.op, (ast.UAdd, ast.USub)):
            operand = self._build(node.operand)
            return self._checked(lambda: operand if isinstance(node.op, ast.UAdd) else -operand)
        elif isinstance(node, ast.BinOp) and type(node.op) in _ARITHMETIC:
            left, right = self._build(node.left), self._build(node.right)
            if isinstance(node.op, ast.Pow):
                self._guard_power(left, right)
            return self._checked(lambda: _ARITHMETIC[type(node.op)](left, right))
        elif isinstance(node, ast.Call):
            return self._call(node)
        elif isinstance(node, (ast.BinOp, ast.UnaryOp)):
            sign = _OPERATORS.get(type(node.op), type(node.op).__name__)
            hint = "use ** for powers" if sign == "^" else _EXPECTED
            raise _Reject(f"operator {sign!r} is not allowed; {hint}")
        else:
            what = _CONSTRUCTS.get(type(node), f"{type(node).__name__} expression")
        raise _Reject(f"{what} is not allowed; {_EXPECTED}")

    def _name(self, name: str) -> sp.Expr:
        if name.startswith("__"):
            raise _Reject(f"name {name!r} is not allowed; expected no leading '__'")
        if name in self.symbols:
            value = self.symbols[name]
            return _exact(value) if isinstance(value, (int, float, Decimal)) else value
        if name in CONSTANTS:
            return CONSTANTS[name]
        if name in self.functions:
            raise _Reject(f"function {name!r} is not called; expected e.g. {name}(x)")
        if self.allow_unknown:
            try:
                return symbol(name)
            except ExpressionError as exc:
                raise _Reject(str(exc)) from None
        known = sorted(self.symbols)
        listed = ", ".join(known[:10]) + (f", ... ({len(known) - 10} more)" if known[10:] else "")
        raise _Reject(f"unknown symbol {name!r}; "
                      + (f"known symbols: {listed}" if known else "no symbols are defined here"))

    def _call(self, node: ast.Call) -> sp.Expr:
        if not isinstance(node.func, ast.Name):
            self._build(node.func)  # names the hostile construct, e.g. attribute access
            raise _Reject(f"only named functions can be called; {_EXPECTED}")
        name = node.func.id
        if name not in self.functions:
            allowed = _ALLOWED if len(self.functions) == len(FUNCTIONS) else \
                "allowed: " + ", ".join(sorted(self.functions))
            raise _Reject(f"function {name!r} is not allowed; {allowed}")
        if node.keywords or any(isinstance(arg, ast.Starred) for arg in node.args):
            raise _Reject(f"keyword or starred arguments are not allowed in {name}(); "
                          "expected plain positional arguments")
        function, arity = self.functions[name]
        if arity is not None and len(node.args) != arity:
            raise _Reject(f"{name}() takes {arity} argument{'s' * (arity > 1)}, got "
                          f"{len(node.args)}; expected {name}({', '.join('yx'[-arity:])})")
        args = [self._build(arg) for arg in node.args]
        if function in (sp.exp, sp.sinh, sp.cosh):
            self._guard_exp(args[0])
        return self._checked(lambda: function(*args))

    def _guard_power(self, base: sp.Expr, exponent: sp.Expr) -> None:
        if base is sp.E or isinstance(base, sp.exp):  # SymPy turns these into exp(a*b)
            self._guard_exp(exponent * (base.args[0] if base.args else 1))
        if exponent.is_number:
            self._bound(exponent, base)

    def _guard_exp(self, arg: sp.Expr) -> None:
        if arg.is_number and not _magnitude(arg) <= MAX_GROWTH:
            raise _Reject(f"argument {_show(arg, 60)} of exp, sinh or cosh is too large; "
                          f"expected a magnitude at most {MAX_GROWTH}")
        # SymPy evaluates exp(k*log(y)) to y**k and folds k*log(y) in sums into
        # log(y**k), so every numeric coefficient of a log is an exponent in disguise.
        for term in sp.preorder_traversal(arg):
            if isinstance(term, sp.Mul) and term.has(sp.log):
                k = sp.Mul(*[f for f in term.args if not f.has(sp.log)])
                if k.is_number:
                    self._bound(k, arg)

    @staticmethod
    def _bound(exponent: sp.Expr, source: sp.Expr) -> None:
        size = _magnitude(exponent)
        if not size <= MAX_EXPONENT:  # also catches nan
            raise _Reject(f"exponent {_show(exponent, 60)} is too large; "
                          f"expected an exponent of magnitude at most {MAX_EXPONENT}")
        if _bits(source) * size > MAX_BITS:
            raise _Reject(f"the power would be a number of more than {MAX_BITS} bits")

    @staticmethod
    def _checked(compute) -> sp.Expr:
        try:
            result = compute()
        except Exception as exc:  # whatever SymPy cannot compute is a bad input, not a crash
            detail = f": {str(exc)[:120]}" if str(exc) else ""
            raise _Reject(f"cannot be computed ({type(exc).__name__}{detail})") from None
        if isinstance(result, sp.MatrixBase) and result.shape == (1, 1):
            result = result[0, 0]  # a row times a column (v^T v) is a scalar
        if not isinstance(result, sp.Expr):  # a matrix or quaternion of the notation
            return result
        if result.has(sp.zoo, sp.oo, -sp.oo, sp.nan):
            raise _Reject("division by zero or undefined value")
        if result.has(sp.I) or (result.is_number and result.is_extended_real is False):
            raise _Reject("not a real value; every quantity of a model is real")
        if _bits(result) > MAX_BITS:
            raise _Reject(f"an intermediate number has more than {MAX_BITS} bits")
        return result
