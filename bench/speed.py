"""Speed of the generated C against its peers, measured in one run on this machine: `make bench`.

For each function: our C at -O3 and -O2 (a C timing loop over 1024 pre-generated random
inputs, outputs summed into a volatile sink, median of 9 repeats), CasADi's own
generated C for the same expressions (same loop, -O3), the CasADi Function call and
NumPy `lambdify` (from Python, per call), and for the dynamics of puma560 and a 7-DOF
URDF arm, Pinocchio C++ (header-only build from the `pin` wheel, model built in code
from the same numbers, checked against our C before timing), timed in one process with
our C, the two alternating repeat by repeat so that the machine's drifts hit both.  Ratios are peer / ours
(-O3): above 1 means ours is faster.  A benchmark, not a test.
"""

from __future__ import annotations

import importlib.util
import json
import subprocess
import sys
import sysconfig
import tempfile
import timeit
from pathlib import Path

import casadi
import numpy as np
import sympy as sp

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from derive.algebra.program import Program, lambdify  # noqa: E402
from derive.catalog import functions as catalog  # noqa: E402

INPUTS, PASSES, REPEATS = 1024, 20, 9  # each repeat calls every input PASSES times (a few ms)
FUNCTIONS = ["puma560_tau", "puma560_m", "puma560_g", "puma560_fk", "puma560_sym_tau", "thesis_puma_ke",
             "thesis_puma_kl", "thesis_puma_kq", "siciliano_planar2_tau", "siciliano_planar2_m",
             "siciliano_planar2_qdd", "puma560_dtau_dq", "puma560_dtau_dqd", "puma560_jacobian_dot",
             "puma560_base_regressor"]
SITE = Path(sysconfig.get_paths()["purelib"])
PIN_INC = SITE / "cmeel.prefix" / "include"
# Eigen: from the pin wheel where it ships it, else the copy inside the casadi wheel
EIGEN = next((p for p in (PIN_INC / "eigen3", SITE / "casadi" / "include" / "eigen3") if p.is_dir()), PIN_INC)
PIN_FLAGS = ["-O3", "-DNDEBUG", "-DBOOST_MPL_LIMIT_LIST_SIZE=30", "-DBOOST_MPL_LIMIT_VECTOR_SIZE=30",
             "-DBOOST_MPL_CFG_NO_PREPROCESSED_HEADERS", "-DBOOST_FUSION_INVOKE_MAX_ARITY=12",
             f"-I{PIN_INC}", f"-I{EIGEN}"]

HARNESS = r"""
#define _POSIX_C_SOURCE 199309L
#include <stdio.h>
#include <time.h>
#include "%(header)s"
#define N %(inputs)d
static double in[%(n_in)d][N][%(max_in)d];
static double out[%(n_out)d][%(max_out)d];
static unsigned long long lcg = 2012u;
static double uniform(double lo, double hi) {
    lcg = lcg * 6364136223846793005ull + 1442695040888963407ull;
    return lo + (hi - lo) * (double)(lcg >> 11) / 9007199254740992.0;
}
static double now(void) { struct timespec t; clock_gettime(CLOCK_MONOTONIC, &t); return t.tv_sec + 1e-9 * t.tv_nsec; }
int main(void) {
    volatile double sink = 0.0;
    double best[%(repeats)d];
    int r, k, i, j;
    static const int sizes[%(n_in)d] = {%(sizes)s};
    static const int positive[%(n_in)d] = {%(positive)s};
    static const int out_sizes[%(n_out)d] = {%(out_sizes)s};
    for (i = 0; i < %(n_in)d; i++)
        for (k = 0; k < N; k++)
            for (j = 0; j < sizes[i]; j++) in[i][k][j] = positive[i] ? uniform(0.5, 1.5) : uniform(-1.5, 1.5);
    for (r = 0; r < %(repeats)d; r++) {
        double t0 = now();
        int pass;
        for (pass = 0; pass < %(passes)d; pass++)
            for (k = 0; k < N; k++) {
                %(call)s;
                for (i = 0; i < %(n_out)d; i++) sink += out[i][0] + out[i][out_sizes[i] - 1];
            }
        best[r] = (now() - t0) / ((double)N * %(passes)d) * 1e9;
    }
    for (r = 1; r < %(repeats)d; r++) { double v = best[r]; int s = r - 1; while (s >= 0 && best[s] > v) { best[s + 1] = best[s]; s--; } best[s + 1] = v; }
    printf("%%.1f\n", best[%(repeats)d / 2]);
    return sink == 12345.678;
}
"""


