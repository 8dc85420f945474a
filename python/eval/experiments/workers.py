"""Worker processes that die with the process that started them.

A benchmark killed with SIGKILL cannot stop its pool: its workers (spawned interpreters,
~300 MB each) would be reparented to init and live on, blocked on their task queue.  Every
worker of :func:`pool` runs :func:`die_with_parent` first: on Linux the kernel sends it
SIGKILL when its parent dies (``prctl(PR_SET_PDEATHSIG)``), and everywhere a daemon thread
polls ``os.getppid()`` and ends the worker once its parent is gone.  multiprocessing's
resource tracker needs nothing more: it exits when the last process holding its pipe (the
parent and the workers) is gone.

The kernel ties ``PR_SET_PDEATHSIG`` to the *thread* that started the worker: submit to the pool
from a thread that lives as long as the pool (``run_trials`` does, from the calling thread;
``ProcessPoolExecutor`` starts spawned workers from ``submit``).
"""

from __future__ import annotations

import os
import signal
import sys
import threading
import time

__all__ = ["die_with_parent", "pool"]

PR_SET_PDEATHSIG = 1  #: linux/prctl.h
POLL_S = 0.5  #: how often the watchdog thread looks for the parent


def _end() -> None:
    os.kill(os.getpid(), signal.SIGKILL)


def die_with_parent(parent: int, poll_s: float = POLL_S) -> None:
    """Make this process end when process ``parent`` (its parent, by pid) ends."""
    if sys.platform.startswith("linux"):
        try:
            import ctypes

            ctypes.CDLL(None, use_errno=True).prctl(PR_SET_PDEATHSIG, int(signal.SIGKILL), 0, 0, 0)
        except (OSError, AttributeError):
            pass  # the watchdog below still ends it
    if os.getppid() != parent:  # the parent died before the request was made
        _end()

    def watch() -> None:
        while True:
            time.sleep(poll_s)
            if os.getppid() != parent:
                _end()

    threading.Thread(target=watch, name="die-with-parent", daemon=True).start()


def _init(parent: int, env: dict) -> None:
    for k, v in env.items():
        os.environ.setdefault(k, v)
    die_with_parent(parent)


def pool(jobs: int, env: dict | None = None):
    """A ``ProcessPoolExecutor`` of ``jobs`` spawned workers that die with this process;
    ``env``: environment variables each worker sets (unless already set) before its work."""
    import multiprocessing as mp
    from concurrent.futures import ProcessPoolExecutor

    return ProcessPoolExecutor(
        max_workers=jobs, mp_context=mp.get_context("spawn"), initializer=_init, initargs=(os.getpid(), dict(env or {}))
    )
