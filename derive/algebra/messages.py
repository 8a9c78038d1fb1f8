"""User text inside messages: escaped and cut, so that a message is one readable line.

Names, paths and values in model files and on the command line come from
strangers: a joint name may hold a newline or a terminal escape sequence
(``\\x1b[2J`` clears the screen), a robot name may be a megabyte long.  Every
message that shows such text builds it with :func:`quoted` / :func:`shown`
(one value, quoted, at most ``LIMIT`` characters) or :func:`clipped` (the same
without quotes, for paths and field names), and :func:`one_line` is the last
guard on a whole message before it is printed.
"""

from __future__ import annotations

import unicodedata
from typing import Any

__all__ = ["LIMIT", "LINE_LIMIT", "ascii_letters", "clipped", "quoted", "shown", "one_line", "listing"]

LIMIT = 80  # characters of one piece of user text in a message
LINE_LIMIT = 1000  # characters of a whole message line
ELLIPSIS = "..."
_NAMED = {"\n": "\\n", "\r": "\\r", "\t": "\\t"}


def _escape(ch: str, backslash: bool) -> str:
    if ch == "\\":
        return "\\\\" if backslash else ch
    if ch.isprintable():  # letters of every script stay; controls, bidi marks, lone surrogates do not
        return ch
    if ch in _NAMED:
        return _NAMED[ch]
    code = ord(ch)
    return f"\\x{code:02x}" if code < 0x100 else f"\\u{code:04x}" if code < 0x10000 else f"\\U{code:08x}"


def _cut(text: str, limit: int, backslash: bool) -> str:
    """Escape ``text``; if the result is longer than ``limit``, cut it at a whole escape and add ``...``."""
    pieces, length = [], 0
    for ch in text:  # stops early: a megabyte of text costs no more than ``limit`` characters
        pieces.append(_escape(ch, backslash))
        length += len(pieces[-1])
        if length > limit:
            while length > limit - len(ELLIPSIS):
                length -= len(pieces.pop())
            return "".join(pieces) + ELLIPSIS
    return "".join(pieces)


def clipped(text: Any, limit: int = LIMIT) -> str:
    """``text`` (any value, as ``str``) with non-printable characters and backslashes escaped
    as in a Python string literal, cut to at most ``limit`` characters with ``...``."""
    return _cut(str(text), limit, backslash=True)


def quoted(text: Any, limit: int = LIMIT) -> str:
    """``clipped(text)`` between quotes, as Python's repr quotes it (double quotes if the text
    holds a single quote but no double quote): one piece of user text inside a message."""
    text = str(text)
    quote = '"' if "'" in text and '"' not in text else "'"
    body = clipped(text, limit)
    return quote + (body.replace(quote, "\\" + quote) if quote in body else body) + quote


def shown(value: Any, limit: int = LIMIT) -> str:
    """A value read from a file, for a message: strings quoted, other values by their repr, cut."""
    if isinstance(value, str):
        return quoted(value, limit)
    try:
        text = repr(value)
    except (ValueError, RecursionError):  # repr of a huge int raises; so does a deeply nested list
        return f"<{type(value).__name__} too large to show>"
    return clipped(text, limit)


def listing(names, limit: int = 10, quote: bool = False) -> str:
    """At most ``limit`` names, each escaped and cut (and quoted), then how many more there are."""
    names = list(names)
    text = ", ".join((quoted if quote else clipped)(n, 40) for n in names[:limit])
    return text + (f", ... ({len(names) - limit} more)" if len(names) > limit else "")


def one_line(message: str, limit: int = LINE_LIMIT) -> str:
    """The last guard before printing: no control characters (backslashes are left as they
    are, since the pieces were escaped already) and at most ``limit`` characters."""
    return _cut(message, limit, backslash=False)


# letters NFKD does not decompose into a base letter and marks
_LETTERS = {"ß": "ss", "æ": "ae", "Æ": "AE", "ø": "o", "Ø": "O", "œ": "oe", "Œ": "OE", "ł": "l", "Ł": "L",
            "đ": "d", "Đ": "D", "þ": "th", "Þ": "Th", "ı": "i"}


def ascii_letters(text: str) -> str:
    """``text`` with accents dropped and the common ligatures spelt out (``Straße`` -> ``Strasse``);
    what is still not ASCII is left for the caller's rule (ids and code names replace it)."""
    return "".join(_LETTERS.get(c, c) for c in unicodedata.normalize("NFKD", text)
                   if not unicodedata.combining(c))
