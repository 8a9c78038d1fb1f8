"""What the three printers share: names only through a map, numbers only as finite doubles,
and a refusal, before anything is written, of every expression a target cannot compute.

A printer never falls back to SymPy's own rendering of something it does not
understand: ``zoo``, ``nan``, ``oo``, ``I``, an undefined function ``f(x)``, a
``Piecewise`` or a symbol that has no name in the function raise
:class:`UnprintableError` instead of becoming code that does not compile or,
worse, computes something else.
"""

from __future__ import annotations

import math

import sympy as sp

# Functions every target computes with its own library call (C math.h, Octave, casadi).
FUNCTIONS = (sp.sin, sp.cos, sp.tan, sp.asin, sp.acos, sp.atan, sp.atan2, sp.exp, sp.log,
             sp.sinh, sp.cosh, sp.tanh, sp.Abs, sp.sign)  # sign(0) = 0 in every target


class UnprintableError(ValueError):
    """An expression holds something the target language cannot compute as a double."""


def double_value(x) -> float:
    """The double nearest to the real number ``x`` (a SymPy or Python number), correctly rounded.

    Raises UnprintableError if it is not finite, or not zero but below the
    smallest double (it would silently become 0).
    """
    try:
        if isinstance(x, sp.Rational) or isinstance(x, int):
            r = sp.Rational(x)
            value = r.p / r.q  # Python's int / int rounds once, correctly
        else:
            value = float(x)
    except (OverflowError, TypeError) as exc:
        raise UnprintableError(f"{x} is out of the range of doubles ({exc})") from None
    if not math.isfinite(value):
        raise UnprintableError(f"{_short(x)} is not a finite double")
    if value == 0 and x != 0:
        raise UnprintableError(f"{_short(x)} underflows to 0 as a double")
    return value


def as_doubles(expr: sp.Basic) -> sp.Basic:
    """Exact numbers (rationals, pi, e) replaced by the nearest double, except as exponents
    (printing only: ``x**(1/2)`` must stay a square root; M_PI is not C99)."""
    if expr.is_Rational:
        return expr if expr.is_Integer else sp.Float(double_value(expr), 17)
    if expr.is_NumberSymbol:
        return sp.Float(double_value(expr.evalf(40)), 17)
    if expr.is_Atom:
        return expr
    if isinstance(expr, sp.Pow):
        return sp.Pow(as_doubles(expr.base), expr.exp, evaluate=False)
    return expr.func(*(as_doubles(a) for a in expr.args))


def check_printable(expr: sp.Basic, symbol_map: dict, target: str) -> None:
    """Raise UnprintableError for the first part of ``expr`` that ``target`` cannot compute."""
    for node in sp.preorder_traversal(expr):
        if isinstance(node, sp.Symbol):
            if node not in symbol_map:
                raise UnprintableError(f"symbol {node.name!r} has no name in the function")
        elif node.is_Number:
            if node.is_Float or node.is_Rational:
                double_value(node)
            else:
                raise UnprintableError(f"{_describe(node)} cannot be computed in {target}")
        elif node.is_NumberSymbol or isinstance(node, (sp.Add, sp.Mul, sp.Pow)):
            continue
        elif isinstance(node, FUNCTIONS):
            if isinstance(node, sp.log) and len(node.args) != 1:
                raise UnprintableError(f"log with a base cannot be computed in {target}")
        else:
            raise UnprintableError(f"{_describe(node)} cannot be computed in {target}")


def _describe(node: sp.Basic) -> str:
    names = {sp.zoo: "zoo (complex infinity)", sp.nan: "nan", sp.oo: "oo (infinity)", -sp.oo: "-oo",
             sp.I: "I (the imaginary unit)"}
    for known, name in names.items():
        if node == known:
            return name
    if isinstance(node, sp.core.function.AppliedUndef):
        return f"the undefined function {type(node).__name__}"
    return f"{type(node).__name__} ({_short(node)})"


def _short(x, limit: int = 80) -> str:
    text = sp.sstr(x) if isinstance(x, sp.Basic) else repr(x)
    return text if len(text) <= limit else text[:limit] + "..."


class NamedPrinter:
    """Mixin for a SymPy code printer: ``symbol_map`` gives each symbol its name in the code."""

    target = "?"
    symbol_map: dict

    def doprint(self, expr, assign_to=None):
        expr = sp.sympify(expr)
        check_printable(expr, self.symbol_map, self.target)
        return super().doprint(as_doubles(expr), assign_to)

    def _print_Symbol(self, expr):
        name = self.symbol_map.get(expr)
        if name is None:
            raise UnprintableError(f"symbol {expr.name!r} has no name in the function")
        return name

    _print_Dummy = _print_Symbol
