"""Model texts of serial chains that several tests share (TOML, as a user would write them).

- :data:`RPR`: a revolute–prismatic–revolute chain with motors on joints 1 and 2, exact
  rational data, home rotations of ±π/2: the smallest model with a slider, motors and
  products of inertia (base parameters, regressor, derivatives, Newton–Euler forms).
- :func:`random_local_chain`, :func:`random_dh_chain`: seeded random chains with exact data
  (rational unit axes such as (3/5, 4/5, 0), rational offsets, rpy from a list of angles,
  physical box inertias in rotated axes, random centres of mass, a tool frame), written in
  ``local`` or standard-DH form.  Same seed, same text.
- :func:`generic_chain_text`: the n-joint chain with nothing special about it (float
  directions, offsets and angles) of the cost guard and ``bench/cost.py``.

Lengths in m, masses in kg, inertias in kg m², angles in rad, gravity in m/s².
"""

from __future__ import annotations

import random
from fractions import Fraction

import numpy as np

RPR = """
id = "rpr"
gravity = [0, 0, "-981/100"]
[[joints]]
name = "j1"
type = "revolute"
local = { axis = [0, 0, 1], xyz = [0, 0, "1/2"], rpy = [0, 0, 0] }
link = { name = "l1", mass = 3, com = ["1/10", 0, "1/5"], inertia = { ixx = "1/10", iyy = "1/8", izz = "1/9", ixy = "1/100" } }
motor = { gear_ratio = 50, rotor_inertia = "1/1000", mass = 1 }
[[joints]]
name = "j2"
type = "prismatic"
local = { axis = [0, 1, 0], xyz = ["3/10", 0, 0], rpy = ["pi/2", 0, 0] }
link = { name = "l2", mass = 2, com = [0, "1/10", "-1/10"], inertia = { ixx = "1/20", iyy = "1/30", izz = "1/25", iyz = "-1/200" } }
motor = { gear_ratio = 200, rotor_inertia = "1/2000", mass = "1/2" }
[[joints]]
name = "j3"
type = "revolute"
local = { axis = [1, 0, 0], xyz = [0, "1/5", "1/10"], rpy = [0, "-pi/2", 0] }
link = { name = "l3", mass = 1, com = ["1/20", "1/20", 0], inertia = { ixx = "1/50", iyy = "1/40", izz = "1/45", ixz = "1/400" } }
"""

AXES = [(1, 0, 0), (0, 1, 0), (0, 0, 1), (-1, 0, 0), (0, 0, -1), ("3/5", "4/5", 0), (0, "-3/5", "4/5"),
        ("2/3", "1/3", "-2/3"), ("2/7", "-3/7", "6/7"), ("1/9", "4/9", "8/9")]
ANGLES = ["0", "pi/2", "-pi/2", "pi", "pi/3", "-pi/6", "pi/4", "2*pi/3"]


def _fr(x: Fraction) -> str:
    return f'"{x.numerator}/{x.denominator}"'


def _vec(xs) -> str:
    return "[" + ", ".join(x if isinstance(x, str) and x.startswith('"') else f'"{x}"' for x in xs) + "]"


def _rational_rotation(rng) -> np.ndarray:
    """An exact rotation from an integer quaternion (entries are Fractions)."""
    while True:
        w, x, y, z = (int(v) for v in rng.integers(-3, 4, 4))
        n2 = w * w + x * x + y * y + z * z
        if n2:
            break
    R = [[w*w + x*x - y*y - z*z, 2*(x*y - w*z), 2*(x*z + w*y)],
         [2*(x*y + w*z), w*w - x*x + y*y - z*z, 2*(y*z - w*x)],
         [2*(x*z - w*y), 2*(y*z + w*x), w*w - x*x - y*y + z*z]]
    return np.array([[Fraction(v, n2) for v in row] for row in R], dtype=object)


def _random_link(rng, name: str) -> str:
    """Link with mass 0.5–5, random com and the inertia of a box in random (exact) axes."""
    m = Fraction(int(rng.integers(50, 501)), 100)
    a, b, c = (Fraction(int(s), 100) for s in rng.integers(5, 61, 3))
    D = np.diag([m * (b*b + c*c) / 12, m * (a*a + c*c) / 12, m * (a*a + b*b) / 12]).astype(object)
    R = _rational_rotation(rng)
    I = R.dot(D).dot(R.T)
    com = [Fraction(int(k), 20) for k in rng.integers(-6, 7, 3)]
    inertia = ", ".join(f"{key} = {_fr(I[r, s])}" for key, (r, s) in
                        (("ixx", (0, 0)), ("iyy", (1, 1)), ("izz", (2, 2)),
                         ("ixy", (0, 1)), ("ixz", (0, 2)), ("iyz", (1, 2))))
    return (f'link = {{ name = "{name}", mass = {_fr(m)}, com = {_vec(_fr(x) for x in com)}, '
            f'inertia = {{ {inertia} }} }}')


