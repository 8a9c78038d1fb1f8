"""The prose of the thesis diff (notes, errata, remarks), kept as data next to the checks.

Every section module ``sections_X.py`` has a data file ``sections_X.toml`` beside it,
read with ``tomllib`` only (never evaluated), with three kinds of tables:

* ``[entry."<transcription id>"]``: what the diff says about that entry, in the fields
  ``note`` (a match: how it was proved, remarks), ``explanation`` (a mismatch: who is
  right and how we know; not checkable: why), ``consequence`` (a mismatch: what of the
  thesis still holds), and for errors in the text ``derived`` and ``difference``;
* ``[text.<name>]``: pieces of sentences that a check assembles itself (one per branch,
  per case), filled and passed on as a value;
* ``[shared]``: texts that several entries include.

Values the checks compute (a number found, an expression, a point) stay computed:
the text names them as placeholders ``${name}`` or ``${name:spec}`` (``spec`` as in
``format(value, spec)``), a ``[shared]`` text as ``${name}``, and ``$$`` is a literal
``$``.  Braces alone are text (the thesis writes ``T_{0,1}``).  Filling is strict: a
placeholder without a value, a value that no text of its entry names, or a stray ``$``
is an error naming the file, the table and the field, so that a typo in a data file
fails loudly instead of printing a wrong sentence.
"""

from __future__ import annotations

import re
import tomllib
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Iterable, Mapping

from derive.thesis.shared import per_run

HERE = Path(__file__).resolve().parent
ENTRY_FIELDS = ("note", "explanation", "consequence", "derived", "difference")
TABLES = ("shared", "entry", "text")

_NAME = r"[A-Za-z_][A-Za-z0-9_]*"
# one token: ${name}, ${name:spec}, $$, or a $ that starts none of them (an error)
_TOKEN = re.compile(r"\$(?:\{(?P<name>" + _NAME + r")(?::(?P<spec>[^{}$]*))?\}|(?P<dollar>\$)|)")


class ProseError(ValueError):
    """A data file of the thesis diff is malformed, or a text and its values do not fit."""


def placeholders(text: str, where: str = "text") -> list[tuple[str, str]]:
    """The (name, spec) of every placeholder in ``text``, in order (``spec`` "" when none)."""
    found = []
    for m in _TOKEN.finditer(text):
        if m.group("dollar"):
            continue
        if m.group("name") is None:
            raise ProseError(f"{where}: a '$' at character {m.start()} starts no ${{name}} (write $$ for $)")
        found.append((m.group("name"), m.group("spec") or ""))
    return found


def names_in(text: str, where: str = "text") -> set[str]:
    """The names of the placeholders of ``text`` (see :func:`placeholders`)."""
    return {name for name, _ in placeholders(text, where)}


def fill(text: str, values: Mapping[str, Any], where: str, shared: Mapping[str, str] | None = None) -> str:
    """``text`` with every placeholder replaced: a shared text by name, a value by format(value, spec).

    A placeholder that names neither a value nor a shared text is an error; so is a name
    that is both.  (Unused values are judged by the caller, who knows all the texts that
    may name them.)
    """
    shared = shared or {}
    placeholders(text, where)  # a stray $ is an error even where nothing is filled

    def one(m: re.Match) -> str:
        if m.group("dollar"):
            return "$"
        name, spec = m.group("name"), m.group("spec") or ""
        if name in values and name in shared:
            raise ProseError(f"{where}: ${{{name}}} is both a computed value and a shared text")
        if name in shared:
            if spec:
                raise ProseError(f"{where}: the shared text ${{{name}}} takes no format")
            return shared[name]
        if name not in values:
            raise ProseError(f"{where}: no value for ${{{name}}} (given: {sorted(values) or 'none'})")
        return format(values[name], spec)

    return _TOKEN.sub(one, text)


