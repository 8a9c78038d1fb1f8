"""Derivation time of the full puma560 set: `make bench`.

Times, on this machine (median of 3 runs), what `derive emit` does for the
PUMA 560 with numeric parameters: fk, jacobian, τ, M, C, g derived, lowered
(CSE, factoring) and printed for the three targets (C, Octave, CasADi), and
the same dynamics with the 60 inertial parameters symbolic.  Broken down by
phase.  A benchmark, not a test; the target is ≤ 2.5 s for the first line.
"""

from __future__ import annotations

import statistics
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from derive.catalog import functions_for  # noqa: E402
from derive.codegen.emit import emit_c, emit_casadi, emit_octave  # noqa: E402
from derive.codegen.passes import lower  # noqa: E402
from derive.models.loader import load  # noqa: E402
from derive.models.model import inertial_symbols, numeric, symbolic_inertia  # noqa: E402


def run(model, kinematics: bool) -> dict[str, float]:
    t0 = time.perf_counter()
    fns = functions_for(model, (("fk", "jacobian") if kinematics else ()) + ("tau", "M", "C", "g"), prefix="bench")
    t1 = time.perf_counter()
    lowered = [lower(f) for f in fns]
    t2 = time.perf_counter()
    for low in lowered:
        emit_c(low, f"{low.function.name}.h"), emit_octave(low), emit_casadi(low)
    t3 = time.perf_counter()
    return {"derive": t1 - t0, "lower": t2 - t1, "print": t3 - t2, "total": t3 - t0}


def main() -> None:
    puma = load("puma560")
    cases = [("puma560: fk, jacobian, tau, M, C, g", numeric(puma), True),
             ("puma560, 60 inertial parameters: tau, M, C, g",
              numeric(symbolic_inertia(puma), keep=inertial_symbols(puma)), False)]
    print("full derivation, three targets (median of 3 runs, seconds)")
    print(f"  {'':48s} {'derive':>7} {'lower':>7} {'print':>7} {'total':>7}")
    for label, model, kinematics in cases:
        runs = [run(model, kinematics) for _ in range(3)]
        med = {k: statistics.median(r[k] for r in runs) for k in runs[0]}
        print(f"  {label:48s} {med['derive']:7.2f} {med['lower']:7.2f} {med['print']:7.2f} {med['total']:7.2f}")


if __name__ == "__main__":
    main()
