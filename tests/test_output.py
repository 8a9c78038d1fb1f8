"""Output folders: we write only into folders we made, swap them in atomically, and lose nothing.

Refusals go through the CLI (exit 2, one ``error:`` line, every file untouched); the swap is
checked by killing writers with SIGKILL at random moments: the target is always the old tree or
the new one, complete, and the next run clears what the killed one left.
"""

from __future__ import annotations

import os
import random
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from derive import cli
import derive
from derive.codegen import output
from derive.codegen.output import MARKER, OutputError, check_target, write_tree

ROOT = Path(__file__).resolve().parents[1]
MODEL = ROOT / "derive" / "models" / "thesis_planar2.toml"


def snapshot(folder: Path) -> dict[str, bytes]:
    """Every file below ``folder`` (dot files and markers included) with its bytes."""
    return {p.relative_to(folder).as_posix(): p.read_bytes()
            for p in sorted(folder.rglob("*"))
            if p.is_file() and not p.is_symlink() and "__pycache__" not in p.parts}


def emit(capsys, *argv) -> tuple[int, str]:
    code = cli.main(["emit", *map(str, argv), "--quantities", "fk"])
    return code, capsys.readouterr().err


def refused(capsys, tmp_path, out, *, model=MODEL, where=None, cwd=None, expect=""):
    """`derive emit MODEL --out OUT` exits 2 with one error line and changes nothing below ``where``."""
    where = Path(where or tmp_path)
    before = snapshot(where)
    old = Path.cwd()
    os.chdir(cwd or tmp_path)
    try:
        code, err = emit(capsys, model, "--out", out)
    finally:
        os.chdir(old)
    lines = [line for line in err.splitlines() if line.startswith("error: ")]
    assert code == 2, err
    assert len(lines) == 1 and expect in lines[0], err
    assert "Traceback" not in err
    assert snapshot(where) == before


def test_new_folder_is_written_with_a_marker_listing_every_file(tmp_path, capsys):
    out = tmp_path / "a" / "b" / "out"
    code, err = emit(capsys, MODEL, "--out", out)
    assert code == 0, err
    files = snapshot(out)
    assert MARKER in files
    assert output.listed(out) == set(files) - {MARKER}
    assert "thesis_planar2/c/thesis_planar2_fk.c" in files and "manifest.json" in files


def test_a_folder_we_wrote_is_replaced_and_an_empty_one_is_taken(tmp_path, capsys):
    out = tmp_path / "out"
    write_tree({"old/one.txt": "1\n", "two.txt": "2\n"}, out)
    assert emit(capsys, MODEL, "--out", out)[0] == 0
    assert "old/one.txt" not in snapshot(out)
    empty = tmp_path / "empty"
    empty.mkdir()
    assert emit(capsys, MODEL, "--out", empty)[0] == 0
    assert sorted(p.name for p in tmp_path.iterdir()) == ["empty", "out"], "staging folders left behind"


def test_a_folder_with_user_files_is_refused(tmp_path, capsys):
    out = tmp_path / "mine"
    out.mkdir()
    (out / "notes.txt").write_text("my notes\n")
    refused(capsys, tmp_path, out, expect="holds files derive did not write ('notes.txt')")


def test_a_file_added_to_a_folder_we_wrote_makes_it_the_users(tmp_path, capsys):
    out = tmp_path / "out"
    write_tree({"f.c": "int x;\n"}, out)
    (out / "sub").mkdir()
    (out / "sub" / "added.txt").write_text("mine\n")
    refused(capsys, tmp_path, out, expect="'sub/added.txt'")


def test_a_marker_does_not_cover_a_changed_listing(tmp_path, capsys):
    """The marker lists files; one it does not list is the user's, even with a marker present."""
    out = tmp_path / "out"
    out.mkdir()
    (out / MARKER).write_text("a.txt\n")
    (out / "a.txt").write_text("ours\n")
    (out / "b.txt").write_text("theirs\n")
    refused(capsys, tmp_path, out, expect="'b.txt'")


