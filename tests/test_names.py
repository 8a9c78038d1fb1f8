"""Names in emitted code: a robot named after everything we generate and every keyword
computes exactly what its plain-named twin computes, in C (also compiled as C++),
Octave and CasADi; the namer's rules; printers that refuse what they cannot print.

The twins are one geometry written twice: the hostile one calls its parameters,
joint variables, joints and links ``x0``, ``t0``, ``_cse0``, ``tau1``, ``XX1``,
``q``, ``int``, ``end``, ``M_PI``, ``i``, ``casadi``, ``_Hostile__id_tau``, ... ; the
plain one ``a1``, ``q1``, ... .  Both go through ``python -m derive emit``.
"""

from __future__ import annotations

import ctypes
import json
import os
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import sympy as sp
from hypothesis import given, settings
from hypothesis import strategies as st

from derive.algebra.program import internal_symbol
from derive.codegen.emit import emit_all
from derive.codegen.ir import Function, Input, Output
from derive.codegen.names import IDENTIFIER, RESERVED, allocate, portable, sanitise
from derive.codegen.printers.base import UnprintableError
from derive.codegen.printers.c import CPrinter
from derive.codegen.printers.casadi import CasadiPrinter
from derive.codegen.printers.octave import OctavePrinter
from reference.emitted import c_library, call_c, casadi_function, octave_script, relative, run_octave

ROOT = Path(__file__).resolve().parents[1]
STRICT_C = ["gcc", "-std=c99", "-Wall", "-Wextra", "-Werror", "-pedantic", "-Wconversion", "-Wshadow"]
STRICT_CXX = ["g++", "-x", "c++", "-std=c++17", "-Wall", "-Wextra", "-Werror", "-pedantic", "-Wshadow"]
QUANTITIES = "fk,jacobian,frames,tau,M,C,g,qdd,regressor,dtau_dq"
POINTS = 12

# Parameters of the hostile twin: our temporaries, program values, arrays, outputs, helpers, the
# function name and its header guard, keywords of C, C++, Octave and Python, math.h names, Octave
# constants.  (sin, pi, lambda, None are refused by the model loader, so they are tested below
# through the Python interface.)
HOSTILE_PARAMETERS = [
    "x0", "x3", "t0", "t_0", "t1", "_cse0", "_fac0", "XX1", "MA1", "IA1", "tau3", "p", "T", "M", "C", "g",
    "J", "Y", "f", "dtau_dq", "valid", "int", "int_", "double", "end", "function", "const", "new", "M_PI", "HUGE_VAL",
    "NAN", "y1", "i", "j", "e", "eps", "Inf", "casadi", "float", "zeros", "_Hostile__id_tau", "DERIVE__HOSTILE__ID_TAU_H",
]
# (q, qd, qdd) of each joint: the other arrays' names and the applied torques of forward dynamics
HOSTILE_ID = "_Hostile__id"
HOSTILE_JOINT_VARIABLES = [("tau1", "qdd", "x1"), ("q", "tau", "t2"), ("x", "qd", "tau2")]
HOSTILE_FRAMES = [("int", "M_PI"), ("double", "casadi"), ("end", "function")]  # (joint name, link name)


def _model(model_id: str, parameters, joint_variables, frames) -> str:
    """Three joints (revolute z, revolute y, prismatic x; motors on the first two) and a tool offset,
    whose every length, mass, inertia and gravity component is a parameter."""
    P = iter(parameters)
    lines = [f'id = "{model_id}"', f"parameters = {json.dumps(list(parameters))}",
             f'gravity = ["{next(P)}", "-{next(P)}", "{next(P)}"]']
    for (q, qd, qdd), (joint, link), (axis, kind) in zip(
            joint_variables, frames, (("[0, 0, 1]", "revolute"), ("[0, 1, 0]", "revolute"),
                                      ("[1, 0, 0]", "prismatic"))):
        xyz = ", ".join(f'"{next(P)}"' for _ in range(3))
        com = ", ".join(f'"{next(P)}"' for _ in range(3))
        inertia = ", ".join(f'{k} = "{next(P)}"' for k in ("ixx", "iyy", "izz"))
        lines += ["", "[[joints]]", f'name = "{joint}"', f'type = "{kind}"', f'q = "{q}"', f'qd = "{qd}"',
                  f'qdd = "{qdd}"', f"local = {{ axis = {axis}, xyz = [{xyz}] }}",
                  f'link = {{ name = "{link}", mass = "{next(P)}", com = [{com}], inertia = {{ {inertia} }} }}']
        if kind == "revolute":
            lines.append(f'motor = {{ gear_ratio = "{next(P)}", rotor_inertia = "{next(P)}", mass = "{next(P)}" }}')
    tool = ", ".join(f'"{next(P)}"' for _ in range(3))
    lines[3:3] = [f"tool = {{ xyz = [{tool}] }}"]
    rest = list(P)
    assert not rest, f"unused parameters {rest}"
    return "\n".join(lines) + "\n"


