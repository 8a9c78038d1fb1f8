"""Octave/MATLAB printer: SymPy's OctaveCodePrinter with names from a symbol map (``theta1``, ``t12``).

Anything Octave cannot compute as a real double raises
:class:`~derive.codegen.printers.base.UnprintableError` (see :mod:`derive.codegen.printers.base`).
"""

from __future__ import annotations

import sympy as sp
from sympy.printing.octave import OctaveCodePrinter

from derive.codegen.printers.base import NamedPrinter, double_value


class OctavePrinter(NamedPrinter, OctaveCodePrinter):
    """Octave/MATLAB code of one expression: the function's local names for symbols, exact doubles."""

    target = "Octave"

    def __init__(self, symbol_map: dict[sp.Symbol, str] | None = None):
        super().__init__({"inline": True})
        self.symbol_map = dict(symbol_map or {})

    def _print_Float(self, expr):
        return repr(double_value(expr))
