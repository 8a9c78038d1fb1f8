"""Every manifest entry, in all three targets, against NumPy evaluation of the same
SymPy expressions at 100 random inputs: the C compiled with strict flags and
called through ctypes, the .m files run in GNU Octave, the CasADi modules
imported and their CasADi-generated C compiled and called."""

from __future__ import annotations

import ctypes
import importlib.util
import json
import shutil
import subprocess
from pathlib import Path

import casadi
import numpy as np
import pytest
import sympy as sp

from derive.algebra.program import Program, lambdify
from derive.catalog import functions
from derive.codegen.names import allocate
from derive.codegen.passes import lower
from derive.codegen.printers.c import CPrinter
from derive.codegen.printers.casadi import CasadiPrinter
from derive.codegen.printers.octave import OctavePrinter

ROOT = Path(__file__).resolve().parents[1]
# Every function at 100 points in three targets: the long check, left out of make test-fast
# (tests/test_names.py still compiles and runs emitted code there).
pytestmark = pytest.mark.slow
MANIFEST = json.loads((ROOT / "generated" / "manifest.json").read_text())
STRICT = ["-std=c99", "-Wall", "-Wextra", "-Werror", "-pedantic", "-Wconversion", "-Wshadow", "-O2"]
POINTS = 100


def _relative(a, b) -> float:
    a, b = np.asarray(a, float), np.asarray(b, float)
    return float(np.max(np.abs(a - b)) / max(1.0, float(np.max(np.abs(b)))))


@pytest.fixture(scope="module")
def reference():
    """name → (Function, numpy evaluator of its SymPy outputs, random inputs per point)."""
    rng = np.random.default_rng(2012)
    out = {}
    for fn in functions():
        program = Program()
        program.assignments.extend(fn.assignments)
        args = [list(i.symbols) for i in fn.inputs]
        f = lambdify(program, args, [sp.Matrix(o.matrix) for o in fn.outputs])
        exists = lambdify(program, args, [e for e, _ in fn.checks]) if fn.checks else (lambda *a: [])
        # Parameters (lengths, masses) positive; joint values, points and torques of either sign.
        points = [[rng.uniform(0.5, 1.5, len(i.symbols)) if i.name == "p" else rng.uniform(-2, 2, len(i.symbols))
                   for i in fn.inputs] for _ in range(POINTS)]
        out[fn.name] = (fn, f, points, exists)
    return out


def tolerance(fn) -> float:
    """1e-12 relative; forward dynamics solves with M, whose conditioning enters."""
    return 1e-9 if fn.quantity == "qdd" else 1e-12


def _defined(exists, point) -> bool:
    return all(float(c) >= 0 for c in exists(*point))


def _code(exists, point) -> int:
    """The C return code: 0, or 1 + the index of the first condition that fails."""
    return next((k + 1 for k, c in enumerate(exists(*point)) if not float(c) >= 0), 0)


def test_manifest_lists_every_function_with_the_contract_shape(reference):
    entries = {e["name"]: e for e in MANIFEST["functions"]}
    assert MANIFEST["version"] == 1
    assert sorted(entries) == sorted(reference)
    for name, e in entries.items():
        fn = reference[name][0]
        assert (e["branch"] is None) == (fn.quantity != "ik")
        frames = {"frames"} if fn.frames else set()
        assert set(e) == {"name", "model", "quantity", "branch", "doc", "joints", "nq", "nv", "inputs", "outputs",
                          "ops", "c", "matlab", "casadi"} | frames
        assert (e["joints"], e["nq"], e["nv"]) == (list(fn.joints), fn.nq, fn.nv) and fn.joints
        assert e.get("frames", []) == list(fn.frames)
        state = [i for i in e["inputs"] if i["name"] in ("q", "v")]
        assert not state or len(state[0]["symbols"]) == e["nq"]
        assert [{k: i[k] for k in ("name", "symbols")} for i in e["inputs"]] == \
            [{"name": i.name, "symbols": [s.name for s in i.symbols]} for i in fn.inputs]
        # each input maps its symbols, in order, to the names the code reads them into
        names = allocate(fn.name, [(i.name, i.symbols) for i in fn.inputs], [o.name for o in fn.outputs])
        assert [i["code_names"] for i in e["inputs"]] == [names.code_names(i.symbols) for i in fn.inputs]
        assert e["outputs"] == [{"name": o.name, "shape": list(o.shape)} for o in fn.outputs]
        assert set(e["ops"]) == {"mul", "add", "div", "trig", "sqrt", "other"}
        for path in (e["c"]["header"], e["c"]["source"], e["matlab"]["file"], e["casadi"]["module"]):
            assert (ROOT / path).is_file(), path
        assert "static" not in (ROOT / e["c"]["source"]).read_text()


