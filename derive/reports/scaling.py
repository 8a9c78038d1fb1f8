"""Scaling study: operation counts of τ, M and g for random n-DOF serial chains.

The chain of n joints is the first n joints of one 12-joint chain drawn from
a fixed seed, so that each row adds one joint to the previous one: revolute
and prismatic joints (joints 3, 7 and 11 prismatic), joint axes along ±x, ±y or ±z
of their frames (as in real arms and URDF files), home offsets in tenths of a
metre, home rotations in multiples of π/2, and random physical inertias
(positive masses, full inertia tensors that satisfy the triangle inequality).  They are derived and lowered like every emitted
function; the counts go to generated/scaling.csv and generated/scaling.png.
Derivation *times* are not deterministic, so they are measured by
`make bench` (bench/scaling.py), not written here.
"""

from __future__ import annotations

import random
from collections.abc import Callable
from fractions import Fraction

from derive.codegen.ir import Function
from derive.codegen.passes import lower
from derive.models.loader import load_model_text
from derive.models.model import Model
from derive.reports.rendering import figure_png, pinned_pyplot

DOFS = tuple(range(2, 13))
QUANTITIES = ("tau", "M", "g")
SEED = 2012
AXES = [(1, 0, 0), (0, 1, 0), (0, 0, 1), (-1, 0, 0), (0, -1, 0), (0, 0, -1)]
ANGLES = ["0", "pi/2", "-pi/2", "pi"]
# The emitted functions of a model for some quantities: derive.catalog.functions_for, passed in
# by the app layer (reports sit below the catalog)
FunctionsOf = Callable[[Model, tuple[str, ...]], list[Function]]
COLUMNS = ["n", "joints"] + [f"{q}_{k}" for q in QUANTITIES for k in ("mul", "add", "ops", "trig")]


def _q(x: Fraction) -> str:
    return f'"{x.numerator}/{x.denominator}"' if x.denominator != 1 else str(x.numerator)


def chain_text(n: int, seed: int = SEED) -> str:
    """TOML of the random n-DOF chain of the study: the first n joints of the seed's 12-joint chain."""
    rng = random.Random(seed)
    lines = [f'id = "random{n}"', 'gravity = [0, 0, "-981/100"]']
    for i in range(n):  # the draws of joint i do not depend on n: each chain extends the previous one
        kind = "prismatic" if i % 4 == 2 else "revolute"
        axis = ", ".join(f'"{a}"' for a in rng.choice(AXES))
        xyz = ", ".join(f'"{rng.randint(-4, 4)}/10"' for _ in range(3))
        rpy = ", ".join(f'"{rng.choice(ANGLES)}"' for _ in range(3))
        mass = Fraction(rng.randint(1, 40), 4)
        com = ", ".join(_q(Fraction(rng.randint(-4, 4), 10)) for _ in range(3))
        # principal moments that satisfy the triangle inequality, plus small products
        a, b = Fraction(rng.randint(2, 20), 100), Fraction(rng.randint(2, 20), 100)
        c = Fraction(rng.randint(int(100 * abs(a - b)) + 1, int(100 * (a + b)) - 1), 100)
        off = [Fraction(rng.randint(-5, 5), 1000) for _ in range(3)]
        inertia = (f"ixx = {_q(a)}, iyy = {_q(b)}, izz = {_q(c)}, "
                   f"ixy = {_q(off[0])}, ixz = {_q(off[1])}, iyz = {_q(off[2])}")
        lines += ["[[joints]]", f'name = "j{i + 1}"', f'type = "{kind}"',
                  f"local = {{ axis = [{axis}], xyz = [{xyz}], rpy = [{rpy}] }}",
                  f'link = {{ name = "l{i + 1}", mass = {_q(mass)}, com = [{com}], inertia = {{ {inertia} }} }}']
    return "\n".join(lines) + "\n"


def chain(n: int, seed: int = SEED) -> Model:
    """The first ``n`` joints of the seeded random chain, as a loaded model."""
    return load_model_text(chain_text(n, seed), f"<random chain n={n}>")


def counts(model: Model, functions_of: FunctionsOf) -> dict[str, int | str]:
    """One row of scaling.csv: the operation counts of the emitted τ, M and g of ``model``."""
    row: dict[str, int | str] = {"n": model.dof,
                                 "joints": "".join("R" if j.revolute else "P" for j in model.joints)}
    for fn in functions_of(model, QUANTITIES):
        ops = lower(fn).ops
        row.update({f"{fn.quantity}_mul": ops["mul"], f"{fn.quantity}_add": ops["add"],
                    f"{fn.quantity}_ops": ops["mul"] + ops["add"], f"{fn.quantity}_trig": ops["trig"]})
    return row


def rows(functions_of: FunctionsOf) -> list[dict]:
    """Every row of scaling.csv, n = 2 … 12."""
    return [counts(chain(n), functions_of) for n in DOFS]


def csv_text(table: list[dict]) -> str:
    """scaling.csv: one line per chain, columns ``COLUMNS``."""
    out = [",".join(COLUMNS)]
    out += [",".join(str(r[c]) for c in COLUMNS) for r in table]
    return "\n".join(out) + "\n"


def read_csv(text: str) -> list[dict[str, int | str]]:
    """The table of a scaling.csv written by csv_text (counts as ints, ``joints`` as text)."""
    header, *lines = text.splitlines()
    if header.split(",") != COLUMNS:
        raise ValueError(f"unexpected scaling CSV header {header!r}")
    table = [dict(zip(COLUMNS, line.split(","))) for line in lines]
    return [{c: v if c == "joints" else int(v) for c, v in r.items()} for r in table]


def plot_png(csv: str) -> bytes:
    """generated/scaling.png, drawn from the written scaling.csv text (so that it follows its bytes)."""
    table = read_csv(csv)
    plt = pinned_pyplot()
    fig, ax = plt.subplots(figsize=(6.4, 4.2))
    n = [r["n"] for r in table]
    for q, style in zip(QUANTITIES, ("o-", "s-", "^-")):
        ax.plot(n, [r[f"{q}_ops"] for r in table], style, label=f"{q} (mul + add)")
    ax.set_xlabel("degrees of freedom n")
    ax.set_ylabel("operations per call (mul + add)")
    ax.set_title("Random serial chains: emitted operation counts")
    ax.legend()
    return figure_png(fig)


def products(functions_of: FunctionsOf) -> dict[str, str | bytes]:
    """generated/scaling.csv and generated/scaling.png."""
    csv = csv_text(rows(functions_of))
    return {"scaling.csv": csv, "scaling.png": plot_png(csv)}