def _plain():
    n = len(HOSTILE_PARAMETERS)
    return ([f"a{k + 1}" for k in range(n)], [(f"q{k}", f"qd{k}", f"qdd{k}") for k in (1, 2, 3)],
            [(f"J{k}", f"link{k}") for k in (1, 2, 3)])


def _emit(model: Path, out: Path) -> subprocess.Popen:
    return subprocess.Popen([sys.executable, "-m", "derive", "emit", str(model), "--out", str(out),
                             "--quantities", QUANTITIES], cwd=ROOT, stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)


@pytest.fixture(scope="module")
def twins(tmp_path_factory):
    """{"hostile": (folder, manifest by quantity), "plain": ...}, both emitted through the CLI."""
    work = tmp_path_factory.mktemp("twins")
    runs = {}
    # the hostile id starts with an underscore and holds a double one, as ids may
    for name, model_id, spec in (("hostile", HOSTILE_ID, (HOSTILE_PARAMETERS, HOSTILE_JOINT_VARIABLES,
                                                          HOSTILE_FRAMES)),
                                 ("plain", "plain", _plain())):
        model = work / f"{name}.toml"
        model.write_text(_model(model_id, *spec))
        runs[name] = (work / name, _emit(model, work / name))
    out = {}
    for name, (folder, run) in runs.items():
        _, err = run.communicate(timeout=900)
        assert run.returncode == 0, err
        manifest = json.loads((folder / "manifest.json").read_text())
        out[name] = (folder, {e["quantity"]: e for e in manifest["functions"]})
    return out


def _points(entry, rng):
    """Random inputs: parameters (lengths, masses, inertias) in [0.5, 1.5], the rest in [-1, 1]."""
    return [[rng.uniform(0.5, 1.5, len(i["symbols"])) if i["name"] == "p" else rng.uniform(-1, 1, len(i["symbols"]))
             for i in entry["inputs"]] for _ in range(POINTS)]


def test_every_hostile_name_is_an_input_and_the_manifest_maps_it(twins):
    _, entries = twins["hostile"]
    tau = entries["tau"]
    symbols = [s for i in tau["inputs"] for s in i["symbols"]]
    assert set(HOSTILE_PARAMETERS) | {n for v in HOSTILE_JOINT_VARIABLES for n in v} == set(symbols)
    for e in entries.values():
        fixed = {e["name"], f"DERIVE_{e['name'].upper()}_H"} | {i["name"] for i in e["inputs"]} | \
            {o["name"] for o in e["outputs"]}
        code = []
        for i in e["inputs"]:
            assert list(i["code_names"]) == i["symbols"]  # in symbol order, one per symbol
            code += list(i["code_names"].values())
        assert len(set(code)) == len(code), e["name"]
        seen = set()  # forward dynamics' applied torques tau1, tau2 come after the user's joint variables
        for user, name in zip((s for i in e["inputs"] for s in i["symbols"]), code):
            assert IDENTIFIER.match(name) and name not in RESERVED and name not in fixed, (e["name"], user, name)
            if portable(user) and user not in fixed | seen:
                assert name == user, (e["name"], user, name)  # a usable name is kept
            seen.add(user)
    names = {k: v for i in tau["inputs"] for k, v in i["code_names"].items()}
    # the rules on a few names: keyword -> name_, and the next number when name_ is a user's own
    assert (names["int"], names["int_"], names["end"], names["M_PI"], names["i"]) == ("int_2", "int_", "end_",
                                                                                       "M_PI_", "i_")
    assert (names["_cse0"], names["q"], names["tau"]) == ("cse0", "q_", "tau_")
    # the function's own name and its header guard, both with '__' (not portable): sanitised
    assert (names["_Hostile__id_tau"], names["DERIVE__HOSTILE__ID_TAU_H"]) == ("Hostile_id_tau",
                                                                              "DERIVE_HOSTILE_ID_TAU_H")
    assert names["x0"] == "x0" and names["t0"] == "t0"  # kept: the temporaries move out of their way
    source = (twins["hostile"][0] / tau["c"]["source"]).read_text()
    assert "const double t0 = p[" in source and re.search(r"const double tt0 = ", source)  # t0 and t_0 taken


