"""The command line as a user runs it: `python -m derive ...` in a fresh process.

Every process costs about a second (SymPy import), so each command is run
once per module and its result shared by the tests that read it.
"""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

import pytest
import sympy as sp

from derive.algebra.expr import parse_expression, symbol

ROOT = Path(__file__).resolve().parents[1]
SHIPPED = ["puma560", "siciliano_planar2", "thesis_planar2", "thesis_puma", "walker4"]
# the worked example of thesis 3.1: theta = (pi/2, pi/2, 0, -pi/2, pi/2, pi/2)
EXAMPLE = "theta1=pi/2,theta2=pi/2,theta3=0,theta4=-pi/2,theta5=pi/2,theta6=pi/2"
D3, L2, D4 = symbol("D3"), symbol("L2"), symbol("D4")


def derive(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "derive", *map(str, args)],
                          capture_output=True, text=True, cwd=ROOT, timeout=120)


def entries(stdout: str) -> dict[str, str]:
    """'  KL(1,4) = D4 + L2' lines → {'KL(1,4)': 'D4 + L2'} (last section wins)."""
    out = {}
    for line in stdout.splitlines():
        label, sep, text = line.strip().partition(" = ")
        if sep:
            out[label] = text
    return out


def value(text: str) -> sp.Expr:
    """Printed expression → SymPy, through the safe parser (never eval)."""
    return parse_expression(text, allow_unknown=True)


def same(text: str, expected) -> bool:
    return sp.simplify(value(text) - expected) == 0


def one_error_line(result: subprocess.CompletedProcess) -> str:
    assert result.returncode == 2, result
    assert "Traceback" not in result.stderr, result.stderr
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: "), result.stderr
    return lines[0]


@pytest.fixture(scope="module")
def bad_model(tmp_path_factory) -> Path:
    path = tmp_path_factory.mktemp("models") / "bad_arm.toml"
    path.write_text('id = "bad_arm"\n\n[[joints]]\nname = "J1"\ntype = "revolute"\n'
                    'local = { axis = [0, 0, 1] }\n\n[[joints]]\nname = "J2"\ntype = "revolute"\n'
                    'local = { axis = [0, 0, 0], xyz = [1, 0, 0] }\n', encoding="utf-8")
    return path


# --------------------------------------------------------------------------
# listing


def test_help_lists_the_commands():
    result = derive("--help")
    assert result.returncode == 0, result.stderr
    for command in ("models", "show", "fk", "generate"):
        assert re.search(rf"^\s+{command}\s", result.stdout, re.M), result.stdout
    assert "--debug" in result.stdout


def test_models_lists_the_shipped_models():
    result = derive("models")
    assert result.returncode == 0, result.stderr
    ids = [line.split()[0] for line in result.stdout.splitlines() if line.strip()]
    assert ids == SHIPPED
    assert "6 DOF" in result.stdout


def test_show_thesis_puma():
    result = derive("show", "thesis_puma")
    assert result.returncode == 0, result.stderr
    assert "parameters: D3, d3, L2, D4" in result.stdout
    joints = re.findall(r"^\s+(\d)\. (J\d) \(revolute, q=(theta\d)", result.stdout, re.M)
    assert joints == [(str(n), f"J{n}", f"theta{n}") for n in range(1, 7)]


# --------------------------------------------------------------------------
# forward kinematics


@pytest.fixture(scope="module")
def fk_all() -> subprocess.CompletedProcess:
    return derive("fk", "thesis_puma")


def test_fk_prints_the_thesis_sections(fk_all):
    assert fk_all.returncode == 0, fk_all.stderr
    out = fk_all.stdout
    for section in ("Ke:", "KL:", "Kq:"):
        assert re.search(rf"^{section}", out, re.M), section
    labels = [line.split(" = ")[0].strip() for line in out.splitlines() if " = " in line]
    assert [f"Ke({i},{j})" for i in range(1, 5) for j in range(1, 5)] == labels[:16]
    assert "KL(1,1)" in labels and "KL(4,4)" in labels
    assert {"x'", "y'", "z'", "q0", "qx", "qy", "qz"} <= set(labels)


