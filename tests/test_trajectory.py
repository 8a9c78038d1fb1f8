"""Trajectories of thesis 3.3-3.4: IK along the paths, rates, torques, CSVs, generated C, controller."""

from __future__ import annotations

import csv
import ctypes
import io
import re
import subprocess
from pathlib import Path

import mpmath
import numpy as np
import pytest
import sympy as sp

from derive import kinematics as kin
from derive.kinematics.ik import BRANCHES
from derive.models.loader import load
from derive.models.model import numeric
from derive.reports import trajectory as tr
from derive.reports.plots import arm_points
from reference.finite_differences import derivative, second_derivative

ROOT = Path(__file__).resolve().parents[1]
GENERATED = ROOT / "generated"
COMBOS = [(name, branch) for name in tr.PATHS for branch in BRANCHES]


@pytest.fixture(scope="module")
def run():
    """One run of the trajectories for the module: derived and sampled once, as make derive does."""
    return tr.Trajectories()


@pytest.fixture(scope="module")
def samples(run):
    return run.all_samples


@pytest.mark.parametrize("name, branch", COMBOS)
def test_csv_columns_and_sampling(name, branch):
    text = (GENERATED / "trajectories" / f"{name}_{branch}.csv").read_text(encoding="utf-8")
    rows = list(csv.reader(io.StringIO(text)))
    assert rows[0] == ["t", "theta1", "theta2", "omega1", "omega2", "epsilon1", "epsilon2",
                       "tau1_links", "tau2_links", "tau1", "tau2"]
    t = [float(r[0]) for r in rows[1:]]
    assert len(t) == 241 and t[0] == 0 and t[-1] == 2.4
    assert np.allclose(np.diff(t), 0.01, atol=1e-12)
    assert all(len(r) == 11 and all(np.isfinite(float(v)) for v in r) for r in rows[1:])


def _fk():
    model = load("thesis_planar2")
    p = kin.fk(model)[:2, 3].subs({sp.Symbol("L1", real=True): 1, sp.Symbol("L2", real=True): 1})
    return sp.lambdify([list(model.q)], list(p), "math")


@pytest.mark.parametrize("name, branch", COMBOS)
def test_fk_of_the_ik_reproduces_the_path(name, branch, samples):
    fk = _fk()
    worst = 0.0
    for row in samples[(name, branch)]:
        x, _, _ = tr.tool_motion(name, row[0])
        worst = max(worst, float(np.max(np.abs(np.array(fk(row[1:3])) - np.array(x)))))
    assert worst <= 1e-12, worst


@pytest.mark.parametrize("branch", BRANCHES)
def test_branches_have_the_sign_of_theta2(branch, samples):
    for name in tr.PATHS:
        theta2 = samples[(name, branch)][:, 2]
        assert np.all(theta2 > 0) if branch == "elbow_down" else np.all(theta2 < 0)


@pytest.mark.parametrize("name, branch", COMBOS)
def test_rates_agree_with_finite_differences_of_q(run, name, branch):
    h = 1e-5
    q_of = lambda t: run.joint_motion(name, branch, t)[0]  # noqa: E731
    qd_of = lambda t: run.joint_motion(name, branch, t)[1]  # noqa: E731
    for t in np.linspace(0.01, 2.39, 40):
        _, qd0, qdd0 = run.joint_motion(name, branch, t)
        assert np.allclose(derivative(q_of, t, h), qd0, rtol=1e-7, atol=1e-7), t
        assert np.allclose(derivative(qd_of, t, h), qdd0, rtol=1e-6, atol=1e-6), t
        assert np.allclose(second_derivative(q_of, t, h), qdd0, rtol=1e-3, atol=1e-3), t


def test_the_curve_is_the_printed_parabola_not_the_half_circle():
    t = sp.Symbol("t", real=True)
    curve = tr.PATHS["curve"]
    x, y = curve.x.subs(tr.T, t), curve.y.subs(tr.T, t)
    assert sp.simplify(y - (1 - x**2)) == 0
    assert sp.simplify(x**2 + y**2 - 1) != 0
    assert "parabola" in curve.note and "half circle" in curve.note


