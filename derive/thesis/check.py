"""The thesis diff: every transcribed formula compared with what the engine derives.

Each entry of ``transcription.toml`` has exactly one check, registered by id in
a section module (``sections_2``, ``sections_31``, ...).  A check returns a
:class:`Verdict`:

* ``match``: the printed formula equals ours (or the printed claim holds),
  proved exactly where a proof exists, with random points as a second opinion;
* ``mismatch``: it does not; ``difference`` is printed - derived (non-zero, with
  a point where it is non-zero) and ``explanation`` says who is right and how we
  know; ``consequence`` says what of the thesis still holds;
* ``not-checkable``: nothing to compare (prose, a naming convention, an ellipsis),
  with the reason in ``explanation``.

A check decides and computes; it writes no prose.  The words (a match's note, a
mismatch's explanation and consequence, the reason an entry is not checkable) are
data: the entry's table in the section module's ``sections_X.toml``
(:mod:`derive.thesis.prose`), filled by :func:`run` with the values the check put
in ``Verdict.values``.

A check that raises is a failure of the checker, not a finding about the thesis.
"""

from __future__ import annotations

import tomllib
from dataclasses import dataclass, field, replace
from importlib import import_module
from pathlib import Path
from typing import Any, Callable, Mapping

import sympy as sp

from derive.thesis import prose as prose_data
from derive.thesis.algebra import Comparison, NotationError, Quat, compare, evaluate
from derive.thesis.shared import one_run, per_run

DATA = Path(__file__).resolve().parent / "transcription.toml"
SECTION_MODULES = ("sections_2", "sections_23", "sections_31", "sections_314", "sections_32", "sections_33")
STATUSES = ("match", "mismatch", "not-checkable")
CATEGORIES = ("formula", "text")


@dataclass
class Verdict:
    """What a check found for one entry; ``run`` fills its texts from the entry's data table."""
    status: str
    derived: Any = None  # a notation value, or text (None: the entry's ``derived`` text, if any)
    difference: Any = None  # printed - derived (None: the entry's ``difference`` text, if any)
    explanation: str = ""  # filled by run() from the data file: the note, explanation or reason
    consequence: str = ""  # filled by run() from the data file
    method: str = ""  # exact | numeric | witness | model | none
    witness: dict = field(default_factory=dict)  # for a mismatch: a point where printed != derived
    # for a mismatch: "formula" (a printed formula or mathematical claim is wrong) or "text"
    # (the formulas are right; a cross-reference, a word or a name in the text is not)
    category: str = "formula"
    values: dict = field(default_factory=dict)  # computed values that the entry's texts name as ${name}

    def __post_init__(self):
        if self.status not in STATUSES:
            raise ValueError(f"unknown status {self.status!r}")
        if self.category not in CATEGORIES:
            raise ValueError(f"unknown category {self.category!r}")


Check = Callable[[dict], Verdict]


def load_entries(path: Path = DATA) -> list[dict]:
    """The transcribed entries of ``path`` (transcription.toml), in the thesis's order."""
    with Path(path).open("rb") as handle:
        return tomllib.load(handle)["entry"]


@per_run
def _entries_by_id() -> dict[str, dict]:
    """id -> transcribed entry (read once)."""
    return {e["id"]: e for e in load_entries()}


def entry_by_id(key: str) -> dict:
    """A transcribed entry by its id (for checks that compare one printed formula with another)."""
    return _entries_by_id()[key]


def registry() -> dict[str, Check]:
    """id -> check, over all section modules (an id registered twice is an error)."""
    out: dict[str, Check] = {}
    for name in SECTION_MODULES:
        module = import_module(f"{__package__}.{name}")
        for key, check in module.CHECKS.items():
            if key in out:
                raise ValueError(f"thesis check {key!r} registered twice ({name})")
            out[key] = check
    return out


def prose_by_id() -> dict[str, prose_data.Prose]:
    """id -> the data file that holds its texts: the file of the module that checks it.

    A table for an id that its module does not check (a typo, an entry moved to another
    section) is an error.
    """
    out: dict[str, prose_data.Prose] = {}
    for name in SECTION_MODULES:
        checks = import_module(f"{__package__}.{name}").CHECKS
        texts = prose_data.load(name)
        stray = sorted(set(texts.entries) - set(checks))
        if stray:
            raise prose_data.ProseError(f"{texts.path.name}: tables for ids that {name} does not check: {stray}")
        out.update(dict.fromkeys(texts.entries, texts))
    return out


