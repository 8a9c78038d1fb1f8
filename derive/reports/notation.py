"""The thesis's notation for printed formulas: C1 = cos θ1, S12 = sin(θ1 + θ2), ….

Chapter 3 abbreviates ``cos(theta_i)`` as ``Ci`` and ``sin(theta_i)`` as ``Si``
(3.1, upper case) or ``ci``, ``s12`` (3.2, lower case).  These helpers rewrite
SymPy expressions into that notation, so a reader can put our output side by
side with the printed tables.
"""

from __future__ import annotations

import sympy as sp

from derive.models.model import Model


def trig_abbreviations(model: Model, lower: bool = False) -> dict[sp.Expr, sp.Symbol]:
    """{cos(q_j): Cj, sin(q_j): Sj} and the same for sums of consecutive joints."""
    return dict(_abbreviations(model.q, lower))


def _abbreviations(q: tuple, lower: bool) -> dict[sp.Expr, sp.Symbol]:
    c, s = ("c", "s") if lower else ("C", "S")
    out: dict[sp.Expr, sp.Symbol] = {}
    for i in range(len(q)):
        for k in range(i, len(q)):
            angle = sum(q[i:k + 1], sp.Integer(0))
            tag = "".join(str(n + 1) for n in range(i, k + 1))
            out[sp.cos(angle)] = sp.Symbol(f"{c}{tag}")
            out[sp.sin(angle)] = sp.Symbol(f"{s}{tag}")
    return out


def thesis_text(expr: sp.Expr, model: Model, lower: bool = False) -> str:
    """``expr`` printed with the thesis's Ci/Si abbreviations (exact, deterministic)."""
    return sp.sstr(sp.sympify(expr).xreplace(_abbreviations(model.q, lower)))


def matrix_entries(name: str, M: sp.Matrix, model: Model, lower: bool = False) -> list[tuple[str, str]]:
    """[("Ke(1,1)", "…"), …]: 1-based labels as in the thesis tables."""
    return [(f"{name}({i + 1},{j + 1})", thesis_text(M[i, j], model, lower))
            for i in range(M.rows) for j in range(M.cols)]


def step_entries(steps, model: Model, lower: bool = False) -> list[tuple[str, str]]:
    """[("k0", "…"), …]: named intermediate values of a recorded chain, in the same notation."""
    return [(s.name, thesis_text(e, model, lower)) for s, e in steps]


GREEK = {"theta": "θ", "omega": "ω", "epsilon": "ε", "tau": "τ"}


def greek_name(name: str) -> str:
    """theta1 → θ1, omega2 → ω2, epsilon1 → ε1 (the thesis's letters); other names unchanged."""
    for word, letter in GREEK.items():
        if name.startswith(word) and name[len(word):].isdigit():
            return letter + name[len(word):]
    return name


def grouped(expr: sp.Expr, model: Model) -> sp.Expr:
    """A compact grouped form: one factored coefficient per acceleration, velocity product and g."""
    e = sp.expand(expr)
    g = [s for s in model.parameters if s.name == "g"] + [s for s, _ in model.values if s.name == "g"]
    qd = list(model.qd)
    keys = list(model.qdd) + [a * b for i, a in enumerate(qd) for b in qd[i:]] + g
    parts = sp.collect(sp.expand(e), keys, evaluate=False)
    out = sp.Integer(0)
    for key in keys + [sp.Integer(1)]:
        if key in parts:
            out += sp.factor_terms(sp.trigsimp(parts[key])) * key
    return out


def thesis_dynamics_text(expr: sp.Expr, model: Model) -> str:
    """Printed as in thesis 3.2: c2, s12 for cos θ2, sin(θ1 + θ2); ε1, ω1 for q̈1, q̇1."""
    e = sp.sympify(expr).xreplace(trig_abbreviations(model, lower=True))
    rename = {s: sp.Symbol(greek_name(s.name)) for s in e.free_symbols if greek_name(s.name) != s.name}
    return sp.sstr(e.xreplace(rename))
