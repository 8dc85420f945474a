"""THE sagittal (x-z plane) mirror of the robot: one rule, used everywhere.

The rule, from the joint names and joint axes of ``params.yaml``:

* **partner**: a joint named ``<side>_<rest>`` (``side`` one of the two ``sides`` of
  params.yaml, ``left``/``right``) maps to ``<other side>_<rest>``; any other joint lies on
  the symmetry plane and maps to itself;
* **sign**: the angle of a joint about the ``x`` or ``z`` axis (roll, yaw) changes sign, about
  ``y`` (pitch) it keeps it (:data:`FLIP_AXES`).

``mirrored = sign * q[..., perm]`` (:class:`JointMirror`).  The floating base
``[x, y, z, yaw, pitch, roll]`` and its rates mirror by :data:`BASE_SIGN`; a sole-LOCAL
wrench or impulse ``(fx, fy, fz, mx, my, mz)`` by :data:`WRENCH_SIGN`.  The state mirror
(:func:`mirror_states`) and the gait mirror (:func:`gaitopt.gaits.mirror.mirror_gait`) are
built on this map; :attr:`gaitopt.robot.RobotSpec.mirror_perm` / ``mirror_sign`` hold it
for a loaded robot (and are what the C++ core must agree with: ``tests/robot/test_mirror.py``).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Sequence

import numpy as np

from gaitopt.robot.errors import RobotError

__all__ = [
    "SIDES",
    "FLIP_AXES",
    "BASE_SIGN",
    "WRENCH_SIGN",
    "flips",
    "partner",
    "JointMirror",
    "joint_mirror",
    "mirror_states",
    "mirror_state",
    "mirror_wrench",
]

#: Default side names (params.yaml ``sides``: left first).
SIDES = ("left", "right")
#: Joint angles about these axes flip sign under the x-z mirror.
FLIP_AXES = ("x", "z")
#: Floating-base coordinates x, y, z, yaw, pitch, roll (and their rates) under the mirror.
BASE_SIGN = np.array([1.0, -1.0, 1.0, -1.0, 1.0, -1.0])
#: Sole-LOCAL wrench / impulse fx, fy, fz, mx, my, mz under the mirror.
WRENCH_SIGN = np.array([1.0, -1.0, 1.0, -1.0, 1.0, -1.0])


def flips(axis: str) -> bool:
    """True if a joint angle about ``axis`` ("x", "y", "z") changes sign under the mirror."""
    return axis in FLIP_AXES


def partner(name: str, sides: Sequence[str] = SIDES) -> str:
    """Name of the mirror partner of joint (or body, frame) ``name``."""
    a, b = sides
    if name.startswith(a + "_"):
        return b + name[len(a) :]
    if name.startswith(b + "_"):
        return a + name[len(b) :]
    return name


@dataclass(frozen=True, eq=False)
class JointMirror:
    """The joint-space mirror: ``perm`` (n,) int, ``sign`` (n,) +-1."""

    perm: np.ndarray
    sign: np.ndarray

    def joints(self, x: Any) -> np.ndarray:
        """Mirror (..., n) joint positions / velocities / torques."""
        return np.asarray(x)[..., self.perm] * self.sign


def joint_mirror(names: Sequence[str], axes: Sequence[str], sides: Sequence[str] = SIDES) -> JointMirror:
    """THE mirror map of joints ``names`` with rotation ``axes`` (see the module docstring).

    Raises:
        RobotError: a joint has no partner, or ``axes`` does not match ``names``.
    """
    names = list(names)
    if len(axes) != len(names):
        raise RobotError(f"mirror map: {len(names)} joints but {len(axes)} axes")
    index = {n: i for i, n in enumerate(names)}
    perm, sign = [], []
    for n, axis in zip(names, axes):
        other = partner(n, sides)
        if other not in index:
            raise RobotError(f"no mirror partner {other!r} for joint {n!r}")
        perm.append(index[other])
        sign.append(-1.0 if flips(axis) else 1.0)
    return JointMirror(np.array(perm, dtype=np.int64), np.array(sign))


def _map_of(robot: Any) -> JointMirror:
    """The JointMirror of a RobotSpec (its ``mirror_perm``/``mirror_sign``) or a JointMirror."""
    if isinstance(robot, JointMirror):
        return robot
    return JointMirror(np.asarray(robot.mirror_perm), np.asarray(robot.mirror_sign))


def mirror_states(robot: Any, X: Any) -> np.ndarray:
    """Mirror (..., 6 + n) configurations / velocities / accelerations: base by
    :data:`BASE_SIGN`, joints by the joint mirror of ``robot`` (a RobotSpec or JointMirror)."""
    X = np.asarray(X, dtype=float)
    out = np.empty_like(X)
    out[..., :6] = X[..., :6] * BASE_SIGN
    out[..., 6:] = _map_of(robot).joints(X[..., 6:])
    return out


def mirror_state(robot: Any, q: Any, v: Any) -> tuple[np.ndarray, np.ndarray]:
    """Mirror a full state (q (6 + n,), v (6 + n,)) -> mirrored copies."""
    return mirror_states(robot, q), mirror_states(robot, v)


def mirror_wrench(w: Any) -> np.ndarray:
    """Mirror (..., 6) sole-LOCAL wrenches or impulses."""
    return np.asarray(w, dtype=float) * WRENCH_SIGN