@pytest.mark.parametrize("target", [".", "..", "sub/.."])
def test_the_current_folder_and_its_parents_are_refused(tmp_path, capsys, target):
    work = tmp_path / "work"
    (work / "sub").mkdir(parents=True)
    (work / "keep.txt").write_text("keep\n")
    refused(capsys, tmp_path, target, cwd=work, expect="current folder or a parent of it")


def test_the_model_file_and_its_folder_are_refused(tmp_path, capsys):
    model = tmp_path / "models" / "arm.toml"
    model.parent.mkdir()
    model.write_text(MODEL.read_text())
    refused(capsys, tmp_path, model, model=model, expect="would replace")
    refused(capsys, tmp_path, model.parent, model=model, expect="would replace")


def test_the_package_and_the_repository_root_are_refused(tmp_path, capsys):
    package = Path(derive.__file__).resolve().parent
    refused(capsys, tmp_path, package, where=package, expect="derive package")
    refused(capsys, tmp_path, package / "models", where=package, expect="inside the derive package")
    root = output.repository_root()
    if root is not None:  # running from a checkout
        refused(capsys, tmp_path, root / "templates", where=root / "templates", expect="")
        old = Path.cwd()
        os.chdir(tmp_path)
        try:
            with pytest.raises(OutputError, match="would replace the derive"):
                check_target(root)
        finally:
            os.chdir(old)


def test_a_link_and_a_file_are_refused(tmp_path, capsys):
    real = tmp_path / "real"
    write_tree({"a.txt": "a\n"}, real)
    link = tmp_path / "link"
    link.symlink_to(real, target_is_directory=True)
    refused(capsys, tmp_path, link, expect="symbolic link")
    afile = tmp_path / "file.txt"
    afile.write_text("text\n")
    refused(capsys, tmp_path, afile, expect="not a folder")


def test_refusal_comes_before_the_derivation(tmp_path):
    """A refused --out costs no derivation: the error arrives at once."""
    out = tmp_path / "mine"
    out.mkdir()
    (out / "x").write_text("x")
    start = time.perf_counter()
    run = subprocess.run([sys.executable, "-m", "derive", "emit", "puma560", "--out", str(out)],
                         capture_output=True, text=True, cwd=tmp_path, timeout=60)
    assert run.returncode == 2 and run.stderr.startswith("error: "), run.stderr
    assert time.perf_counter() - start < 15  # the full PUMA set takes far longer to derive
    assert "deriving" not in run.stderr


def test_paths_outside_the_tree_are_refused(tmp_path):
    for bad in ("../escape.txt", "/abs.txt", "a/../../b", MARKER, ""):
        with pytest.raises(ValueError):
            write_tree({bad: "x"}, tmp_path / "out")
    assert not (tmp_path / "out").exists() and not (tmp_path / "escape.txt").exists()


def test_leftovers_of_a_killed_run_are_cleared_and_foreign_folders_kept(tmp_path):
    out = tmp_path / "out"
    write_tree({"a.txt": "old\n"}, out)
    stale = tmp_path / ".out.new-abc123"
    write_tree({"half.txt": "half\n"}, stale)  # carries our marker, as a real staging folder does
    foreign = tmp_path / ".out.new-users"
    foreign.mkdir()
    (foreign / "theirs.txt").write_text("theirs\n")
    write_tree({"a.txt": "new\n"}, out)
    assert not stale.exists()
    assert (foreign / "theirs.txt").read_text() == "theirs\n"
    assert snapshot(out)["a.txt"] == b"new\n"


