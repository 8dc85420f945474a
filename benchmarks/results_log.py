"""Where the benchmark scripts write their logs: benchmarks/results/<benchmark>_<date>.log.

Each script adds ``--log PATH`` / ``--no-log`` with :func:`add_arguments` and runs its
body inside :func:`tee`, which copies everything it prints to the log, after a header
(command line, UTC time, git commit, CPUs and load) so that a log says what produced it.
A rerun on the same day replaces that day's log: the newest run is the current one, and
older days' logs are pruned by hand when a newer one supersedes them.
"""

from __future__ import annotations

import argparse
import contextlib
import datetime
import os
import shlex
import sys
from pathlib import Path

from gaitopt.provenance import describe_commit, git_commit, machine

RESULTS = Path(__file__).resolve().parent / "results"


def default_path(benchmark: str, date: datetime.date | None = None) -> Path:
    """benchmarks/results/<benchmark>_<YYYY-MM-DD>.log (UTC date)."""
    date = date or datetime.datetime.now(datetime.timezone.utc).date()
    return RESULTS / f"{benchmark}_{date.isoformat()}.log"


def add_arguments(parser: argparse.ArgumentParser, benchmark: str) -> None:
    """--log / --no-log for a script whose log is named after ``benchmark``."""
    parser.add_argument(
        "--log",
        default=None,
        metavar="PATH",
        help=f"copy the output to PATH (default benchmarks/results/{benchmark}_<date>.log)",
    )
    parser.add_argument("--no-log", action="store_true", help="print only, write no log")


def header() -> str:
    now = datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d %H:%M UTC")
    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")
    cmd = " ".join(shlex.quote(a) for a in ["python", *sys.argv])
    return (
        f"# {cmd}\n# {now}, commit {describe_commit(git_commit())}, {machine()}, "
        f"1-min load average {load:.1f} at the start\n"
    )


class _Tee:
    def __init__(self, *streams):
        self.streams = streams

    def write(self, s):
        for st in self.streams:
            st.write(s)
        return len(s)

    def flush(self):
        for st in self.streams:
            st.flush()

    def isatty(self):
        return False


@contextlib.contextmanager
def tee(args: argparse.Namespace, benchmark: str):
    """Copy stdout to the benchmark's log while the block runs (nothing with --no-log)."""
    if getattr(args, "no_log", False):
        yield None
        return
    path = Path(args.log) if getattr(args, "log", None) else default_path(benchmark)
    path.parent.mkdir(parents=True, exist_ok=True)
    with open(path, "w", encoding="utf-8") as f:
        f.write(header())
        old = sys.stdout
        sys.stdout = _Tee(old, f)
        try:
            yield path
        finally:
            sys.stdout.flush()
            sys.stdout = old
    print(f"log: {path}")
