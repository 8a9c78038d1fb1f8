"""Passes on a Function: cheap clean-ups, common-subexpression elimination, op counts.

``lower`` turns a :class:`~derive.codegen.ir.Function` into straight-line code:
temporaries in dependency order and one expression per output entry, all
built by SymPy's ``cse`` over the recorded program and the outputs together.
Every symbol made here is an :func:`~derive.codegen.names.internal_symbol`, never the
same object as a user's symbol of the same name; printed names are chosen at
emission (:mod:`derive.codegen.names`).
Counting follows what the printers emit: ``x**3`` is two multiplications,
``x**-1`` one division, ``a - b`` one addition.
"""

from __future__ import annotations

from dataclasses import dataclass

import sympy as sp

from derive.algebra.program import internal_symbol, internal_symbols
from derive.codegen.ir import Function

TRIG = (sp.sin, sp.cos, sp.tan, sp.asin, sp.acos, sp.atan, sp.atan2)


@dataclass(frozen=True)
class Lowered:
    """A Function ready to print: its temporaries (CSE and factoring) in order, the simplified outputs and
    checks, and the operation counts of the straight-line code."""

    function: Function
    temporaries: tuple[tuple[sp.Symbol, sp.Expr], ...]
    outputs: tuple[sp.Matrix, ...]  # same shapes as function.outputs
    checks: tuple[sp.Expr, ...] = ()  # function.checks' expressions, in the temporaries

    @property
    def ops(self) -> dict[str, int]:
        return count_ops([e for _, e in self.temporaries] + list(self.checks) + [e for M in self.outputs for e in M])


def lower(fn: Function) -> Lowered:
    """Straight-line code for ``fn``: temporaries (internal symbols) in dependency order, then outputs."""
    program = list(fn.assignments)
    exprs = [e for e, _ in fn.checks] + [e for o in fn.outputs for e in o.matrix]
    # The recorded program goes through CSE together with the outputs, so that
    # shared pieces of the recursion and of the outputs become one temporary.
    replacements, reduced = sp.cse([e for _, e in program] + exprs,
                                   symbols=internal_symbols("_cse"), order="none")
    defs = dict(replacements)
    defs.update({s: e for (s, _), e in zip(program, reduced[:len(program)])})
    outputs = reduced[len(program):]
    aliases = _resolve_aliases(defs)
    defs = {s: e.xreplace(aliases) for s, e in defs.items() if s not in aliases}
    outputs = [e.xreplace(aliases) for e in outputs]
    factored = _Factoring(defs)
    defs = {s: factored(e) for s, e in defs.items()}
    outputs = [factored(e) for e in outputs]
    defs.update(factored.defs)
    order = _needed_in_order(defs, outputs)
    rename = {s: internal_symbol(f"t{i}") for i, s in enumerate(order)}
    temporaries = tuple((rename[s], defs[s].xreplace(rename)) for s in order)
    flat = [e.xreplace(rename) for e in outputs]
    checks, flat = tuple(flat[:len(fn.checks)]), flat[len(fn.checks):]
    matrices, k = [], 0
    for o in fn.outputs:
        r, c = o.shape
        matrices.append(sp.Matrix(r, c, flat[k:k + r * c]))
        k += r * c
    return Lowered(fn, temporaries, tuple(matrices), checks)


