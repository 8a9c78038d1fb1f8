"""Hostile and broken input, end to end through the command line (issue: reliability and security).

Every bad file gets exactly one line on stderr, ``error: <file>: <field>: <what>``,
exit status 2, no traceback, and leaves the output folder of ``derive emit``
exactly as it was.  Nothing in a model file, URDF, DH table or thesis
transcription reaches eval/exec/sympify: injected code is refused and does
not run (a marker file it would create never appears).
"""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

import pytest

from derive import cli
from derive.algebra.expr import ExpressionError, parse_notation
from derive.models.bounds import MAX_DOF, MAX_FILE_BYTES, MAX_TOML_BYTES

ROOT = Path(__file__).resolve().parents[1]
MARKER = "PWNED_MARKER"

ONE = """id = "bad"
[[joints]]
name = "j1"
type = "{type}"
local = {{ axis = {axis}, xyz = [0, 0, 0], rpy = [0, 0, 0] }}
link = {{ name = "l1", mass = {mass}, com = [0, 0, 0], inertia = {{ ixx = {ixx}, iyy = 1, izz = 1 }} }}
"""


def toml(type="revolute", axis="[0, 0, 1]", mass="1", ixx="1") -> str:
    return ONE.format(type=type, axis=axis, mass=mass, ixx=ixx)


def injected(tmp: Path) -> list[tuple[str, str]]:
    target = tmp / MARKER
    return [
        (f"\"__import__('os').system('touch {target}')\"", "attribute access is not allowed"),
        (f"\"__import__('pathlib').Path('{target}').touch()\"", "attribute access is not allowed"),
        (f"\"(lambda: open('{target}', 'w'))()\"", "lambda is not allowed"),
        ("\"().__class__.__bases__[0].__subclasses__()\"", "not allowed"),
        ("\"__builtins__\"", "name '__builtins__' is not allowed"),
        ("\"eval('1')\"", "function 'eval' is not allowed"),
    ]


TWO_JOINTS = """id = "bad"
[[joints]]
name = "{a}"
type = "revolute"
local = {{ axis = [0, 0, 1], xyz = [0, 0, 0], rpy = [0, 0, 0] }}
link = {{ name = "{la}", mass = 1 }}
[[joints]]
name = "{b}"
type = "revolute"
local = {{ axis = [0, 0, 1], xyz = [1, 0, 0], rpy = [0, 0, 0] }}
link = {{ name = "{lb}", mass = 1 }}
"""

URDF = """<robot name="r"><link name="a"/><link name="b"><inertial><mass value="{mass}"/>
<inertia ixx="{ixx}" iyy="1" izz="1" ixy="0" ixz="0" iyz="0"/></inertial></link>
<joint name="j" type="{type}"><parent link="a"/><child link="b"/><axis xyz="{axis}"/></joint>{extra}</robot>"""


def urdf(type="revolute", axis="0 0 1", mass="1", ixx="1", extra="") -> str:
    return URDF.format(type=type, axis=axis, mass=mass, ixx=ixx, extra=extra)


