"""Octave/MATLAB printer: SymPy's OctaveCodePrinter with a symbol map (``q(1)``, ``t12``)."""

from __future__ import annotations

import sympy as sp
from sympy.printing.octave import OctaveCodePrinter

from .c import as_doubles


class OctavePrinter(OctaveCodePrinter):
    def __init__(self, symbol_map: dict[sp.Symbol, str] | None = None):
        super().__init__({"inline": True})
        self.symbol_map = dict(symbol_map or {})

    def doprint(self, expr, assign_to=None):
        return super().doprint(as_doubles(sp.sympify(expr)), assign_to)

    def _print_Symbol(self, expr):
        name = self.symbol_map.get(expr)
        return name if name is not None else super()._print_Symbol(expr)

    def _print_Float(self, expr):
        return repr(float(expr))
