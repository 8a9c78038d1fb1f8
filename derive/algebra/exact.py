"""Exact arithmetic first, floating point only beyond a size: the rule every derivation follows.

Constant transforms (home poses) are multiplied exactly while their entries stay small, and in
``FLOAT_DIGITS``-digit floating point beyond ``EXACT_NODES`` tree nodes; :func:`vanishes` decides
zero exactly, or within ``FLOAT_TOLERANCE`` once floats are in.  :func:`substitute` and
:func:`fold_constants` map over any frozen dataclass of expressions (a Model or a part of one).
"""

from __future__ import annotations

import dataclasses

import sympy as sp

from derive.algebra.trig import trig_is_zero

Matrix = sp.ImmutableMatrix

# Exact constants that no longer simplify (cos(3/10), radicals of normalised axes) grow with
# every product along a chain: a tree of 3^n nodes after n joints, and every SymPy operation
# on a number that large evaluates it numerically.  A product whose entries pass this many
# nodes continues in floating point of FLOAT_DIGITS digits, far beyond double precision.
EXACT_NODES = 200
FLOAT_DIGITS = 30
# Two floating-point results agree when they differ by less than this (30-digit arithmetic on
# metre-scale data leaves differences near 1e-28; a real disagreement is at least 1e-16).
FLOAT_TOLERANCE = sp.Float("1e-20")


def tree_size(expr, memo: dict | None = None) -> int:
    """Number of nodes of ``expr`` written out as a tree, counted over its shared subtrees
    (time linear in the number of distinct subexpressions, however large the tree)."""
    memo = {} if memo is None else memo
    stack = [sp.sympify(expr)]
    while stack:
        e = stack[-1]
        if e in memo:
            stack.pop()
            continue
        pending = [a for a in e.args if a not in memo]
        if pending:
            stack.extend(pending)
            continue
        memo[e] = 1 + sum(memo[a] for a in e.args)
        stack.pop()
    return memo[sp.sympify(expr)]


def _floating(M: sp.Matrix) -> sp.Matrix:
    return M.applyfunc(lambda e: sp.expand(sp.sympify(e).evalf(FLOAT_DIGITS)))


def compose(A, B) -> sp.Matrix:
    """A·B of two constant transforms (home poses): exact while the entries stay small, else
    (and from then on, once A holds floating-point numbers) in FLOAT_DIGITS-digit floating point."""
    A, B = sp.Matrix(A), sp.Matrix(B)
    if A.has(sp.Float):
        return _floating(A * _floating(B))
    P = A * B
    memo: dict = {}
    if all(tree_size(e, memo) <= EXACT_NODES for e in P):
        return P
    return _floating(P)


def vanishes(expr) -> bool:
    """Test that an expression (or matrix) is zero for all parameter values.

    Exact for exact expressions; one that holds floating-point numbers (see :func:`compose`)
    vanishes when every coefficient, in every monomial of its symbols, is below FLOAT_TOLERANCE.
    """
    entries = list(expr) if isinstance(expr, sp.MatrixBase) else [expr]
    if all(sp.expand(e) == 0 for e in entries):
        return True
    if any(sp.sympify(e).has(sp.Float) for e in entries):
        return all(_negligible(e) for e in entries)
    try:
        return trig_is_zero(sp.Matrix(entries))
    except (ValueError, sp.PolynomialError):
        return False


def _negligible(e) -> bool:
    e = sp.expand(sp.sympify(e).evalf(FLOAT_DIGITS))
    for coeff in e.as_coefficients_dict().values():
        if not coeff.is_number or abs(coeff) >= FLOAT_TOLERANCE:
            return False
    return True


def substitute(obj, mapping: dict, digits: int | None = None):
    """``obj`` (a Model or any part of it) with symbols replaced, e.g. numeric values.

    With ``digits``, every constant also becomes a Float of that many digits
    (exact irrationals such as √3 would otherwise pile up in numeric evaluation).
    """
    if isinstance(obj, (sp.Basic, sp.MatrixBase)):
        out = obj.xreplace(mapping)
        if digits is not None:
            out = out.evalf(digits)
        return Matrix(out) if isinstance(obj, sp.MatrixBase) else out
    if isinstance(obj, tuple):
        return tuple(substitute(x, mapping, digits) for x in obj)
    if dataclasses.is_dataclass(obj):
        return dataclasses.replace(obj, **{f.name: substitute(getattr(obj, f.name), mapping, digits)
                                           for f in dataclasses.fields(obj)})
    return obj


def fold_constants(obj):
    """``obj`` (a Model or any part of it) with every irrational constant, such as cos(3/10) or
    √5/5, evaluated to a Float of FLOAT_DIGITS digits; rationals and symbols stay exact.
    For chains too long for closed forms, whose recorded steps would otherwise carry
    (and print, and sort by numeric value) the same exact constants over and over."""
    if isinstance(obj, sp.MatrixBase):
        return Matrix(obj.applyfunc(fold_constants))
    if isinstance(obj, sp.Basic):
        return obj.replace(lambda e: not e.is_Atom and e.is_number and not e.is_Rational,
                           lambda e: e.evalf(FLOAT_DIGITS))
    if isinstance(obj, tuple):
        return tuple(fold_constants(x) for x in obj)
    if dataclasses.is_dataclass(obj):
        return dataclasses.replace(obj, **{f.name: fold_constants(getattr(obj, f.name))
                                           for f in dataclasses.fields(obj)})
    return obj
