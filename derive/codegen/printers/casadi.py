"""CasADi printer: Python code building ``casadi`` SX expressions.

SymPy's Python printer maps known functions through a module prefix; here
that prefix is ``casadi`` (``casadi.sin``, ``casadi.sqrt``), and symbols print
through a symbol map (``theta1``, ``t12``).  Anything CasADi cannot compute as
a real double raises :class:`~derive.codegen.printers.base.UnprintableError`.
"""

from __future__ import annotations

import sympy as sp
from sympy.printing.pycode import PythonCodePrinter

from derive.codegen.printers.base import NamedPrinter, double_value

_CASADI_FUNCTIONS = {name: f"casadi.{name}" for name in
                     ("sin", "cos", "tan", "asin", "acos", "atan", "atan2", "sqrt", "exp", "log",
                      "sinh", "cosh", "tanh", "fabs", "sign")}


class CasadiPrinter(NamedPrinter, PythonCodePrinter):
    """CasADi (Python) code of one expression over SX symbols: the function's local names for symbols."""

    target = "CasADi"
    _kf = {**PythonCodePrinter._kf, **_CASADI_FUNCTIONS, "Abs": "casadi.fabs"}

    def __init__(self, symbol_map: dict[sp.Symbol, str] | None = None):
        super().__init__({"fully_qualified_modules": True})
        self.symbol_map = dict(symbol_map or {})
        self.known_functions = {k: v for k, v in self._kf.items()}

    def _print_sign(self, expr):
        return f"casadi.sign({self._print(expr.args[0])})"  # 0 at 0, as in C and Octave

    def _print_Float(self, expr):
        return repr(double_value(expr))

    def _print_Pow(self, expr, rational=False):
        if expr.exp == sp.Rational(1, 2):
            return f"casadi.sqrt({self._print(expr.base)})"
        return super()._print_Pow(expr, rational)

    def _module_format(self, fqn, register=True):
        # Known functions already carry the casadi prefix; nothing to import.
        return fqn
