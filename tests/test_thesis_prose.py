"""The prose of the thesis diff as data: derive/thesis/sections_X.toml beside each section module.

The filler (derive.thesis.prose) is tested on small texts written here; the shipped data
files against the transcription, the checks and one run of the diff: every entry table
names a transcribed entry checked by its own module, every verdict that needs words has
them, and every placeholder of every field of an entry is a value its check computed (also
in the fields of the path not taken, so that a typo there fails today, not on the day the
thesis transcription changes).
"""

from __future__ import annotations

import ast
import fnmatch
import tomllib
from importlib import import_module
from pathlib import Path

import pytest

from derive.thesis import check, prose
from derive.thesis.prose import ProseError

ROOT = Path(__file__).resolve().parents[1]
THESIS = ROOT / "derive" / "thesis"
IDS = [e["id"] for e in check.load_entries()]


def write(tmp_path: Path, text: str) -> Path:
    path = tmp_path / "sections_x.toml"
    path.write_text(text, encoding="utf-8")
    return path


# --- the filler --------------------------------------------------------------------------

def test_fill_substitutes_values_specs_shared_texts_and_dollars():
    text = "theta1 = ${theta:.4f} rad, ${count} of ${total}; ${why} Costs $$5; T_{0,1} and e^{S q} stay."
    out = prose.fill(text, {"theta": 0.95687, "count": 3, "total": 16}, "t", {"why": "Because."})
    assert out == "theta1 = 0.9569 rad, 3 of 16; Because. Costs $5; T_{0,1} and e^{S q} stay."


@pytest.mark.parametrize("text, values, message", [
    ("at ${theta1_printd}", {"theta1_printed": 1}, "no value for"),
    ("a $5 bill", {}, "starts no"),
    ("${x y}", {}, "starts no"),
    ("${why:.3f}", {}, "takes no format"),
    ("${why}", {"why": 1}, "both"),
])
def test_fill_refuses_what_it_cannot_fill(text, values, message):
    with pytest.raises(ProseError, match=message):
        prose.fill(text, values, "sections_x.toml: [entry.'e'] note", {"why": "Because."})


def test_entry_texts_refuse_a_value_that_no_field_names(tmp_path):
    texts = prose.read(write(tmp_path, '[entry.e]\nnote = "at ${a}"\nexplanation = "${a} and ${b}"\n'))
    assert texts.entry("e", ("note",), {"a": 1, "b": 2}) == {"note": "at 1"}  # b: named by the explanation
    with pytest.raises(ProseError, match=r"\['c'\] are named by no field"):
        texts.entry("e", ("note",), {"a": 1, "c": 3})
    with pytest.raises(ProseError, match="no value for"):
        texts.entry("e", ("explanation",), {"a": 1})


def test_assembled_pieces_are_strict_too(tmp_path):
    texts = prose.read(write(tmp_path, '[text.witness]\nbranch = "the ${sign} sign"\n'))
    assert texts.text("witness", "branch", sign="upper") == "the upper sign"
    with pytest.raises(ProseError, match="not named"):
        texts.text("witness", "branch", sign="upper", extra=1)
    with pytest.raises(ProseError, match="no such text"):
        texts.text("witness", "other")


@pytest.mark.parametrize("text, message", [
    ("[entry.e]\nnote = 1\n", "expected a string"),
    ("[entry.e]\nnotes = 'x'\n", "unknown fields"),
    ("[remarks]\nx = 'y'\n", "unknown tables"),
    ("[shared]\nwhy = 'because ${x}'\n[entry.e]\nnote = '${why}'\n", "no placeholders"),
    ("[shared]\nwhy = 'because'\n", "included nowhere"),
    ("[entry.e]\nnote = 'a $ b'\n", "starts no"),
    ("[entry.e]\nnote = 'unterminated\n", "sections_x.toml"),
])
def test_a_malformed_data_file_is_refused_by_name(tmp_path, text, message):
    with pytest.raises(ProseError, match=message):
        prose.read(write(tmp_path, text))


