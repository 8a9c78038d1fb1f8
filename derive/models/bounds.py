"""What a model file may be: its size, its kind of file, its ids, its inertias.

One place for the limits every reader (TOML, URDF) applies before and while
it reads, so that hostile input is refused with a message, not a hang: a
model file is read only if it is a regular file after following symlinks
(not a FIFO, device, socket or folder) of at most ``MAX_TOML_BYTES`` (TOML)
or ``MAX_FILE_BYTES`` (URDF); a model id must match ``ID_PATTERN``.  Numbers
are bounded where they are parsed (:mod:`derive.algebra.expr`).
"""

from __future__ import annotations

import os
import re
import stat
from itertools import combinations
from pathlib import Path

import sympy as sp

from derive.algebra.messages import ascii_letters
from derive.models.model import ModelError

MAX_FILE_BYTES = 4 * 1024 * 1024  # URDF files, which real robots fill with visual and collision data
# TOML model files: tomllib reads a few hundred kB/s of tiny items (a 4 MiB array of zeros takes
# half a minute), and a real model file is a few kB
MAX_TOML_BYTES = 1024 * 1024
MAX_DOF = 64
MAX_ID = 48
MAX_NAMES = 1000  # parameters, and named values: far beyond any robot's
# model ids and function prefixes: C, Octave and Python identifiers, short enough for every
# generated name (prefix + "_" + quantity) to stay within the 63 significant characters of C99
ID_PATTERN = re.compile(r"[A-Za-z_][A-Za-z0-9_]{0,%d}" % (MAX_ID - 1))
ID_FALLBACK = "robot"

def is_identifier(text) -> bool:
    """Whether ``text`` may be a model id or function prefix as it is."""
    return isinstance(text, str) and ID_PATTERN.fullmatch(text) is not None


def identifier_from(name: str) -> str:
    """A model id made from any text (a URDF robot name), deterministically.

    Letters lose their accents (``Müller`` -> ``Muller``), every run of other
    characters becomes one ``_``, ``_`` at both ends is dropped, a leading digit
    gets ``robot_`` in front, and the result is cut to ``MAX_ID`` characters;
    if nothing is left, ``ID_FALLBACK``.  A name that already is an id is kept.
    """
    if is_identifier(name):
        return name
    letters = ascii_letters(name[:4 * MAX_ID])
    text = re.sub(r"[^A-Za-z0-9]+", "_", letters).strip("_")
    if text[:1].isdigit():
        text = f"{ID_FALLBACK}_{text}"
    return text[:MAX_ID].rstrip("_") or ID_FALLBACK


def read_model_file(path: str | Path, limit: int | None = None) -> bytes:
    """The bytes of a model file, refusing anything that could block or exhaust memory.

    Only a regular file (after following symlinks) of at most ``limit`` bytes
    (default ``MAX_FILE_BYTES``) is read: the path is checked with ``stat``,
    opened without blocking (a FIFO swapped in meanwhile cannot hang the open),
    checked again on the open descriptor, and at most ``limit + 1`` bytes are
    read, so a file that grows meanwhile is refused too.  Errors are
    :class:`ModelError` naming the file.
    """
    limit = MAX_FILE_BYTES if limit is None else limit
    name = str(path)

    def refuse(message: str):
        raise ModelError(name, "", message)

    def check(info: os.stat_result):
        if not stat.S_ISREG(info.st_mode):
            refuse(f"not a regular file ({_file_kind(info.st_mode)}); expected a model file")
        if info.st_size > limit:
            refuse(f"file is {info.st_size} bytes, over the {limit}-byte limit")

    try:
        check(os.stat(path))
        fd = os.open(path, os.O_RDONLY | os.O_NONBLOCK | os.O_NOCTTY | os.O_CLOEXEC)
    except (OSError, ValueError) as exc:  # ValueError: a NUL byte in the path
        refuse(f"cannot read file: {getattr(exc, 'strerror', None) or exc}")
    try:
        check(os.fstat(fd))
        chunks, size = [], 0
        while size <= limit:
            chunk = os.read(fd, limit + 1 - size)
            if not chunk:
                break
            chunks.append(chunk)
            size += len(chunk)
    except OSError as exc:
        refuse(f"cannot read file: {exc.strerror or exc}")
    finally:
        os.close(fd)
    if size > limit:
        refuse(f"file grew over the {limit}-byte limit while being read")
    return b"".join(chunks)


def _file_kind(mode: int) -> str:
    for test, kind in ((stat.S_ISDIR, "a folder"), (stat.S_ISFIFO, "a FIFO"), (stat.S_ISCHR, "a character device"),
                       (stat.S_ISBLK, "a block device"), (stat.S_ISSOCK, "a socket")):
        if test(mode):
            return kind
    return "not a plain file"


def positive_semidefinite(A: sp.Matrix) -> bool:
    """Exact test: every principal minor of the symmetric matrix is non-negative."""
    n = A.rows
    for size in range(1, n + 1):
        for rows in combinations(range(n), size):
            minor = A.extract(list(rows), list(rows)).det()
            negative = minor.is_negative
            if negative is None:  # an exact number SymPy cannot sign symbolically
                negative = bool(minor.evalf(50) < 0)
            if negative:
                return False
    return True


def positive_semidefinite_numeric(A: sp.Matrix, digits: int = 40) -> bool:
    """The same test on the entries rounded to ``digits`` significant digits, with a tolerance of
    10^(5 − digits) times the matrix's scale per factor of a minor: for matrices whose exact
    entries are large algebraic numbers (bodies merged through rotations), whose exact minors
    cost minutes."""
    n = A.rows
    B = [[sp.Float(sp.N(A[i, k], digits), digits) for k in range(n)] for i in range(n)]
    scale = max([abs(x) for row in B for x in row] + [sp.Float(1e-300)])
    tolerance = sp.Float(10) ** (5 - digits)
    for size in range(1, n + 1):
        for rows in combinations(range(n), size):
            minor = sp.Matrix([[B[i][k] for k in rows] for i in rows]).det(method="berkowitz")
            if minor < -tolerance * scale ** size:
                return False
    return True