def test_c_and_cxx_equal_the_plain_twin(twins, tmp_path):
    (hfolder, hostile), (pfolder, plain) = twins["hostile"], twins["plain"]
    libs = {}
    for label, folder, entries, compiler in (("c", hfolder, hostile, STRICT_C), ("c++", hfolder, hostile, STRICT_CXX),
                                             ("plain", pfolder, plain, STRICT_C)):
        (tmp_path / label).mkdir()
        libs[label] = c_library(folder, entries, compiler, tmp_path / label)
    rng = np.random.default_rng(16)
    for quantity, e in hostile.items():
        for point in _points(e, rng):
            want_code, want = call_c(libs["plain"], plain[quantity], point)
            assert want_code == 0 and all(np.all(np.isfinite(w)) for w in want), quantity
            for label in ("c", "c++"):
                code, got = call_c(libs[label], e, point)
                assert code == want_code, (label, quantity)
                for g_, w in zip(got, want):
                    assert relative(g_, w) <= 1e-12, (label, quantity)


def test_octave_equals_the_plain_twin(twins, tmp_path):
    rng = np.random.default_rng(17)
    script, expected = [], {}
    for quantity, e in twins["hostile"][1].items():
        points = _points(e, rng)
        for twin in ("hostile", "plain"):
            folder, entries = twins[twin]
            script += octave_script(folder, entries[quantity], points, tmp_path / f"{quantity}.in",
                                    tmp_path / f"{twin}_{quantity}.out")
        expected[quantity] = len(points)
    run_octave(script, tmp_path / "driver.m")
    for quantity, n in expected.items():
        got = np.loadtxt(tmp_path / f"hostile_{quantity}.out", ndmin=2)
        want = np.loadtxt(tmp_path / f"plain_{quantity}.out", ndmin=2)
        assert got.shape == want.shape and got.shape[0] == n, quantity
        assert np.all(np.isfinite(want)), quantity
        for g_, w in zip(got, want):
            assert relative(g_, w) <= 1e-12, quantity


def test_casadi_equals_the_plain_twin(twins):
    import casadi

    rng = np.random.default_rng(18)
    for quantity, e in twins["hostile"][1].items():
        F = casadi_function(twins["hostile"][0], e)
        G = casadi_function(twins["plain"][0], twins["plain"][1][quantity])
        assert [F.name_in(k) for k in range(F.n_in())] == [i["name"] for i in e["inputs"]]
        for point in _points(e, rng):
            got, want = F(*point), G(*point)
            got, want = ([got], [want]) if not isinstance(got, (list, tuple)) else (got, want)
            for g_, w in zip(got, want):
                w = np.asarray(casadi.DM(w).full())
                assert np.all(np.isfinite(w)), quantity
                assert relative(np.asarray(casadi.DM(g_).full()), w) <= 1e-12, quantity


# -- names the model loader refuses, through the Python interface -----------------------------