def test_data_files_are_read_with_tomllib_not_evaluated():
    tree = ast.parse((THESIS / "prose.py").read_text(encoding="utf-8"))
    called = {n.func.id for n in ast.walk(tree) if isinstance(n, ast.Call) and isinstance(n.func, ast.Name)}
    assert not called & {"eval", "exec", "compile", "__import__"}
    assert "tomllib" in {a.name for n in ast.walk(tree) if isinstance(n, ast.Import) for a in n.names}


# --- the shipped data files ---------------------------------------------------------------

def test_every_section_module_has_its_data_file_and_every_data_file_a_module():
    data = {p.stem for p in THESIS.glob("sections_*.toml")}
    modules = {p.stem for p in THESIS.glob("sections_*.py")}
    assert data == modules == set(check.SECTION_MODULES)


@pytest.mark.parametrize("module", check.SECTION_MODULES)
def test_entry_tables_name_transcribed_entries_that_their_module_checks(module):
    texts = prose.load(module)
    checks = import_module(f"derive.thesis.{module}").CHECKS
    assert set(texts.entries) <= set(IDS), sorted(set(texts.entries) - set(IDS))
    assert set(texts.entries) <= set(checks), sorted(set(texts.entries) - set(checks))
    # the tables follow the transcription's order, so that the file reads along the thesis
    assert list(texts.entries) == [i for i in IDS if i in texts.entries]


def test_a_typo_in_a_data_file_fails_the_run_naming_file_and_entry(tmp_path):
    key = IDS[0]
    texts = prose.read(write(tmp_path, f'[entry."{key}"]\nnote = "gives theta1 = ${{theta1_printd}} rad"\n'))
    checks = {key: lambda entry: check.Verdict("match", 0, method="exact", values={"theta1_printed": 0.9569})}
    with pytest.raises(RuntimeError, match=r"failed: ProseError: sections_x.toml: \[entry.*theta1_printed"):
        check.run([check.entry_by_id(key)], checks, texts={key: texts})


def test_an_entry_table_in_the_wrong_file_is_refused(monkeypatch):
    wrong = prose.Prose(Path("sections_2.toml"), {}, {"Ke(1,3)": {"note": "x"}}, {})
    monkeypatch.setattr(prose, "load", lambda module: wrong)
    with pytest.raises(ProseError, match="does not check"):
        check.prose_by_id()


@pytest.mark.parametrize("module", [*check.SECTION_MODULES, "outputs"])
def test_every_assembled_piece_is_used_by_its_module(module):
    """A [text.name] key is a string literal of its module (dead data fails)."""
    texts = prose.load(module)
    tree = ast.parse((THESIS / f"{module}.py").read_text(encoding="utf-8"))
    literals = {n.value for n in ast.walk(tree) if isinstance(n, ast.Constant) and isinstance(n.value, str)}
    for name, table in texts.texts.items():
        assert name in literals, (module, name)
        for key in table:
            # a key chosen at run time is two literals joined: "formula" + "_difference"
            assert key in literals or any(key.endswith(p) and key[:-len(p)] in literals for p in literals if p), \
                (module, name, key)


def test_the_data_files_ship_with_the_package():
    """pyproject's package-data for derive.thesis covers every data file beside the modules."""
    data = tomllib.loads((ROOT / "pyproject.toml").read_text(encoding="utf-8"))
    patterns = data["tool"]["setuptools"]["package-data"]["derive.thesis"]
    files = [p.relative_to(THESIS).as_posix() for p in THESIS.rglob("*")
             if p.is_file() and p.suffix in (".toml", ".md") and "__pycache__" not in p.parts]
    assert files
    for name in files:
        assert any(fnmatch.fnmatchcase(name, pattern) for pattern in patterns), name


# --- one run of the diff -------------------------------------------------------------------

def test_unfilled_placeholders_finds_a_typo_in_a_field_not_taken(tmp_path):
    texts = prose.read(write(tmp_path, '[entry.e]\nnote = "at ${theta1}"\n'
                                       'explanation = "gives ${theta1_printd} rad"\n'))
    assert prose.unfilled("e", texts, {"theta1": 1, "theta1_printed": 2}) == {
        "explanation": {"theta1_printd"}}
