"""Which commit produced a result: one helper for every log, report and benchmark file."""

from __future__ import annotations

import subprocess
from pathlib import Path

#: The checkout this package was imported from (python/gaitopt/ -> the repository root).
REPO_ROOT = Path(__file__).resolve().parents[2]


def git_commit(root: str | Path | None = None) -> str | None:
    """Short hash of the checkout at ``root`` (default: this package's), with ``+changes``
    appended when tracked files differ from it; None outside a git checkout or without git."""
    cwd = Path(root) if root is not None else REPO_ROOT
    try:
        head = subprocess.run(
            ["git", "rev-parse", "--short", "HEAD"], cwd=cwd, capture_output=True, text=True, timeout=10, check=True
        ).stdout.strip()
        dirty = subprocess.run(
            ["git", "status", "--porcelain", "--untracked-files=no"],
            cwd=cwd,
            capture_output=True,
            text=True,
            timeout=10,
            check=True,
        ).stdout.strip()
    except (OSError, subprocess.SubprocessError):
        return None
    return (head + (DIRTY_SUFFIX if dirty else "")) if head else None


#: what :func:`git_commit` appends for a checkout whose tracked files differ from its commit
DIRTY_SUFFIX = "+changes"


def describe_commit(commit: str | None, quote: str = "") -> str:
    """How a log or report names the commit a result was produced on: only a commit that
    exists, with the words ``with uncommitted changes`` where :func:`git_commit` recorded
    ``<commit>+changes`` (results files keep that short form), e.g.
    ``"cdb1e2a with uncommitted changes"``; ``"not recorded"`` for None or an empty string.
    ``quote`` goes either side of the hash (a Markdown report: ``"`"``)."""
    if not commit:
        return "not recorded"
    if commit.endswith(DIRTY_SUFFIX):
        return f"{quote}{commit[: -len(DIRTY_SUFFIX)]}{quote} with uncommitted changes"
    return f"{quote}{commit}{quote}"


def machine() -> str:
    """The CPUs a result was measured on, e.g. ``"2 CPUs (AMD EPYC)"``: the model from
    /proc/cpuinfo where there is one, else ``platform.processor()``. Throughput on a shared
    host differs by model, so every timed result names it."""
    import os
    import platform

    model = ""
    try:
        with open("/proc/cpuinfo", encoding="utf-8", errors="replace") as f:
            for line in f:
                if line.lower().startswith("model name"):
                    model = line.split(":", 1)[1].strip()
                    break
    except OSError:
        pass
    model = model or platform.processor() or platform.machine()
    n = os.cpu_count() or 0
    return f"{n} CPUs ({model})" if model else f"{n} CPUs"
