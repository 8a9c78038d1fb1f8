"""generated/<model>/base_parameters.md: the regrouping of the standard parameters, as a report.

The grouping table (β = π_b + Σ c π_d, exact decimals where the model's data
were decimals), what is unidentifiable, β for the model's data, and for the
planar arms τ = Y_b β in the thesis's notation.
"""

from __future__ import annotations

import re
from decimal import Decimal

import sympy as sp

from derive.dynamics.base_parameters import (NUMERIC_DIGITS, NUMERIC_TOLERANCE, BaseParameters,
                                             base_parameters)
from derive.dynamics.regressor import parametrised, regressor
from derive.dynamics.tree import Tree, parameter_values
from derive.models.model import Model
from derive.reports.notation import thesis_dynamics_text


def _coefficient(c: sp.Expr) -> str:
    """An exact coefficient as text: finite decimals (the model's data were decimals) as decimals."""
    if c.is_Rational and not c.is_Integer:
        q = int(c.q)
        while q % 2 == 0:
            q //= 2
        while q % 5 == 0:
            q //= 5
        if q == 1:
            return format(Decimal(int(c.p)) / Decimal(int(c.q)), "f")
    text = sp.sstr(c)
    return f"({text})" if c.is_Add else text


def formula_text(bp: BaseParameters, k: int) -> str:
    """β_k = … as text: terms in the order of π, exact decimals where the model's data were decimals."""
    out = []
    for p, c in bp.terms[k]:
        text = str(p) if c == 1 else f"-{p}" if c == -1 else f"{_coefficient(c)}*{p}"
        out.append(text if not out else (f"- {text[1:]}" if text.startswith("-") else f"+ {text}"))
    return " ".join(out)


def latex_name(symbol: sp.Symbol) -> str:
    """``Izz1`` → ``I_{zz1}``, ``m1`` → ``m_{1}``: the thesis's subscripts."""
    m = re.fullmatch(r"([A-Za-z])([A-Za-z]*)(\d+)", symbol.name)
    return f"{m[1]}_{{{m[2]}{m[3]}}}" if m else symbol.name


def markdown(model: Model, bp: BaseParameters | None = None) -> str:
    """generated/<model>/base_parameters.md: the grouping, and β in the model's own notation."""
    bp = base_parameters(model) if bp is None else bp
    if model.is_tree:  # the bodies of a tree (the root's first, where it moves) and their values
        values = parameter_values(Tree.of(model))
    else:
        _, _, values = parametrised(model)
    own = bp.values(values)
    regrouped = [k for k, b in enumerate(bp.base) if len(bp.terms[k]) > 1]
    geometry = sorted(set().union(*(c.free_symbols for t in bp.terms for _, c in t)), key=str)
    lines = [
        f"# Base parameters of {model.id}: {model.title}",
        "",
        f"{bp.count} base parameters of the {len(bp.pi)} standard parameters of `{model.id}_regressor` "
        f"(the rank of the regressor over all states): τ = Y π = Y_b β, Y_b = `{model.id}_base_regressor`, "
        f"its columns those of {', '.join(p.name for p in (bp.pi[c] for c in bp.columns))}.",
        "",
        "Standard parameters π, per link j in the joint frame: XXj … ZZj inertia about the joint origin, "
        "MXj MYj MZj the first moment m·c, Mj the mass; IAj, MAj a motor's rotor inertia and mass. "
        + ("j = 0 is the root link's body, in the root frame (a moving root's). " if model.is_tree else "")
        + ("FVj, FCj, OFFj the joint's viscous and Coulomb friction and its torque offset. " if model.friction
           else "")
        + "A base parameter that absorbs others carries Khalil's R (ZZR1).  "
        + (("Found by exact elimination over "
            + (f"the rational functions of {', '.join(map(str, geometry))}" if geometry else "ℚ")
            + " at random rational states (`derive/dynamics/base_parameters.py`); valid for generic values of the "
            "geometric parameters.") if bp.exact else
           (f"Found in floating point (the model has constants that are not rational): Gram-Schmidt in π's "
            f"order, relative tolerance {NUMERIC_TOLERANCE:g}, coefficients to {NUMERIC_DIGITS} digits.")),
        "",
        "## Grouping",
        "",
        "| β | = |",
        "|---|---|",
    ]
    lines += [f"| {b} | {formula_text(bp, k)} |" for k, b in enumerate(bp.base)]
    lines += ["", f"{len(regrouped)} regrouped, {bp.count - len(regrouped)} identifiable as they are.", ""]
    if bp.unidentifiable:
        lines += ["No effect on τ at all (zero columns of Y): "
                  + ", ".join(p.name for p in bp.unidentifiable) + ".", ""]
    others = [p for p in bp.pi if p not in set(bp.unidentifiable) and p not in {bp.pi[c] for c in bp.columns}]
    if others:
        lines += ["Identifiable only through the groups above: " + ", ".join(p.name for p in others) + ".", ""]
    symbolic = any(not v.is_Number for v in own.values())
    lines += ["## In this model's parameters" if symbolic else "## Values for this model's data", ""]
    lines += ["| β | value | LaTeX |" if symbolic else "| β | value |", "|---|---|---|" if symbolic else "|---|---|"]
    for b in bp.base:
        v = sp.factor(own[b]) if symbolic else own[b]
        if symbolic:
            names = {s: latex_name(s) for s in v.free_symbols}
            lines.append(f"| {b} | {sp.sstr(v)} | ${sp.latex(v, symbol_names=names)}$ |")
        else:
            lines.append(f"| {b} | {_coefficient(v) if v.is_Rational else sp.sstr(v)} |")
    lines.append("")
    if symbolic and model.dof <= 2:
        Yb, _ = regressor(model)
        Yb = Yb.extract(list(range(Yb.rows)), list(bp.columns))
        lines += ["## τ in the base parameters", "",
                  "τ = Y_b β in the thesis's notation (c2 = cos θ2, s12 = sin(θ1 + θ2), ω the velocities, "
                  "ε the accelerations); with the values above it is the τ of thesis 3.2.", "", "```"]
        for i in range(Yb.rows):
            tau_i = sp.Add(*(sp.factor(sp.trigsimp(Yb[i, k])) * b for k, b in enumerate(bp.base)))
            lines.append(f"tau{i + 1} = {thesis_dynamics_text(tau_i, model)}")
        lines += ["```", ""]
    return "\n".join(lines)
