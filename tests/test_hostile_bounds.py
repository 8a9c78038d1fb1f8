"""Hostile input through the command line, each case in its own bounded process.

Classes of the issue: names, ids, numbers, files, trees, size.  Every case
runs the command line in a process of its own, in a fresh folder, under
``resource`` limits (address space ``MEMORY_BYTES``, CPU ``CPU_SECONDS``) and a
wall-clock timeout: most in a child forked from this process, which has SymPy
imported already (a second saved per case), some (``fresh``) as
``python -m derive`` in a new interpreter.  Each asserts one of two outcomes:

* refused: exit status 2, exactly one ``error:`` line on stderr naming the file
  (other lines only ``derive:`` notices), no traceback, no raw control
  characters anywhere in the output, and the folder exactly as before (nothing
  written, nothing deleted);
* accepted: exit status 0 and what the case says (the id that was used, the
  names of the files written), again without raw control characters.

The cases run concurrently (one process per core, no threads) in a module
fixture; each test checks one case's result.
"""

from __future__ import annotations

import hashlib
import json
import os
import resource
import subprocess
import sys
import signal
import time
import traceback
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable

import pytest

from derive.models.bounds import MAX_DOF, MAX_FILE_BYTES, MAX_ID, MAX_TOML_BYTES

ROOT = Path(__file__).resolve().parents[1]
MEMORY_BYTES = 2 * 1024**3
CPU_SECONDS = 60
WALL_SECONDS = 60  # per case; the worst case measured takes a few seconds


def raw_controls(text: str) -> list[str]:
    """Characters that must not reach a terminal raw: controls (but the line break), bidi
    overrides, lone surrogates: whatever str.isprintable() refuses."""
    return sorted({c for c in text if c != "\n" and not c.isprintable()})


# --- model texts -------------------------------------------------------------------

def toml(xyz: str = "1", mass: str = "1", name: str = '"j1"', model_id: str = '"bad"', extra: str = "") -> str:
    return (f"id = {model_id}\n{extra}[[joints]]\nname = {name}\ntype = \"revolute\"\n"
            f"local = {{ axis = [0, 0, 1], xyz = [{xyz}, 0, 0], rpy = [0, 0, 0] }}\n"
            f"link = {{ name = \"l1\", mass = {mass}, inertia = {{ ixx = 1, iyy = 1, izz = 1 }} }}\n")


def urdf(robot: str = "r", joint: str = "j", mass: str = "1", xyz: str = "0 0 0", extra: str = "",
         jtype: str = "revolute") -> str:
    return (f'<robot name="{robot}"><link name="a"/><link name="b"><inertial><mass value="{mass}"/>'
            '<inertia ixx="1" iyy="1" izz="1" ixy="0" ixz="0" iyz="0"/></inertial></link>'
            f'<joint name="{joint}" type="{jtype}"><parent link="a"/><child link="b"/>'
            f'<origin xyz="{xyz}"/><axis xyz="0 0 1"/></joint>{extra}</robot>')


def links(*names: str) -> str:
    return "".join(f'<link name="{n}"/>' for n in names)


def joint(name: str, parent: str, child: str, jtype: str = "revolute", xyz: str = "0 0 0") -> str:
    return (f'<joint name="{name}" type="{jtype}"><parent link="{parent}"/><child link="{child}"/>'
            f'<origin xyz="{xyz}"/><axis xyz="0 0 1"/></joint>')


def fixed_chain(n: int) -> str:
    """n fixed joints in a row, then one moving joint: merged into one link."""
    body = links(*(f"l{i}" for i in range(n + 2)))
    body += "".join(joint(f"f{i}", f"l{i}", f"l{i + 1}", "fixed", "0.01 0 0") for i in range(n))
    return f'<robot name="long">{body}{joint("m", f"l{n}", f"l{n + 1}")}</robot>'


def star(n: int) -> str:
    """One moving joint and n links fixed to the root."""
    body = links("root", "arm", *(f"s{i}" for i in range(n)))
    body += "".join(joint(f"f{i}", "root", f"s{i}", "fixed", "0 0.1 0") for i in range(n))
    return f'<robot name="star">{body}{joint("m", "root", "arm")}</robot>'


