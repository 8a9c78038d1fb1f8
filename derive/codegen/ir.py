"""Target-agnostic description of one emitted function.

A :class:`Function` names its inputs (ordered symbol lists, each one flat
array argument in every target; the names of one input's symbols are
distinct) and its outputs (SymPy matrices, row-major in C), and may carry a recorded program (``assignments``: intermediate values the
outputs refer to, in dependency order) so that recursions are emitted with
their structure instead of as closed forms.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import sympy as sp



@dataclass(frozen=True)
class Input:
    """One flat array argument: ``name`` in code, ``symbols`` its entries in order."""

    name: str
    symbols: tuple[sp.Symbol, ...]


@dataclass(frozen=True)
class Output:
    """One output array: ``name`` in code, ``matrix`` its value (row-major in C, column-major in Octave)."""

    name: str
    matrix: sp.ImmutableMatrix

    @property
    def shape(self) -> tuple[int, int]:
        return self.matrix.shape


@dataclass(frozen=True)
class Function:
    """One emitted function: ``model`` is the model's id, ``quantity`` the name of the registry entry
    (:data:`derive.catalog.QUANTITIES`) that built it, ``doc`` the text of its header comment."""

    name: str
    model: str
    quantity: str
    doc: str
    inputs: tuple[Input, ...]
    outputs: tuple[Output, ...]
    assignments: tuple[tuple[sp.Symbol, sp.Expr], ...] = field(default=())
    branch: str | None = None
    # Conditions for the result to exist: (expression that must be >= 0, message).
    checks: tuple[tuple[sp.Expr, str], ...] = field(default=())
    # The model's joints in q order (the manifest's "joints"), the sizes of q and v (a floating root
    # adds its coordinates: nq = 7 + n, nv = 6 + n for a free flyer), and the frames whose outputs
    # the function has, in output order (the link names; empty where no output is per frame).
    joints: tuple[str, ...] = field(default=())
    nq: int = 0
    nv: int = 0
    frames: tuple[str, ...] = field(default=())

    def __post_init__(self):
        if not self.quantity:
            raise ValueError(f"{self.name}: no quantity")
        for i in self.inputs:
            names = [s.name for s in i.symbols]
            if len(set(names)) != len(names):  # the manifest maps each name of an input to its name in code
                raise ValueError(f"{self.name}: input {i.name} has two symbols of one name: {names}")
        known = {s for i in self.inputs for s in i.symbols} | {s for s, _ in self.assignments}
        free = set().union(*(o.matrix.free_symbols for o in self.outputs), *(e.free_symbols for e, _ in self.checks))
        free |= set().union(*(e.free_symbols for _, e in self.assignments)) if self.assignments else set()
        missing = sorted(free - known, key=lambda s: s.name)
        if missing:
            raise ValueError(f"{self.name}: outputs use symbols that are no input: {missing}")
