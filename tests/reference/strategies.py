"""Hypothesis strategies of random serial chains, their TOML text and random states.

:data:`chains` draws 2–7 joints: revolute (3 in 4) or prismatic, axes aligned or not (from
:data:`AXES`), offsets in tenths of a metre within ±0.5 m, home rpy from :data:`ANGLES`, and a
physical link: mass 1/4–10 kg, centre of mass within ±0.5 m, principal moments a, b, c (in
kg m² / 100) that satisfy the triangle inequalities, products of inertia of at most 0.003.
:func:`chain_text` writes such a draw as a model file; :func:`states` gives a seeded
(q, q̇, q̈); :func:`floated` evaluates a model at a state with 17-digit floats.
"""

from __future__ import annotations

import numpy as np
from hypothesis import strategies as st

from derive.algebra.exact import substitute

AXES = [(1, 0, 0), (0, 1, 0), (0, 0, 1), (0, 0, -1), ("3/5", "4/5", 0), (0, "3/5", "-4/5"),
        ("2/3", "1/3", "2/3"), ("-2/7", "3/7", "6/7")]
ANGLES = ["0", "pi/2", "-pi/2", "pi", "pi/3", "-pi/6"]
TENTHS = st.integers(-5, 5).map(lambda k: f"{k}/10")

inertial = st.fixed_dictionaries({
    "mass": st.integers(1, 40).map(lambda k: f"{k}/4"),
    "com": st.lists(TENTHS, min_size=3, max_size=3),
    # principal moments a, b and c within [|a - b|, a + b], small products of inertia
    "ab": st.tuples(st.integers(2, 20), st.integers(2, 20)),
    "c": st.floats(0.05, 0.95),
    "off": st.lists(st.integers(-3, 3), min_size=3, max_size=3),
})
joint = st.fixed_dictionaries({
    "type": st.sampled_from(["revolute", "revolute", "revolute", "prismatic"]),
    "axis": st.sampled_from(AXES),
    "xyz": st.lists(TENTHS, min_size=3, max_size=3),
    "rpy": st.lists(st.sampled_from(ANGLES), min_size=3, max_size=3),
    "link": inertial,
})
chains = st.lists(joint, min_size=2, max_size=7)
state = st.integers(0, 2**32 - 1)  # the seed of a state, see states()


def _q(xs) -> str:
    return "[" + ", ".join(f'"{x}"' for x in xs) + "]"


def _link_toml(i: int, link: dict) -> str:
    a, b = link["ab"]
    lo, hi = abs(a - b) + 1, a + b - 1
    c = lo + round(link["c"] * (hi - lo))
    ox, oy, oz = (k / 1000 for k in link["off"])
    return (f'link = {{ name = "l{i}", mass = "{link["mass"]}", com = {_q(link["com"])}, inertia = {{ '
            f'ixx = "{a}/100", iyy = "{b}/100", izz = "{c}/100", ixy = {ox}, ixz = {oy}, iyz = {oz} }} }}')


def chain_text(joints, gravity=("0", "0", "-981/100")) -> str:
    """The model file of a draw of :data:`chains` (id "random", joints j0, j1, …)."""
    lines = ['id = "random"', f"gravity = {_q(gravity)}"]
    for i, j in enumerate(joints):
        lines += ["[[joints]]", f'name = "j{i}"', f'type = "{j["type"]}"',
                  f'local = {{ axis = {_q(j["axis"])}, xyz = {_q(j["xyz"])}, rpy = {_q(j["rpy"])} }}',
                  _link_toml(i, j["link"])]
    return "\n".join(lines) + "\n"


def floated(obj, mapping: dict):
    """``obj`` with ``mapping`` substituted and every constant a 17-digit Float: our derivation
    code evaluated at one state, without exact irrationals (√3, …) piling up."""
    return substitute(obj, mapping, digits=17)


def states(seed: int, n: int):
    """(q, q̇, q̈) of n joints from ``seed``: q in ±π, q̇ in ±2, q̈ in ±3 (rad or m, per s, per s²)."""
    rng = np.random.default_rng(seed)
    return rng.uniform(-np.pi, np.pi, n), rng.uniform(-2, 2, n), rng.uniform(-3, 3, n)
