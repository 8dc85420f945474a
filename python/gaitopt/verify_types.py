"""The result types of :mod:`gaitopt.verify`: tolerances, one check, the report of a gait.

Shared by the check functions of :mod:`gaitopt.verify` (physics) and
:mod:`gaitopt.verify_derived` (what is derived from the trajectories: collocation defects,
virtual constraints, the dense reference, the grid).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Sequence

import numpy as np

__all__ = ["Tolerances", "Check", "Report", "worst", "merge", "make_check", "optional_check"]


@dataclass(frozen=True)
class Tolerances:
    """Tolerances of :func:`verify_gait` (SI units; ``*_rtol`` relative to m g)."""

    dyn_rtol: float = 1e-5  # node inverse dynamics, x m g [N]
    mid_rtol: float = 2e-2  # mid-point inverse dynamics (discretisation error), x m g
    position: float = 1e-5  # m: stance drift, ground contact, touchdown, periodicity of q
    angle: float = 1e-5  # rad
    velocity: float = 1e-4  # m/s, rad/s: J v, periodicity of v, continuity
    impulse_rtol: float = 1e-5  # impact momentum residual, x m (1 m/s) [N s]
    limit: float = 1e-6  # rad, rad/s, and relative to the torque limits
    force: float = 1e-3  # N, N m: friction, normal force, CoP, yaw torque
    height: float = 1e-5  # m: swing sole height and clearance
    command: float = 1e-4  # m/s: average base velocity vs command
    # derived data (gaitopt.verify_derived; measured on the bundled library, 189 cells:
    # worst defect_q 2.3e-9 rad, defect_v 5.4e-8 rad/s, virtual constraints 2.3e-7 rad,
    # reference 5.2e-8 relative (float32 rounding only); a 0.01 rad edit of one joint at one node makes
    # defect_q 0.01, a +0.05 Bezier coefficient the virtual constraints >= 1e-2)
    defect_q: float = 1e-5  # rad: collocation defect of the joint positions between nodes
    defect_v: float = 1e-4  # rad/s: collocation defect of the joint velocities
    outputs: float = 1e-4  # rad: virtual-constraint (Bezier output) residual, / output_gain^2
    reference_rtol: float = 1e-5  # /reference vs rebuilt from the cell: |d| <= rtol (1 + |x|)


@dataclass
class Check:
    """One verification result."""

    name: str
    value: float
    tol: float
    unit: str = ""
    where: str = ""
    applicable: bool = True  # False: skipped (e.g. its option is absent); counts as passed

    @property
    def passed(self) -> bool:
        if not self.applicable:
            return True
        return bool(np.isfinite(self.value) and self.value <= self.tol)


@dataclass
class Report:
    """All checks of one gait."""

    checks: list[Check] = field(default_factory=list)
    source: str = ""

    @property
    def ok(self) -> bool:
        return all(c.passed for c in self.checks)

    def failed(self) -> list[str]:
        """Names of the failed checks."""
        return [c.name for c in self.checks if not c.passed]

    def __getitem__(self, name: str) -> Check:
        for c in self.checks:
            if c.name == name:
                return c
        raise KeyError(name)

    def names(self) -> list[str]:
        return [c.name for c in self.checks]

    def table(self) -> str:
        """Printable table: check, worst value, tolerance, unit, PASS/FAIL, where."""
        w = max([len(c.name) for c in self.checks] + [5])
        lines = [f"{'check':<{w}}  {'worst':>12}  {'tol':>10}  {'unit':<9} {'':4}  where", "-" * (w + 50)]
        for c in self.checks:
            flag = "n/a" if not c.applicable else ("PASS" if c.passed else "FAIL")
            value = f"{'-':>12}" if not c.applicable else f"{c.value:>12.4g}"
            lines.append(f"{c.name:<{w}}  {value}  {c.tol:>10.3g}  {c.unit:<9} {flag:4}  {c.where}")
        n_fail = len(self.failed())
        lines.append(
            f"{len(self.checks) - n_fail}/{len(self.checks)} checks passed"
            + (f"; FAILED: {', '.join(self.failed())}" if n_fail else "")
        )
        return "\n".join(lines)


def worst(values: np.ndarray, label: str) -> tuple[float, str]:
    """Max of a (N, ...) array and 'label node k' of where it occurs."""
    values = np.asarray(values, dtype=float)
    if values.size == 0:
        return -np.inf, ""
    flat = values.reshape(values.shape[0], -1).max(axis=1)
    k = int(np.argmax(flat))
    return float(flat[k]), f"{label} node {k}"


def merge(parts: Sequence[tuple[float, str]]) -> tuple[float, str]:
    best = max(parts, key=lambda p: p[0])
    return best


def make_check(name: str, parts: Sequence[tuple[float, str]], tol: float, unit: str, suffix: str = "") -> Check:
    value, where = merge(parts)
    return Check(name, value, tol, unit, where + suffix)


def optional_check(name: str, parts: Sequence[tuple[float, str]], tol: float, unit: str) -> Check:
    """A check of an option that may be absent (no parts: not applicable)."""
    if parts:
        return make_check(name, parts, tol, unit)
    return Check(name, float("nan"), tol, unit, "option absent", applicable=False)