def test_out_of_reach_and_singular_points_are_named(monkeypatch):
    far = tr.Path("far", 3 - tr.T, sp.Integer(0), "test", "test")
    stretched = tr.Path("stretched", sp.Integer(2), sp.Integer(0) * tr.T, "test", "test")
    monkeypatch.setitem(tr.PATHS, "far", far)
    monkeypatch.setitem(tr.PATHS, "stretched", stretched)
    with pytest.raises(tr.TrajectoryError, match=r"out of reach at t = 0\.5 s, tool point \(x, y\) = \(2\.5, 0\)"):
        tr.Trajectories().joint_motion("far", "elbow_down", 0.5)
    with pytest.raises(tr.TrajectoryError, match=r"singular configuration .* at t = 1 s"):
        tr.Trajectories().joint_motion("stretched", "elbow_up", 1.0)


def test_siciliano_arm_has_the_kinematics_used_for_the_paths():
    sic = numeric(load("siciliano_planar2"))
    thesis = load("thesis_planar2")
    a = kin.fk(sic)[:2, 3]
    b = kin.fk(thesis)[:2, 3].subs({sp.Symbol("L1", real=True): 1, sp.Symbol("L2", real=True): 1})
    b = b.subs(dict(zip(thesis.q, sic.q)))
    assert sp.simplify(a - b) == sp.zeros(2, 1)


def test_torques_are_the_models(samples):
    """τ from the SymPy model equals M q̈ + C q̇ + g assembled from the engine's own M, C, g."""
    from derive import dynamics as dyn
    sic = numeric(load("siciliano_planar2"))
    for motors, cols in ((False, slice(7, 9)), (True, slice(9, 11))):
        M, C, g = dyn.mass_matrix(sic, motors=motors), dyn.coriolis_matrix(sic, motors=motors), \
            dyn.gravity_vector(sic, motors=motors)
        f = sp.lambdify([list(sic.q), list(sic.qd), list(sic.qdd)],
                        list(M * sp.Matrix(sic.qdd) + C * sp.Matrix(sic.qd) + g), "math")
        for row in samples[("curve", "elbow_down")][::20]:
            assert np.allclose(f(row[1:3], row[3:5], row[5:7]), row[cols], rtol=1e-12, atol=1e-9)


# --- the generated C ------------------------------------------------------------------

@pytest.fixture(scope="module")
def c_functions(tmp_path_factory):
    names = {"siciliano_planar2_tau": "siciliano_planar2", "thesis_planar2_tau": "thesis_planar2",
             **{f"thesis_planar2_ik_motion_{b}": "thesis_planar2" for b in BRANCHES}}
    build = tmp_path_factory.mktemp("traj")
    sources = [str(GENERATED / model / "c" / f"{name}.c") for name, model in names.items()]
    lib = build / "libtraj.so"
    subprocess.run(["gcc", "-std=c99", "-O2", "-fPIC", "-shared", *sources, "-o", str(lib), "-lm"], check=True)
    dll = ctypes.CDLL(str(lib))
    for name in names:
        getattr(dll, name).restype = ctypes.c_int
    return dll


def _call(fn, *arrays, outs):
    ins = [np.ascontiguousarray(a, dtype=np.float64) for a in arrays]
    res = [np.zeros(n) for n in outs]
    code = fn(*[a.ctypes.data_as(ctypes.POINTER(ctypes.c_double)) for a in ins + res])
    return code, res


# Siciliano's numbers (Siciliano et al. 2009, sec. 7.3.2; derive/models/siciliano_planar2.toml) as the
# parameter vector p of thesis_planar2, in its order: m1 m2 a1 a2 L1 Izz1 Izz2 g L2
LINKS = [50, 50, 0.5, 0.5, 1, 10, 10, 9.81, 1]