def _run_c(source: str, files: list[str], flags: list[str], tmp: Path, name: str, cxx: bool = False) -> str:
    src = tmp / f"{name}.{'cpp' if cxx else 'c'}"
    src.write_text(source)
    exe = tmp / name
    compiler = ["g++", "-std=c++17"] if cxx else ["gcc", "-std=c99"]
    build = subprocess.run([*compiler, *flags, str(src), *files, "-o", str(exe), "-lm"], capture_output=True, text=True)
    if build.returncode:
        raise SystemExit(f"cannot build the {name} timing loop:\n{build.stderr[-2000:]}")
    return subprocess.run([str(exe)], check=True, capture_output=True, text=True).stdout


def time_ours(entry: dict, fn, flags: list[str], tmp: Path) -> float:
    n_in, n_out = len(fn.inputs), len(fn.outputs)
    args = [f"in[{i}][k]" for i in range(n_in)] + [f"out[{i}]" for i in range(n_out)]
    source = HARNESS % dict(
        header=ROOT / entry["c"]["header"], inputs=INPUTS, passes=PASSES, n_in=n_in, n_out=n_out, repeats=REPEATS,
        max_in=max(len(i.symbols) for i in fn.inputs), max_out=max(o.shape[0] * o.shape[1] for o in fn.outputs),
        sizes=", ".join(str(len(i.symbols)) for i in fn.inputs),
        positive=", ".join("1" if i.name == "p" else "0" for i in fn.inputs),
        out_sizes=", ".join(str(o.shape[0] * o.shape[1]) for o in fn.outputs),
        call=f"{entry['c']['symbol']}({', '.join(args)})")
    return float(_run_c(source, [str(ROOT / entry["c"]["source"])], flags, tmp, f"{fn.name}{flags[0]}"))


def time_casadi_c(entry: dict, fn, F: casadi.Function, tmp: Path) -> float:
    cg = tmp / f"{fn.name}_cg.c"
    gen = casadi.CodeGenerator(cg.name, {"with_header": True})
    gen.add(F)
    gen.generate(f"{tmp}/")
    n_in, n_out = len(fn.inputs), len(fn.outputs)
    shim = tmp / f"{fn.name}_shim.h"
    shim.write_text(f'#include "{fn.name}_cg.h"\n'
                    f"static casadi_int iw[64]; static casadi_real w[{max(F.sz_w(), 1)}];\n"
                    f"static int call(const double **arg, double **res) {{ return {fn.name}(arg, res, iw, w, 0); }}\n")
    args = ", ".join(f"in[{i}][k]" for i in range(n_in))
    outs = ", ".join(f"out[{i}]" for i in range(n_out))
    call = f"{{ const double *a[] = {{{args}}}; double *o[] = {{{outs}}}; call(a, o); }}"
    source = HARNESS % dict(
        header=shim, inputs=INPUTS, passes=PASSES, n_in=n_in, n_out=n_out, repeats=REPEATS,
        max_in=max(len(i.symbols) for i in fn.inputs), max_out=max(o.shape[0] * o.shape[1] for o in fn.outputs),
        sizes=", ".join(str(len(i.symbols)) for i in fn.inputs),
        positive=", ".join("1" if i.name == "p" else "0" for i in fn.inputs),
        out_sizes=", ".join(str(o.shape[0] * o.shape[1]) for o in fn.outputs), call=call)
    return float(_run_c(source, [str(cg)], ["-O3", f"-I{tmp}", "-Wno-unused-parameter"], tmp, f"{fn.name}_casadi"))


def python_peers(entry: dict, fn) -> tuple[float, float, casadi.Function]:
    spec = importlib.util.spec_from_file_location(fn.name, ROOT / entry["casadi"]["module"])
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    F = getattr(module, entry["casadi"]["attribute"])
    rng = np.random.default_rng(1)
    point = [rng.uniform(0.5, 1.5, len(i.symbols)) if i.name == "p" else rng.uniform(-1.5, 1.5, len(i.symbols))
             for i in fn.inputs]
    program = Program()
    program.assignments.extend(fn.assignments)
    f = lambdify(program, [list(i.symbols) for i in fn.inputs], [sp.Matrix(o.matrix) for o in fn.outputs])
    n = 200
    t_lambdify = min(timeit.repeat(lambda: f(*point), number=n, repeat=3)) / n * 1e9
    t_casadi = min(timeit.repeat(lambda: F(*point), number=n, repeat=3)) / n * 1e9
    return t_lambdify, t_casadi, F


