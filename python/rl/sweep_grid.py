"""The grid of a sweep (:mod:`rl.sweep`): its points (a seed and swept reward weights), their
run names, and the parsing of ``--weight TERM=V1,V2,...``.

The grid is the product of the seeds and the values of every swept term, seeds outermost;
a point's name (``seed1_imitation_joints=2.5``) spells each value exactly
(:func:`format_value`), so that distinct values train in distinct run folders.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass

__all__ = ["SweepError", "Point", "format_value", "parse_weight_spec", "expand_grid"]


class SweepError(ValueError):
    """Bad sweep input (one-line message for the CLI, exit status 2)."""


@dataclass(frozen=True)
class Point:
    """One grid point: a seed and the swept reward weights (term, value) in command-line order."""

    seed: int
    weights: tuple[tuple[str, float], ...] = ()

    @property
    def name(self) -> str:
        """Deterministic run name, e.g. ``seed1_imitation_joints=2.5``."""
        return "_".join([f"seed{self.seed}", *(f"{t}={format_value(v)}" for t, v in self.weights)])


def format_value(v: float) -> str:
    """Shortest exact spelling of a weight: 3.0 -> "3", 2.5 -> "2.5", 1e-05 -> "1e-05"."""
    s = repr(float(v))
    return s[:-2] if s.endswith(".0") else s


def parse_weight_spec(spec: str) -> tuple[str, tuple[float, ...]]:
    """``"imitation_joints=1,2.5"`` -> ("imitation_joints", (1.0, 2.5)); SweepError if malformed
    or not a reward term (rl.train.parse_weights / rl.config.check_terms)."""
    from rl.train import parse_weights

    term, sep, values = spec.partition("=")
    items = [v.strip() for v in values.split(",")]
    if not sep or not term.strip() or not all(items):
        raise SweepError(f"--weight {spec!r}: expected TERM=V1,V2,...")
    out: list[float] = []
    for v in items:
        try:
            w = parse_weights([f"{term.strip()}={v}"])
        except ValueError as exc:
            msg = str(exc)
            raise SweepError(
                f"--weight {spec!r}: expected TERM=V1,V2,... (numbers)" if "expected TERM=NUMBER" in msg else msg
            ) from None
        value = next(iter(w.values()))
        if not math.isfinite(value):
            raise SweepError(f"--weight {spec!r}: {v} is not a finite number")
        out.append(value)
    return term.strip(), tuple(dict.fromkeys(out))


def expand_grid(seeds, weight_specs) -> list[Point]:
    """All (seed, weights) combinations: seeds outermost, then the terms in the order given;
    repeated seeds or values count once; a term given twice is a SweepError."""
    terms: list[tuple[str, tuple[float, ...]]] = [parse_weight_spec(s) for s in weight_specs or ()]
    names = [t for t, _ in terms]
    dup = sorted({t for t in names if names.count(t) > 1})
    if dup:
        raise SweepError(f"--weight {dup[0]} given more than once; list its values as {dup[0]}=V1,V2,...")
    seeds = list(dict.fromkeys(int(s) for s in seeds))
    return [
        Point(seed, tuple(zip(names, combo)))
        for seed in seeds
        for combo in itertools.product(*(vals for _, vals in terms))
    ]
