"""Policy observation: layout and construction, engine-agnostic (plain numpy).

This module is shared by the MuJoCo training environment (``rl.env``) and the
PyBullet sim-to-sim benchmark, so that both build bit-for-bit the same policy
input from the same physical state.  It depends on numpy and the robot layer's
rotations (``gaitopt.robot.rotations``) only.

Conventions (all arrays batched over N robots, float):

* ``base_quat``: (N, 4) base (pelvis) orientation, **wxyz**, world <- body.
* ``base_lin_vel_world``: (N, 3) base linear velocity in the **world** frame
  [m/s] (MuJoCo: ``qvel[0:3]`` of the free joint; PyBullet:
  ``getBaseVelocity()[0]``).
* ``base_ang_vel_body``: (N, 3) base angular velocity in the **body** frame
  [rad/s] (MuJoCo: ``qvel[3:6]``; PyBullet: rotate ``getBaseVelocity()[1]``
  into the body frame with :func:`quat_rotate_inverse`).
* ``joint_q``, ``joint_dq``: (N, n) joint positions [rad] / velocities
  [rad/s] in the policy's joint order (``policy.json: joint_names``).
* ``command``: (N, 3) commanded (vx [m/s], vy [m/s], yaw rate [rad/s]) in the
  base heading frame.
* ``phase``: (N,) gait-cycle phase in [0, 1).
* ``prev_action``: (N, n) the policy's previous raw action (before scaling).
* ``standing_q``: (n,) standing pose; joint positions are observed relative to it.

The observation is the concatenation of the blocks of
:func:`observation_layout`, each multiplied by its scale from
:class:`ObservationScales`, clipped to ``+-clip``, as float32.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np

# the project's one copy of the rotation helpers (re-exported here for the observation's users)
from gaitopt.robot.rotations import projected_gravity, quat_rotate, quat_rotate_inverse

__all__ = ["ObservationScales", "observation_layout", "observation_size", "layout_slices", "clock",
           "build_observation", "projected_gravity", "quat_rotate", "quat_rotate_inverse"]


@dataclass(frozen=True)
class ObservationScales:
    """Multiplicative scales of the observation blocks (legged_gym conventions) and the clip."""

    lin_vel: float = 2.0
    ang_vel: float = 0.25
    joint_pos: float = 1.0
    joint_vel: float = 0.05
    clip: float = 100.0

    def as_dict(self) -> dict:
        return asdict(self)


def observation_layout(num_joints: int) -> list[tuple[str, int]]:
    """The observation blocks in order, as (name, size).

    Args:
        num_joints: n, the number of actuated joints (23 for humanoid23).

    Returns:
        ``[("clock", 3), ("base_lin_vel", 3), ("base_ang_vel", 3),
        ("projected_gravity", 3), ("command", 3), ("joint_pos", n),
        ("joint_vel", n), ("prev_action", n)]``.  ``clock`` is
        (phase, sin 2*pi*phase, cos 2*pi*phase); ``base_lin_vel`` and
        ``base_ang_vel`` are in the body frame; ``projected_gravity`` is the
        unit gravity direction in the body frame ((0, 0, -1) upright).
    """
    n = int(num_joints)
    if n <= 0:
        raise ValueError(f"num_joints must be positive, got {num_joints}")
    return [
        ("clock", 3),
        ("base_lin_vel", 3),
        ("base_ang_vel", 3),
        ("projected_gravity", 3),
        ("command", 3),
        ("joint_pos", n),
        ("joint_vel", n),
        ("prev_action", n),
    ]


def observation_size(layout: list[tuple[str, int]]) -> int:
    """Total size D of a layout."""
    return int(sum(size for _, size in layout))


def layout_slices(layout: list[tuple[str, int]]) -> dict[str, slice]:
    """Column slice of each block in the (N, D) observation."""
    out, start = {}, 0
    for name, size in layout:
        out[name] = slice(start, start + size)
        start += size
    return out


def clock(phase: np.ndarray) -> np.ndarray:
    """(N, 3) clock input (phase, sin 2*pi*phase, cos 2*pi*phase) for phase (N,) in [0, 1)."""
    ph = np.asarray(phase, dtype=np.float64)
    ang = 2.0 * np.pi * ph
    return np.stack([ph, np.sin(ang), np.cos(ang)], axis=1)


def build_observation(
    base_quat: np.ndarray,
    base_lin_vel_world: np.ndarray,
    base_ang_vel_body: np.ndarray,
    joint_q: np.ndarray,
    joint_dq: np.ndarray,
    command: np.ndarray,
    phase: np.ndarray,
    prev_action: np.ndarray,
    standing_q: np.ndarray,
    scales: ObservationScales = ObservationScales(),
) -> np.ndarray:
    """Build the (N, D) float32 policy observation; see the module docstring for conventions.

    Args:
        base_quat: (N, 4) wxyz.
        base_lin_vel_world: (N, 3) world frame.
        base_ang_vel_body: (N, 3) body frame.
        joint_q, joint_dq: (N, n).
        command: (N, 3) (vx, vy, yaw rate).
        phase: (N,) in [0, 1).
        prev_action: (N, n).
        standing_q: (n,).
        scales: block scales and clip.

    Returns:
        (N, D) float32 with D = ``observation_size(observation_layout(n))``.
    """
    q = np.asarray(base_quat, dtype=np.float64)
    n = np.asarray(joint_q).shape[1]
    lin_body = quat_rotate_inverse(q, base_lin_vel_world)
    cmd = np.asarray(command, dtype=np.float64)
    cmd_scale = np.array([scales.lin_vel, scales.lin_vel, scales.ang_vel])
    blocks = {
        "clock": clock(phase),
        "base_lin_vel": lin_body * scales.lin_vel,
        "base_ang_vel": np.asarray(base_ang_vel_body, dtype=np.float64) * scales.ang_vel,
        "projected_gravity": projected_gravity(q),
        "command": cmd * cmd_scale,
        "joint_pos": (np.asarray(joint_q, dtype=np.float64) - np.asarray(standing_q)) * scales.joint_pos,
        "joint_vel": np.asarray(joint_dq, dtype=np.float64) * scales.joint_vel,
        "prev_action": np.asarray(prev_action, dtype=np.float64),
    }
    layout = observation_layout(n)
    obs = np.concatenate([blocks[name] for name, _ in layout], axis=1)
    np.clip(obs, -scales.clip, scales.clip, out=obs)
    return obs.astype(np.float32)
