"""One writer per output: an advisory lock file naming its holder (pid, host, command, start).

A long command (a training run, a sweep, a benchmark, a library build) holds
``output_lock(path)`` for as long as it writes ``path``.  The lock is an ``flock`` on
``<path>/.lock`` (a folder) or ``<path>.lock`` (a file): the kernel drops it when the holder
dies, however it dies (SIGKILL included), so a lock file left by a dead process is stale and
is taken over with a message naming the dead holder.  A second command that finds the lock
held is refused with :class:`LockError`, whose one-line message names the holder.

A child process that must keep the lock alive after its parent exits (a sweep's training)
inherits the descriptor: ``subprocess.Popen(..., pass_fds=(lock.fileno(),))``.
"""

from __future__ import annotations

import fcntl
import json
import os
import socket
import sys
import time
from contextlib import contextmanager
from pathlib import Path
from typing import IO, Callable, Iterator

__all__ = ["LOCK_NAME", "LockError", "lock_file_of", "holder", "is_locked", "output_lock"]

#: The lock file inside a locked folder.
LOCK_NAME = ".lock"


class LockError(RuntimeError):
    """The output is held by another live command (one-line message naming the holder)."""


def lock_file_of(path: str | os.PathLike) -> Path:
    """``<path>/.lock`` for a folder (existing, or named with a trailing slash), else ``<path>.lock``."""
    s = os.fspath(path)
    p = Path(s)
    if p.is_dir() or s.endswith(os.sep):
        return p / LOCK_NAME
    return p.with_name(p.name + ".lock")


def holder(lock_file: str | os.PathLike) -> dict | None:
    """The holder recorded in a lock file (``pid``, ``host``, ``command``, ``since``), or None."""
    try:
        info = json.loads(Path(lock_file).read_text())
    except (OSError, ValueError):
        return None
    return info if isinstance(info, dict) else None


def _describe(info: dict | None) -> str:
    if not info:
        return "another process"
    since = info.get("since")
    when = time.strftime("%Y-%m-%d %H:%M:%S", time.localtime(since)) if isinstance(since, (int, float)) else "?"
    return f"pid {info.get('pid', '?')} on {info.get('host', '?')} ({info.get('command', '?')}, since {when})"


def is_locked(path: str | os.PathLike) -> bool:
    """True if a live process holds the lock of ``path`` now (probes without keeping it)."""
    lf = lock_file_of(path)
    if not lf.exists():
        return False
    with open(lf, "a") as fh:
        try:
            fcntl.flock(fh, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            return True
        fcntl.flock(fh, fcntl.LOCK_UN)
    return False


@contextmanager
def output_lock(
    path: str | os.PathLike, what: str = "output", *, on_stale: Callable[[str], None] | None = None
) -> Iterator[IO[str]]:
    """Hold the lock of ``path`` (a folder or a file, whose parent must exist) for the block.

    Args:
        path: the output folder or file the caller writes.
        what: how the refusal names the output ("training run", "benchmark folder", ...).
        on_stale: called with a one-line message when a stale lock (its holder is dead) is
            taken over; default: print it to stderr.
    Yields:
        The open lock file (its ``fileno()`` may be passed to a child that must hold it).
    Raises:
        LockError: another live process holds the lock.
    """
    lf = lock_file_of(path)
    fh = open(lf, "a+")
    try:
        try:
            fcntl.flock(fh, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            raise LockError(
                f"{what} {os.fspath(path)} is in use by {_describe(holder(lf))}; "
                "wait for it to end or choose another output"
            ) from None
        old = holder(lf)
        if old and old.get("pid") != os.getpid():
            msg = (
                f"taking over the stale lock of {os.fspath(path)} left by {_describe(old)}, which is no longer running"
            )
            (on_stale or (lambda m: print(m, file=sys.stderr)))(msg)
        info = {
            "pid": os.getpid(),
            "host": socket.gethostname(),
            "command": " ".join([Path(sys.argv[0]).name, *sys.argv[1:]])[:300],
            "since": time.time(),
        }
        fh.seek(0)
        fh.truncate()
        fh.write(json.dumps(info) + "\n")
        fh.flush()
        yield fh
        fh.seek(0)
        fh.truncate()  # a clean release leaves an empty lock file: nothing stale to report
        fh.flush()
    finally:
        fh.close()
