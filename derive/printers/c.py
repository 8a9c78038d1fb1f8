"""C99 printer: SymPy's C99CodePrinter with the conventions of the emitted code.

- symbols print as the array element they are read from (``q[0]``) or as the
  temporary they name (``t12``), through a symbol map, never by string edits;
- integer powers print as products (``x*x``, ``1.0/(x*x)``), never ``pow``;
- exact rationals print as double literals that round-trip (``9.81``, ``0.5``).
"""

from __future__ import annotations

import sympy as sp
from sympy.printing.c import C99CodePrinter


class CPrinter(C99CodePrinter):
    def __init__(self, symbol_map: dict[sp.Symbol, str] | None = None):
        super().__init__({"strict": False})
        self.symbol_map = dict(symbol_map or {})

    def doprint(self, expr, assign_to=None):
        # Exact rationals print as double constants; as Floats they are atoms,
        # so the Mul printer does not wrap them in parentheses.
        return super().doprint(as_doubles(sp.sympify(expr)), assign_to)

    def _print_Symbol(self, expr):
        name = self.symbol_map.get(expr)
        return name if name is not None else super()._print_Symbol(expr)

    def _print_Rational(self, expr):
        return _double(float(expr.p) / float(expr.q))

    def _print_Integer(self, expr):
        return _double(float(expr))

    def _print_Float(self, expr):
        return _double(float(expr))

    def _print_Pow(self, expr):
        base, exp = expr.base, expr.exp
        if exp.is_Integer and 0 < exp <= 8:
            b = self.parenthesize(base, sp.printing.precedence.PRECEDENCE["Mul"])
            return "*".join([b] * int(exp))
        if exp.is_Integer and -8 <= exp < 0:
            return f"1.0/({self._print(sp.Pow(base, -exp, evaluate=False))})"
        if exp == sp.Rational(1, 2):
            return f"sqrt({self._print(base)})"
        return super()._print_Pow(expr)


def as_doubles(expr: sp.Basic) -> sp.Basic:
    """Non-integer rationals replaced by the nearest double, except as exponents
    (printing only: ``x**(1/2)`` must stay a square root)."""
    if expr.is_Rational:
        return expr if expr.is_Integer else sp.Float(float(expr.p) / float(expr.q), 17)
    if expr.is_Atom:
        return expr
    if isinstance(expr, sp.Pow):
        return sp.Pow(as_doubles(expr.base), expr.exp, evaluate=False)
    return expr.func(*(as_doubles(a) for a in expr.args))


def _double(x: float) -> str:
    text = repr(float(x))
    if "e" not in text and "." not in text and "inf" not in text and "nan" not in text:
        text += ".0"
    return text
