"""Atomic file writes: nothing half-written is ever left at the destination; and the check
every command runs on an output path BEFORE its work starts (:func:`check_output_path`)."""

from __future__ import annotations

import os
import shutil
import stat
import tempfile
from contextlib import contextmanager
from typing import Iterator

__all__ = [
    "atomic_path",
    "atomic_write_bytes",
    "atomic_write_text",
    "atomic_copy",
    "check_output_path",
    "check_output_dir",
    "OutputPathError",
]


class OutputPathError(ValueError):
    """An output path that cannot be written (one line naming the path and why)."""


def check_output_path(path: str | os.PathLike, what: str = "output", *, overwrite: bool = True) -> None:
    """Refuse, before any work, an output file that :func:`atomic_path` could not write.

    The one definition of the output-path rule of every command (``gaitopt solve -o``,
    ``gaitopt library -o``; the rl and eval CLIs may call it too): the path must name a file
    (not an existing directory, nor end with a slash, nor an existing non-regular file such as
    a device), its directory must exist and be writable (checked by creating and removing a
    temporary file there, the way :func:`atomic_path` writes, so read-only or virtual file
    systems such as ``/proc`` are caught even for root), and, with ``overwrite=False``, the
    name must be free.

    Raises:
        OutputPathError: with a one-line message ``<what> <path>: <why>``.
    """
    s = os.fspath(path)
    if not s:
        raise OutputPathError(f"{what}: empty path")
    if s.endswith(os.sep) or os.path.isdir(s):
        raise OutputPathError(f"{what} {s} is a directory; give a file name")
    if os.path.lexists(s):
        try:
            mode = os.stat(s).st_mode
        except OSError as e:
            raise OutputPathError(f"{what} {s}: {e.strerror or e}") from None
        if not stat.S_ISREG(mode):
            raise OutputPathError(f"{what} {s} exists and is not a regular file")
        if not overwrite:
            raise OutputPathError(f"{what} {s} exists; choose another name or remove it")
    directory = os.path.dirname(os.path.abspath(s))
    if not os.path.isdir(directory):
        what_is = "is not a directory" if os.path.exists(directory) else "does not exist"
        raise OutputPathError(f"{what} {s}: output directory {directory} {what_is}")
    _probe(directory, f"{what} {s}: output directory {directory}", os.path.basename(s))


def check_output_dir(path: str | os.PathLike, what: str = "output directory") -> None:
    """Refuse, before any work, an output folder that could not be written: an existing one
    must be a writable directory; a new one (created with its parents) needs its nearest
    existing ancestor to be a writable directory.

    Raises:
        OutputPathError: with a one-line message ``<what> <path>: <why>``.
    """
    s = os.fspath(path)
    if not s:
        raise OutputPathError(f"{what}: empty path")
    p = os.path.abspath(s)
    while not os.path.exists(p):
        parent = os.path.dirname(p)
        if parent == p:
            break
        p = parent
    if not os.path.isdir(p):
        raise OutputPathError(f"{what} {s}: {p} exists and is not a directory")
    _probe(p, f"{what} {s}: {p}" if p != os.path.abspath(s) else f"{what} {s}", "dir")


def _probe(directory: str, label: str, stem: str) -> None:
    """Create and remove a temporary file in ``directory``, the way :func:`atomic_path`
    writes (so read-only or virtual file systems such as ``/proc`` are caught even for root)."""
    try:
        fd, probe = tempfile.mkstemp(prefix="." + stem + ".", suffix=".probe.tmp", dir=directory)
    except OSError as e:
        raise OutputPathError(f"{label} is not writable ({e.strerror or type(e).__name__})") from None
    os.close(fd)
    try:
        os.remove(probe)
    except OSError:
        pass


@contextmanager
def atomic_path(path: str | os.PathLike) -> Iterator[str]:
    """Yield a temporary file path next to ``path``; if the block completes, the file
    replaces ``path`` (``os.replace``, atomic on POSIX), otherwise it is removed."""
    path = os.fspath(path)
    directory = os.path.dirname(os.path.abspath(path))
    fd, tmp = tempfile.mkstemp(prefix=os.path.basename(path) + ".", suffix=".tmp", dir=directory)
    os.close(fd)
    umask = os.umask(0)  # mkstemp makes 0600; give the result the usual 0666 & ~umask
    os.umask(umask)
    os.chmod(tmp, 0o666 & ~umask)
    try:
        yield tmp
        os.replace(tmp, path)
    finally:
        if os.path.exists(tmp):
            os.remove(tmp)


def atomic_write_bytes(path: str | os.PathLike, data: bytes) -> None:
    """Write ``data`` to ``path`` through :func:`atomic_path`, flushed to disk (``fsync``)
    before it replaces ``path``."""
    with atomic_path(path) as tmp, open(tmp, "wb") as f:
        f.write(data)
        f.flush()
        os.fsync(f.fileno())


def atomic_write_text(path: str | os.PathLike, text: str, encoding: str = "utf-8") -> None:
    """Write ``text`` to ``path`` through :func:`atomic_path` (encoded with ``encoding``, no
    newline translation: what ``text`` holds is what the file holds)."""
    atomic_write_bytes(path, text.encode(encoding))


def atomic_copy(src: str | os.PathLike, dst: str | os.PathLike) -> None:
    """Copy the file ``src`` to ``dst`` through :func:`atomic_path` (``dst`` gets the usual
    permissions, not those of ``src``); nothing to do when both name the same file."""
    if os.path.exists(dst) and os.path.samefile(src, dst):
        return
    with atomic_path(dst) as tmp:
        shutil.copyfile(src, tmp)
