"""Derivation time of the full dynamics (τ, M, C, G, then CSE): `make bench`.

Prints wall-clock seconds on this machine, median of a few runs; a benchmark,
not a test.
"""

from __future__ import annotations

import statistics
import time

import sympy as sp

from derive import dynamics as dyn
from derive.loader import load
from derive.model import inertial_symbols, numeric, symbolic_inertia
from derive.program import Program


def derive_all(model, program: Program | None):
    outputs = [dyn.tau(model, program=program), dyn.mass_matrix(model, program=program),
               dyn.coriolis_matrix(model, program=program), dyn.gravity_vector(model, program=program)]
    exprs = [e for out in outputs for e in out]
    if program is not None:
        exprs = [e for _, e in program.assignments] + exprs
    replacements, reduced = sp.cse(exprs, order="none")
    return len(replacements), sum(sp.count_ops(e) for _, e in replacements) + sum(sp.count_ops(e) for e in reduced)


def timed(fn, repeats: int = 3):
    times, result = [], None
    for _ in range(repeats):
        t0 = time.perf_counter()
        result = fn()
        times.append(time.perf_counter() - t0)
    return statistics.median(times), result


def main() -> None:
    puma = load("puma560")
    cases = [("puma560, numeric parameters", numeric(puma)),
             ("puma560, 60 symbolic inertial parameters",
              numeric(symbolic_inertia(puma), keep=inertial_symbols(puma)))]
    print("derivation of tau, M, C, G with CSE (median of 3 runs; closed forms: 1 run)")
    for label, model in cases:
        for how, make, repeats in (("recursion recorded as a program", Program, 3),
                                   ("closed forms", lambda: None, 1)):
            if how == "closed forms" and "symbolic" in label:
                continue  # minutes: the point of recording the recursion
            seconds, (temps, ops) = timed(lambda: derive_all(model, make()), repeats)
            print(f"  {label:42s} {how:32s} {seconds:6.2f} s   {temps:5d} temporaries, {ops:6d} ops")


if __name__ == "__main__":
    main()