class _Factoring:
    """Common factors of a sum taken out: ``c x + c y`` → ``c u`` with a new ``u = x + y``.

    CSE shares whole subexpressions but never distributes; here a number or a
    symbol that multiplies two or more terms of one sum is factored out (the
    one shared by most terms first, repeatedly), which saves one
    multiplication per extra term.  The inner sums become new temporaries,
    so no unevaluated product is left for a later rewrite to re-distribute.
    """

    def __init__(self, existing: dict):
        self.defs: dict[sp.Symbol, sp.Expr] = {}
        self._names = internal_symbols("_fac")
        self._memo: dict[sp.Expr, sp.Expr] = {}
        # an inner sum that is already a temporary (or its negative) reuses it
        self._named: dict[sp.Expr, sp.Expr] = {}
        for s, e in existing.items():
            self._named.setdefault(e, s)
            self._named.setdefault(-e, -s)

    def __call__(self, e: sp.Expr) -> sp.Expr:
        if e.is_Atom:
            return e
        known = self._memo.get(e)
        if known is None:
            args = [self(a) for a in e.args]
            known = self._sum(args) if isinstance(e, sp.Add) else e.func(*args)
            self._memo[e] = known
        return known

    def _sum(self, terms: list) -> sp.Expr:
        counts: dict = {}
        for t in terms:
            c, rest = t.as_coeff_Mul()
            keys = {f for f in sp.Mul.make_args(rest) if f.is_Symbol}
            if abs(float(c)) != 1.0:  # 1.0 is a unit too (SymPy's Float(1.0) != 1): no key, or no end
                keys.add(abs(c))
            for k in keys:
                counts[k] = counts.get(k, 0) + 1
        shared = [k for k, n in counts.items() if n >= 2]
        if not shared:
            return sp.Add(*terms)
        k = min(shared, key=lambda k: (-counts[k], not k.is_Number, sp.default_sort_key(k)))
        inside, outside = [], []
        for t in terms:
            c, rest = t.as_coeff_Mul()
            if (k.is_Number and abs(c) == k) or (k.is_Symbol and k in sp.Mul.make_args(rest)):
                inside.append(t / k)
            else:
                outside.append(t)
        inner = self._sum(inside)
        if not inner.is_Atom:
            name = self._named.get(inner)
            if name is None:
                name = self._named[inner] = next(self._names)
                self._named[-inner] = -name
                self.defs[name] = inner
            inner = name
        return k * inner + (self._sum(outside) if outside else 0)


def _resolve_aliases(defs: dict) -> dict:
    """Definitions that are a bare symbol or number are substituted, not emitted."""
    aliases = {}
    for s, e in defs.items():
        if e.is_Atom:
            aliases[s] = e
    # Follow chains x -> y -> 3.
    changed = True
    while changed:
        changed = False
        for s, e in aliases.items():
            if e in aliases:
                aliases[s] = aliases[e]
                changed = True
    return aliases


def _needed_in_order(defs: dict, roots) -> list:
    """Every definition the roots use, each after the ones it uses (iterative DFS)."""
    order, done, active = [], set(), set()
    for root in roots:
        stack = [(sym, False) for sym in sorted(sp.sympify(root).free_symbols & defs.keys(),
                                                key=sp.default_sort_key)]
        while stack:
            sym, expanded = stack.pop()
            if sym in done:
                continue
            if expanded:
                done.add(sym)
                order.append(sym)
                continue
            if sym in active:
                continue
            active.add(sym)
            stack.append((sym, True))
            for dep in sorted(defs[sym].free_symbols & defs.keys(), key=sp.default_sort_key, reverse=True):
                if dep not in done:
                    stack.append((dep, False))
    return order


def count_ops(exprs) -> dict[str, int]:
    """Operation counts (mul, add, div, trig, sqrt, other) of ``exprs`` as printed straight-line code."""
    counts = dict(mul=0, add=0, div=0, trig=0, sqrt=0, other=0)
    for e in exprs:
        _count(sp.sympify(e), counts)
    return counts


def _count(e: sp.Basic, c: dict) -> None:
    if e.is_Atom:
        return
    if isinstance(e, sp.Add):
        c["add"] += len(e.args) - 1
    elif isinstance(e, sp.Mul):
        coeff, rest = e.as_coeff_Mul()
        factors = sp.Mul.make_args(rest)
        num = [f for f in factors if not (f.is_Pow and f.exp.is_negative)]
        den = [f for f in factors if f.is_Pow and f.exp.is_negative]
        c["mul"] += max(len(num) - 1, 0) + (1 if coeff not in (1, -1) and num else 0)
        c["div"] += 1 if den else 0
        c["mul"] += max(len(den) - 1, 0)
        for f in num:
            _count(f, c)
        for f in den:
            _count(1 / f, c)
        return
    elif isinstance(e, sp.Pow):
        if e.exp == sp.Rational(1, 2):
            c["sqrt"] += 1
        elif e.exp.is_Integer and e.exp > 0:
            c["mul"] += int(e.exp) - 1
        elif e.exp.is_Integer and e.exp < 0:
            c["div"] += 1
            c["mul"] += int(-e.exp) - 1
        else:
            c["other"] += 1
        _count(e.base, c)
        return
    elif isinstance(e, TRIG):
        c["trig"] += 1
    else:
        c["other"] += 1
    for a in e.args:
        _count(a, c)
