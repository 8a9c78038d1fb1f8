"""Output trees written safely: never into a user's folder, swapped in atomically.

Every tree we write (``generated/`` by ``make derive``, the ``--out`` folder of
``derive emit``) goes through :func:`write_tree`:

- the target is refused (:class:`OutputError`, nothing touched) when it is the
  current folder or a parent of it, the model file or a folder holding it, the
  package or a folder holding it, the repository root, a symbolic link, a file,
  or a folder with files that we did not write;
- a folder counts as ours when it holds the marker file :data:`MARKER`, which
  lists every file we wrote there, and nothing else has been added since;
- the new tree is written into a fresh sibling folder, then exchanged with the
  old one in one atomic step (``renameat2(RENAME_EXCHANGE)``); where the kernel
  or file system lacks it, two renames are used and the next run recovers from
  a death between them.  A process killed at any moment leaves the target as
  the old tree or the new one, complete; leftovers are cleared on the next run.
"""

from __future__ import annotations

import ctypes
import errno
import os
import tempfile
from pathlib import Path, PurePosixPath

MARKER = ".derive-tree"
_MARKER_HEADER = "# Written by derive; it replaces this folder only while it holds just these files.\n"
_AT_FDCWD = -100
_RENAME_NOREPLACE, _RENAME_EXCHANGE = 1, 2


class OutputError(ValueError):
    """An output folder we may not write or replace; the message says which and how to proceed."""


def _renameat2():
    try:
        fn = ctypes.CDLL(None, use_errno=True).renameat2
    except (AttributeError, OSError):
        return None
    fn.argtypes = [ctypes.c_int, ctypes.c_char_p, ctypes.c_int, ctypes.c_char_p, ctypes.c_uint]
    fn.restype = ctypes.c_int
    return fn


_RENAMEAT2 = _renameat2()


def _rename2(src: Path, dst: Path, flags: int) -> bool:
    """``renameat2(src, dst, flags)``; False where the kernel or file system does not offer it."""
    if _RENAMEAT2 is None:
        return False
    if _RENAMEAT2(_AT_FDCWD, os.fsencode(src), _AT_FDCWD, os.fsencode(dst), flags) == 0:
        return True
    err = ctypes.get_errno()
    if err in (errno.ENOSYS, errno.EINVAL, errno.ENOTSUP):
        return False
    raise OSError(err, os.strerror(err), str(dst))


def _within(path: Path, folder: Path) -> bool:
    return path == folder or folder in path.parents


def package_folder() -> Path:
    """The folder of the installed derive package (never written to)."""
    return Path(__file__).resolve().parent.parent  # derive/, above codegen/


def repository_root() -> Path | None:
    """The checkout this package runs from, if it runs from one (not from an installed wheel)."""
    top = package_folder().parent
    return top if (top / "pyproject.toml").is_file() and (top / "templates").is_dir() else None


def listed(folder: Path) -> set[str] | None:
    """The files the marker of ``folder`` says we wrote, or None where there is no marker."""
    marker = folder / MARKER
    if not marker.is_file() or marker.is_symlink():
        return None
    lines = marker.read_text(encoding="utf-8", errors="replace").splitlines()
    return {line for line in lines if line and not line.startswith("#")}


def _present(folder: Path) -> list[str]:
    """Every file and link below ``folder`` (folders themselves are not listed), sorted."""
    out = []
    for dirpath, dirnames, filenames in os.walk(folder):
        rel = Path(dirpath).relative_to(folder)
        for name in filenames + [d for d in dirnames if (Path(dirpath) / d).is_symlink()]:
            out.append((rel / name).as_posix())
    return sorted(out)


def check_target(out: Path, protected: tuple[Path, ...] = ()) -> Path:
    """``out`` made absolute if we may replace it; else :class:`OutputError`.

    ``protected`` are further paths that must survive (the model file of ``derive emit``).
    """
    out = Path(os.path.abspath(out))
    shown = str(out)
    if out.is_symlink():
        raise OutputError(f"{shown}: is a symbolic link; give the folder it points to, or a new folder")
    real = out.resolve()
    cwd = Path.cwd().resolve()
    if _within(cwd, real):
        raise OutputError(f"{shown}: is the current folder or a parent of it; give a new folder inside it")
    if _within(real, package_folder()):
        raise OutputError(f"{shown}: is inside the derive package; give a folder outside it")
    guarded = [(package_folder(), "the derive package")]
    root = repository_root()
    if root is not None:
        guarded.append((root, "the derive repository root"))
    guarded += [(Path(p).resolve(), f"'{p}'") for p in protected]
    for path, what in guarded:
        if _within(path, real):
            raise OutputError(f"{shown}: would replace {what}; give a new folder")
    if out.exists() and not out.is_dir():
        raise OutputError(f"{shown}: exists and is not a folder; give a new folder")
    if out.is_dir():
        present = _present(out)
        ours = listed(out)
        foreign = [f for f in present if f != MARKER and (ours is None or f not in ours)]
        if foreign:
            sample = ", ".join(repr(f) for f in foreign[:3]) + (", ..." if len(foreign) > 3 else "")
            raise OutputError(f"{shown}: holds files derive did not write ({sample}); give a new or empty "
                              f"folder, or move those files away first")
    return out


