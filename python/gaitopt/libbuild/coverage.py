"""The coverage report of a library build (text grid of solved / mirrored / failed cells)."""

from __future__ import annotations

from typing import Mapping, Sequence

__all__ = ["coverage_table"]


def coverage_table(gx: Sequence[float], gy: Sequence[float], status: Mapping) -> str:
    """Text grid: rows vy (descending), columns vx; ``#`` solved, ``m`` mirrored, ``x`` failed."""
    sym = {"ok": "#", "mirror": "m", "failed": "x"}
    head = "vy \\ vx " + "".join(f"{v:>6.2f}" for v in gx)
    lines = [head]
    for iy in reversed(range(len(gy))):
        lines.append(f"{gy[iy]:>+7.2f} " + "".join(f"{sym.get(status.get((ix, iy)), '.'):>6}" for ix in range(len(gx))))
    n = len(gx) * len(gy)
    ok = sum(1 for s in status.values() if s == "ok")
    mi = sum(1 for s in status.values() if s == "mirror")
    fa = sum(1 for s in status.values() if s == "failed")
    lines.append(
        f"coverage {ok + mi}/{n} ({100.0 * (ok + mi) / n:.0f}%): {ok} solved, {mi} mirrored, "
        f"{fa} failed, {n - ok - mi - fa} not attempted   (# solved, m mirrored, x failed)"
    )
    return "\n".join(lines)