def moving_chain(n: int) -> str:
    body = links(*(f"l{i}" for i in range(n + 1)))
    body += "".join(joint(f"j{i}", f"l{i}", f"l{i + 1}", xyz="0.1 0 0") for i in range(n))
    return f'<robot name="snake">{body}</robot>'


# --- the cases ---------------------------------------------------------------------

@dataclass
class Case:
    """One hostile input.  ``files``: name -> text or bytes or a callable making it in the folder;
    ``argv``: the derive command (file names relative to the folder); ``error``: what the one
    error line must contain (refusal), or None (acceptance, checked by ``accept``)."""

    id: str
    files: dict[str, str | bytes | Callable[[Path], None]]
    argv: list[str]
    error: str | None
    accept: Callable[[Path, str, str], None] | None = None
    names_file: bool = True  # the error line names the first file
    fresh: bool = False  # run as `python -m derive` in a new interpreter, not in a forked child
    result: dict = field(default_factory=dict)


def _fifo(path: Path):
    os.mkfifo(path)


def _socket(path: Path):
    import socket

    here = os.getcwd()
    os.chdir(path.parent)  # a relative name: socket paths are limited to 108 bytes
    try:
        with socket.socket(socket.AF_UNIX) as s:  # the file stays after the socket is closed
            s.bind(path.name)
    finally:
        os.chdir(here)


def _symlink_to(target: str):
    return lambda path: path.symlink_to(target)


def _sparse(size: int, head: bytes):
    def make(path: Path):
        with open(path, "wb") as f:
            f.write(head)
            f.truncate(size)
    return make


def _folder(path: Path):
    path.mkdir()


def _accept_id(expected: str, files: tuple[str, ...] = ()):
    """Exit 0; one notice naming the id used; ``files`` written under out/ with that id."""
    def check(folder: Path, stdout: str, stderr: str):
        notices = [line for line in stderr.splitlines() if "is not an identifier" in line]
        assert len(notices) == 1 and notices[0].startswith("derive: robot name ") \
            and notices[0].endswith(f"using id '{expected}'"), stderr
        if files:
            manifest = json.loads((folder / "out" / "manifest.json").read_text())
            entries = manifest["functions"]
            assert [e["c"]["symbol"] for e in entries] == [f"{expected}_{q}" for q in files], entries
            for e in entries:
                assert (folder / "out" / e["c"]["source"]).name == f"{e['c']['symbol']}.c"
                assert (folder / "out" / e["c"]["source"]).is_file(), e
        else:
            assert stdout.startswith(f"{expected}: "), stdout[:200]
    return check


def _accept_show(*fragments: str):
    def check(folder: Path, stdout: str, stderr: str):
        for fragment in fragments:
            assert fragment in stdout, (fragment, stdout[:500])
    return check


LONG_NAME = "Arm " * 75  # 300 characters
LONG_ID = "Arm_" * 11 + "Arm"  # what the 300 characters become: cut to 48, no trailing _
assert len(LONG_ID) <= MAX_ID
ESC = "\x1b[2J\x1b[31m"