def random_local_chain(seed: int, dof: int) -> str:
    """A ``local`` chain of ``dof`` joints, at least two of them prismatic, with gravity and tool."""
    rng = np.random.default_rng(seed)
    gravity = [Fraction(int(k), 4) for k in rng.integers(-40, 41, 3)]
    lines = [f'id = "random_local_{seed}"', f"gravity = {_vec(_fr(x) for x in gravity)}"]
    tool_xyz = [Fraction(int(k), 20) for k in rng.integers(-6, 7, 3)]
    lines.append(f"tool = {{ xyz = {_vec(_fr(x) for x in tool_xyz)}, "
                 f"rpy = {_vec(ANGLES[k] for k in rng.integers(0, len(ANGLES), 3))} }}")
    types = ["revolute"] * dof
    for k in rng.choice(dof, size=2, replace=False):  # at least two sliders in every chain
        types[k] = "prismatic"
    for i in range(dof):
        axis = AXES[int(rng.integers(len(AXES)))]
        xyz = [Fraction(int(k), 20) for k in rng.integers(-10, 11, 3)]
        rpy = [ANGLES[k] for k in rng.integers(0, len(ANGLES), 3)]
        lines += ["[[joints]]", f'name = "j{i + 1}"', f'type = "{types[i]}"',
                  f"local = {{ axis = {_vec(axis)}, xyz = {_vec(_fr(x) for x in xyz)}, rpy = {_vec(rpy)} }}",
                  _random_link(rng, f"l{i + 1}")]
    return "\n".join(lines) + "\n"


def random_dh_chain(seed: int, dof: int) -> str:
    """Standard DH: link data in DH frame j (exercises Link.frame with random α)."""
    rng = np.random.default_rng(seed)
    lines = [f'id = "random_dh_{seed}"']
    for i in range(dof):
        jtype = "prismatic" if i in (1, 4) else "revolute"
        a, d = (_fr(Fraction(int(k), 20)) for k in rng.integers(-10, 11, 2))
        alpha, theta = (ANGLES[k] for k in rng.integers(0, len(ANGLES), 2))
        lines += ["[[joints]]", f'name = "j{i + 1}"', f'type = "{jtype}"',
                  f'dh = {{ convention = "standard", a = {a}, alpha = "{alpha}", d = {d}, theta = "{theta}" }}',
                  _random_link(rng, f"l{i + 1}")]
    return "\n".join(lines) + "\n"


GENERIC_SEED = 16


def _decimal(x: float) -> str:
    return repr(round(x, 3))


def generic_chain_text(n: int, seed: int = GENERIC_SEED, zero_mass: tuple[int, ...] = ()) -> str:
    """TOML of an n-joint chain with nothing special about it: joint j (0-based) is
    prismatic with probability 1/4, its axis a random direction (three decimals, normalised
    on load), its home offset random in ±0.5 m and its home rpy random in ±3.1 rad (three
    decimals: cos and sin of them are transcendental), with a random physical link.  Links
    whose index is in ``zero_mass`` carry no mass and no inertia.  Each chain extends the
    shorter ones of the same seed."""
    rng = random.Random(seed)
    lines = [f'id = "generic{n}"']
    for j in range(n):
        kind = "prismatic" if rng.random() < 0.25 else "revolute"
        axis = [rng.uniform(-1, 1) for _ in range(3)]
        if max(abs(a) for a in axis) < 0.1:
            axis[0] = 1.0
        xyz = [rng.uniform(-0.5, 0.5) for _ in range(3)]
        rpy = [rng.uniform(-3.1, 3.1) for _ in range(3)]
        mass = rng.uniform(0.5, 5)
        com = [rng.uniform(-0.2, 0.2) for _ in range(3)]
        a, b = rng.uniform(0.01, 0.1), rng.uniform(0.01, 0.1)  # principal moments: a + b > c > |a - b|
        c = (a + b) * rng.uniform(0.55, 0.95)
        if j in zero_mass:
            link = "mass = 0"
        else:
            link = (f"mass = {_decimal(mass)}, com = [{', '.join(map(_decimal, com))}], inertia = "
                    f"{{ ixx = {a:.4f}, iyy = {b:.4f}, izz = {c:.4f} }}")
        lines += ["[[joints]]", f'name = "j{j + 1}"', f'type = "{kind}"',
                  f"local = {{ axis = [{', '.join(map(_decimal, axis))}], xyz = [{', '.join(map(_decimal, xyz))}], "
                  f"rpy = [{', '.join(map(_decimal, rpy))}] }}",
                  f"link = {{ {link} }}"]
    return "\n".join(lines) + "\n"
