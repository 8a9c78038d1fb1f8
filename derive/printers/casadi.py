"""CasADi printer: Python code building ``casadi`` SX expressions.

SymPy's Python printer maps known functions through a module prefix; here
that prefix is ``casadi`` (``casadi.sin``, ``casadi.sqrt``), and symbols print
through a symbol map (``q[0]``, ``t12``).
"""

from __future__ import annotations

import sympy as sp
from sympy.printing.pycode import PythonCodePrinter

from .c import as_doubles

_CASADI_FUNCTIONS = {name: f"casadi.{name}" for name in
                     ("sin", "cos", "tan", "asin", "acos", "atan", "atan2", "sqrt", "exp", "log",
                      "sinh", "cosh", "tanh", "fabs")}


class CasadiPrinter(PythonCodePrinter):
    _kf = {**PythonCodePrinter._kf, **_CASADI_FUNCTIONS, "Abs": "casadi.fabs"}

    def __init__(self, symbol_map: dict[sp.Symbol, str] | None = None):
        super().__init__({"fully_qualified_modules": True})
        self.symbol_map = dict(symbol_map or {})
        self.known_functions = {k: v for k, v in self._kf.items()}

    def doprint(self, expr, assign_to=None):
        return super().doprint(as_doubles(sp.sympify(expr)), assign_to)

    def _print_Symbol(self, expr):
        name = self.symbol_map.get(expr)
        return name if name is not None else super()._print_Symbol(expr)

    def _print_Float(self, expr):
        return repr(float(expr))

    def _print_Pow(self, expr, rational=False):
        if expr.exp == sp.Rational(1, 2):
            return f"casadi.sqrt({self._print(expr.base)})"
        return super()._print_Pow(expr, rational)

    def _module_format(self, fqn, register=True):
        # Known functions already carry the casadi prefix; nothing to import.
        return fqn
