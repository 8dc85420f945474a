"""The command grid of a library build: ``--vx`` / ``--vy`` specs and the cell names."""

from __future__ import annotations

import math

import numpy as np

__all__ = ["DEFAULT_VX", "DEFAULT_VY", "GridError", "parse_grid", "cell_name"]

DEFAULT_VX = "-1.0:1.0:0.1"
DEFAULT_VY = "-0.4:0.4:0.1"


class GridError(ValueError):
    """A malformed grid specification (one line)."""


def parse_grid(text: str, what: str = "grid", limit: float = 6.0) -> np.ndarray:
    """Grid values from ``"A:B:STEP"`` (inclusive, ascending), ``"V"`` or ``"V1,V2,..."``.

    Values are rounded to 1e-9 (so 0.1 steps are exact decimals) and ``-0.0`` becomes 0.
    Raises GridError for a bad spec (non-numeric, step <= 0, B < A, B - A not a multiple of
    STEP, |value| > limit, not strictly ascending, more than 1000 values).
    """
    s = str(text).strip()
    try:
        if ":" in s:
            parts = s.split(":")
            if len(parts) != 3:
                raise GridError(f"{what} {text!r}: expected START:STOP:STEP")
            a, b, step = (float(p) for p in parts)
            if not (math.isfinite(a) and math.isfinite(b) and math.isfinite(step)):
                raise GridError(f"{what} {text!r}: non-finite value")
            if step <= 0:
                raise GridError(f"{what} {text!r}: STEP must be > 0")
            if b < a:
                raise GridError(f"{what} {text!r}: STOP < START (the grid would be empty)")
            n = (b - a) / step
            if abs(n - round(n)) > 1e-6:
                raise GridError(f"{what} {text!r}: STOP - START is not a multiple of STEP")
            if round(n) + 1 > 1000:
                raise GridError(f"{what} {text!r}: more than 1000 values")
            values = a + step * np.arange(int(round(n)) + 1)
        else:
            values = np.array([float(p) for p in s.split(",") if p.strip() != ""])
    except ValueError as exc:
        if isinstance(exc, GridError):
            raise
        raise GridError(f"{what} {text!r}: not a number (expected START:STOP:STEP, V or V1,V2,...)") from None
    values = np.round(values, 9) + 0.0
    if values.size == 0:
        raise GridError(f"{what} {text!r}: empty grid")
    if not np.all(np.isfinite(values)) or np.any(np.abs(values) > limit):
        raise GridError(f"{what} {text!r}: values must be finite with |v| <= {limit:g} m/s")
    if np.any(np.diff(values) <= 0):
        raise GridError(f"{what} {text!r}: values must be strictly ascending")
    return values


def _fmt(v: float) -> str:
    s = f"{v:+.4f}".rstrip("0")
    head, _, tail = s.partition(".")
    return f"{head}.{tail:0<2}"


def cell_name(vx: float, vy: float) -> str:
    """Store file stem of a command, e.g. ``vx+0.30_vy+0.10``."""
    return f"vx{_fmt(vx + 0.0)}_vy{_fmt(vy + 0.0)}"
