"""Progress of a library build: a tqdm bar, or one line per finished cell."""

from __future__ import annotations

import sys
from typing import Mapping

from tqdm import tqdm

__all__ = ["Progress"]


class Progress:
    """A progress bar on a terminal (or with ``mode`` True), else one line per finished cell."""

    def __init__(self, total: int, mode: bool | None):
        self.total, self.n, self.ok = total, 0, 0
        self._bar = None
        tty = sys.stderr.isatty()
        self._lines = (mode is None and not tty) or mode is False
        if total and ((mode is None and tty) or mode is True):
            self._bar = tqdm(total=total, unit="cell", file=sys.stderr, dynamic_ncols=True)

    def update(self, s: Mapping) -> None:
        self.n += 1
        self.ok += s.get("status") == "ok"
        line = (
            f"[{self.n}/{self.total}] {s['name']} {s.get('status'):<6} {str(s.get('start', '')):<28} "
            f"it {s.get('iterations', 0):>4} {s.get('solve_time', 0.0):6.1f} s"
            + (f"  ({s.get('reason')})" if s.get("status") != "ok" else "")
        )
        if self._bar is not None:
            self._bar.set_postfix(ok=self.ok, failed=self.n - self.ok, refresh=False)
            self._bar.update(1)
        elif self._lines:
            print(line, flush=True)

    def close(self) -> None:
        if self._bar is not None:
            self._bar.close()
