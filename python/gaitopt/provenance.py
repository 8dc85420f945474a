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