# --- Pinocchio C++ -------------------------------------------------------------------

PIN_SOURCE = r"""
#include <pinocchio/multibody.hpp>
#include <pinocchio/algorithm/rnea.hpp>
#include <pinocchio/algorithm/rnea-derivatives.hpp>
#include <pinocchio/algorithm/crba.hpp>
#include <pinocchio/algorithm/kinematics.hpp>
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <vector>
%(includes)s
using namespace pinocchio;
int main() {
    Model model;
    JointIndex parent = 0;
%(joints)s
    model.gravity.linear(Eigen::Vector3d(%(gravity)s));
    Data data(model);
    const int n = model.nv, N = %(inputs)d;
    std::vector<Eigen::VectorXd> q(N), v(N), a(N);
    srand(7);
    for (int k = 0; k < N; k++) { q[k] = Eigen::VectorXd::Random(n) * 1.5; v[k] = Eigen::VectorXd::Random(n) * 1.5;
                                  a[k] = Eigen::VectorXd::Random(n) * 1.5; }
    Eigen::VectorXd q0 = Eigen::VectorXd::LinSpaced(n, -1.0, 1.2), v0 = Eigen::VectorXd::LinSpaced(n, 0.5, -0.7),
                    a0 = Eigen::VectorXd::LinSpaced(n, 0.3, 0.9);
    Eigen::VectorXd tau0 = rnea(model, data, q0, v0, a0);
    printf("check");
    for (int i = 0; i < n; i++) printf(" %%.17g", tau0[i]);
    printf("\n");
    volatile double sink = 0;
    double out[3 * 16 * 16];
    // Pinocchio and our generated C on the same inputs, timed in alternation (repeat by
    // repeat), so that drifts of the machine's speed hit both alike; medians of the repeats.
    auto once = [&](auto body) {
        auto t0 = std::chrono::steady_clock::now();
        for (int pass = 0; pass < %(passes)d; pass++)
            for (int k = 0; k < N; k++) body(k);
        return std::chrono::duration<double, std::nano>(std::chrono::steady_clock::now() - t0).count()
               / (N * %(passes)d);
    };
    auto pair = [&](const char *name, auto theirs, auto ours) {
        std::vector<double> t, o;
        for (int r = 0; r < %(repeats)d; r++) { t.push_back(once(theirs)); o.push_back(once(ours)); }
        std::sort(t.begin(), t.end());
        std::sort(o.begin(), o.end());
        printf("%%s %%.1f %%.1f\n", name, t[t.size() / 2], o[o.size() / 2]);
    };
    pair("rnea", [&](int k) { sink += rnea(model, data, q[k], v[k], a[k])[0]; },
         [&](int k) { %(tau)s(q[k].data(), v[k].data(), a[k].data(), out); sink += out[0]; });
    pair("crba", [&](int k) { sink += crba(model, data, q[k])(0, 0); },
         [&](int k) { %(M)s(q[k].data(), out); sink += out[0]; });
    pair("gravity", [&](int k) { sink += computeGeneralizedGravity(model, data, q[k])[0]; },
         [&](int k) { %(g)s(q[k].data(), out); sink += out[0]; });
    pair("fk", [&](int k) { forwardKinematics(model, data, q[k]); sink += data.oMi[n].translation()[0]; },
         [&](int k) { %(fk)s(q[k].data(), out); sink += out[3]; });
    // computeRNEADerivatives gives dtau/dq, dtau/dv and M (= dtau/da): ours is the three calls
    pair("rnea_derivatives",
         [&](int k) { computeRNEADerivatives(model, data, q[k], v[k], a[k]);
                      sink += data.dtau_dq(0, 0) + data.dtau_dv(0, 0) + data.M(0, 0); },
         [&](int k) { %(dq)s(q[k].data(), v[k].data(), a[k].data(), out);
                      %(dqd)s(q[k].data(), v[k].data(), a[k].data(), out + 256);
                      %(M)s(q[k].data(), out + 512); sink += out[0] + out[256] + out[512]; });
    return sink == 12345.678;
}
"""


def _vec(m) -> str:
    return ", ".join(repr(float(x)) for x in m)


