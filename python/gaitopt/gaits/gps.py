"""The Gait Profile Score (GPS) of a walk against the normative human curves.

Baker et al. (2009), "The Gait Profile Score and Movement Analysis Profile", Gait & Posture
30(3):265-269.  For each kinematic variable ``i`` of the normative data and each side, the
**Gait Variable Score** is the RMS over the gait cycle of the difference between the
time-normalised curve of the walk and the normative mean curve::

    GVS_i = sqrt( (1/P) sum_p (x_i(p) - xbar_i(p))^2 )

and the **GPS** is the RMS of the GVSs::

    GPS = sqrt( (1/N) sum_i GVS_i^2 )

in degrees.  The minimal clinically important difference of the GPS is 1.6 deg (Baker,
McGinley, Schwartz, Thomason, Rodda, Graham (2012), "The minimal clinically important
difference for the Gait Profile Score", Gait & Posture 35(4):612-615): :data:`MCID_DEG`.

Here (docs/naturalness.md):

* the variables are the curves of ``robots/human_walking.yaml`` (hip flexion, knee flexion,
  ankle dorsiflexion, sagittal; Baker's nine include pelvis and frontal / transverse angles
  that the file has no curves for), for both legs: N = 2 x 3 = 6 GVSs for the overall GPS,
  3 for ``gps_left`` / ``gps_right``;
* a cycle runs from a touchdown of a foot to its next touchdown; it is time-normalised by
  linear interpolation to the norm's percent points 0, 5, ..., 95 % (P = 20; 100 % is 0 % of
  the next cycle, so the points sample the periodic cycle uniformly);
* with several cycles of a leg, a GVS is the RMS over all points of all its cycles (the
  square root of the mean of the per-cycle GVS^2): one number per walk, the same pooling as
  the ``*_rms`` figures of :mod:`gaitopt.gaits.naturalness`.

Consequences used by the tests: a walk on the normative curves has GPS 0; a constant offset
of d degrees in one variable of one leg gives that GVS = d and GPS = d / sqrt(6); in one
variable of both legs, d / sqrt(3); in every variable, d.

Only numpy is needed; the curves are passed in (human conventions, degrees).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Mapping, Sequence

import numpy as np

__all__ = ["MCID_DEG", "GaitProfile", "gait_variable_score", "gait_profile_score", "normalise_cycle", "cycle_curves"]

#: Minimal clinically important difference of the GPS [deg] (Baker et al. 2012).
MCID_DEG = 1.6

SIDES = ("left", "right")


@dataclass(frozen=True)
class GaitProfile:
    """The GPS of a walk [deg]; NaN where no variable of a side has a complete cycle.

    Attributes:
        gps: RMS of every GVS (both sides).
        gps_left, gps_right: RMS of one side's GVSs.
        gvs: GVS per ``"{side}_{variable}"`` (e.g. ``left_knee_flexion``) [deg].
        cycles: complete cycles used per side.
    """

    gps: float
    gps_left: float
    gps_right: float
    gvs: dict = field(default_factory=dict)
    cycles: dict = field(default_factory=dict)

    def as_dict(self) -> dict:
        """Flat figures: ``gps``, ``gps_left``, ``gps_right`` and ``gvs_<side>_<variable>``."""
        out = {"gps": self.gps, "gps_left": self.gps_left, "gps_right": self.gps_right}
        out.update({f"gvs_{k}": v for k, v in self.gvs.items()})
        return out

    def exceeds(self, other: "GaitProfile") -> bool:
        """True when this GPS is larger than ``other``'s by more than the MCID."""
        return bool(self.gps - other.gps > MCID_DEG)


def normalise_cycle(t: np.ndarray, x: np.ndarray, a: int, b: int, percent: np.ndarray) -> np.ndarray:
    """``x`` over the cycle ``[t[a], t[b]]`` (sample indices) resampled at ``percent`` [%] of it
    (linear interpolation): the time normalisation of the clinical gait literature."""
    t = np.asarray(t, float)
    x = np.asarray(x, float)
    if not 0 <= a < b < len(t) or t[b] <= t[a]:
        raise ValueError(f"bad cycle [{a}, {b}] of {len(t)} samples")
    tt = t[a] + (t[b] - t[a]) * np.asarray(percent, float) / 100.0
    return np.interp(tt, t[a : b + 1], x[a : b + 1])


def gait_variable_score(curves, norm_mean) -> float:
    """GVS [deg]: RMS of ``curves - norm_mean`` over every point of every cycle.

    Args:
        curves: (P,) one cycle or (C, P) cycles, time-normalised to the norm's points.
        norm_mean: (P,) the normative mean at the same points.
    Returns NaN for no cycle.
    """
    c = np.atleast_2d(np.asarray(curves, float))
    m = np.asarray(norm_mean, float)
    if c.size == 0:
        return float("nan")
    if c.shape[1] != m.shape[0]:
        raise ValueError(f"curves have {c.shape[1]} points, the norm {m.shape[0]}")
    return float(np.sqrt(np.mean((c - m) ** 2)))


def _rms(xs) -> float:
    xs = [x for x in xs if np.isfinite(x)]
    return float(math.sqrt(np.mean(np.square(xs)))) if xs else float("nan")


def gait_profile_score(curves: Mapping[str, Mapping[str, np.ndarray]], norms: Mapping[str, np.ndarray]) -> GaitProfile:
    """GPS of per-side curves.

    Args:
        curves: ``{side: {variable: (C, P) or (P,) curves}}`` in the norm's units and
            conventions at its points (a side or variable may be missing or have no cycle:
            it is left out of the RMS).
        norms: ``{variable: (P,) normative mean}``; every variable scored is one of these.
    """
    gvs, cycles, per_side = {}, {}, {}
    for side in SIDES:
        scores = []
        n = 0
        for var, mean in norms.items():
            c = (curves.get(side) or {}).get(var)
            if c is None or np.size(c) == 0:
                continue
            c = np.atleast_2d(np.asarray(c, float))
            g = gait_variable_score(c, mean)
            gvs[f"{side}_{var}"] = g
            scores.append(g)
            n = max(n, len(c))
        cycles[side] = n
        per_side[side] = _rms(scores)
    return GaitProfile(
        gps=_rms(list(gvs.values())), gps_left=per_side["left"], gps_right=per_side["right"], gvs=gvs, cycles=cycles
    )


def cycle_curves(
    t, signals: Mapping[str, Mapping[str, np.ndarray]], cycles: Mapping[str, Sequence[tuple[int, int]]], percent
) -> dict:
    """Time-normalised curves ``{side: {variable: (C, P)}}`` of per-side signals
    ``{side: {variable: (T,)}}`` over each side's cycles ``{side: [(a, b), ...]}``."""
    out: dict = {}
    for side, sig in signals.items():
        out[side] = {}
        for var, x in sig.items():
            cs = [normalise_cycle(t, x, a, b, percent) for a, b in cycles.get(side, ())]
            out[side][var] = np.asarray(cs) if cs else np.zeros((0, len(percent)))
    return out
