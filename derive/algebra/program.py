"""Straight-line programs: a derivation's intermediate quantities as named values.

A recursion such as Newton–Euler builds each quantity (V_i, V̇_i, F_i) from the
previous ones.  Written out as one closed expression per output, the sharing
is lost and the expressions grow with every link; recorded as assignments
``x12 = …`` they stay small, derive in a fraction of the time, and seed common
subexpression elimination.  ``inline`` recovers the closed forms.
"""

from __future__ import annotations

import sympy as sp

# In no identifier, so in no model symbol's name; and below every character an identifier has,
# so a marked name sorts where the plain one would (x1' < x12' < x2' < xd1, as x1 < x12 < x2 < xd1).
INTERNAL_MARK = "'"


def internal_symbol(name: str) -> sp.Symbol:
    """A real symbol for a value the derivation makes (a program value, a CSE or factoring temporary).

    Its name is ``name`` with a mark (``x12'``) that no model symbol can carry
    (their names are identifiers), so it is never the same object as one,
    whatever the user called theirs.  Unlike a Dummy it orders among the
    user's symbols exactly as the plain name would: SymPy's canonical order of
    sums and products, and so CSE and the operation counts, do not change.
    """
    return sp.Symbol(name + INTERNAL_MARK, real=True)


def internal_symbols(stem: str):
    """``stem0'``, ``stem1'``, ...: an endless supply of :func:`internal_symbol`."""
    k = 0
    while True:
        yield internal_symbol(f"{stem}{k}")
        k += 1


class Program:
    """Collects ``symbol = expression`` assignments in dependency order."""

    def __init__(self, prefix: str = "x"):
        self.prefix = prefix
        self.assignments: list[tuple[sp.Symbol, sp.Expr]] = []
        self._named: dict[sp.Expr, sp.Symbol] = {}

    def let(self, expr: sp.Expr) -> sp.Expr:
        """A named value for ``expr``, or ``expr`` itself when naming saves nothing.

        An expression already named gets the same name again: recursions that
        repeat a pass (M column by column, C by polarisation) share its values.
        """
        expr = sp.sympify(expr)
        if _trivial(expr):
            return expr
        known = self._named.get(expr)
        if known is not None:
            return known
        s = internal_symbol(f"{self.prefix}{len(self.assignments)}")  # never a model's symbol
        self.assignments.append((s, expr))
        self._named[expr] = s
        return s

    def let_matrix(self, M: sp.Matrix) -> sp.Matrix:
        return sp.Matrix(M).applyfunc(self.let)

    def needed(self, expr) -> list[tuple[sp.Symbol, sp.Expr]]:
        """The assignments ``expr`` depends on, directly or not, in program order."""
        wanted = set(_free_symbols(expr))
        out = []
        for s, e in reversed(self.assignments):
            if s in wanted:
                out.append((s, e))
                wanted |= e.free_symbols
        return out[::-1]

    def inline(self, expr):
        """``expr`` with every recorded name replaced by its closed form."""
        closed: dict[sp.Symbol, sp.Expr] = {}
        for s, e in self.assignments:
            closed[s] = e.xreplace(closed)
        return expr.xreplace(closed)


def _trivial(expr: sp.Expr) -> bool:
    if expr.is_Atom:
        return True
    if isinstance(expr, (sp.sin, sp.cos)) and expr.args[0].is_Atom:
        return True
    coeff, rest = expr.as_coeff_Mul()
    return coeff != 1 and rest.is_Atom


def lambdify(program: Program, args, expr, modules="numpy"):
    """A numeric function of ``expr`` that evaluates the program's assignments first.

    The outputs keep the program's structure (no expansion into closed forms),
    which is what makes large recursions cheap to evaluate.  The program's
    names (``x12'``) are no Python identifiers; the generated function sees
    them as Dummies.
    """
    return sp.lambdify(args, expr, modules, cse=lambda exprs: as_identifiers(program, exprs))


def as_identifiers(program: Program, exprs, needed_only: bool = True):
    """(assignments, exprs) for ``sympy.lambdify``'s ``cse`` hook: the assignments ``exprs``
    need (all of them with ``needed_only=False``), their names (``x12'``, no identifiers)
    replaced by Dummies, in the assignments and in ``exprs`` alike."""
    needed = program.needed(exprs) if needed_only else list(program.assignments)
    rename = {s: sp.Dummy(s.name.rstrip(INTERNAL_MARK)) for s, _ in needed}
    return [(rename[s], e.xreplace(rename)) for s, e in needed], _xreplace(exprs, rename)


def _xreplace(expr, rename: dict):
    if isinstance(expr, (list, tuple)):
        return type(expr)(_xreplace(e, rename) for e in expr)
    return sp.sympify(expr).xreplace(rename)


def _free_symbols(expr) -> set:
    if isinstance(expr, (list, tuple)):
        return set().union(*(_free_symbols(e) for e in expr)) if expr else set()
    return sp.sympify(expr).free_symbols
