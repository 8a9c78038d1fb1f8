"""Cost of the commands against the number of joints: `make bench`.

Times `show`, `fk` (every method) and `emit --quantities fk,tau` through the command line,
each in a fresh process, on generic chains of 6, 12, 24 and 48 joints (see
:func:`generic_chain_text`), and prints the time per size, the growth factor per doubling
of n and the exponent k of a least-squares fit t ≈ c n^k.  A polynomial cost shows as a
bounded factor (2^k); an exponential one as a factor that grows with n.
"""

from __future__ import annotations

import math
import subprocess
import sys
import tempfile
import time
from pathlib import Path

# the chain generator is shared with the cost guard of the tests (tests/test_cost.py)
sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))
from reference.chains import generic_chain_text  # noqa: E402

SIZES = (6, 12, 24, 48)
COMMANDS = {
    "show": lambda model, out: ["show", model],
    "fk": lambda model, out: ["fk", model],
    "emit fk,tau": lambda model, out: ["emit", model, "--quantities", "fk,tau", "--out", out],
}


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