# --- the printed value of an entry ---------------------------------------------------

def printed_value(entry: dict, env: Mapping | None = None, functions: Mapping | None = None):
    """The value of an expression / matrix / vector entry, or (lhs, rhs) of an equation."""
    where = f"transcription {entry['id']!r}"
    ev = lambda text: evaluate(text, env, functions, where)  # noqa: E731
    kind = entry["kind"]
    if kind == "expression":
        return ev(entry["text"])
    if kind == "matrix":
        M = assemble([[ev(x) for x in row] for row in entry["rows"]])
        if "times" in entry:
            M = M * sp.Matrix([ev(x) for x in entry["times"]])
        return M
    if kind == "vector":
        return sp.Matrix([ev(x) for x in entry["items"]])
    if kind == "equation":
        return ev(entry["lhs"]), ev(entry["rhs"])
    if kind == "table-row":
        return {name: ev(text) for name, text in entry["fields"].items()}
    raise NotationError(f"{where}: a {kind} entry has no formula value")


def assemble(rows: list[list]) -> sp.Matrix:
    """A matrix from printed cells that may be blocks: [[R, b], [0, 1]], [[m*I, 0], [0, J]].

    Each block row has the height of its matrix cells and each block column the
    width of its matrix cells; a scalar cell is 1x1, or s*I (0 as a zero block)
    where its row and column are wider.
    """
    def size(cell):
        return cell.shape if isinstance(cell, sp.MatrixBase) else None

    heights = [next((size(c)[0] for c in row if size(c)), 1) for row in rows]
    widths = [next((size(row[j])[1] for row in rows if size(row[j])), 1) for j in range(len(rows[0]))]
    out = []
    for h, row in zip(heights, rows):
        blocks = []
        for w, cell in zip(widths, row):
            if isinstance(cell, Quat):
                raise NotationError("a quaternion as a matrix cell")
            if isinstance(cell, sp.MatrixBase):
                if cell.shape != (h, w):
                    raise NotationError(f"a {cell.shape} block where {h}x{w} fits")
                blocks.append(sp.Matrix(cell))
            elif h == w:
                blocks.append(sp.eye(h) * cell)
            elif cell == 0:
                blocks.append(sp.zeros(h, w))
            else:
                raise NotationError(f"a scalar {cell} where a {h}x{w} block fits")
        out.append(sp.Matrix.hstack(*blocks))
    return sp.Matrix.vstack(*out)


# --- check builders --------------------------------------------------------------------

def verdict_of(cmp: Comparison, derived, values: Mapping | None = None) -> Verdict:
    """The verdict of a comparison; its texts come from the entry's table (see :func:`run`)."""
    values = dict(values or {})
    if cmp.equal:
        return Verdict("match", derived, method=cmp.method, values=values)
    return Verdict("mismatch", derived, cmp.difference_value, method=cmp.method, witness=dict(cmp.witness),
                   values=values)


def expect(derived: Callable[[], Any], env: Mapping | Callable[[], Mapping] | None = None,
           functions: Mapping | None = None, assume: Mapping | None = None) -> Check:
    """Check: the entry's printed value equals ``derived()`` (our engine's value)."""
    def check(entry: dict) -> Verdict:
        e = env() if callable(env) else env
        value = printed_value(entry, e, functions)
        if entry["kind"] == "equation":
            value = value[1]
        ours = derived()
        return verdict_of(compare(value, ours, assume=assume), ours)
    return check


def identity(env: Mapping | Callable[[], Mapping] | None = None, functions: Mapping | None = None,
             assume: Mapping | None = None) -> Check:
    """Check an equation entry as a claim: lhs and rhs, both evaluated in the notation, agree.

    ``derived`` is the left-hand side as the notation evaluates it, i.e. what the printed
    right-hand side should be; ``difference`` is printed rhs - lhs.
    """
    def check(entry: dict) -> Verdict:
        e = env() if callable(env) else env
        lhs, rhs = printed_value(entry, e, functions)
        return verdict_of(compare(rhs, lhs, assume=assume), lhs)
    return check