@pytest.fixture(scope="module")
def c_library(tmp_path_factory):
    build = tmp_path_factory.mktemp("c")
    sources = [str(ROOT / e["c"]["source"]) for e in MANIFEST["functions"]]
    objects = []
    for src in sources:
        obj = build / (Path(src).stem + ".o")
        subprocess.run(["gcc", *STRICT, "-fPIC", "-c", src, "-o", str(obj)], check=True, capture_output=True)
        objects.append(str(obj))
    lib = build / "libderive.so"
    subprocess.run(["gcc", "-shared", "-o", str(lib), *objects, "-lm"], check=True, capture_output=True)
    return ctypes.CDLL(str(lib))


def test_c_matches_numpy(reference, c_library):
    for e in MANIFEST["functions"]:
        fn, f, points, exists = reference[e["name"]]
        cfun = getattr(c_library, e["c"]["symbol"])
        cfun.restype = ctypes.c_int
        worst, refused = 0.0, 0
        for point in points:
            ins = [np.ascontiguousarray(x, dtype=np.float64) for x in point]
            outs = [np.zeros(o.shape[0] * o.shape[1]) for o in fn.outputs]
            ptrs = [a.ctypes.data_as(ctypes.POINTER(ctypes.c_double)) for a in ins + outs]
            code = cfun(*ptrs)
            assert code == _code(exists, point), (e["name"], point)
            if code:
                refused += 1
                continue
            expected = f(*point)
            for got, want, o in zip(outs, expected, fn.outputs):
                assert np.all(np.isfinite(got)), e["name"]
                worst = max(worst, _relative(got.reshape(o.shape), want))
        assert worst <= tolerance(fn), (e["name"], worst)
        assert refused < len(points), e["name"]


