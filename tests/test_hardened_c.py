"""The generated C under AddressSanitizer + UndefinedBehaviorSanitizer and once under valgrind.

One harness calls every function of generated/manifest.json at random finite
inputs (parameters: the models' own physical values where the dynamics need
them, positive elsewhere): no sanitizer report, no valgrind error or leak, and
every output finite whenever the function returns 0.  Non-finite inputs
propagate (IEEE arithmetic, no error code) except where a function checks a
condition: there NaN fails the check and the function returns its error code.
"""

from __future__ import annotations

import json
import shutil
import subprocess
from pathlib import Path

import pytest

from derive.models.loader import load
from derive.models.model import inertial_symbols, numeric, symbolic_inertia

ROOT = Path(__file__).resolve().parents[1]
MANIFEST = json.loads((ROOT / "generated" / "manifest.json").read_text())["functions"]
STRICT = ["-std=c99", "-Wall", "-Wextra", "-Werror", "-pedantic", "-Wconversion", "-Wshadow"]


def _physical_parameters(entry) -> list[float] | None:
    """The 60 inertial parameters of the symbolic PUMA 560: its own values (random ones need not be physical)."""
    p = next((i for i in entry["inputs"] if i["name"] == "p"), None)
    if p is None or not entry["name"].startswith("puma560_sym_"):
        return None
    puma = load("puma560")
    values = numeric(symbolic_inertia(puma), keep=inertial_symbols(puma)).values
    by_name = {s.name: float(v) for s, v in values}
    return [by_name[n] for n in p["symbols"]]


def harness(points: int) -> str:
    lines = ["#include <math.h>", "#include <stdio.h>", "#include <string.h>"]
    lines += [f'#include "{ROOT / e["c"]["header"]}"' for e in MANIFEST]
    lines += ["static unsigned long long lcg = 7u;",
              "static double uniform(double lo, double hi) {",
              "    lcg = lcg * 6364136223846793005ull + 1442695040888963407ull;",
              "    return lo + (hi - lo) * (double)(lcg >> 11) / 9007199254740992.0;",
              "}",
              "static int check(const char *name, const double *y, int n) {",
              "    int i;",
              "    for (i = 0; i < n; i++)",
              "        if (!isfinite(y[i])) { printf(\"%s: output %d is not finite\\n\", name, i); return 1; }",
              "    return 0;",
              "}",
              "int main(void) {",
              "    int bad = 0, k, i, ok = 0, refused = 0;",
              "    double in[8][128], out[4][1024];",
              "    (void)i;"]
    for e in MANIFEST:
        physical = _physical_parameters(e)
        lines.append(f"    for (k = 0; k < {points}; k++) {{")
        args = []
        for a, inp in enumerate(e["inputs"]):
            n = len(inp["symbols"])
            if inp["name"] == "p" and physical is not None:
                values = ", ".join(repr(v) for v in physical)
                lines.append(f"        {{ static const double v[{n}] = {{{values}}}; memcpy(in[{a}], v, sizeof v); }}")
            elif inp["name"] == "p":
                lines.append(f"        for (i = 0; i < {n}; i++) in[{a}][i] = uniform(0.5, 1.5);")
            else:
                lines.append(f"        for (i = 0; i < {n}; i++) in[{a}][i] = uniform(-2.0, 2.0);")
            args.append(f"in[{a}]")
        args += [f"out[{o}]" for o in range(len(e["outputs"]))]
        lines.append(f"        if ({e['c']['symbol']}({', '.join(args)}) == 0) {{ ok++;")
        for o, out in enumerate(e["outputs"]):
            size = out["shape"][0] * out["shape"][1]
            lines.append(f"            bad += check(\"{e['name']}\", out[{o}], {size});")
        lines.append("        } else refused++;")
        lines.append("    }")
    lines += ['    printf("calls returning 0: %d, refused (error code): %d\\n", ok, refused);',
              "    return bad != 0;", "}"]
    return "\n".join(lines) + "\n"


def _build(tmp: Path, points: int, flags: list[str]) -> Path:
    src = tmp / "harness.c"
    src.write_text(harness(points))
    exe = tmp / "harness"
    sources = [str(ROOT / e["c"]["source"]) for e in MANIFEST]
    subprocess.run(["gcc", *STRICT, *flags, str(src), *sources, "-o", str(exe), "-lm"], check=True,
                   capture_output=True, text=True)
    return exe


@pytest.mark.slow
def test_every_function_under_address_and_undefined_behaviour_sanitizers(tmp_path):
    exe = _build(tmp_path, 200, ["-O1", "-g", "-fsanitize=address,undefined", "-fno-sanitize-recover=all",
                                 "-fno-omit-frame-pointer"])
    run = subprocess.run([str(exe)], capture_output=True, text=True, timeout=600,
                         env={"ASAN_OPTIONS": "detect_leaks=1:abort_on_error=0", "UBSAN_OPTIONS": "print_stacktrace=1"})
    assert run.returncode == 0, run.stdout[-3000:] + run.stderr[-3000:]
    assert "runtime error" not in run.stderr and "AddressSanitizer" not in run.stderr, run.stderr[-3000:]
    print("\n  " + run.stdout.strip())


@pytest.mark.skipif(shutil.which("valgrind") is None, reason="valgrind is installed by `make test`")
def test_every_function_once_under_valgrind(tmp_path):
    exe = _build(tmp_path, 2, ["-O0", "-g"])
    run = subprocess.run(["valgrind", "--error-exitcode=3", "--leak-check=full", "--errors-for-leak-kinds=all",
                          "--quiet", str(exe)], capture_output=True, text=True, timeout=600)
    assert run.returncode == 0, run.stdout[-3000:] + run.stderr[-3000:]
    assert run.stderr.strip() == "", run.stderr[-3000:]


NONFINITE = r"""
#include <math.h>
#include <stdio.h>
#include "%(tau_h)s"
#include "%(ik_h)s"
int main(void) {
    double q[6] = {0.1, NAN, 0.3, 0.4, 0.5, 0.6}, qd[6] = {0}, qdd[6] = {0}, tau[6];
    double x[2] = {NAN, 0.5}, p[9] = {1, 1, 0.5, 0.5, 1, 1, 1, 9.81, 1}, th[2] = {-7, -7};
    int r1 = puma560_tau(q, qd, qdd, tau);
    int r2 = thesis_planar2_ik_elbow_down(x, p, th);
    printf("%%d %%d %%d %%d\n", r1, isnan(tau[1]) != 0, r2, th[0] == -7);
    return 0;
}
"""


def test_non_finite_inputs_propagate_or_fail_the_check(tmp_path):
    by = {e["name"]: e for e in MANIFEST}
    src = tmp_path / "nonfinite.c"
    src.write_text(NONFINITE % dict(tau_h=ROOT / by["puma560_tau"]["c"]["header"],
                                    ik_h=ROOT / by["thesis_planar2_ik_elbow_down"]["c"]["header"]))
    exe = tmp_path / "nonfinite"
    subprocess.run(["gcc", *STRICT, str(src), str(ROOT / by["puma560_tau"]["c"]["source"]),
                    str(ROOT / by["thesis_planar2_ik_elbow_down"]["c"]["source"]), "-o", str(exe), "-lm"],
                   check=True, capture_output=True, text=True)
    r1, nan_out, r2, untouched = subprocess.run([str(exe)], capture_output=True, text=True,
                                                check=True).stdout.split()
    assert (r1, nan_out) == ("0", "1")  # tau: NaN in, NaN out, return 0
    assert (r2, untouched) == ("1", "1")  # ik: the reach check fails on NaN, error code, output untouched
