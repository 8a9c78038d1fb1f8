"""generated/ is product: reproducible by `make derive`, deterministic, written atomically."""

import os
import subprocess
import sys
from pathlib import Path

import pytest

from derive.codegen import output as gen

ROOT = Path(__file__).resolve().parents[1]
GENERATED = ROOT / "generated"


def _tree(folder: Path) -> dict[str, bytes]:
    return {p.relative_to(folder).as_posix(): p.read_bytes() for p in sorted(folder.rglob("*")) if p.is_file()}


@pytest.fixture(scope="module")
def regenerated(tmp_path_factory):
    """`derive generate` in another process under a fixed hash seed: (tree, stderr, folder).

    `make derive` runs under Python's random hash seed, so the committed tree and this one come
    from two different seeds: equal trees show no timestamps and no hash-order dependence.
    """
    folder = tmp_path_factory.mktemp("regenerated")
    out = folder / "generated"
    env = dict(os.environ, PYTHONHASHSEED="4242")
    run = subprocess.run([sys.executable, "-m", "derive", "generate", "--out", str(out)],
                         cwd=ROOT, env=env, capture_output=True, text=True)
    assert run.returncode == 0, run.stderr
    return _tree(out), run.stderr, folder


@pytest.mark.slow
def test_generated_folder_is_up_to_date(regenerated):
    """Fails when generated/ is stale: run `make derive` and commit the result."""
    fresh, _, _ = regenerated
    committed = _tree(GENERATED)
    assert sorted(committed) == sorted(fresh), "generated/ has missing or extra files; run `make derive`"
    stale = [name for name in fresh if committed[name] != fresh[name]]
    assert not stale, f"stale generated files (run `make derive`): {stale}"


@pytest.mark.slow
def test_cli_generation_reports_and_leaves_no_staging_folders(regenerated):
    fresh, stderr, folder = regenerated
    assert f"wrote {len(fresh) - 1} files" in stderr  # and the marker that lists them
    assert sorted(p.name for p in folder.iterdir()) == ["generated"], "staging folders left behind"


def test_failure_midway_leaves_previous_tree_untouched(tmp_path, monkeypatch):
    out = tmp_path / "generated"
    gen.write_tree({"a/old.txt": "old\n"}, out)
    before = _tree(out)
    written = []
    real_write = gen._write_file

    def failing_write(path, content):
        written.append(path)
        if len(written) == 3:
            raise KeyboardInterrupt  # as if Ctrl-C arrived in the middle
        return real_write(path, content)

    monkeypatch.setattr(gen, "_write_file", failing_write)
    with pytest.raises(KeyboardInterrupt):
        gen.write_tree({"a/one.txt": "1\n", "b/two.txt": "2\n", "c/three.txt": "3\n"}, out)
    monkeypatch.undo()
    assert len(written) == 3
    assert _tree(out) == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["generated"], "staging folders left behind"


def test_successful_write_replaces_whole_tree(tmp_path):
    out = tmp_path / "generated"
    gen.write_tree({"a/old.txt": "old\n"}, out)
    gen.write_tree({"b/new.txt": "new\n"}, out)
    assert sorted(_tree(out)) == [gen.MARKER, "b/new.txt"] and _tree(out)["b/new.txt"] == b"new\n"