def test_fk_uses_the_thesis_notation(fk_all):
    printed = entries(fk_all.stdout)
    ke = " ".join(v for k, v in printed.items() if k.startswith("Ke("))
    assert re.search(r"\bC1\b", ke) and re.search(r"\bS1\b", ke)
    assert "cos(theta1)" not in ke and "sin(theta1)" not in ke
    assert printed["Ke(4,4)"] == "1" and printed["Ke(4,1)"] == "0"
    # Ke(3,3) = cos(theta2 + theta3) cos(theta5) - cos(theta4) sin(theta2 + theta3) sin(theta5)
    C = {k: sp.Symbol(f"C{k}", real=True) for k in range(1, 7)}
    S = {k: sp.Symbol(f"S{k}", real=True) for k in range(1, 7)}
    expected = C[5] * (C[2] * C[3] - S[2] * S[3]) - C[4] * S[5] * (C[2] * S[3] + C[3] * S[2])
    assert same(printed["Ke(3,3)"], expected)


def test_fk_kl_at_the_worked_example():
    result = derive("fk", "thesis_puma", "--method", "Kl", "--at", EXAMPLE)
    assert result.returncode == 0, result.stderr
    printed = entries(result.stdout)
    assert "Ke(1,1)" not in printed and "x'" not in printed
    assert same(printed["KL(1,4)"], D4 + L2)
    assert same(printed["KL(2,4)"], D3)
    assert same(printed["KL(3,4)"], 0)
    rotation = sp.Matrix(3, 3, [value(printed[f"KL({i},{j})"]) for i in range(1, 4) for j in range(1, 4)])
    assert rotation == sp.Matrix([[1, 0, 0], [0, 0, -1], [0, 1, 0]])


def test_fk_kq_point_at_the_worked_example():
    result = derive("fk", "thesis_puma", "--method", "Kq", "--point=-D3,0,0", "--at", EXAMPLE)
    assert result.returncode == 0, result.stderr
    printed = entries(result.stdout)
    point = [printed["x'"], printed["y'"], printed["z'"]]
    assert all(same(text, e) for text, e in zip(point, (-D3 + D4 + L2, D3, 0))), point
    assert "KL(1,1)" not in printed
    # the total rotation is a quarter turn about x: [sqrt(2)/2, (sqrt(2)/2, 0, 0)]
    h = sp.sqrt(2) / 2
    assert all(same(printed[k], e) for k, e in zip(("q0", "qx", "qy", "qz"), (h, h, 0, 0)))


def test_fk_at_accepts_atan2():
    result = derive("fk", "thesis_planar2", "--method", "Kl", "--at", "theta1=atan2(1, 1),theta2=0")
    assert result.returncode == 0, result.stderr
    assert same(entries(result.stdout)["KL(1,1)"], sp.sqrt(2) / 2)


# --------------------------------------------------------------------------
# errors: one line naming file and field, exit status 2


def test_show_bad_model_file(bad_model):
    result = derive("show", bad_model)
    line = one_error_line(result)
    assert str(bad_model) in line
    assert "joints[1] (J2).local.axis" in line and "zero-length" in line
    assert result.stdout == ""


def test_debug_shows_the_traceback(bad_model):
    result = derive("--debug", "show", bad_model)
    assert result.returncode != 0
    assert "Traceback" in result.stderr and "ModelError" in result.stderr
    assert "joints[1] (J2).local.axis" in result.stderr


def test_show_unknown_model():
    line = one_error_line(derive("show", "no_such_model"))
    assert "no_such_model" in line
    assert all(model_id in line for model_id in SHIPPED)


def test_fk_at_unknown_name():
    line = one_error_line(derive("fk", "thesis_puma", "--at", "bogus=1"))
    assert "bogus" in line and "theta1" in line


def test_fk_at_hostile_expression():
    line = one_error_line(derive("fk", "thesis_puma", "--at", "theta1=__import__('os')"))
    assert "--at theta1" in line and "__import__" in line


# --------------------------------------------------------------------------
# generate


def test_dynamics_prints_the_mass_matrix_of_siciliano_arm():
    result = derive("dynamics", "siciliano_planar2", "--quantity", "M", "--numeric")
    assert result.returncode == 0, result.stderr
    printed = entries(result.stdout)
    c2 = sp.Symbol("c2")
    # Siciliano 7.3.2 with the book's numbers: b11 = 200.01 + 50 c2, b12 = 23.5 + 25 c2, b22 = 122.5
    expected = {"M(1,1)": sp.Rational(20001, 100) + 50 * c2, "M(1,2)": sp.Rational(47, 2) + 25 * c2,
                "M(2,2)": sp.Rational(245, 2)}
    for label, value in expected.items():
        assert sp.expand(parse_expression(printed[label], {"c2": c2}) - value) == 0, label