@dataclass(frozen=True)
class Prose:
    """The texts of one section module: shared texts, per-entry fields, assembled pieces."""

    path: Path
    shared: Mapping[str, str]
    entries: Mapping[str, Mapping[str, str]]
    texts: Mapping[str, Mapping[str, str]]

    def where(self, table: str, key: str, field: str = "") -> str:
        return f"{self.path.name}: [{table}.{key!r}]" + (f" {field}" if field else "")

    def entry(self, key: str, fields: Iterable[str], values: Mapping[str, Any]) -> dict[str, str]:
        """The fields of entry ``key`` that its table has, filled with ``values``.

        Every value must be named by some field of the entry (not only those filled now:
        a mismatch text and a match note may share values), and every placeholder of a
        filled field must have a value.
        """
        table = self.entries.get(key, {})
        named = set().union(*(names_in(t, self.where("entry", key, f)) for f, t in table.items()))
        unused = sorted(set(values) - named)
        if unused:
            raise ProseError(f"{self.where('entry', key)}: values {unused} are named by no field")
        return {f: fill(table[f], values, self.where("entry", key, f), self.shared) for f in fields if f in table}

    def text(self, name: str, key: str, **values: Any) -> str:
        """The piece ``key`` of ``[text.name]``, filled with ``values`` (each of which it must name)."""
        where = self.where("text", name, key)
        try:
            text = self.texts[name][key]
        except KeyError:
            raise ProseError(f"{where}: no such text") from None
        unused = sorted(set(values) - names_in(text, where))
        if unused:
            raise ProseError(f"{where}: values {unused} are not named in the text")
        return fill(text, values, where, self.shared)


def _strings(table: Any, where: str) -> dict[str, str]:
    """A table of texts: every value a string, else an error naming ``where``."""
    if not isinstance(table, dict):
        raise ProseError(f"{where}: expected a table of texts")
    for key, value in table.items():
        if not isinstance(value, str):
            raise ProseError(f"{where} {key}: expected a string, got {type(value).__name__}")
    return dict(table)


def read(path: Path) -> Prose:
    """Read and validate one data file (see the module docstring for its tables)."""
    path = Path(path)
    try:
        with path.open("rb") as handle:
            data = tomllib.load(handle)
    except (OSError, tomllib.TOMLDecodeError) as exc:
        raise ProseError(f"{path.name}: {exc}") from None
    unknown = sorted(set(data) - set(TABLES))
    if unknown:
        raise ProseError(f"{path.name}: unknown tables {unknown} (expected {list(TABLES)})")
    shared = _strings(data.get("shared", {}), f"{path.name}: [shared]")
    entries, texts = {}, {}
    for kind, out, fields in (("entry", entries, ENTRY_FIELDS), ("text", texts, None)):
        group = data.get(kind, {})
        if not isinstance(group, dict):
            raise ProseError(f"{path.name}: [{kind}] must hold tables")
        for key, table in group.items():
            out[key] = _strings(table, f"{path.name}: [{kind}.{key!r}]")
            wrong = sorted(set(out[key]) - set(fields)) if fields else []
            if wrong:
                raise ProseError(f"{path.name}: [{kind}.{key!r}] unknown fields {wrong} "
                                 f"(expected some of {list(fields)})")
    prose = Prose(path, shared, entries, texts)
    used: set[str] = set()
    for name, text in shared.items():
        if names_in(text, prose.where("shared", name)):
            raise ProseError(f"{prose.where('shared', name)}: a shared text has no placeholders")
    for kind, group in (("entry", entries), ("text", texts)):
        for key, table in group.items():
            for field, text in table.items():
                used |= names_in(text, prose.where(kind, key, field))
    idle = sorted(set(shared) - used)
    if idle:
        raise ProseError(f"{path.name}: shared texts {idle} are included nowhere")
    return prose


@per_run
def load(module: str) -> Prose:
    """The data file of a section module, by its name (``derive.thesis.sections_31`` or ``sections_31``)."""
    return read(HERE / f"{module.rsplit('.', 1)[-1]}.toml")


def unfilled(key: str, texts: Prose, values: Mapping[str, Any]) -> dict[str, set[str]]:
    """field → the placeholders of that field of entry ``key`` that are neither in ``values`` nor shared texts.

    Every field counts, also those the verdict does not use, so that a typo there is found before the
    check takes that path."""
    out = {}
    for field, text in texts.entries.get(key, {}).items():
        missing = names_in(text) - set(values) - set(texts.shared)
        if missing:
            out[field] = missing
    return out


__all__ = ["Prose", "ProseError", "ENTRY_FIELDS", "fill", "load", "names_in", "placeholders", "read", "unfilled"]