CASES = [
    # (case id, file name, text, what the one error line must contain)
    ("toml-malformed", "m.toml", 'id = "x"\n[[joints]\n', "malformed TOML"),
    ("toml-unknown-joint-type", "m.toml", toml(type="helical"), "joints[0] (j1).type: unknown joint type 'helical'"),
    ("toml-zero-axis", "m.toml", toml(axis="[0, 0, 0]"), "joints[0] (j1).local.axis: zero-length axis"),
    ("toml-negative-mass", "m.toml", toml(mass="-2"), "joints[0] (j1).link.mass: must be non-negative"),
    ("toml-inertia-not-psd", "m.toml", toml(ixx="-1"), "joints[0] (j1).link.inertia: inertia tensor"),
    ("toml-triangle-inequality", "m.toml", toml(ixx="3"), "violate the triangle inequality"),
    ("toml-unknown-symbol", "m.toml", toml(mass='"m7"'), "joints[0] (j1).link.mass"),
    ("toml-unknown-function", "m.toml", toml(mass='"gamma(3)"'), "function 'gamma' is not allowed"),
    ("toml-division-by-zero", "m.toml", toml(mass='"1/0"'), "division by zero"),
    ("toml-duplicate-joint", "m.toml", TWO_JOINTS.format(a="j", b="j", la="l1", lb="l2"),
     "joints[1].name: duplicate joint name 'j'"),
    ("toml-duplicate-link", "m.toml", TWO_JOINTS.format(a="j1", b="j2", la="l", lb="l"),
     "duplicate link name 'l'"),
    ("toml-too-many-dof", "m.toml", 'id = "big"\n' + "".join(
        f'[[joints]]\nname = "j{i}"\ntype = "revolute"\nlocal = {{ axis = [0, 0, 1], xyz = [0, 0, 0], '
        f'rpy = [0, 0, 0] }}\n' for i in range(MAX_DOF + 1)), f"over the limit of {MAX_DOF} degrees of freedom"),
    ("toml-too-large", "m.toml", 'id = "x"\n#' + "x" * MAX_TOML_BYTES + "\n", "byte limit"),
    ("dh-injection", "m.toml", 'id = "d"\n[dh_table]\nconvention = "standard"\ncolumns = ["a", "alpha", "d", '
     '"theta"]\nrows = [[1, 0, 0, "__import__(\'os\').getcwd()"]]\n', "dh_table.rows[0][3]"),
    ("urdf-malformed", "r.urdf", "<robot><link name='a'/>", "malformed XML"),
    ("urdf-unknown-joint-type", "r.urdf", urdf(type="screw"), "joint 'j'.type: unknown joint type"),
    ("urdf-floating-base", "r.urdf", urdf(type="floating"), "type 'floating' is not supported"),
    ("urdf-zero-axis", "r.urdf", urdf(axis="0 0 0"), "joint 'j'.axis.xyz: zero-length axis"),
    ("urdf-negative-mass", "r.urdf", urdf(mass="-1"), "negative mass"),
    ("urdf-inertia-not-psd", "r.urdf", urdf(ixx="-1"), "not positive semi-definite"),
    ("urdf-triangle-inequality", "r.urdf", urdf(ixx="3"), "triangle inequality"),
    ("urdf-missing-link", "r.urdf", urdf(extra='<joint name="k" type="revolute"><parent link="b"/>'
                                               '<child link="zz"/></joint>'), "link 'zz', which is not defined"),
    ("urdf-duplicate-link", "r.urdf", urdf(extra='<link name="b"/>'), "link 'b': defined twice"),
    ("urdf-duplicate-joint", "r.urdf", urdf(extra='<link name="c"/><joint name="j" type="revolute">'
                                                 '<parent link="b"/><child link="c"/></joint>'),
     "joint 'j': defined twice"),
    ("urdf-closed-loop", "r.urdf", urdf(extra='<joint name="k" type="revolute"><parent link="b"/>'
                                             '<child link="a"/></joint>'), "form a closed loop"),
    ("urdf-billion-laughs", "r.urdf", '<?xml version="1.0"?><!DOCTYPE r [<!ENTITY a "aaaaaaaaaa">'
     + "".join(f'<!ENTITY {chr(98 + k)} "{("&" + chr(97 + k) + ";") * 10}">' for k in range(8))
     + ']><robot name="&i;"/>', "entities and DTDs are not allowed"),
    ("urdf-external-entity", "r.urdf", '<?xml version="1.0"?><!DOCTYPE r [<!ENTITY x SYSTEM '
     '"file:///etc/passwd">]><robot name="&x;"/>', "entities and DTDs are not allowed"),
    ("urdf-too-large", "r.urdf", urdf(extra=" " * MAX_FILE_BYTES), "byte limit"),
]


def _run(capsys, *argv) -> tuple[int, str, str]:
    code = cli.main([str(a) for a in argv])
    out = capsys.readouterr()
    return code, out.out, out.err


@pytest.mark.parametrize("case, name, text, message", CASES, ids=[c[0] for c in CASES])
def test_bad_input_gets_one_clear_error_and_exit_2(tmp_path, capsys, case, name, text, message):
    path = tmp_path / name
    path.write_text(text, encoding="utf-8")
    out = tmp_path / "out"
    out.mkdir()
    (out / "previous.txt").write_text("previous\n")
    code, stdout, stderr = _run(capsys, "emit", path, "--out", out)
    lines = [line for line in stderr.splitlines() if not line.startswith("derive: ")]  # progress lines
    assert code == 2, (case, stderr)
    assert len(lines) == 1 and lines[0].startswith("error: "), stderr
    assert str(path) in lines[0] and message in lines[0], lines[0]
    assert "Traceback" not in stderr
    assert sorted(p.name for p in out.iterdir()) == ["previous.txt"]
    assert (out / "previous.txt").read_text() == "previous\n"