def test_python_keywords_and_math_functions_as_symbols_compile_and_compute(tmp_path):
    """Symbols named sin, pi, lambda, None, sqrt, and a temporary's own name, in one C function."""
    names = ["sin", "pi", "lambda", "None", "sqrt", "t0", "x0", "exp"]
    s = [sp.Symbol(n, real=True) for n in names]
    value = sp.Matrix([[sp.sin(s[0]) * s[1] + sp.sqrt(s[2] ** 2 + s[3] ** 2), sp.exp(s[4] * s[5]) + s[6] * s[7]],
                       [sp.sin(s[0]) * s[1] - s[5] * s[6], sp.cos(s[0] * s[2]) * s[1] * s[4] * s[3]]])
    fn = Function("demo_fk", "demo", "fk", "Names from the Python side.", (Input("p", tuple(s)),),
                  (Output("T", sp.ImmutableMatrix(value)),))
    files = emit_all([fn], prefix="")
    source = tmp_path / "demo_fk.c"
    source.write_text(files["demo/c/demo_fk.c"])
    (tmp_path / "demo_fk.h").write_text(files["demo/c/demo_fk.h"])
    lib = tmp_path / "demo.so"
    subprocess.run([*STRICT_C, "-fPIC", "-shared", str(source), "-o", str(lib), "-lm"], check=True)
    subprocess.run([*STRICT_CXX, "-fsyntax-only", str(source)], check=True)
    entry = json.loads(files["manifest.json"])["functions"][0]
    code_names = entry["inputs"][0]["code_names"]
    assert list(code_names) == names and code_names["sin"] == "sin_" and code_names["lambda"] == "lambda_"
    rng = np.random.default_rng(3)
    x = rng.uniform(-1, 1, len(names))
    _, (out,) = call_c(ctypes.CDLL(str(lib)), entry, [x])
    want = np.array(value.subs(dict(zip(s, x))).evalf(30), dtype=float).ravel()
    assert relative(out, want) <= 1e-14


# -- the namer --------------------------------------------------------------------------------

_NAMES = st.one_of(
    st.sampled_from(sorted(RESERVED)),
    st.from_regex(r"(t|t_|t__|x|_cse|_fac|tau|XX)[0-9]{1,2}", fullmatch=True),
    st.sampled_from(["q", "qd", "p", "T", "valid", "demo_tau", "DERIVE_DEMO_TAU_H", "v", "v_1", "int_", "int_2"]),
    st.from_regex(r"[A-Za-z_][A-Za-z0-9_]{0,60}", fullmatch=True),
    st.text(min_size=1, max_size=300),
)


@settings(max_examples=300, deadline=None)
@given(st.lists(_NAMES, min_size=1, max_size=30, unique=True), st.integers(0, 40))
def test_allocation_is_valid_unique_and_deterministic(names, n_temporaries):
    def run():
        symbols = tuple(sp.Symbol(n, real=True) for n in names)
        temporaries = [internal_symbol(f"t{k}") for k in range(n_temporaries)]
        return symbols, temporaries, allocate("demo_tau", [("q", symbols[::2]), ("p", symbols[1::2])], ["tau"],
                                              temporaries)

    symbols, temporaries, cn = run()
    fixed = {"demo_tau", "q", "p", "tau"}
    code = [cn.locals[s] for s in symbols] + [cn.temporaries[t] for t in temporaries] + [cn.valid]
    assert len(set(code)) == len(code)
    for name in code:
        assert IDENTIFIER.match(name) and "__" not in name and name not in RESERVED, name
        assert name not in fixed and name != "DERIVE_DEMO_TAU_H"
    for s in symbols:
        if IDENTIFIER.match(s.name) and "__" not in s.name and s.name not in RESERVED | fixed | {"DERIVE_DEMO_TAU_H"}:
            assert cn.locals[s] == s.name  # a usable user name is never changed
    assert not {cn.temporaries[t] for t in temporaries} & set(names)  # whatever the user chose
    again = run()[2]
    assert [again.locals[s] for s in symbols] == [cn.locals[s] for s in symbols]
    assert list(again.temporaries.values()) == list(cn.temporaries.values())


def test_renaming_rules():
    assert sanitise("_cse0") == "cse0" and sanitise("a__b") == "a_b" and sanitise("élan") == "elan"
    assert sanitise("θ1") == "v_1" and sanitise("1a") == "v_1a" and sanitise("a\nb\x1b[2J") == "a_b_2J"
    assert len(sanitise("x" * 300)) <= 40
    q = [sp.Symbol(n, real=True) for n in ("int", "int_", "q", "θ1", "v_1", "t0")]
    cn = allocate("demo_fk", [("q", q)], ["T"], [internal_symbol("a"), internal_symbol("b")])
    assert [cn.locals[s] for s in q] == ["int_2", "int_", "q_", "v_1_", "v_1", "t0"]
    assert list(cn.temporaries.values()) == ["t_0", "t_1"]
    with pytest.raises(ValueError, match="portable"):
        allocate("demo fk", [("q", q)], ["T"])
    with pytest.raises(ValueError, match="portable"):
        allocate("demo_fk", [("int", q)], ["T"])


