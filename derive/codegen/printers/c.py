"""C99 printer: SymPy's C99CodePrinter with the conventions of the emitted code.

- symbols print as the names allocated for the function (``theta1``, ``t12``),
  through a symbol map, never by string edits; an unmapped symbol raises;
- integer powers print as products (``x*x``, ``1.0/(x*x)``), never ``pow``;
- exact rationals and constants print as double literals that round-trip
  (``9.81``, ``0.5``, ``3.141592653589793``; ``M_PI`` is not C99);
- ``sign(x)`` prints as ``((double)(x > 0.0) - (double)(x < 0.0))``: 0 at 0, as in Octave and CasADi;
- anything C cannot compute (``zoo``, ``nan``, ``I``, ``f(x)``, ...) raises
  :class:`~derive.codegen.printers.base.UnprintableError`.
"""

from __future__ import annotations

import sympy as sp
from sympy.printing.c import C99CodePrinter

from derive.codegen.printers.base import NamedPrinter, double_value


class CPrinter(NamedPrinter, C99CodePrinter):
    """C99 code of one expression: the function's local names for symbols, exact doubles for numbers."""

    target = "C"

    def __init__(self, symbol_map: dict[sp.Symbol, str] | None = None):
        super().__init__({"strict": False})
        self.symbol_map = dict(symbol_map or {})

    def _print_Rational(self, expr):
        return _double(double_value(expr))

    def _print_Integer(self, expr):
        return _double(double_value(expr))

    def _print_Float(self, expr):
        return _double(double_value(expr))

    def _print_sign(self, expr):
        """sign(x) as a double, 0 at 0 (Coulomb friction at rest), as Octave's and CasADi's sign."""
        x = self._print(expr.args[0])
        return f"((double)(({x}) > 0.0) - (double)(({x}) < 0.0))"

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


def _double(x: float) -> str:
    text = repr(float(x))
    return text if "e" in text or "." in text else text + ".0"
