"""The front door and the manual: README.md, docs/*.md and LICENSE say what the code does.

Every relative link resolves, every command line names a real subcommand and real
options, the README's Python uses only the public API (and runs), its C compiles
against generated/ and runs, every TOML example loads, and the license is BSD-3-Clause.
"""

from __future__ import annotations

import ast
import contextlib
import importlib
import io
import re
import shlex
import subprocess
import sys
import tomllib
import warnings
from pathlib import Path

import pytest

import derive
from derive.cli import main
from derive.moved import MOVED

ROOT = Path(__file__).resolve().parents[1]
README = ROOT / "README.md"
PAGES = sorted((ROOT / "docs").glob("*.md"))
DOCUMENTS = [README] + PAGES
README_LIMIT = 8192  # bytes: the front door, not the manual

FENCE = re.compile(r"^```([\w-]*)\n(.*?)^```", re.S | re.M)
LINK = re.compile(r"\[[^\]]*\]\(([^)\s]+)\)")
INLINE_CODE = re.compile(r"`([^`\n]+)`")
# `derive <word>` in a code span; `make derive` is the make target, not the command
NAMED_COMMAND = re.compile(r"(?<!make )(?<![\w./-])derive[ \t]+([a-z][a-z-]*)")


def blocks(path: Path, *languages: str) -> list[str]:
    """The fenced code blocks of a Markdown file in the given languages (all if none)."""
    return [body for lang, body in FENCE.findall(path.read_text(encoding="utf-8"))
            if not languages or lang in languages]


def prose(path: Path) -> str:
    """The text outside fenced code blocks."""
    return FENCE.sub("", path.read_text(encoding="utf-8"))


def slug(heading: str) -> str:
    """The anchor a Markdown renderer gives a heading: lower case, punctuation dropped, blanks as -."""
    text = re.sub(r"[^\w\- ]", "", heading.strip().lower())
    return text.replace(" ", "-")


def anchors(path: Path) -> set[str]:
    return {slug(m) for m in re.findall(r"^#+ (.+)$", prose(path), re.M)}


def help_text(argv: list[str]) -> tuple[int, str]:
    """(exit status, stdout) of ``derive <argv> --help``: argparse reads argv up to the --help."""
    out = io.StringIO()
    formatwarning = warnings.formatwarning  # main() sets the CLI's warning format for the process
    try:
        with contextlib.redirect_stdout(out), contextlib.redirect_stderr(io.StringIO()), warnings.catch_warnings():
            main(argv + ["--help"])
    except SystemExit as exc:
        return int(exc.code or 0), out.getvalue()
    finally:
        warnings.formatwarning = formatwarning
    return 0, out.getvalue()


def command_lines(path: Path) -> list[list[str]]:
    """The arguments of every `derive ...` (`.venv/bin/derive`, `python -m derive`) in shell blocks."""
    out = []
    for body in blocks(path, "sh"):
        pending = ""
        for line in body.replace("\\\n", " ").splitlines():
            pending += line
            try:
                words = shlex.split(pending, comments=True)
            except ValueError:  # a quoted argument that goes on on the next line
                pending += "\n"
                continue
            pending = ""
            for k, word in enumerate(words):
                if word.endswith("/derive") or word == "derive" and (k == 0 or words[k - 1] == "-m"):
                    out.append(words[k + 1:])
                    break
    return out


def subcommand(argv: list[str]) -> str | None:
    return next((a for a in argv if not a.startswith("-")), None)


def test_readme_is_a_front_door_not_a_manual():
    size = len(README.read_bytes())
    assert size <= README_LIMIT, f"README.md is {size} bytes, over {README_LIMIT}: move the detail into docs/"


@pytest.mark.parametrize("path", DOCUMENTS, ids=lambda p: p.relative_to(ROOT).as_posix())
def test_every_relative_link_points_to_a_file_that_exists(path):
    broken = []
    for target in LINK.findall(prose(path)):
        if re.match(r"[a-z]+:", target):  # https:, mailto:
            continue
        file_part, _, anchor = target.partition("#")
        linked = (path.parent / file_part).resolve() if file_part else path
        if not linked.exists():
            broken.append(target)
        elif anchor and linked.suffix == ".md" and anchor not in anchors(linked):
            broken.append(target)
    assert not broken, f"{path.name}: links to nothing: {broken}"


def test_the_docs_pages_the_issue_asks_for_exist_and_the_readme_links_them():
    linked = set(LINK.findall(prose(README)))
    for page in ("model-files", "generated-code", "thesis-diff", "architecture", "api", "cli", "testing"):
        assert (ROOT / "docs" / f"{page}.md").is_file()
        assert f"docs/{page}.md" in linked, f"README does not link docs/{page}.md"


def test_readme_python_uses_only_the_public_api():
    used, imports = set(), []
    for code in blocks(README, "python"):
        tree = ast.parse(code)
        for node in ast.walk(tree):
            if isinstance(node, (ast.Import, ast.ImportFrom)):
                imports.append(ast.unparse(node))
            elif isinstance(node, ast.Attribute) and isinstance(node.value, ast.Name) and node.value.id == "derive":
                used.add(node.attr)
    assert used, "the README shows no use of the Python API"
    assert set(imports) == {"import derive"}, f"README imports beyond the public API: {imports}"
    assert not used - set(derive.__all__), f"not in derive.__all__: {sorted(used - set(derive.__all__))}"


def test_readme_python_runs():
    for code in blocks(README, "python"):
        run = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True, timeout=300)
        assert run.returncode == 0, run.stderr