def test_emitted_code_does_not_depend_on_the_hash_seed(tmp_path):
    script = ("import sympy as sp, sys; from derive.codegen.emit import emit_all; from derive.codegen.ir import *\n"
              "s = [sp.Symbol(n, real=True) for n in ('t0', 'int', 'x0', 'q', 'b', 'a', 'int_', '_fac0')]\n"
              "e = sp.Add(*[sp.cos(a) * b for a, b in zip(s, s[1:] + s[:1])])\n"
              "fn = Function('demo_fk', 'demo', 'fk', 'd', (Input('q', tuple(s)),), "
              "(Output('T', sp.ImmutableMatrix([[e, e * e, sp.sin(s[0]) * e]])),))\n"
              "sys.stdout.write(''.join(v for k, v in sorted(emit_all([fn]).items())))\n")
    texts = {subprocess.run([sys.executable, "-c", script], cwd=ROOT, capture_output=True, text=True, check=True,
                            env={**os.environ, "PYTHONHASHSEED": seed}).stdout for seed in ("1", "2")}
    assert len(texts) == 1


# -- printers refuse what they cannot print ---------------------------------------------------

x, y = sp.symbols("x y", real=True)
UNPRINTABLE = [sp.zoo, sp.nan, sp.oo, -sp.oo, sp.I * x, x + sp.zoo * y, sp.Function("f")(x),
               sp.Piecewise((x, x > 0), (y, True)), sp.Max(x, y), sp.floor(x), sp.Float("1e400") * x,
               sp.Rational(1, 10**400) * x, sp.Integer(10**400) * x, sp.Symbol("unnamed", real=True) * x,
               sp.Derivative(sp.Function("f")(x), x), x > y]


@pytest.mark.parametrize("printer", [CPrinter, OctavePrinter, CasadiPrinter])
@pytest.mark.parametrize("expr", UNPRINTABLE, ids=[sp.srepr(e)[:40] for e in UNPRINTABLE])
def test_printers_raise_on_what_they_cannot_print(printer, expr):
    with pytest.raises(UnprintableError):
        printer({x: "x", y: "y"}).doprint(expr)


def test_printers_print_constants_as_doubles():
    assert CPrinter({x: "x"}).doprint(sp.pi * x + sp.E) == "3.141592653589793*x + 2.718281828459045"
    assert OctavePrinter({x: "x"}).doprint(sp.pi * x) == "3.141592653589793*x"
    assert CasadiPrinter({x: "x"}).doprint(sp.pi * x) == "3.141592653589793*x"
    # a rational whose numerator and denominator are not doubles: rounded once, correctly
    assert CPrinter().doprint(sp.Rational(10**30 + 1, 3 * 10**29)) == repr((10**30 + 1) / (3 * 10**29))


def test_emission_names_the_function_and_the_output_entry():
    ok = Function("demo_fk", "demo", "fk", "d", (Input("q", (x, y)),), (Output("T", sp.ImmutableMatrix([[x, y]])),))
    emit_all([ok])
    bad = Function("demo_fk", "demo", "fk", "d", (Input("q", (x, y)),),
                   (Output("T", sp.ImmutableMatrix([[x, sp.zoo * y]])),))
    with pytest.raises(UnprintableError, match=r"demo_fk: output T\[0, 1\]: .*zoo"):
        emit_all([bad])
    shared = sp.Function("f")(x)  # in both entries: a temporary
    bad = Function("demo_fk", "demo", "fk", "d", (Input("q", (x, y)),),
                   (Output("T", sp.ImmutableMatrix([[y + shared * sp.cos(y), y * shared]])),))
    with pytest.raises(UnprintableError,
                       match=r"demo_fk: temporary t\d+ \(for output T\[0, 0\]\): .*undefined function f"):
        emit_all([bad])