def test_without_renameat2_two_renames_and_recovery(tmp_path, monkeypatch):
    """The fallback path: a death between its two renames leaves no target; the next run restores the old."""
    out = tmp_path / "out"
    write_tree({"a.txt": "old\n"}, out)
    monkeypatch.setattr(output, "_RENAMEAT2", None)
    write_tree({"a.txt": "new\n"}, out)
    assert snapshot(out)["a.txt"] == b"new\n"
    real_rename = os.rename
    calls = []

    def dying_rename(src, dst):
        calls.append((src, dst))
        if len(calls) == 2:  # the new tree's rename into place
            raise SystemExit("killed")
        return real_rename(src, dst)

    monkeypatch.setattr(os, "rename", dying_rename)
    with pytest.raises(SystemExit):
        write_tree({"a.txt": "newer\n"}, out)
    monkeypatch.setattr(os, "rename", real_rename)
    # died between the renames: no target, the old tree beside it, the new staging folder cleared
    assert not out.exists()
    olds = [p for p in tmp_path.iterdir() if p.name.startswith(".out.old-")]
    assert len(olds) == 1 and snapshot(olds[0])["a.txt"] == b"new\n"
    write_tree({"a.txt": "newest\n"}, out)  # the next run restores, then replaces
    assert snapshot(out)["a.txt"] == b"newest\n"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out"]


def test_recovery_puts_an_old_tree_back(tmp_path):
    """What the fallback leaves when killed between its renames: no target, the old tree beside it."""
    out = tmp_path / "out"
    write_tree({"a.txt": "old\n"}, tmp_path / "x")
    os.rename(tmp_path / "x", tmp_path / ".out.old-k1ll3d")
    write_tree({"half.txt": "half\n"}, tmp_path / ".out.new-k1ll3d")
    output.recover(out)
    assert snapshot(out)["a.txt"] == b"old\n"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out"]


WRITER = """
import sys
from pathlib import Path
import derive.generate as generate
from derive import cli
source, tag = Path(sys.argv[1]), sys.argv[3]
files = {p.relative_to(source).as_posix(): p.read_bytes() + tag.encode()
         for p in sorted(source.rglob("*")) if p.is_file() and p.name != ".derive-tree"}

def products(progress=None):  # the write phase of `make derive`, without its derivation
    print("writing", flush=True)
    return files

generate.products = products
sys.exit(cli.main(["generate", "--out", sys.argv[2]]))
"""


@pytest.mark.slow
def test_make_derive_killed_at_random_moments_leaves_old_or_new_tree(tmp_path):
    """`derive generate` (what `make derive` runs) killed with SIGKILL at random moments of its write phase.

    The derivation is replaced by the committed tree (each file tagged A or B), so that every kill falls
    into the part that touches the disk: from the moment the files are ready to the process's exit.
    """
    source = ROOT / "generated"
    script = tmp_path / "writer.py"
    script.write_text(WRITER)
    out = tmp_path / "generated"

    def run(tag, kill_after=None) -> float:
        proc = subprocess.Popen([sys.executable, str(script), str(source), str(out), tag], cwd=tmp_path,
                                stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        assert proc.stdout.readline() == "writing\n"
        ready = time.perf_counter()
        if kill_after is not None:
            time.sleep(kill_after)
            proc.send_signal(signal.SIGKILL)
        _, err = proc.communicate(timeout=120)
        assert kill_after is not None or proc.returncode == 0, err
        return time.perf_counter() - ready

    run("A")
    tree_a = snapshot(out)
    window = run("B")
    tree_b = snapshot(out)
    assert tree_a != tree_b and len(tree_a) == len(tree_b) > 100
    trees = {"A": tree_a, "B": tree_b}
    rng = random.Random(16)
    current, seen, reach = "B", [], window
    for k in range(24):
        tag = "A" if current == "B" else "B"
        run(tag, kill_after=rng.uniform(0.0, reach))
        now = snapshot(out)
        state = next((name for name, tree in trees.items() if now == tree), None)
        assert state is not None, f"kill {k}: generated/ is neither the old nor the new tree"
        seen.append(state != current)
        current = state
        if not any(seen[-3:]) and len(seen) >= 3:
            reach *= 1.5  # a loaded machine writes slower than the timed run did: reach further
    run("A")  # a complete run after the kills: clean tree, nothing left beside it
    assert snapshot(out) == tree_a
    assert sorted(p.name for p in tmp_path.iterdir()) == ["generated", "writer.py"]
    assert any(seen) and not all(seen), f"kills did not fall both before and after the swap: {seen}"