def test_dynamics_tau_uses_the_thesis_notation():
    result = derive("dynamics", "thesis_planar2")
    assert result.returncode == 0, result.stderr
    assert "tau2 = " in result.stdout and "ε1" in result.stdout and "ω1" in result.stdout and "c12" in result.stdout


# --------------------------------------------------------------------------
# base-parameters


def test_base_parameters_command_prints_the_grouping():
    result = derive("base-parameters", "thesis_planar2")
    assert result.returncode == 0, result.stderr
    assert "6 base parameters of the 20 standard parameters" in result.stdout
    assert "| ZZR1 | ZZ1 + L1**2*M2 |" in result.stdout
    assert result.stdout == (ROOT / "generated" / "thesis_planar2" / "base_parameters.md").read_text()


def test_base_parameters_command_on_a_urdf_and_on_a_bad_file(tmp_path):
    result = derive("base-parameters", ROOT / "tests" / "fixtures" / "urdf" / "prismatic.urdf")
    assert result.returncode == 0, result.stderr
    assert "Found in floating point" in result.stdout and "| MR2 | M2 + M3 |" in result.stdout
    bad = tmp_path / "bad.toml"
    bad.write_text('id = "bad"\n[[joints]]\nname = "j"\ntype = "helical"\n')
    result = derive("base-parameters", bad)
    assert result.returncode == 2 and result.stderr.startswith(f"error: {bad}") and not result.stdout


def test_emit_id_may_use_capitals_and_a_leading_underscore(tmp_path):
    out = tmp_path / "out"
    result = derive("emit", "thesis_planar2", "--quantities", "fk", "--id", "_Arm2", "--out", out)
    assert result.returncode == 0, result.stderr
    assert any(out.rglob("_Arm2_fk.c")), sorted(out.rglob("*"))
    for bad in ("2arm", "arm-2", "a" * 49, "arm\x1b[2J"):
        line = one_error_line(derive("emit", "thesis_planar2", "--quantities", "fk", "--id", bad, "--out", out))
        assert "--id" in line and "expected an identifier" in line and "\x1b" not in line, line
    assert any(out.rglob("_Arm2_fk.c"))  # a refused --id leaves the output alone


def test_urdf_robot_name_that_is_no_identifier_gives_a_derived_id(tmp_path):
    path = tmp_path / "r.urdf"
    path.write_text('<robot name="Roböter Ärm"><link name="a"/><link name="b"/><joint name="j&#10;1" '
                    'type="revolute"><parent link="a"/><child link="b"/></joint></robot>', encoding="utf-8")
    result = derive("show", path)
    assert result.returncode == 0, result.stderr
    assert result.stderr == "derive: robot name 'Roböter Ärm' is not an identifier; using id 'Roboter_Arm'\n"
    assert result.stdout.startswith("Roboter_Arm: Roböter Ärm\n") and "1. j\\n1 (revolute" in result.stdout


# --- one selection of the chain for every command that takes a robot ---------------------------

URDF_ARM = "tests/fixtures/urdf/fixed_joints.urdf"


@pytest.mark.parametrize("command", ["show", "fk", "dynamics", "base-parameters", "emit"])
def test_every_robot_command_takes_the_same_selection(command):
    text = derive(command, "--help").stdout
    assert "--base BASE" in text and "--tip TIP" in text


def test_show_fk_and_dynamics_follow_base_and_tip_of_a_urdf():
    shown = derive("show", URDF_ARM, "--base", "link1", "--tip", "link3")
    assert shown.returncode == 0 and "URDF fixed_joints.urdf, link1 -> link3" in shown.stdout
    assert shown.stdout.count("(revolute") + shown.stdout.count("(prismatic") == 2  # joint2, joint3
    whole = entries(derive("fk", URDF_ARM, "--method", "fk", "--notation", "sympy").stdout)
    part = entries(derive("fk", URDF_ARM, "--base", "link1", "--method", "fk", "--notation", "sympy").stdout)
    assert whole and part and whole.keys() == part.keys() and whole != part  # the frames of link1, not world
    g = derive("dynamics", URDF_ARM, "--base", "link1", "--quantity", "g")
    assert g.returncode == 0 and g.stdout.startswith("g:")
    assert [line.split(" = ")[0].strip() for line in g.stdout.splitlines()[1:]] == ["g1", "g2"]


@pytest.mark.parametrize("command", ["show", "fk", "dynamics"])
def test_base_and_tip_of_a_model_file_are_refused(command):
    line = one_error_line(derive(command, "thesis_planar2", "--tip", "link2"))
    assert "--base and --tip apply to URDF files only" in line