@pytest.mark.parametrize("name, branch", COMBOS)
def test_generated_c_reproduces_the_trajectory_and_its_torques(c_functions, samples, name, branch):
    ik = getattr(c_functions, f"thesis_planar2_ik_motion_{branch}")
    for row in samples[(name, branch)]:
        x, xd, xdd = tr.tool_motion(name, row[0])
        code, (q, qd, qdd) = _call(ik, x, xd, xdd, LINKS, outs=(2, 2, 2))
        assert code == 0
        assert np.allclose(np.concatenate([q, qd, qdd]), row[1:7], rtol=1e-12, atol=1e-12)
        code, (tau,) = _call(c_functions.siciliano_planar2_tau, q, qd, qdd, outs=(2,))
        assert code == 0 and np.allclose(tau, row[9:11], rtol=1e-12, atol=1e-9)
        code, (tau,) = _call(c_functions.thesis_planar2_tau, q, qd, qdd, LINKS, outs=(2,))
        assert code == 0 and np.allclose(tau, row[7:9], rtol=1e-12, atol=1e-9)


def test_generated_ik_returns_codes_out_of_reach_and_at_singularities(c_functions):
    ik = c_functions.thesis_planar2_ik_motion_elbow_down
    zero = [0.0, 0.0]
    assert _call(ik, [2.5, 0.0], zero, zero, LINKS, outs=(2, 2, 2))[0] == 1
    assert _call(ik, [2.0, 0.0], zero, zero, LINKS, outs=(2, 2, 2))[0] == 2
    assert _call(ik, [1.2, 1.5], zero, zero, LINKS, outs=(2, 2, 2))[0] == 0


# --- the controller -----------------------------------------------------------------

@pytest.fixture(scope="module")
def controller():
    subprocess.run(["make", "-s", "build/controller"], cwd=ROOT, check=True)
    return ROOT / "build" / "controller"


def _run(controller, *args) -> dict[str, float]:
    out = subprocess.run([str(controller), *args], capture_output=True, text=True, check=True).stdout
    return {k: float(v) for k, v in re.findall(r"^(max \|e\|(?: for t >= 1 s)?|final \|e\|) = (\S+) rad$", out, re.M)}


def test_controller_tracks_the_line_with_the_right_model(controller):
    good = _run(controller, "--model", "motors", "--offset", "0.05")
    assert good["max |e|"] == pytest.approx(0.05)  # the initial offset
    assert good["max |e| for t >= 1 s"] < 1e-3  # measured 8.9e-5 rad
    assert good["final |e|"] < 1e-3


def test_controller_tracks_worse_with_a_wrong_model(controller):
    good = _run(controller, "--model", "motors")
    bad = _run(controller, "--model", "links")
    assert bad["max |e| for t >= 1 s"] > 100 * good["max |e| for t >= 1 s"]
    assert bad["max |e| for t >= 1 s"] > 1e-2


def test_controller_refuses_bad_options(controller):
    run = subprocess.run([str(controller), "--model", "nonsense"], capture_output=True, text=True)
    assert run.returncode == 2 and "bad option" in run.stderr


# --- the written numbers: correctly rounded, the same on every machine --------------------

def _exact_row(name: str, branch: str, t: sp.Rational) -> list[sp.Expr]:
    """One CSV row derived independently of the sampler: SymPy's closed forms at exact t, unevaluated."""
    from derive import dynamics as dyn
    from derive.kinematics.ik import planar_ik

    path, s = tr.PATHS[name], sp.Symbol("s", real=True)
    x, y = sp.Symbol("x", real=True), sp.Symbol("y", real=True)
    theta, _ = planar_ik(load("thesis_planar2"), x, y, branch)
    theta = theta.subs({sp.Symbol("L1", real=True): 1, sp.Symbol("L2", real=True): 1})
    q_of_s = theta.subs({x: path.x.subs(tr.T, s), y: path.y.subs(tr.T, s)})
    q, qd, qdd = (q_of_s.diff(s, k).subs(s, t) for k in range(3))
    sic = numeric(load("siciliano_planar2"))
    state = dict(zip([*sic.q, *sic.qd, *sic.qdd], [*q, *qd, *qdd]))
    taus = [[e.xreplace(state) for e in dyn.tau(sic, motors=m)] for m in (False, True)]
    return [t, *q, *qd, *qdd, *taus[0], *taus[1]]