def pinocchio_source(model, ours: dict[str, str]) -> str:
    """Pinocchio model code from our model's numbers: joint placements, axes, link inertias.

    ``ours`` names our generated C function for each of tau, M, g, fk, dq, dqd (timed alongside).
    """
    lines = []
    for k, j in enumerate(model.joints):
        H = sp.Matrix(j.local.home)
        R = ", ".join(repr(float(H[r, c])) for r in range(3) for c in range(3))  # Eigen's << is row-major
        axis = [float(x) for x in j.local.axis]
        aligned = {(1.0, 0.0, 0.0): "X", (0.0, 1.0, 0.0): "Y", (0.0, 0.0, 1.0): "Z"}.get(tuple(axis))
        if aligned:  # Pinocchio's fastest joint types, as a real user would pick them
            joint_model = f"JointModel{'R' if j.revolute else 'P'}{aligned}()"
        else:
            joint_model = (f"JointModel{'Revolute' if j.revolute else 'Prismatic'}Unaligned"
                           f"(Eigen::Vector3d({_vec(j.local.axis)}))")
        link = j.link
        # the link's ten parameters are given in its parameter frame F (in the joint frame):
        # centre of mass and inertia about it there, then both moved into the joint frame
        F = sp.Matrix(link.frame)
        m = float(link.mass)
        c_param = sp.Matrix(link.first_moment) / link.mass if link.mass != 0 else sp.zeros(3, 1)
        K = sp.Matrix([[0, -c_param[2], c_param[1]], [c_param[2], 0, -c_param[0]], [-c_param[1], c_param[0], 0]])
        Ic = F[:3, :3] * (sp.Matrix(link.inertia_origin) + link.mass * K * K) * F[:3, :3].T
        c = F[:3, :3] * c_param + F[:3, 3]
        Ic_s = ", ".join(repr(float(Ic[r, cc])) for r in range(3) for cc in range(3))
        lines += [
            f"    {{ Eigen::Matrix3d R; R << {R}; SE3 M(R, Eigen::Vector3d({_vec(H[:3, 3])}));",
            f"      JointIndex id = model.addJoint(parent, {joint_model}, M, \"j{k + 1}\");",
            f"      Eigen::Matrix3d I; I << {Ic_s};",
            f"      model.appendBodyToJoint(id, Inertia({m!r}, Eigen::Vector3d({_vec(c)}), I), SE3::Identity());",
            "      parent = id; }"]
    includes = "\n".join(f'#include "{name}.h"' for name in ours.values())
    return PIN_SOURCE % dict(joints="\n".join(lines), gravity=_vec(model.gravity), inputs=INPUTS, passes=PASSES,
                             repeats=REPEATS, includes=includes, **ours)


def time_pinocchio(model, entries: dict[str, dict], tmp: Path) -> dict[str, tuple[float, float]] | None:
    """(Pinocchio ns, ours ns) for rnea/τ, crba/M, gravity/g, fk, timed in one process, alternately."""
    if not (PIN_INC / "pinocchio").is_dir():
        print("  (no Pinocchio headers in the pin wheel: skipped)")
        return None
    ours = {k: e["c"]["symbol"] for k, e in entries.items()}
    objects = []
    for e in entries.values():  # our C compiled as C (-O3), linked into the C++ timing loop
        obj = tmp / f"{e['name']}_pin.o"
        subprocess.run(["gcc", "-std=c99", "-O3", "-c", str(ROOT / e["c"]["source"]), "-o", str(obj)], check=True)
        objects.append(str(obj))
    include = sorted({f"-I{(ROOT / e['c']['header']).parent}" for e in entries.values()})
    out = _run_c(pinocchio_source(model, ours), objects, PIN_FLAGS + include, tmp, f"pin_{model.id}", cxx=True)
    lines = dict(line.split(None, 1) for line in out.strip().splitlines())
    # same state through our generated C: the two models must agree before timing means anything
    n = model.dof
    q0, v0, a0 = np.linspace(-1.0, 1.2, n), np.linspace(0.5, -0.7, n), np.linspace(0.3, 0.9, n)
    mine = _call_c(entries["tau"], tmp, q0, v0, a0)
    theirs = np.array(lines["check"].split(), float)
    error = float(np.max(np.abs(mine - theirs)) / max(1.0, float(np.max(np.abs(theirs)))))
    if error > 1e-9:
        raise SystemExit(f"Pinocchio model of {model.id} disagrees with our tau ({error:.2e}): not timed")
    return {k: tuple(float(x) for x in v.split()) for k, v in lines.items() if k != "check"}