def claim(fn: Callable[[dict], Verdict]) -> Check:
    """A hand-written check (statements, definitions, numeric examples)."""
    return fn


def text_error() -> Check:
    """A mismatch in the text around correct formulas: a wrong cross-reference, word or name.

    What is right (``derived``), what differs, how we know and what follows are the entry's texts.
    """
    def check(entry: dict) -> Verdict:
        return Verdict("mismatch", method="claim", category="text")
    return check


def not_checkable() -> Check:
    """Nothing to compare; the reason is the entry's ``explanation``."""
    def check(entry: dict) -> Verdict:
        return Verdict("not-checkable", method="none")
    return check


# --- the texts of a verdict ------------------------------------------------------------

TEXT_OF_STATUS = {"match": "note", "mismatch": "explanation", "not-checkable": "explanation"}


def with_prose(key: str, verdict: Verdict, texts: prose_data.Prose | None) -> Verdict:
    """The verdict with its texts from the entry's table, filled with ``verdict.values``.

    A match takes ``note``, a mismatch ``explanation`` and ``consequence``, a not-checkable
    entry ``explanation``; ``derived`` and ``difference`` texts fill what the check left None.
    A mismatch or a not-checkable entry without an explanation is refused, and so is a
    check that wrote its own prose or a text that the check also computed.
    """
    where = texts.path.name if texts else "the data file of its section"
    if verdict.explanation or verdict.consequence:
        raise ValueError(f"thesis check {key!r} wrote its own prose; it belongs in {where}")
    main = TEXT_OF_STATUS[verdict.status]
    wanted = (main, "consequence", "derived", "difference") if verdict.status == "mismatch" else \
        (main, "derived", "difference")
    if texts is None:
        if verdict.values:
            raise prose_data.ProseError(f"thesis check {key!r} gives values {sorted(verdict.values)} "
                                        "but its entry has no texts")
        filled = {}
    else:
        filled = texts.entry(key, wanted, verdict.values)
    for name in ("derived", "difference"):
        if name in filled and getattr(verdict, name) is not None:
            raise prose_data.ProseError(f"{where}: [entry.{key!r}] {name} is also computed by the check")
    if verdict.status != "match" and not filled.get(main):
        raise AssertionError(f"a {verdict.status} needs an explanation; write one in {where} [entry.{key!r}]")
    return replace(verdict, explanation=filled.get(main, ""), consequence=filled.get("consequence", ""),
                   derived=filled.get("derived", verdict.derived),
                   difference=filled.get("difference", verdict.difference))


# --- running ---------------------------------------------------------------------------

@dataclass
class Result:
    """A transcribed entry and its verdict."""
    entry: dict
    verdict: Verdict


def run(entries: list[dict] | None = None, checks: Mapping[str, Check] | None = None,
        progress: Callable[[str], None] = lambda _: None,
        texts: Mapping[str, prose_data.Prose] | None = None) -> list[Result]:
    """Every entry's verdict, in transcription order, with its texts (see :func:`with_prose`)."""
    entries = load_entries() if entries is None else entries
    checks = registry() if checks is None else checks
    texts = prose_by_id() if texts is None else texts
    missing = [e["id"] for e in entries if e["id"] not in checks]
    if missing:
        raise KeyError(f"no thesis check registered for {missing}")
    unknown = sorted(set(checks) - {e["id"] for e in entries})
    if unknown:
        raise KeyError(f"thesis checks registered for ids not in the transcription: {unknown}")
    out = []
    with one_run():
        for entry in entries:
            progress(entry["id"])
            try:
                verdict = checks[entry["id"]](entry)
                if not isinstance(verdict, Verdict):
                    raise TypeError(f"returned {type(verdict).__name__}, not a Verdict")
                verdict = with_prose(entry["id"], verdict, texts.get(entry["id"]))
            except Exception as exc:  # a bug of the checker or of its data files, not of the thesis
                raise RuntimeError(f"thesis check {entry['id']!r} failed: {type(exc).__name__}: {exc}") from exc
            out.append(Result(entry, verdict))
    return out


__all__ = ["Verdict", "Result", "one_run", "per_run", "load_entries", "registry", "prose_by_id", "printed_value", "expect", "identity",
           "claim", "text_error", "not_checkable", "verdict_of", "with_prose", "run", "entry_by_id", "Quat",
           "compare"]