def test_readme_c_compiles_against_generated_and_runs(tmp_path):
    (code,) = blocks(README, "c")
    headers = set(re.findall(r'#include "(\w+)\.h"', code))
    assert headers, "the C example includes no generated header"
    folders = {next(ROOT.glob(f"generated/*/c/{h}.h")).parent for h in headers}
    source = tmp_path / "example.c"
    source.write_text(code)
    binary = tmp_path / "example"
    sources = [str(f / f"{h}.c") for h in sorted(headers) for f in folders if (f / f"{h}.c").exists()]
    subprocess.run(["gcc", "-std=c99", "-Wall", "-Wextra", "-Werror", "-pedantic",
                    *[f"-I{f}" for f in sorted(folders)], str(source), *sources, "-lm", "-o", str(binary)],
                   check=True, capture_output=True)
    run = subprocess.run([str(binary)], capture_output=True, text=True)
    assert run.returncode == 0 and "tau = (" in run.stdout


@pytest.mark.parametrize("path", DOCUMENTS, ids=lambda p: p.relative_to(ROOT).as_posix())
def test_every_derive_subcommand_named_is_real(path):
    text = prose(path)
    spans = INLINE_CODE.findall(text) + re.findall(r"^#+ (.+)$", text, re.M)  # code spans and headings
    named = {m for span in spans for m in NAMED_COMMAND.findall(span)}
    named |= {subcommand(argv) for argv in command_lines(path)} - {None}
    unknown = sorted(c for c in named if help_text([c])[0] != 0)
    assert not unknown, f"{path.name} names subcommands derive does not have: {unknown}"


@pytest.mark.parametrize("path", DOCUMENTS, ids=lambda p: p.relative_to(ROOT).as_posix())
def test_every_derive_command_line_parses(path):
    for argv in command_lines(path):
        status, text = help_text(argv)
        assert status == 0, f"{path.name}: `derive {shlex.join(argv)}` does not parse"
        for option in (a.split("=")[0] for a in argv if a.startswith("--")):
            assert option in text, f"{path.name}: `derive {shlex.join(argv)}`: no option {option}"
        for file in (a for a in argv if a.endswith((".toml", ".urdf"))):
            assert (ROOT / file).is_file(), f"{path.name}: `derive {shlex.join(argv)}`: no file {file}"


# a repository path at the start of a word of a code span (placeholders such as <model> or * are skipped)
CITED_PATH = re.compile(r"(?:\.venv/bin/)?((?:derive|tests|bench|examples|templates|docs|generated|\.ci)/[\w./-]*)$")


def resolves(dotted: str) -> bool:
    """Whether ``derive.a.b`` names a module, or an attribute of one (an old path of derive.moved does not)."""
    parts = dotted.split(".")
    if any(".".join(parts[:k]) in MOVED for k in range(1, len(parts) + 1)):
        return False
    for k in range(len(parts), 0, -1):
        try:
            obj = importlib.import_module(".".join(parts[:k]))
        except ImportError:
            continue
        try:
            for name in parts[k:]:
                obj = getattr(obj, name)
        except AttributeError:
            return False
        return True
    return False


@pytest.mark.parametrize("path", DOCUMENTS, ids=lambda p: p.relative_to(ROOT).as_posix())
def test_every_path_and_module_name_cited_exists(path):
    missing = []
    for span in INLINE_CODE.findall(prose(path)):
        for word in span.split():
            cited = CITED_PATH.match(word.strip(",;:()"))
            if cited and not re.search(r"[<*{]", word) and not (ROOT / cited.group(1)).exists():
                missing.append(cited.group(1))
        dotted = re.match(r"derive(?:\.\w+)+", span)
        if dotted and not resolves(dotted.group()):
            missing.append(dotted.group())
    assert not missing, f"{path.name} cites what does not exist: {missing}"


def test_every_toml_example_loads():
    examples = [(p, text) for p in DOCUMENTS for text in blocks(p, "toml")]
    examples += [(p, p.read_text()) for p in sorted((ROOT / "docs" / "examples").glob("*.toml"))]
    assert examples
    for path, text in examples:
        model = derive.load_model_text(text, str(path))
        assert model.dof >= 1


def test_readme_model_file_is_the_shipped_example():
    (text,) = blocks(README, "toml")
    assert text == (ROOT / "docs" / "examples" / "two_link.toml").read_text()


def test_api_page_lists_every_public_name():
    page = (ROOT / "docs" / "api.md").read_text(encoding="utf-8")
    listed = {re.match(r"[A-Za-z_]\w*", span).group() for span in INLINE_CODE.findall(page)
              if re.match(r"[A-Za-z_]\w*", span)}
    missing = sorted(set(derive.__all__) - listed)
    assert not missing, f"docs/api.md does not document: {missing}"


def test_generated_code_page_has_the_quantities_markers_once():
    page = (ROOT / "docs" / "generated-code.md").read_text(encoding="utf-8")
    begin, end = "<!-- quantities:begin -->", "<!-- quantities:end -->"
    assert page.count(begin) == 1 and page.count(end) == 1 and page.index(begin) < page.index(end)


def test_license_is_bsd_3_clause():
    text = (ROOT / "LICENSE").read_text()
    assert text.startswith("BSD 3-Clause License\n")
    assert "Copyright (c) 2026, the derive authors" in text
    for clause in ("Redistributions of source code must retain the above copyright notice",
                   "Redistributions in binary form must reproduce the above copyright notice",
                   "Neither the name of the copyright holder nor the names of its",
                   'THIS SOFTWARE IS PROVIDED BY THE COPYRIGHT HOLDERS AND CONTRIBUTORS "AS IS"'):
        assert clause in text, f"LICENSE lacks: {clause}"
    project = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]
    assert project["license"] == "BSD-3-Clause" and project["license-files"] == ["LICENSE"]