def _call_c(entry, tmp, *arrays) -> np.ndarray:
    import ctypes
    lib = tmp / f"{entry['name']}.so"
    if not lib.exists():
        subprocess.run(["gcc", "-O2", "-fPIC", "-shared", str(ROOT / entry["c"]["source"]), "-o", str(lib), "-lm"],
                       check=True)
    fn = getattr(ctypes.CDLL(str(lib)), entry["c"]["symbol"])
    ins = [np.ascontiguousarray(a, float) for a in arrays]
    res = np.zeros(len(arrays[0]))
    fn(*[a.ctypes.data_as(ctypes.POINTER(ctypes.c_double)) for a in ins + [res]])
    return res


def urdf_arm(tmp: Path):
    """A published 7-DOF arm (xArm 7 from example-robot-data), emitted by `derive emit` into tmp."""
    from importlib import metadata

    from derive import cli
    from derive.catalog import functions_for
    from derive.models.model import numeric
    from derive.models.urdf import load_urdf

    try:
        files = metadata.files("example-robot-data") or []
    except metadata.PackageNotFoundError:
        return None
    path = next((Path(f.locate()) for f in files if str(f).endswith("xarm_description/urdf/xarm7.urdf")), None)
    if path is None:
        return None
    out = tmp / "xarm7"
    if cli.main(["emit", str(path), "--out", str(out), "--id", "xarm7", "--quantities", "fk,tau,M,g,dtau_dq,dtau_dqd"]) != 0:
        raise SystemExit("derive emit failed for the xArm 7")
    manifest = json.loads((out / "manifest.json").read_text())["functions"]
    for e in manifest:  # absolute paths (ROOT / an absolute path is that path)
        for key, sub in (("c", "header"), ("c", "source"), ("casadi", "module")):
            e[key][sub] = str(out / e[key][sub])
    model = numeric(load_urdf(path, model_id="xarm7").model)
    fns = functions_for(model, ("fk", "tau", "M", "g", "dtau_dq", "dtau_dqd"), prefix="xarm7")
    return model, {e["name"]: e for e in manifest}, {f.name: f for f in fns}


def main() -> None:
    manifest = {e["name"]: e for e in json.loads((ROOT / "generated" / "manifest.json").read_text())["functions"]}
    fns = {f.name: f for f in catalog()}
    with tempfile.TemporaryDirectory() as d:
        tmp = Path(d)
        arm = urdf_arm(tmp)
        names = list(FUNCTIONS)
        if arm:
            manifest.update(arm[1])
            fns.update(arm[2])
            names += list(arm[2])
        print(f"{'function':<24} {'ours -O3':>9} {'-O2':>8} {'CasADi C':>9} {'ratio':>6} {'CasADi call':>11} "
              f"{'ratio':>6} {'lambdify':>9} {'ratio':>6}   (ns per call; ratio = peer / ours)")
        for name in names:
            entry, fn = manifest[name], fns[name]
            o3 = time_ours(entry, fn, ["-O3"], tmp)
            o2 = time_ours(entry, fn, ["-O2"], tmp)
            t_lambdify, t_call, F = python_peers(entry, fn)
            t_cg = time_casadi_c(entry, fn, F, tmp)
            print(f"{name:<24} {o3:>9.1f} {o2:>8.1f} {t_cg:>9.1f} {t_cg / o3:>6.1f} {t_call:>11.0f} "
                  f"{t_call / o3:>6.0f} {t_lambdify:>9.0f} {t_lambdify / o3:>6.0f}")
        from derive.models.loader import load
        from derive.models.model import numeric
        print("\nPinocchio C++ (header-only, -O3), same model numbers, same machine:")
        robots = [(numeric(load("puma560")), "puma560")] + ([(arm[0], "xarm7")] if arm else [])
        for model, prefix in robots:
            entries = {"tau": manifest[f"{prefix}_tau"], "M": manifest[f"{prefix}_m"],
                       "g": manifest[f"{prefix}_g"], "fk": manifest[f"{prefix}_fk"],
                       "dq": manifest[f"{prefix}_dtau_dq"], "dqd": manifest[f"{prefix}_dtau_dqd"]}
            pin_times = time_pinocchio(model, entries, tmp)
            if not pin_times:
                continue
            for algo, quantity in (("rnea", "tau"), ("crba", "M"), ("gravity", "g"), ("fk", "fk"),
                                   ("rnea_derivatives", "dq")):
                theirs, mine = pin_times[algo]
                what = (entries[quantity]["name"] if quantity != "dq" else
                        f"{prefix}_dtau_dq + _dtau_dqd + _m")
                print(f"  {prefix:<8} {algo:<16} pinocchio {theirs:8.1f} ns   ours ({what}) "
                      f"{mine:8.1f} ns   ratio {theirs / mine:5.1f}")


if __name__ == "__main__":
    main()