def test_zero_mass_is_accepted_and_gives_finite_code(tmp_path, capsys):
    """toml-zero-mass: a massless link is legal (mass >= 0); its dynamics are emitted without nan or inf."""
    path = tmp_path / "m.toml"
    path.write_text(toml(mass="0"), encoding="utf-8")
    out = tmp_path / "out"
    code, _, stderr = _run(capsys, "emit", path, "--out", out, "--quantities", "tau,M,g,qdd")
    assert code == 0, stderr
    sources = sorted(out.rglob("*.c"))
    assert len(sources) == 4
    for src in sources:
        text = src.read_text()
        assert not re.search(r"\b(nan|inf|infinity|zoo|HUGE_VAL)\b", text, re.IGNORECASE), src


@pytest.mark.parametrize("k", range(6))
def test_injected_code_is_refused_and_never_runs(tmp_path, capsys, k):
    value, message = injected(tmp_path)[k]
    for field in ("mass", "ixx"):
        path = tmp_path / "evil.toml"
        path.write_text(toml(**{field: value}), encoding="utf-8")
        code, _, stderr = _run(capsys, "show", path)
        assert code == 2 and message in stderr and "joints[0] (j1).link" in stderr, stderr
    assert not (tmp_path / MARKER).exists()


def test_injected_code_in_values_and_parameters_is_refused(tmp_path, capsys):
    target = tmp_path / MARKER
    for text in (f'id = "x"\n[values]\nL = "__import__(\'os\').system(\'touch {target}\')"\n',
                 'id = "x"\nparameters = ["__class__"]\n',
                 f'id = "x"\ngravity = [0, 0, "__import__(\'os\').system(\'touch {target}\')"]\n'):
        path = tmp_path / "evil.toml"
        path.write_text(text + toml().split("\n", 1)[1], encoding="utf-8")
        code, _, stderr = _run(capsys, "show", path)
        assert code == 2 and str(path) in stderr, stderr
    assert not target.exists()


def test_injected_code_in_a_urdf_number_is_refused(tmp_path, capsys):
    target = tmp_path / MARKER
    path = tmp_path / "evil.urdf"
    path.write_text(urdf(mass=f"__import__('os').system('touch {target}')"), encoding="utf-8")
    code, _, stderr = _run(capsys, "show", path)
    assert code == 2 and "expected a number" in stderr, stderr
    assert not target.exists()


def test_thesis_notation_parser_refuses_code(tmp_path):
    target = tmp_path / MARKER
    for text in (f"__import__('os').system('touch {target}')", "(lambda: 1)()", "qmul.__globals__",
                 "open('x')", "exec('1')"):
        with pytest.raises(ExpressionError):
            parse_notation(text, {}, {})
    assert not target.exists()


def test_non_unit_axis_is_normalised_with_a_warning(tmp_path):
    """Documented choice: a non-unit axis is normalised exactly, with a warning naming the field."""
    path = tmp_path / "m.toml"
    path.write_text(toml(axis="[0, 0, 2]"), encoding="utf-8")
    run = subprocess.run([sys.executable, "-m", "derive", "show", str(path)], cwd=ROOT, capture_output=True,
                         text=True)
    assert run.returncode == 0
    assert "warning:" in run.stderr and "joints[0] (j1).local.axis" in run.stderr and "normalised" in run.stderr


def test_debug_shows_the_traceback(tmp_path):
    path = tmp_path / "m.toml"
    path.write_text(toml(type="helical"), encoding="utf-8")
    plain = subprocess.run([sys.executable, "-m", "derive", "show", str(path)], cwd=ROOT,
                           capture_output=True, text=True)
    debug = subprocess.run([sys.executable, "-m", "derive", "--debug", "show", str(path)], cwd=ROOT,
                           capture_output=True, text=True)
    assert plain.returncode == 2 and "Traceback" not in plain.stderr
    assert debug.returncode != 0 and "Traceback" in debug.stderr and "unknown joint type" in debug.stderr