def _import(path: Path):
    spec = importlib.util.spec_from_file_location(path.stem, path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_casadi_modules_and_their_generated_c_match_numpy(reference, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)  # CasADi's generator writes into the working directory
    for e in MANIFEST["functions"]:
        fn, f, points, exists = reference[e["name"]]
        F = getattr(_import(ROOT / e["casadi"]["module"]), e["casadi"]["attribute"])
        assert isinstance(F, casadi.Function)
        assert [F.name_in(k) for k in range(F.n_in())] == [i.name for i in fn.inputs]
        assert [F.name_out(k) for k in range(F.n_out())] == [o.name for o in fn.outputs]
        source = tmp_path / f"{fn.name}_cg.c"
        F.generate(source.name, {"with_header": False})
        lib = tmp_path / f"{fn.name}_cg.so"
        subprocess.run(["gcc", "-std=c99", "-Wall", "-Wextra", "-Werror", "-Wno-unused-parameter", "-O1",
                        "-fPIC", "-shared", str(source), "-o", str(lib), "-lm"], check=True, capture_output=True)
        G = casadi.external(fn.name, str(lib))
        for point in points[:20]:
            defined = _defined(exists, point)
            expected = f(*point) if defined else None
            for H in (F, G):
                got = H(*point)
                got = [got] if not isinstance(got, (list, tuple)) else got
                for k, (g, o) in enumerate(zip(got, fn.outputs)):
                    g = np.asarray(casadi.DM(g).full())
                    assert g.shape == o.shape
                    if defined:
                        assert _relative(g, expected[k]) <= tolerance(fn), e["name"]
                    else:
                        assert np.all(np.isnan(g)), e["name"]  # no result: NaN, documented


def test_octave_matches_numpy(reference, tmp_path):
    """One Octave start runs every function at every point."""
    assert shutil.which("octave-cli"), "octave-cli is missing: `make test` installs Debian's octave"
    script = ["format long;"]
    for e in MANIFEST["functions"]:
        script.append(f"addpath('{(ROOT / e['matlab']['file']).parent}');")
    expected = {}
    for e in MANIFEST["functions"]:
        fn, f, points, exists = reference[e["name"]]
        inputs = tmp_path / f"{fn.name}.in"
        np.savetxt(inputs, np.array([np.concatenate(p) for p in points]), fmt="%.17g")
        sizes = np.cumsum([0] + [len(i.symbols) for i in fn.inputs])
        outs = ", ".join(o.name for o in fn.outputs)
        call_args = ", ".join(f"X(k, {sizes[j] + 1}:{sizes[j + 1]})'" for j in range(len(fn.inputs)))
        script += [f"X = load('{inputs}');", f"fid = fopen('{tmp_path / (fn.name + '.out')}', 'w');",
                   "for k = 1:rows(X)",
                   "  try",
                   f"    [{outs}] = {e['matlab']['function']}({call_args});",
                   *[f"    fprintf(fid, '%.17g ', {o.name}');" for o in fn.outputs],
                   "  catch err",
                   "    fprintf(fid, 'error');",  # no result: the function raised an error
                   "  end",
                   "  fprintf(fid, '\\n');", "end", "fclose(fid);"]
        expected[fn.name] = [f(*p) if _defined(exists, p) else None for p in points]
    driver = tmp_path / "driver.m"
    driver.write_text("\n".join(script) + "\n")
    run = subprocess.run(["octave-cli", "--no-gui", "--quiet", str(driver)], capture_output=True, text=True,
                         timeout=600)
    assert run.returncode == 0, run.stdout + run.stderr
    for name, rows in expected.items():
        fn = reference[name][0]
        lines = (tmp_path / f"{name}.out").read_text().splitlines()
        assert len(lines) == len(rows), name
        for line, want in zip(lines, rows):
            if want is None:
                assert line.strip() == "error", name
                continue
            row = np.array(line.split(), dtype=float)
            flat = np.concatenate([np.asarray(w, float).ravel() for w in want])  # fprintf of M' prints M row by row
            assert _relative(row, flat) <= tolerance(fn), name


def test_printers_print_exact_strings():
    x, y = sp.symbols("x y", real=True)
    c = CPrinter({x: "q[0]", y: "q[1]"})
    assert c.doprint(x**2) == "q[0]*q[0]"
    assert c.doprint(x**-2) == "1.0/(q[0]*q[0])"
    assert c.doprint(sp.Rational(981, 100) * y) == "9.81*q[1]"
    assert c.doprint(sp.sqrt(x) + 2) == "sqrt(q[0]) + 2.0"
    assert c.doprint(sp.sin(x) * sp.cos(y)) == "sin(q[0])*cos(q[1])"
    o = OctavePrinter({x: "q(1)", y: "y"})
    assert o.doprint(sp.Rational(1, 2) * x**2) == "0.5*q(1).^2"
    assert o.doprint(sp.atan2(x, y)) == "atan2(q(1), y)"
    k = CasadiPrinter({x: "q[0]"})
    assert k.doprint(sp.sin(x) + sp.sqrt(x)) == "casadi.sqrt(q[0]) + casadi.sin(q[0])"
    assert k.doprint(sp.Rational(-3, 4) * x) == "-0.75*q[0]"


def test_c_layout_of_a_small_function_is_exact():
    """Reads into named locals, temporaries, outputs and the signature of a two-line function, character
    for character."""
    from derive.codegen.emit import emit_c
    from derive.codegen.ir import Function, Input, Output

    a, b = sp.symbols("a b", real=True)
    fn = Function("demo_fk", "demo", "fk", "A demo.", (Input("q", (a,)), Input("p", (b,))),
                  (Output("y", sp.ImmutableMatrix([[b * sp.cos(a) ** 2, b * sp.cos(a) ** 2 + sp.sin(a)]])),))
    header, source = emit_c(lower(fn), "demo_fk.h")
    assert "int demo_fk(const double *q, const double *p, double *y);" in header
    body = source[source.index("{"):]
    assert body == ("{\n"
                    "    const double a = q[0];\n"
                    "    const double b = p[0];\n"
                    "    const double t0 = b*cos(a)*cos(a);\n"
                    "    y[0] = t0;\n"
                    "    y[1] = t0 + sin(a);\n"
                    "    return 0;\n"
                    "}\n")


def test_operation_counts_follow_the_printed_code():
    from derive.codegen.passes import count_ops

    x, y, z = sp.symbols("x y z", real=True)

    def ops(e):
        return {k: v for k, v in count_ops([e]).items() if v}

    assert ops(x * y + z) == {"mul": 1, "add": 1}
    assert ops(x**3) == {"mul": 2}  # x*x*x
    assert ops(2 * x / y) == {"mul": 1, "div": 1}
    assert ops(x / y**2) == {"mul": 1, "div": 1}  # x/(y*y)
    assert ops(-x * y) == {"mul": 1}
    assert ops(sp.sin(x) * sp.cos(x) - z) == {"mul": 1, "add": 1, "trig": 2}
    assert ops(sp.sqrt(x + 1)) == {"sqrt": 1, "add": 1}
    assert ops(sp.atan2(y, x) + sp.exp(z)) == {"add": 1, "trig": 1, "other": 1}
