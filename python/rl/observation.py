"""Policy observation: layout and construction, engine-agnostic (numpy arrays or torch tensors).

This module is shared by the MuJoCo training environment (``rl.env``) and the
PyBullet sim-to-sim benchmark, so that both build bit-for-bit the same policy
input from the same physical state.  It depends on the array helpers and the robot layer's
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

import math
from dataclasses import asdict, dataclass

from gaitopt.arrays import as_float

# the project's one copy of the rotation helpers (re-exported here for the observation's users)
from gaitopt.robot.rotations import projected_gravity, quat_rotate, quat_rotate_inverse

__all__ = [
    "ObservationScales",
    "observation_layout",
    "observation_size",
    "layout_slices",
    "clock",
    "build_observation",
    "projected_gravity",
    "quat_rotate",
    "quat_rotate_inverse",
]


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


def clock(phase):
    """(N, 3) clock input (phase, sin 2*pi*phase, cos 2*pi*phase) for phase (N,) in [0, 1)."""
    xp, ph = as_float(phase)
    ang = 2.0 * math.pi * ph
    return xp.stack([ph, xp.sin(ang), xp.cos(ang)], axis=1)


def build_observation(
    base_quat,
    base_lin_vel_world,
    base_ang_vel_body,
    joint_q,
    joint_dq,
    command,
    phase,
    prev_action,
    standing_q,
    scales: ObservationScales = ObservationScales(),
):
    """Build the (N, D) float32 policy observation; see the module docstring for conventions.

    Numpy arrays in, a numpy array out; torch tensors in, a tensor on their device out
    (:mod:`gaitopt.arrays`).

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
    xp, q, lin_w, ang_b, jq, jdq, cmd, prev, q0 = as_float(
        base_quat, base_lin_vel_world, base_ang_vel_body, joint_q, joint_dq, command, prev_action, standing_q
    )
    n = jq.shape[1]
    lin_body = quat_rotate_inverse(q, lin_w)
    blocks = {
        "clock": clock(phase),
        "base_lin_vel": lin_body * scales.lin_vel,
        "base_ang_vel": ang_b * scales.ang_vel,
        "projected_gravity": projected_gravity(q),
        "command": xp.stack(
            [cmd[:, 0] * scales.lin_vel, cmd[:, 1] * scales.lin_vel, cmd[:, 2] * scales.ang_vel], axis=1
        ),
        "joint_pos": (jq - q0) * scales.joint_pos,
        "joint_vel": jdq * scales.joint_vel,
        "prev_action": prev,
    }
    layout = observation_layout(n)
    obs = xp.concat([xp.astype(blocks[name], cmd.dtype) for name, _ in layout], axis=1)
    return xp.astype(xp.clip(obs, -scales.clip, scales.clip), xp.float32)
