"""Cost of the commands against the number of joints: `make bench`.

Times `show`, `fk` (every method) and `emit --quantities fk,tau` through the command line,
each in a fresh process, on generic chains of 6, 12, 24 and 48 joints (see
:func:`generic_chain_text`), and prints the time per size, the growth factor per doubling
of n and the exponent k of a least-squares fit t ≈ c n^k.  A polynomial cost shows as a
bounded factor (2^k); an exponential one as a factor that grows with n.
"""

from __future__ import annotations

import math
import random
import subprocess
import sys
import tempfile
import time
from pathlib import Path

SIZES = (6, 12, 24, 48)
SEED = 16
COMMANDS = {
    "show": lambda model, out: ["show", model],
    "fk": lambda model, out: ["fk", model],
    "emit fk,tau": lambda model, out: ["emit", model, "--quantities", "fk,tau", "--out", out],
}


def _num(x: float) -> str:
    return repr(round(x, 3))


def generic_chain_text(n: int, seed: int = SEED, zero_mass: tuple[int, ...] = ()) -> str:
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
            link = (f"mass = {_num(mass)}, com = [{', '.join(map(_num, com))}], inertia = "
                    f"{{ ixx = {a:.4f}, iyy = {b:.4f}, izz = {c:.4f} }}")
        lines += ["[[joints]]", f'name = "j{j + 1}"', f'type = "{kind}"',
                  f"local = {{ axis = [{', '.join(map(_num, axis))}], xyz = [{', '.join(map(_num, xyz))}], "
                  f"rpy = [{', '.join(map(_num, rpy))}] }}",
                  f"link = {{ {link} }}"]
    return "\n".join(lines) + "\n"


def run(argv: list[str], timeout: float | None = None) -> float:
    """Seconds of one `python -m derive ARGV` (output discarded); raises if it fails."""
    t0 = time.perf_counter()
    subprocess.run([sys.executable, "-m", "derive", *argv], check=True, timeout=timeout,
                   stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    return time.perf_counter() - t0


def fitted_exponent(sizes, times) -> float:
    """k of the least-squares fit log t = log c + k log n."""
    xs, ys = [math.log(n) for n in sizes], [math.log(t) for t in times]
    mx, my = sum(xs) / len(xs), sum(ys) / len(ys)
    return sum((x - mx) * (y - my) for x, y in zip(xs, ys)) / sum((x - mx) ** 2 for x in xs)


def main() -> None:
    print("cost of the commands on generic chains (seconds, one run each, fresh process)")
    print(f"  {'command':12s}" + "".join(f" {f'n={n}':>8}" for n in SIZES)
          + "   growth per doubling      fitted k (t ~ n^k)")
    with tempfile.TemporaryDirectory() as tmp:
        models = {}
        for n in SIZES:
            models[n] = Path(tmp) / f"generic{n}.toml"
            models[n].write_text(generic_chain_text(n))
        for name, argv in COMMANDS.items():
            times = [run([str(a) for a in argv(models[n], Path(tmp) / f"out{n}")]) for n in SIZES]
            growth = " ".join(f"{b / a:5.2f}" for a, b in zip(times, times[1:]))
            print(f"  {name:12s}" + "".join(f" {t:8.2f}" for t in times)
                  + f"   {growth:22s}   {fitted_exponent(SIZES, times):5.2f}", flush=True)


if __name__ == "__main__":
    main()
