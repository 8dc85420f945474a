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
        head = subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=cwd, capture_output=True, text=True,
                              timeout=10, check=True).stdout.strip()
        dirty = subprocess.run(["git", "status", "--porcelain", "--untracked-files=no"], cwd=cwd,
                               capture_output=True, text=True, timeout=10, check=True).stdout.strip()
    except (OSError, subprocess.SubprocessError):
        return None
    return (head + ("+changes" if dirty else "")) if head else None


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