# rows with a value that double-precision evaluation rounds the wrong way at 12 digits
# (tau2_links at t = 1.82 is -94.96272114775 to 13 digits), and rows with exact zeros
ROWS = [("curve", "elbow_down", 182), ("curve", "elbow_up", 209), ("line", "elbow_down", 120),
        ("curve", "elbow_up", 120), ("line", "elbow_up", 0), ("curve", "elbow_down", 240)]


@pytest.mark.parametrize("name, branch, k", ROWS)
def test_written_numbers_are_the_exact_values_correctly_rounded(name, branch, k):
    text = (GENERATED / "trajectories" / f"{name}_{branch}.csv").read_text(encoding="utf-8").splitlines()
    floors = tr.column_floors(tr.read_csv("\n".join(text)))
    written = text[1 + k].split(",")
    for column, value, floor, got in zip(tr.COLUMNS, _exact_row(name, branch, sp.Rational(k, 100)), floors, written):
        exact = mpmath.mpf(str(sp.N(value, 40)))
        want = "0" if abs(exact) <= floor else mpmath.nstr(exact, tr.WRITTEN_DIGITS, strip_zeros=False)
        if want != "0":
            assert float(got) == float(want), (column, got, exact)
        else:
            assert got == "0", (column, got, exact)


def test_rates_that_are_exactly_zero_are_written_as_zero():
    """At t = 1.2 s the tool crosses x = 0, where d(c2)/dt = x xd + y yd = 0 on both paths: omega2 = 0 exactly
    (double-precision evaluation gives about 1e-16 there, with a CPU-dependent value)."""
    for name, branch in COMBOS:
        rows = (GENERATED / "trajectories" / f"{name}_{branch}.csv").read_text(encoding="utf-8").splitlines()
        row = dict(zip(tr.COLUMNS, rows[1 + 120].split(",")))
        assert row["t"] == "1.2" and row["omega2"] == "0", (name, branch, row)


def test_values_below_the_resolution_of_their_column_are_zero():
    rows = np.zeros((3, len(tr.COLUMNS)))
    rows[:, 0] = [0.0, 0.01, 0.02]
    rows[:, 1] = [2.5, 1e-16, -2.5e-12]  # 2.5e-12 is the column's last written digit: 0
    rows[:, 2] = [1e-16, 3e-17, 0.0]  # a column of small values keeps them: its own scale
    rows[:, 3] = [-0.0, 0.0, 0.0]
    lines = [r.split(",") for r in tr.csv_text(rows).splitlines()[1:]]
    assert [r[1] for r in lines] == ["2.5", "0", "0"]
    assert [r[2] for r in lines] == ["1e-16", "3e-17", "0"]
    assert [r[3] for r in lines] == ["0", "0", "0"]
    assert [r[0] for r in lines] == ["0", "0.01", "0.02"]
    back = tr.read_csv(tr.csv_text(rows))
    assert back[0, 1] == 2.5 and back[1, 2] == 3e-17


def test_figures_are_drawn_from_the_written_numbers(run):
    """The arm points of the configuration figures: forward kinematics of the written angles."""
    rows = run.written_samples[("curve", "elbow_up")]
    fk = _fk()
    for row in rows[::10]:
        elbow, tip = arm_points(row[1], row[2])
        assert np.allclose(tip, fk(row[1:3]), rtol=0, atol=1e-14)
        assert np.hypot(*elbow) == pytest.approx(1.0, abs=1e-15)
    assert tr.csv_text(run.all_samples[("curve", "elbow_up")]) == \
        (GENERATED / "trajectories" / "curve_elbow_up.csv").read_text(encoding="utf-8")
