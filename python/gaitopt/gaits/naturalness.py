"""Naturalness of a walking gait: how close it is to normative human walking.

One set of metrics for any joint trajectory, so that an optimised gait (a gait file or a
library cell, :func:`gait_naturalness`) and a policy rollout in a simulator
(:func:`naturalness`) are scored by the same code.  Inputs are plain arrays:

* ``t (T,)`` [s], increasing;
* ``q (T, n)`` joint angles [rad] in the order of ``joint_names`` (the robot spec's
  ``RobotSpec.joint_names``; joints are found by name: ``left_hip_pitch``, ``torso_roll``, ...);
* ``base_quat (T, 4)`` pelvis orientation, quaternion **wxyz**, world z up;
* ``soles (T, 2, 3)`` left (0) and right (1) sole-centre positions [m] (any common offset
  per sample is allowed: only left minus right is used, so the gait files' sole positions
  relative to the CoM do);
* ``contact (T, 2)`` optional foot contact flags (left, right); inferred from the sole
  heights when absent.

The human reference is ``robots/human_walking.yaml`` (digitised normative data with
sources).  Definitions and sign conventions: ``docs/naturalness.md``.  Only numpy, yaml and
the robot layer's rotations are needed here; :func:`gait_naturalness` also reads the gait
through :func:`gaitopt.gaits.reader.read_gait`.
"""

from __future__ import annotations

import math
import os
from dataclasses import asdict, dataclass, field, replace
from pathlib import Path
from typing import Mapping, Sequence

import numpy as np
import yaml

from gaitopt.gaits import gps as G
from gaitopt.gaits.reader import read_gait
from gaitopt.gaits.reference import gait_reference, in_domain1
from gaitopt.gaits.schema import DOMAINS, cell_is_valid
from gaitopt.robot import load_robot
from gaitopt.robot.rotations import matrix_to_euler_zyx, quat_to_matrix

__all__ = [
    "HUMAN_DATA",
    "NaturalnessMetrics",
    "Target",
    "TargetResult",
    "TARGETS",
    "robot_targets",
    "SAGITTAL",
    "load_human_data",
    "normative_curve",
    "touchdowns",
    "debounce_contact",
    "infer_contact",
    "naturalness",
    "check_targets",
    "gait_naturalness",
    "library_naturalness",
    "is_forward",
    "ATTR_PREFIX",
    "naturalness_attrs",
    "summary_line",
    "GaitProfile",
    "MCID_DEG",
    "gait_profile_score",
]
GaitProfile, MCID_DEG, gait_profile_score = G.GaitProfile, G.MCID_DEG, G.gait_profile_score

_HERE = Path(__file__).resolve()
#: The bundled human data file (next to the bundled robots: in the repository, or in the
#: installed package's ``robots/``).
HUMAN_DATA = next(
    (
        p
        for p in (
            _HERE.parents[1] / "robots" / "human_walking.yaml",
            _HERE.parents[3] / "robots" / "human_walking.yaml",
        )
        if p.is_file()
    ),
    _HERE.parents[3] / "robots" / "human_walking.yaml",
)

#: Robot sagittal joint -> human angle: (joint name without side, sign); human angle =
#: sign * robot angle (docs/robot.md: hip pitch < 0 is flexion, knee pitch > 0 is flexion,
#: ankle pitch > 0 is plantarflexion).
SAGITTAL = {
    "hip_flexion": ("hip_pitch", -1.0),
    "knee_flexion": ("knee_pitch", 1.0),
    "ankle_dorsiflexion": ("ankle_pitch", -1.0),
}
SIDES = ("left", "right")


# ----------------------------------------------------------------------------- human data
def load_human_data(path: str | os.PathLike | None = None) -> dict:
    """The normative data file (default :data:`HUMAN_DATA`; ``GAITOPT_HUMAN_DATA`` overrides)."""
    path = path or os.environ.get("GAITOPT_HUMAN_DATA") or HUMAN_DATA
    with open(path, encoding="utf-8") as f:
        data = yaml.safe_load(f)
    curves = data["curves"]
    n = len(curves["percent"])
    for name, c in curves.items():
        if name != "percent" and (len(c["mean"]) != n or len(c["sd"]) != n):
            raise ValueError(f"{path}: curve {name} has not {n} points")
    return data


