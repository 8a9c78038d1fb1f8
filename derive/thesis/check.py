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

A check that raises is a failure of the checker, not a finding about the thesis.
"""

from __future__ import annotations

import tomllib
from dataclasses import dataclass, field
import functools
from contextlib import contextmanager
from contextvars import ContextVar
from importlib import import_module
from pathlib import Path
from typing import Any, Callable, Mapping

import sympy as sp

from derive.thesis.algebra import Comparison, NotationError, Quat, compare, evaluate

DATA = Path(__file__).resolve().parent / "transcription.toml"
SECTION_MODULES = ("sections_2", "sections_23", "sections_31", "sections_314", "sections_32", "sections_33")
STATUSES = ("match", "mismatch", "not-checkable")
CATEGORIES = ("formula", "text")


@dataclass
class Verdict:
    status: str
    derived: Any = None  # a notation value, or text
    difference: Any = None
    explanation: str = ""
    consequence: str = ""
    method: str = ""  # exact | numeric | witness | model | none
    witness: dict = field(default_factory=dict)  # for a mismatch: a point where printed != derived
    # for a mismatch: "formula" (a printed formula or mathematical claim is wrong) or "text"
    # (the formulas are right; a cross-reference, a word or a name in the text is not)
    category: str = "formula"

    def __post_init__(self):
        if self.status not in STATUSES:
            raise ValueError(f"unknown status {self.status!r}")
        if self.category not in CATEGORIES:
            raise ValueError(f"unknown category {self.category!r}")


Check = Callable[[dict], Verdict]


def load_entries(path: Path = DATA) -> list[dict]:
    with Path(path).open("rb") as handle:
        return tomllib.load(handle)["entry"]


# --- what the checks of one run share ------------------------------------------------------

# The memo of the run in progress (None outside one): derivations the checks share, such as the
# PUMA's Ke, are made once per run and dropped with it; nothing persists between runs.
_RUN_MEMO: ContextVar[dict | None] = ContextVar("thesis_run_memo", default=None)


@contextmanager
def one_run():
    """Inside the block, every :func:`per_run` derivation is made once (a block inside another shares its memo)."""
    token = _RUN_MEMO.set({} if _RUN_MEMO.get() is None else _RUN_MEMO.get())
    try:
        yield
    finally:
        _RUN_MEMO.reset(token)


def per_run(derivation):
    """A derivation the checks share: made once inside :func:`one_run`, afresh outside it.

    Its arguments must be hashable; its result must not be mutated by a caller.
    """
    @functools.wraps(derivation)
    def shared(*args):
        memo = _RUN_MEMO.get()
        if memo is None:
            return derivation(*args)
        key = (derivation, args)
        if key not in memo:
            memo[key] = derivation(*args)
        return memo[key]
    return shared


@per_run
def _entries_by_id() -> dict[str, dict]:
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

def verdict_of(cmp: Comparison, derived, explanation: str = "", consequence: str = "",
               match_note: str = "") -> Verdict:
    if cmp.equal:
        return Verdict("match", derived, explanation=match_note, method=cmp.method)
    if not explanation:
        raise AssertionError("a mismatch needs an explanation; write one in the check")
    return Verdict("mismatch", derived, cmp.difference_value, explanation, consequence, cmp.method,
                   dict(cmp.witness))


def expect(derived: Callable[[], Any], env: Mapping | Callable[[], Mapping] | None = None,
           functions: Mapping | None = None, explanation: str = "", consequence: str = "",
           assume: Mapping | None = None, note: str = "") -> Check:
    """Check: the entry's printed value equals ``derived()`` (our engine's value)."""
    def check(entry: dict) -> Verdict:
        e = env() if callable(env) else env
        value = printed_value(entry, e, functions)
        if entry["kind"] == "equation":
            value = value[1]
        ours = derived()
        return verdict_of(compare(value, ours, assume=assume), ours, explanation, consequence, note)
    return check


def identity(env: Mapping | Callable[[], Mapping] | None = None, functions: Mapping | None = None,
             explanation: str = "", consequence: str = "", assume: Mapping | None = None,
             note: str = "") -> Check:
    """Check an equation entry as a claim: lhs and rhs, both evaluated in the notation, agree.

    ``derived`` is the left-hand side as the notation evaluates it, i.e. what the printed
    right-hand side should be; ``difference`` is printed rhs - lhs.
    """
    def check(entry: dict) -> Verdict:
        e = env() if callable(env) else env
        lhs, rhs = printed_value(entry, e, functions)
        return verdict_of(compare(rhs, lhs, assume=assume), lhs, explanation, consequence, note)
    return check


def claim(fn: Callable[[dict], Verdict]) -> Check:
    """A hand-written check (statements, definitions, numeric examples)."""
    return fn


def text_error(derived: str, difference: str, explanation: str, consequence: str) -> Check:
    """A mismatch in the text around correct formulas: a wrong cross-reference, word or name."""
    def check(entry: dict) -> Verdict:
        return Verdict("mismatch", derived, difference, explanation, consequence, "claim", category="text")
    return check


def not_checkable(reason: str) -> Check:
    def check(entry: dict) -> Verdict:
        return Verdict("not-checkable", explanation=reason, method="none")
    return check


# --- running ---------------------------------------------------------------------------

@dataclass
class Result:
    entry: dict
    verdict: Verdict


def run(entries: list[dict] | None = None, checks: Mapping[str, Check] | None = None,
        progress: Callable[[str], None] = lambda _: None) -> list[Result]:
    entries = load_entries() if entries is None else entries
    checks = registry() if checks is None else checks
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
            except Exception as exc:
                raise RuntimeError(f"thesis check {entry['id']!r} failed: {type(exc).__name__}: {exc}") from exc
            if not isinstance(verdict, Verdict):
                raise TypeError(f"thesis check {entry['id']!r} returned {type(verdict).__name__}")
            out.append(Result(entry, verdict))
    return out


__all__ = ["Verdict", "Result", "one_run", "per_run", "load_entries", "registry", "printed_value", "expect", "identity",
           "claim", "text_error", "not_checkable", "verdict_of", "run", "entry_by_id", "Quat", "compare"]