def _leftovers(out: Path) -> list[Path]:
    parent = out.parent
    if not parent.is_dir():
        return []
    return sorted(p for p in parent.iterdir()
                  if p.name.startswith((f".{out.name}.new-", f".{out.name}.old-")) and p.is_dir()
                  and not p.is_symlink())


def _remove_tree(folder: Path) -> None:
    """Remove a tree of ours, its marker last: a removal cut short still leaves it recognisably ours."""
    for dirpath, dirnames, filenames in os.walk(folder, topdown=False):
        here = Path(dirpath)
        for name in filenames:
            if not (here == folder and name == MARKER):
                os.unlink(here / name)
        for name in dirnames:
            (here / name).unlink() if (here / name).is_symlink() else os.rmdir(here / name)
    if (folder / MARKER).exists():
        os.unlink(folder / MARKER)
    os.rmdir(folder)


def recover(out: Path) -> None:
    """Clear what a killed run left beside ``out``: staging folders, and an old tree whose swap was cut short."""
    for p in _leftovers(out):
        if listed(p) is None and any(p.iterdir()):
            continue  # not ours: leave it
        if p.name.startswith(f".{out.name}.old-") and not out.exists() and listed(p) is not None:
            os.rename(p, out)  # died between the two renames of the fallback: the old tree goes back
            continue
        _remove_tree(p)


def _safe_relative(rel: str) -> PurePosixPath:
    path = PurePosixPath(rel)
    if path.is_absolute() or not path.parts or any(part in ("", ".", "..") for part in path.parts) \
            or path.as_posix() == MARKER:
        raise ValueError(f"not a relative file path inside the output tree: {rel!r}")
    return path


def _write_file(path: Path, content: str | bytes) -> None:
    data = content if isinstance(content, bytes) else content.encode("utf-8")
    with open(path, "wb") as fh:
        fh.write(data)
        fh.flush()
        os.fsync(fh.fileno())


def _fsync_folder(path: Path) -> None:
    fd = os.open(path, os.O_RDONLY | os.O_DIRECTORY)
    try:
        os.fsync(fd)
    finally:
        os.close(fd)


def write_tree(files: dict[str, str | bytes], out: Path, protected: tuple[Path, ...] = ()) -> Path:
    """Replace ``out`` by exactly ``files`` (relative path -> text or bytes) and the marker.

    Refuses (:class:`OutputError`, nothing touched) where :func:`check_target` does.  On any
    failure, or when killed, ``out`` is the old tree or the new one, complete.
    """
    paths = {_safe_relative(rel): content for rel, content in files.items()}
    out = check_target(out, protected)
    out.parent.mkdir(parents=True, exist_ok=True)
    recover(out)
    out = check_target(out, protected)  # recovery may have put an old tree back
    staging = Path(tempfile.mkdtemp(prefix=f".{out.name}.new-", dir=out.parent))
    try:
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(staging, 0o777 & ~umask)  # mkdtemp makes 0700; the tree is for everyone
        # The marker comes first: a staging folder left by a killed run is recognisably ours.
        listing = sorted(p.as_posix() for p in paths)
        _write_file(staging / MARKER, _MARKER_HEADER + "".join(f"{p}\n" for p in listing))
        for rel, content in paths.items():
            target = staging.joinpath(*rel.parts)
            target.parent.mkdir(parents=True, exist_ok=True)
            _write_file(target, content)
        for folder in sorted({staging.joinpath(*rel.parts[:-1]) for rel in paths}, reverse=True):
            _fsync_folder(folder)
        if not out.exists():
            if not _rename2(staging, out, _RENAME_NOREPLACE):
                os.rename(staging, out)
        elif not _rename2(staging, out, _RENAME_EXCHANGE):
            # rename(2) replaces an empty folder: the old tree takes the place of a fresh, empty one
            old = Path(tempfile.mkdtemp(prefix=f".{out.name}.old-", dir=out.parent))
            os.rename(out, old)
            os.rename(staging, out)
            staging = old
        _fsync_folder(out.parent)
    finally:
        if staging.exists():
            _remove_tree(staging)
    return out


__all__ = ["MARKER", "OutputError", "check_target", "listed", "recover", "write_tree"]