CASES = [
    # names and ids
    Case("id-not-identifier", {"m.toml": toml(model_id='"my-arm"')}, ["show", "m.toml"],
         "id: 'my-arm' is not an identifier"),
    Case("id-too-long", {"m.toml": toml(model_id='"' + "a" * (MAX_ID + 1) + '"')}, ["show", "m.toml"],
         "is not an identifier"),
    Case("id-starts-with-digit", {"m.toml": toml(model_id='"6dof"')}, ["show", "m.toml"], "id: '6dof'"),
    Case("id-with-escape", {"m.toml": toml(model_id='"arm\\u001b[2J"')}, ["show", "m.toml"], "'arm\\x1b[2J'"),
    Case("option-id-newline", {}, ["emit", "thesis_planar2", "--out", "out", "--id", "a\nb"], "--id 'a\\nb'",
         names_file=False),
    Case("option-id-too-long", {}, ["emit", "thesis_planar2", "--out", "out", "--id", "x" * 49],
         "expected an identifier", names_file=False),
    Case("option-unknown-with-escape", {}, ["show", "thesis_planar2", "--bogus" + ESC], "unrecognized arguments",
         names_file=False, fresh=True),
    Case("joint-name-escape-in-error", {"m.toml": toml(name='"j\\u001b[2J\\n"', mass='"m9"')}, ["show", "m.toml"],
         "joints[0] (j\\x1b[2J\\n).link.mass"),
    Case("joint-name-bidi-override", {"m.toml": toml(name='"j\\u202eevil"', mass='"m9"')}, ["show", "m.toml"],
         "joints[0] (j\\u202eevil).link.mass"),
    Case("joint-name-huge-in-error", {"r.urdf": urdf(joint="J" * 100_000, jtype="screw")}, ["show", "r.urdf"],
         "unknown joint type 'screw'"),
    Case("symbol-name-too-long", {"m.toml": toml(extra=f'parameters = ["{"L" * 49}"]\n')}, ["show", "m.toml"],
         "expected at most 48"),
    Case("path-with-newline", {}, ["show", "no\nsuch" + ESC + ".toml"], "no\\nsuch\\x1b[2J", names_file=False),
    Case("urdf-non-ascii-name", {"r.urdf": urdf(robot="Roböter Ärm")}, ["show", "r.urdf"], None,
         _accept_id("Roboter_Arm")),
    Case("urdf-300-char-name", {"r.urdf": urdf(robot=LONG_NAME)}, ["emit", "r.urdf", "--out", "out",
                                                                  "--quantities", "fk"], None,
         _accept_id(LONG_ID, ("fk",)), fresh=True),
    Case("urdf-name-no-latin-letters", {"r.urdf": urdf(robot="机器人")}, ["show", "r.urdf"], None,
         _accept_id("robot")),
    Case("urdf-name-starts-with-digit", {"r.urdf": urdf(robot="7-dof arm")}, ["show", "r.urdf"], None,
         _accept_id("robot_7_dof_arm")),
    Case("urdf-joint-name-control-characters", {"r.urdf": urdf(joint="elbow&#10;&#9;j")}, ["show", "r.urdf"], None,
         _accept_show("1. elbow\\n\\tj (revolute")),
    Case("urdf-robot-name-tab-in-report", {"r.urdf": urdf(robot="left&#9;arm")}, ["base-parameters", "r.urdf"], None,
         _accept_show("# Base parameters of left_arm: left\\tarm")),
    # numbers
    Case("toml-1e399", {"m.toml": toml(xyz="1e399")}, ["show", "m.toml"],
         "joints[0] (j1).local.xyz[0]: number 1E+399", fresh=True),
    Case("toml-1e-310", {"m.toml": toml(xyz="1e-310")}, ["show", "m.toml"],
         "local.xyz[0]: number 1E-310 is out of range"),
    Case("toml-inf", {"m.toml": toml(mass="inf")}, ["show", "m.toml"], "link.mass: number is not finite"),
    Case("toml-nan", {"m.toml": toml(xyz="nan")}, ["show", "m.toml"], "local.xyz[0]: number is not finite"),
    Case("toml-65-characters", {"m.toml": toml(xyz="0." + "0" * 62 + "1")}, ["show", "m.toml"],
         "expected a number of at most 64 characters, got '0.000"),
    Case("toml-5000-digit-integer", {"m.toml": toml(xyz="1" * 5000)}, ["show", "m.toml"], "malformed TOML"),
    Case("expression-underflows", {"m.toml": toml(xyz='"1e-60 * 1e-60"')}, ["show", "m.toml"],
         "local.xyz[0]: value 1.00e-120 is out of range"),
    Case("expression-literal-1e400", {"m.toml": toml(mass='"2 * 1e400"')}, ["show", "m.toml"],
         "link.mass: number 1E+400 is out of range"),
    Case("urdf-huge-exponent", {"r.urdf": urdf(mass="1e999999999")}, ["show", "r.urdf"],
         "link 'b'.inertial.mass: number 1E+999999999 is out of range"),
    Case("urdf-100000-digits", {"r.urdf": urdf(mass="1." + "3" * 100_000)}, ["show", "r.urdf"],
         "expected a number of at most 64 characters, got '1.333"),
    Case("urdf-nan", {"r.urdf": urdf(xyz="0 nan 0")}, ["show", "r.urdf"],
         "joint 'j'.origin.xyz[1]: number is not finite"),
    Case("urdf-million-numbers", {"r.urdf": urdf(xyz="0 " * 1_000_000)}, ["show", "r.urdf"], "expected 3 numbers"),
    Case("option-at-out-of-range", {}, ["fk", "thesis_planar2", "--method", "Kl", "--at", "theta1=1e999"],
         "out of range", names_file=False),
    # files
    Case("toml-fifo", {"m.toml": _fifo}, ["show", "m.toml"], "not a regular file (a FIFO)"),
    Case("urdf-fifo", {"r.urdf": _fifo}, ["show", "r.urdf"], "not a regular file (a FIFO)", fresh=True),
    Case("toml-dev-zero", {"m.toml": _symlink_to("/dev/zero")}, ["show", "m.toml"],
         "not a regular file (a character device)"),
    Case("urdf-dev-zero", {"r.urdf": _symlink_to("/dev/zero")}, ["emit", "r.urdf", "--out", "out"],
         "not a regular file (a character device)", fresh=True),
    Case("urdf-socket", {"r.urdf": _socket}, ["show", "r.urdf"], "not a regular file (a socket)"),
    Case("toml-folder", {"m.toml": _folder}, ["show", "m.toml"], "not a regular file (a folder)"),
    Case("toml-too-large", {"m.toml": _sparse(MAX_TOML_BYTES + 1, b'id = "x"\n#')}, ["show", "m.toml"],
         f"over the {MAX_TOML_BYTES}-byte limit"),
    Case("urdf-too-large", {"r.urdf": _sparse(2**30, b"<robot>")}, ["show", "r.urdf"],
         f"over the {MAX_FILE_BYTES}-byte limit"),
    Case("toml-not-utf8", {"m.toml": b'id = "\xff\xfe"\n'}, ["show", "m.toml"], "not UTF-8"),
    Case("dangling-symlink", {"m.toml": _symlink_to("/nonexistent/model.toml")}, ["show", "m.toml"],
         "cannot read file"),
    Case("toml-nested-100000-deep", {"m.toml": 'id = "x"\na = ' + "[" * 100_000 + "]" * 100_000 + "\n"},
         ["show", "m.toml"], "nested too deeply"),
    Case("xml-nested-100000-deep", {"r.urdf": "<robot>" + "<a>" * 100_000 + "</a>" * 100_000 + "</robot>"},
         ["show", "r.urdf"], "expected one root link, found 0"),
    # trees
    Case("urdf-loop-without-root", {"r.urdf": urdf(extra=joint("k", "b", "a"))}, ["show", "r.urdf"],
         "the joints 'k', 'j' form a closed loop"),
    Case("urdf-loop-with-tip", {"r.urdf": f'<robot name="r">{links("r0", "a", "b")}{joint("j1", "a", "b")}'
                                          f'{joint("j2", "b", "a")}</robot>'},
         ["emit", "r.urdf", "--tip", "a", "--out", "out"], "form a closed loop"),
    Case("urdf-self-loop", {"r.urdf": urdf(extra='<link name="c"/>' + joint("k", "c", "c"))}, ["show", "r.urdf"],
         "the joints 'k' form a closed loop"),
    Case("urdf-two-parents", {"r.urdf": urdf(extra='<link name="c"/>' + joint("k", "c", "b"))}, ["show", "r.urdf"],
         "link 'b' already has parent joint 'j'"),
    Case("urdf-duplicate-link", {"r.urdf": urdf(extra='<link name="b"/>')}, ["show", "r.urdf"],
         "link 'b': defined twice"),
    Case("urdf-duplicate-joint", {"r.urdf": urdf(extra='<link name="c"/>' + joint("j", "b", "c"))},
         ["show", "r.urdf"], "joint 'j': defined twice"),
    Case("urdf-1000-fixed-joints", {"r.urdf": fixed_chain(1000)}, ["show", "r.urdf"], None,
         _accept_show("long: long", "1. m (revolute", "xyz [10, 0, 0]")),
    Case("urdf-5000-links", {"r.urdf": star(5000)}, ["show", "r.urdf"], None, _accept_show("1. m (revolute")),
    Case("urdf-20000-links", {"r.urdf": star(20_000)}, ["show", "r.urdf"], "over the limit of 10000"),
    Case("urdf-too-many-moving-joints", {"r.urdf": moving_chain(MAX_DOF + 1)}, ["show", "r.urdf"],
         f"{MAX_DOF + 1} moving joints, over the limit of {MAX_DOF}"),
    # size
    Case("toml-100000-parameters", {"m.toml": toml(extra="parameters = [" + ", ".join(
        f'"p{i}"' for i in range(100_000)) + "]\n")}, ["show", "m.toml"], "over the limit of 1000"),
    Case("toml-1-mib-array", {"m.toml": toml(extra="gravity = [" + "0," * (MAX_TOML_BYTES // 2 - 1000) + "]\n")},
         ["show", "m.toml"], "gravity: expected a list of 3 numbers or expressions, got [0, 0, 0"),
    Case("urdf-4-mib-of-links", {"r.urdf": "<robot>" + '<link name="x"/>' * (MAX_FILE_BYTES // 16 - 10) + "</robot>"},
         ["show", "r.urdf"], "<link> elements, over the limit of 10000"),
    Case("toml-50000-values", {"m.toml": toml(extra="[values]\n" + "".join(f"v{i} = {i}\n" for i in range(50_000)))},
         ["show", "m.toml"], "over the limit of 1000"),
]


# --- running -----------------------------------------------------------------------

def _limits():
    resource.setrlimit(resource.RLIMIT_AS, (MEMORY_BYTES, MEMORY_BYTES))
    resource.setrlimit(resource.RLIMIT_CPU, (CPU_SECONDS, CPU_SECONDS))


def _snapshot(folder: Path) -> dict[str, tuple]:
    """Every entry under ``folder`` (not following symlinks): kind, size, mtime, content hash."""
    out = {}
    for path in sorted(folder.rglob("*")):
        info = path.lstat()
        digest = hashlib.sha256(path.read_bytes()).hexdigest() if path.is_file() and not path.is_symlink() \
            and info.st_size < 2**20 else ""
        out[str(path.relative_to(folder))] = (info.st_mode, info.st_size, info.st_mtime_ns, digest)
    return out


def _prepare(case: Case, base: Path) -> Path:
    folder = base / case.id
    folder.mkdir()
    for name, content in case.files.items():
        if callable(content):
            content(folder / name)
        elif isinstance(content, bytes):
            (folder / name).write_bytes(content)
        else:
            (folder / name).write_text(content, encoding="utf-8")
    return folder


def _fork_cli(argv: list[str], folder: Path, out: Path, err: Path) -> int:
    """``derive argv`` in a forked child of this process (SymPy is imported already, which saves
    a second per case): limits, folder and standard streams of its own, exit status of main()."""
    from derive import cli

    pid = os.fork()
    if pid:
        return pid
    code = 1
    try:
        os.chdir(folder)
        _limits()
        for fd, path, flags in ((0, os.devnull, os.O_RDONLY), (1, out, os.O_WRONLY | os.O_CREAT),
                                (2, err, os.O_WRONLY | os.O_CREAT)):
            os.dup2(os.open(path, flags, 0o600), fd)
        sys.stdin = open(0, closefd=False)
        sys.stdout = open(1, "w", encoding="utf-8", closefd=False)
        sys.stderr = open(2, "w", encoding="utf-8", errors="backslashreplace", closefd=False)
        sys.argv = ["derive", *argv]
        code = cli.main(argv)
    except SystemExit as exc:  # argparse
        code = exc.code if isinstance(exc.code, int) else 0 if exc.code is None else 1
    except BaseException:  # what an uncaught exception would print
        traceback.print_exc()
    finally:
        for stream in (sys.stdout, sys.stderr):
            try:
                stream.flush()
            except Exception:
                pass
        os._exit(code)


def _start(case: Case, folder: Path) -> tuple[int, subprocess.Popen | None]:
    out, err = folder.parent / f"{case.id}.stdout", folder.parent / f"{case.id}.stderr"
    if not case.fresh:
        return _fork_cli(case.argv, folder, out, err), None
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    with open(out, "wb") as o, open(err, "wb") as e:
        proc = subprocess.Popen([sys.executable, "-m", "derive", *case.argv], cwd=folder, stdin=subprocess.DEVNULL,
                                stdout=o, stderr=e, env=env, preexec_fn=_limits)
    return proc.pid, proc


@pytest.fixture(scope="module")
def results(tmp_path_factory):
    """Run every case, as many at a time as there are cores; each result in ``case.result``."""
    base = tmp_path_factory.mktemp("hostile")
    start = time.monotonic()
    waiting, running = list(CASES), {}
    width = max(1, min(4, os.cpu_count() or 1))
    while waiting or running:
        while waiting and len(running) < width:
            case = waiting.pop(0)
            folder = _prepare(case, base)
            before = _snapshot(folder)
            pid, proc = _start(case, folder)
            running[pid] = (case, folder, before, proc, time.monotonic())
        for pid, (case, folder, before, proc, began) in list(running.items()):
            done, status, usage = os.wait4(pid, os.WNOHANG)
            if not done:
                if time.monotonic() - began > WALL_SECONDS:
                    os.kill(pid, signal.SIGKILL)  # reaped on the next round
                continue
            del running[pid]
            code = os.waitstatus_to_exitcode(status)
            if proc is not None:
                proc.returncode = code  # reaped here, for its resource usage
            read = lambda suffix: (base / f"{case.id}.{suffix}").read_bytes().decode("utf-8", "replace")  # noqa: E731
            case.result.update(code=code, stdout=read("stdout"), stderr=read("stderr"),
                               seconds=time.monotonic() - began, peak_mib=usage.ru_maxrss / 1024, before=before,
                               after=_snapshot(folder), folder=folder)
        time.sleep(0.01)
    worst_time = max(CASES, key=lambda c: c.result["seconds"])
    worst_memory = max(CASES, key=lambda c: c.result["peak_mib"])
    print(f"\nhostile cases: {len(CASES)} in {time.monotonic() - start:.1f} s; slowest {worst_time.id} "
          f"{worst_time.result['seconds']:.1f} s; most memory {worst_memory.id} "
          f"{worst_memory.result['peak_mib']:.0f} MiB")
    return {case.id: case for case in CASES}


def test_there_are_enough_cases_of_every_class():
    assert len(CASES) >= 30 and len({c.id for c in CASES}) == len(CASES)
    assert sum(c.error is None for c in CASES) >= 5


@pytest.mark.parametrize("case_id", [c.id for c in CASES])
def test_hostile_case(results, case_id):
    case = results[case_id]
    r = case.result
    assert r["seconds"] < WALL_SECONDS, f"{case_id}: took {r['seconds']:.1f} s"
    for stream in (r["stdout"], r["stderr"]):
        raw = raw_controls(stream)
        assert not raw, f"{case_id}: raw control characters {raw!r} in the output"
    assert "Traceback" not in r["stderr"], r["stderr"][-2000:]
    if case.error is None:
        assert r["code"] == 0, r["stderr"][-2000:]
        case.accept(r["folder"], r["stdout"], r["stderr"])
        return
    assert r["code"] == 2, (r["code"], r["stderr"][-2000:])
    lines = r["stderr"].splitlines()
    errors = [line for line in lines if line.startswith("error: ")]
    assert len(errors) == 1, r["stderr"]
    assert all(line.startswith(("error: ", "derive: ")) for line in lines), r["stderr"]
    line = errors[0]
    assert case.error in line, line
    assert len(line) <= 1100, len(line)
    if case.names_file:
        assert f"error: {next(iter(case.files))}: " in line, line
    assert r["after"] == r["before"], f"{case_id}: the folder changed"
    assert not r["stdout"], r["stdout"][:500]
