"""The wheel works: built from a copy of the source, installed into a fresh venv, emitting from elsewhere.

Nothing of the checkout may be needed at run time: the templates, the shipped models and the thesis
transcription travel inside the wheel as package data.
"""

from __future__ import annotations

import shutil
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
SOURCE = ("derive", "templates", "pyproject.toml", "README.md", "LICENSE")

pytestmark = pytest.mark.slow


def run(*argv, cwd, timeout=600):
    result = subprocess.run([str(a) for a in argv], cwd=cwd, capture_output=True, text=True, timeout=timeout)
    assert result.returncode == 0, f"{argv}:\n{result.stdout}\n{result.stderr}"
    return result


@pytest.fixture(scope="module")
def installed(tmp_path_factory):
    """(python of a fresh venv with the wheel installed, the wheel's path)."""
    top = tmp_path_factory.mktemp("wheel")
    source = top / "source"
    source.mkdir()
    for name in SOURCE:
        path = ROOT / name
        if path.is_dir():
            shutil.copytree(path, source / name, ignore=shutil.ignore_patterns("__pycache__"))
        elif path.exists():
            shutil.copy2(path, source / name)
    run(sys.executable, "-m", "pip", "wheel", "--quiet", "--no-deps", "-w", top / "dist", source, cwd=top)
    wheel = next((top / "dist").glob("derive-*.whl"))
    run(sys.executable, "-m", "venv", top / "venv", cwd=top)
    python = top / "venv" / "bin" / "python"
    run(python, "-m", "pip", "install", "--quiet", wheel, cwd=top)
    return python, wheel


def test_the_wheel_carries_templates_models_and_transcription(installed):
    _, wheel = installed
    names = set(zipfile.ZipFile(wheel).namelist())
    templates = {p.relative_to(ROOT).as_posix() for p in (ROOT / "templates").rglob("*.j2")}
    assert templates and {f"derive/{t}" for t in templates} <= names
    models = {f"derive/models/{p.name}" for p in (ROOT / "derive" / "models").glob("*.toml")}
    assert models <= names and "derive/thesis/transcription.toml" in names
    modules = {p.relative_to(ROOT).as_posix() for p in (ROOT / "derive").rglob("*.py")}
    assert modules <= names, f"modules left out of the wheel: {sorted(modules - names)}"


def test_the_installed_package_emits_from_another_folder(installed, tmp_path):
    python, _ = installed
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    where = run(python, "-c", "import derive; print(derive.__file__)", cwd=elsewhere).stdout.strip()
    assert "site-packages" in where and not where.startswith(str(ROOT))
    run(python, "-m", "derive", "emit", "thesis_planar2", "--out", "out", "--quantities", "fk,tau", cwd=elsewhere)
    urdf = ROOT / "tests" / "fixtures" / "urdf" / "prismatic.urdf"
    run(python, "-m", "derive", "emit", urdf, "--out", "urdf_out", "--quantities", "fk", cwd=elsewhere)
    c_files = sorted((elsewhere / "out").rglob("*.c")) + sorted((elsewhere / "urdf_out").rglob("*.c"))
    assert len(c_files) == 3
    for c in c_files:
        run("gcc", "-std=c99", "-Wall", "-Wextra", "-Werror", "-pedantic", "-c", c, "-o", tmp_path / "x.o",
            cwd=elsewhere)
    assert (elsewhere / "out" / "thesis_planar2" / "casadi" / "thesis_planar2_tau.py").is_file()
    assert (elsewhere / "out" / "thesis_planar2" / "matlab" / "thesis_planar2_fk.m").is_file()
    listing = run(python, "-m", "derive", "models", cwd=elsewhere).stdout
    assert "thesis_puma" in listing and "puma560" in listing