def normative_curve(name: str, data: Mapping | None = None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(percent, mean, sd) of a normative curve (``hip_flexion``, ``knee_flexion``,
    ``ankle_dorsiflexion``), degrees, human conventions."""
    data = data or load_human_data()
    c = data["curves"]
    return (np.asarray(c["percent"], float), np.asarray(c[name]["mean"], float), np.asarray(c[name]["sd"], float))


# ------------------------------------------------------------------------------ helpers
def infer_contact(
    soles: np.ndarray, t: np.ndarray | None = None, height: float = 0.01, speed: float = 0.2
) -> np.ndarray:
    """Contact flags (T, 2) from sole tracks: a sole within ``height`` [m] of its lowest point
    and, when ``t`` is given, moving slower than ``speed`` [m/s] horizontally."""
    soles = np.asarray(soles, float)
    z = soles[:, :, 2]
    c = z <= z.min(axis=0, keepdims=True) + height
    if t is not None and len(t) > 1:
        v = np.gradient(soles[:, :, :2], np.asarray(t, float), axis=0)
        c &= np.linalg.norm(v, axis=-1) < speed
    return c


def debounce_contact(contact: np.ndarray, t: np.ndarray, min_phase: float = 0.1) -> np.ndarray:
    """Contact flags (T, 2) without phases shorter than ``min_phase`` [s].

    First a gap in contact shorter than that between two contacts is filled (a foot that
    chatters on the ground, or bounces at touchdown, stays in stance), then a contact
    shorter than that between two swings is dropped (a swing foot that brushes the
    ground).  Phases at the ends of the record are kept.  A walking step's swing and
    stance each last 0.25 s or more, so real events are untouched.
    """
    c = np.array(contact, bool)
    t = np.asarray(t, float)
    if len(t) < 3:
        return c
    k = max(1, int(round(min_phase / float(np.median(np.diff(t))))))
    for value in (False, True):  # fill short gaps, then drop short blips
        for f in range(c.shape[1]):
            x = c[:, f]
            edges = np.flatnonzero(np.diff(x.astype(np.int8))) + 1
            starts, ends = np.r_[0, edges], np.r_[edges, len(x)]
            for a, b in zip(starts, ends):
                if x[a] == value and a > 0 and b < len(x) and b - a < k:
                    x[a:b] = not value
    return c


def touchdowns(contact: np.ndarray, foot: int) -> np.ndarray:
    """Sample indices where ``foot`` (0 left, 1 right) goes from swing to contact."""
    c = np.asarray(contact, bool)[:, foot]
    return np.flatnonzero(~c[:-1] & c[1:]) + 1


def _liftoffs(contact: np.ndarray, foot: int) -> np.ndarray:
    c = np.asarray(contact, bool)[:, foot]
    return np.flatnonzero(c[:-1] & ~c[1:]) + 1


def _joint(q: np.ndarray, names: Sequence[str], name: str) -> np.ndarray | None:
    try:
        return q[:, list(names).index(name)]
    except ValueError:
        return None


def _p2p(x: np.ndarray | None, cycles: list[tuple[int, int]], detrend: bool = False) -> float:
    """Peak to peak [deg] of x [rad]: median over the cycles (whole signal if none)."""
    if x is None:
        return float("nan")
    spans = cycles or [(0, len(x) - 1)]
    out = []
    for a, b in spans:
        seg = np.asarray(x[a : b + 1], float)
        if detrend and len(seg) > 1:  # a turning walker: remove the cycle's mean heading change
            seg = seg - np.linspace(seg[0], seg[-1], len(seg)) + seg[0]
        out.append(np.ptp(seg))
    return float(np.degrees(np.median(out)))


def _corr(a: np.ndarray | None, b: np.ndarray | None) -> float:
    if a is None or b is None or np.std(a) < 1e-9 or np.std(b) < 1e-9:
        return float("nan")
    return float(np.corrcoef(a, b)[0, 1])


def _nanmean(xs) -> float:
    xs = [x for x in xs if x is not None and np.isfinite(x)]
    return float(np.mean(xs)) if xs else float("nan")


# ------------------------------------------------------------------------------ metrics
@dataclass(frozen=True)
class NaturalnessMetrics:
    """Naturalness figures of a walk (angles in degrees, lengths in m).  NaN: not measurable
    (e.g. no complete step, or the robot lacks the joint)."""

    pelvis_roll_p2p: float  #: pelvis roll (obliquity), peak to peak per cycle, median
    pelvis_yaw_p2p: float  #: pelvis yaw (rotation), peak to peak per cycle (trend removed)
    pelvis_pitch_p2p: float  #: pelvis pitch (tilt), peak to peak per cycle
    torso_roll_p2p: float  #: torso_roll joint, peak to peak per cycle
    torso_yaw_p2p: float  #: torso_yaw joint, peak to peak per cycle
    shoulder_abduction_max: float  #: max over time and sides of the shoulder roll's abduction
    hip_yaw_max: float  #: max |hip yaw| over time and sides
    swing_knee_peak_flexion: float  #: knee flexion peak in swing, mean over the swings
    step_length: float  #: forward distance between the soles at touchdown, mean
    cadence: float  #: steps per minute (60 / mean time between touchdowns)
    walk_ratio: float  #: step_length / cadence [m per step/min]
    step_width: float  #: lateral distance between the sole centres at touchdown, mean
    shoulder_hip_correlation: float  #: corr(shoulder pitch, same-side hip pitch), mean of sides
    hip_rms: float  #: RMS of human-convention hip flexion minus the norm, per cycle
    knee_rms: float  #: RMS of knee flexion minus the norm, per cycle
    ankle_rms: float  #: RMS of ankle dorsiflexion minus the norm, per cycle
    steps: int = 0  #: touchdowns used
    cycles: int = 0  #: complete cycles (same-foot touchdown to touchdown) used
    curves: dict = field(default_factory=dict, compare=False, repr=False)
    """Mean robot curves per cycle in human conventions at the norm's percent points:
    ``{"percent": ..., "hip_flexion": ..., "knee_flexion": ..., "ankle_dorsiflexion": ...}``."""
    profile: G.GaitProfile | None = field(default=None, compare=False, repr=False)
    """The Gait Profile Score of the walk (:mod:`gaitopt.gaits.gps`); None when not computed."""

    @property
    def gps(self) -> float:
        """Gait Profile Score [deg] (Baker et al. 2009; :mod:`gaitopt.gaits.gps`), NaN if none."""
        return float(self.profile.gps) if self.profile is not None else float("nan")

    def as_dict(self) -> dict:
        """The figures (not the curves, nor the GPS: :meth:`gps_dict`)."""
        d = {k: v for k, v in asdict(self).items() if k not in ("curves", "profile")}
        return d

    def gps_dict(self) -> dict:
        """``gps``, ``gps_left``, ``gps_right`` and ``gvs_<side>_<variable>`` [deg] (NaN if none)."""
        if self.profile is None:
            return {"gps": float("nan"), "gps_left": float("nan"), "gps_right": float("nan")}
        return self.profile.as_dict()


def naturalness(
    t, q, joint_names: Sequence[str], base_quat, soles, contact=None, *, heading=None, human: Mapping | None = None
) -> NaturalnessMetrics:
    """Naturalness metrics of a trajectory (module docstring for the inputs).

    Args:
        heading: walking direction [rad] in the world (scalar or (T,)), the frame of the
            step length (forward) and step width (lateral). Default: the pelvis yaw averaged
            over one stride around each touchdown.
        human: the normative data (default :func:`load_human_data`).
    Events: a touchdown is a swing -> contact change of a foot (of the contact flags
    without phases under 0.1 s, :func:`debounce_contact`); a cycle runs from a
    touchdown of a foot to its next one; the stride average of the pelvis yaw, the swings
    (lift-off to touchdown) and the per-cycle curves use these events.
    """
    t = np.asarray(t, float)
    q = np.asarray(q, float)
    soles = np.asarray(soles, float)
    T = len(t)
    if q.shape[0] != T or soles.shape[:2] != (T, 2) or np.shape(base_quat)[0] != T:
        raise ValueError("t, q, base_quat and soles must have the same length")
    if q.shape[1] != len(joint_names):
        raise ValueError(f"q has {q.shape[1]} columns for {len(joint_names)} joint names")
    contact = debounce_contact(infer_contact(soles, t) if contact is None else np.asarray(contact, bool), t)
    human = human or load_human_data()
    names = list(joint_names)
    base_quat = np.asarray(base_quat, float)
    ypr = matrix_to_euler_zyx(quat_to_matrix(base_quat / np.linalg.norm(base_quat, axis=-1, keepdims=True)))
    yaw = np.unwrap(ypr[:, 0])

    td = {f: touchdowns(contact, f) for f in (0, 1)}
    cycles = {f: list(zip(td[f][:-1], td[f][1:])) for f in (0, 1)}
    # pelvis / torso ranges per cycle of the left foot (else the right, else the whole signal)
    ref_cycles = cycles[0] or cycles[1]
    pelvis = [_p2p(ypr[:, 2], ref_cycles), _p2p(yaw, ref_cycles, detrend=True), _p2p(ypr[:, 1], ref_cycles)]
    torso = [_p2p(_joint(q, names, "torso_roll"), ref_cycles), _p2p(_joint(q, names, "torso_yaw"), ref_cycles)]

    sign = {"left": 1.0, "right": -1.0}  # left roll > 0 and right roll < 0 are abduction
    abd = [sign[s] * x for s in SIDES if (x := _joint(q, names, f"{s}_shoulder_roll")) is not None]
    shoulder_abd = float(np.degrees(max(a.max() for a in abd))) if abd else float("nan")
    hy = [np.abs(x) for s in SIDES if (x := _joint(q, names, f"{s}_hip_yaw")) is not None]
    hip_yaw = float(np.degrees(max(a.max() for a in hy))) if hy else float("nan")

    # swing knee: peak flexion between a lift-off and the next touchdown of the same foot
    peaks = []
    for f, s in enumerate(SIDES):
        knee = _joint(q, names, f"{s}_knee_pitch")
        if knee is None:
            continue
        for lo in _liftoffs(contact, f):
            nxt = td[f][td[f] > lo]
            if len(nxt):
                peaks.append(np.degrees(knee[lo : nxt[0] + 1].max()))
    swing_knee = float(np.mean(peaks)) if peaks else float("nan")

    # steps: every touchdown, with the other foot's position at that instant
    events = sorted([(i, f) for f in (0, 1) for i in td[f]])
    stride = (
        np.median(np.diff(t[td[0]])) if len(td[0]) > 1 else (np.median(np.diff(t[td[1]])) if len(td[1]) > 1 else None)
    )
    lengths, widths = [], []
    for i, _foot in events:
        if heading is None:
            if stride is None:
                h = yaw[i]
            else:
                w = np.abs(t - t[i]) <= stride / 2
                h = yaw[w].mean()
        else:
            h = float(np.broadcast_to(np.asarray(heading, float), (T,))[i])
        d = soles[i, 0, :2] - soles[i, 1, :2]  # left minus right
        fwd = np.array([math.cos(h), math.sin(h)])
        lat = np.array([-math.sin(h), math.cos(h)])
        lengths.append(abs(float(d @ fwd)))
        widths.append(abs(float(d @ lat)))
    step_times = np.diff(t[[i for i, _ in events]])
    step_length = float(np.mean(lengths)) if lengths else float("nan")
    step_width = float(np.mean(widths)) if widths else float("nan")
    cadence = 60.0 / float(np.mean(step_times)) if len(step_times) else float("nan")
    walk_ratio = step_length / cadence if np.isfinite(cadence) and cadence > 0 else float("nan")

    corr = _nanmean([_corr(_joint(q, names, f"{s}_shoulder_pitch"), _joint(q, names, f"{s}_hip_pitch")) for s in SIDES])

    # sagittal curves against the norms: each leg's cycles from its own touchdown
    rms, curves = {}, {}
    pct = normative_curve("knee_flexion", human)[0]
    keep = pct < 100.0  # 100 % is 0 % of the next cycle
    norms = {key: normative_curve(key, human)[1][keep] for key in SAGITTAL}
    signals = {
        s: {
            key: sgn * np.degrees(x)
            for key, (joint, sgn) in SAGITTAL.items()
            if (x := _joint(q, names, f"{s}_{joint}")) is not None
        }
        for s in SIDES
    }
    side_curves = G.cycle_curves(t, signals, {s: cycles[f] for f, s in enumerate(SIDES)}, pct)
    for key in SAGITTAL:
        per_cycle = [c for s in SIDES if key in side_curves[s] for c in side_curves[s][key]]
        if per_cycle:
            c = np.asarray(per_cycle)
            rms[key] = G.gait_variable_score(c[:, keep], norms[key])
            curves[key] = c.mean(axis=0)
        else:
            rms[key] = float("nan")
    if curves:
        curves["percent"] = pct
    profile = G.gait_profile_score({s: {k: c[:, keep] for k, c in side_curves[s].items()} for s in SIDES}, norms)

    return NaturalnessMetrics(
        pelvis_roll_p2p=pelvis[0],
        pelvis_yaw_p2p=pelvis[1],
        pelvis_pitch_p2p=pelvis[2],
        torso_roll_p2p=torso[0],
        torso_yaw_p2p=torso[1],
        shoulder_abduction_max=shoulder_abd,
        hip_yaw_max=hip_yaw,
        swing_knee_peak_flexion=swing_knee,
        step_length=step_length,
        cadence=cadence,
        walk_ratio=walk_ratio,
        step_width=step_width,
        shoulder_hip_correlation=corr,
        hip_rms=rms["hip_flexion"],
        knee_rms=rms["knee_flexion"],
        ankle_rms=rms["ankle_dorsiflexion"],
        steps=len(events),
        cycles=len(cycles[0]) + len(cycles[1]),
        curves=curves,
        profile=profile,
    )


# ------------------------------------------------------------------------------ targets
@dataclass(frozen=True)
class Target:
    """A naturalness target: ``lo <= metric <= hi`` (None: unbounded on that side)."""

    metric: str
    lo: float | None
    hi: float | None
    forward_only: bool = False  #: judged only on forward cells (vy = 0, |vx| >= 0.3)
    unit: str = "deg"
    #: the joints (canonical names, ``{side}`` for both sides) the metric reads: a robot
    #: without them is not judged on it (:func:`robot_targets`)
    needs: tuple[str, ...] = ()
    #: Froude exponent of the limits: they scale with ``s ** froude`` for a robot of Froude length
    #: scale s (lengths 1, the walk ratio 1.5 = length / cadence, angles 0; :func:`robot_targets`)
    froude: float = 0.0


#: The targets of issue 16 (every solved cell; ``forward_only`` ones on forward cells).
TARGETS: tuple[Target, ...] = (
    Target("pelvis_roll_p2p", None, 12.0),
    Target("pelvis_yaw_p2p", None, 15.0),
    Target("pelvis_pitch_p2p", None, 8.0),
    Target("torso_roll_p2p", None, 10.0, needs=("torso_roll",)),
    Target("torso_yaw_p2p", None, 20.0, needs=("torso_yaw",)),
    Target("shoulder_abduction_max", None, 20.0, needs=("{side}_shoulder_roll",)),
    Target("hip_yaw_max", None, 12.0, needs=("{side}_hip_yaw",)),
    Target("swing_knee_peak_flexion", 35.0, None, forward_only=True, needs=("{side}_knee_pitch",)),
    Target("step_width", 0.09, 0.22, forward_only=True, unit="m", froude=1.0),
    Target("walk_ratio", 0.0045, 0.0085, forward_only=True, unit="m per step/min", froude=1.5),
    Target(
        "shoulder_hip_correlation",
        None,
        -0.3,
        forward_only=True,
        unit="",
        needs=("{side}_shoulder_pitch", "{side}_hip_pitch"),
    ),
)
FORWARD_MIN_SPEED = 0.3


def robot_targets(spec=None) -> tuple[Target, ...]:
    """:data:`TARGETS` for a robot (a :class:`~gaitopt.robot.spec.RobotSpec`; None: the human-sized
    bundled robot, the targets as they are): limits scaled by Froude similarity with the robot's
    length scale ``spec.gait_scale`` (``s ** Target.froude``: step width with s, the walk ratio,
    a length over a cadence, with s^1.5), and without the targets whose joints the robot lacks
    (e.g. Talos has no torso roll and no shoulder pitch).  docs/naturalness.md "Other robots"."""
    if spec is None:
        return TARGETS
    s = float(getattr(spec, "gait_scale", 1.0))
    names = set(spec.joint_names)
    out = []
    for tg in TARGETS:
        if not all(n.format(side=side) in names for n in tg.needs for side in SIDES):
            continue
        k = s**tg.froude
        out.append(replace(tg, lo=None if tg.lo is None else tg.lo * k, hi=None if tg.hi is None else tg.hi * k))
    return tuple(out)


def is_forward(vx: float | None, vy: float | None) -> bool:
    """A forward cell of the targets: vy = 0 and |vx| >= 0.3 m/s."""
    return vx is not None and vy is not None and abs(vy) < 1e-9 and abs(vx) >= FORWARD_MIN_SPEED - 1e-9


@dataclass(frozen=True)
class TargetResult:
    metric: str
    value: float
    lo: float | None
    hi: float | None
    applies: bool  #: False for a forward-only target on a non-forward command
    passed: bool  #: within the limits (NaN fails); True when it does not apply


def check_targets(
    metrics: NaturalnessMetrics, vx: float | None = None, vy: float | None = None, targets: Sequence[Target] = TARGETS
) -> list[TargetResult]:
    """Per-target pass / fail.  Without a command (vx, vy) the forward-only targets apply."""
    forward = True if vx is None and vy is None else is_forward(vx, vy)
    out = []
    for tg in targets:
        v = float(getattr(metrics, tg.metric))
        applies = forward or not tg.forward_only
        ok = np.isfinite(v) and (tg.lo is None or v >= tg.lo) and (tg.hi is None or v <= tg.hi)
        out.append(TargetResult(tg.metric, v, tg.lo, tg.hi, applies, bool(ok) if applies else True))
    return out


#: Prefix of the naturalness attributes of a gait file's / library's cell (docs/gait-format.md).
ATTR_PREFIX = "nat_"


def naturalness_attrs(
    metrics: NaturalnessMetrics, vx: float | None = None, vy: float | None = None, targets: Sequence[Target] = TARGETS
) -> dict:
    """Cell attributes of a gait's naturalness: ``nat_<metric>`` (every figure of
    :class:`NaturalnessMetrics` but the counts and curves), ``nat_gps`` (the Gait Profile
    Score, :mod:`gaitopt.gaits.gps`) and ``nat_targets_met`` / ``nat_targets_judged`` (the
    :data:`TARGETS` that apply to the command)."""
    out = {ATTR_PREFIX + k: float(v) for k, v in metrics.as_dict().items() if k not in ("steps", "cycles")}
    out[ATTR_PREFIX + "gps"] = float(metrics.gps)
    res = [r for r in check_targets(metrics, vx, vy, targets) if r.applies]
    out[ATTR_PREFIX + "targets_met"] = int(sum(r.passed for r in res))
    out[ATTR_PREFIX + "targets_judged"] = len(res)
    return out


def summary_line(
    metrics: NaturalnessMetrics, vx: float | None = None, vy: float | None = None, targets: Sequence[Target] = TARGETS
) -> str:
    """One line of the naturalness figures (as ``gaitopt solve`` prints them)."""
    m = metrics
    res = [r for r in check_targets(m, vx, vy, targets) if r.applies]
    failed = [r.metric for r in res if not r.passed]
    return (
        f"pelvis roll/yaw/pitch {m.pelvis_roll_p2p:.0f}/{m.pelvis_yaw_p2p:.0f}/{m.pelvis_pitch_p2p:.0f} deg p-p, "
        f"torso roll/yaw {m.torso_roll_p2p:.0f}/{m.torso_yaw_p2p:.0f}, shoulder abd. {m.shoulder_abduction_max:.0f}, "
        f"|hip yaw| {m.hip_yaw_max:.0f}, swing knee {m.swing_knee_peak_flexion:.0f} deg; "
        f"walk ratio {m.walk_ratio:.4f} m/(step/min), cadence {m.cadence:.0f}/min, "
        f"arm-leg corr {m.shoulder_hip_correlation:+.2f}; hip/knee RMS from the human norm "
        f"{m.hip_rms:.1f}/{m.knee_rms:.1f} deg, GPS {m.gps:.1f} deg (MCID {G.MCID_DEG}); "
        f"targets {len(res) - len(failed)}/{len(res)} met" + (f" (not: {', '.join(failed)})" if failed else "")
    )


# --------------------------------------------------------------------------- gait files
def _gait_arrays(gait: Mapping, spec=None, cycles: int = 3):
    """(t, q, names, quat, soles, contact) of ``cycles`` repetitions of a gait's cycle."""
    ref = gait.get("reference")
    if ref is None or "feet_rel_com" not in ref:
        if spec is None:
            spec = load_robot()
        ref = gait_reference(gait, spec)
        names = list(spec.joint_names)
    else:
        names = list(gait.get("joint_names") or (spec.joint_names if spec is not None else ()))
    durations = [float(gait[d]["t"][-1] - gait[d]["t"][0]) for d in DOMAINS]
    period = 1.0 / float(ref["frequency"])
    phase = np.asarray(ref["phase"], float)
    n_s = len(phase)
    k = np.arange(cycles * n_s)
    t = (k // n_s + phase[k % n_s]) * period
    tile = lambda a: np.concatenate([np.asarray(a, float)] * cycles)  # noqa: E731
    # Stance follows the domain each sample was taken from. A library stores phase and frequency
    # in float32, which can move a sample at the impact across it, so the rule is applied to the
    # uniform phase the reference was sampled at, with the domains' own durations.
    uniform = np.arange(n_s) / n_s
    left_stance = tile(
        in_domain1(uniform if np.allclose(phase, uniform, rtol=0, atol=1e-6) else phase, durations)
    ).astype(bool)
    contact = np.stack([left_stance, ~left_stance], axis=1)
    return t, tile(ref["q"]), names, tile(ref["base_quat"]), tile(ref["feet_rel_com"]), contact


def gait_naturalness(
    gait: str | os.PathLike | Mapping, cell: str = "0_0", spec=None, human: Mapping | None = None
) -> NaturalnessMetrics:
    """Metrics of one gait: a gait file / library path (``cell`` "ix_iy", read with
    :func:`gaitopt.gaits.reader.read_gait`) or a gait dict (with ``reference``, as
    ``read_gait`` returns, or without, then it is sampled with the robot ``spec``).

    The cycle's dense reference (uniform in phase, domain0 = right stance first) is repeated
    three times; contact follows the domains (left foot in contact in domain1), the soles are
    the reference's sole positions relative to the CoM, the heading is the gait's +x.
    """
    if not isinstance(gait, Mapping):
        gait = read_gait(gait, cell=cell, spec=spec)
    t, q, names, quat, soles, contact = _gait_arrays(gait, spec)
    return naturalness(t, q, names, quat, soles, contact, heading=0.0, human=human)


def library_naturalness(
    path: str | os.PathLike, spec=None, human: Mapping | None = None
) -> list[tuple[float, float, NaturalnessMetrics]]:
    """(vx, vy, metrics) of every valid cell of a gait library, in cell order."""
    import h5py

    with h5py.File(path, "r") as f:
        cells = sorted(f["cells"].keys(), key=lambda c: tuple(int(x) for x in c.split("_")))
        valid = {c: cell_is_valid(f["cells"][c].attrs) for c in cells}
    human = human or load_human_data()
    out = []
    for c in cells:
        if not valid[c]:
            continue
        g = read_gait(path, cell=c, spec=spec)
        out.append((float(g["vx"]), float(g["vy"]), gait_naturalness(g, spec=spec, human=human)))
    return out
