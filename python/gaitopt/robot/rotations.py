"""Rotation helpers, one copy for the whole project (vectorised over leading axes).

The per-step ones (:func:`quat_mul`, :func:`quat_rotate`, :func:`quat_rotate_inverse`,
:func:`projected_gravity`, :func:`yaw_of_quat`, :func:`yaw_rotate_inverse`) take numpy
arrays or torch tensors and return the same kind (:mod:`gaitopt.arrays`); the others
are numpy.

Conventions: ZYX Euler angles ``[yaw, pitch, roll]`` with ``R = Rz(yaw) Ry(pitch) Rx(roll)``
(the optimizer's floating base, :mod:`gaitopt.robot.pinmodel`); quaternions are ``wxyz``
(MuJoCo, the gait library) unless a name says ``xyzw`` (PyBullet, scipy); a quaternion
rotates body-frame vectors into the world frame.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from gaitopt.arrays import as_float

__all__ = [
    "axis_rotation",
    "euler_zyx_to_matrix",
    "matrix_to_euler_zyx",
    "euler_zyx_to_quat_wxyz",
    "quat_wxyz_to_xyzw",
    "quat_xyzw_to_wxyz",
    "quat_to_matrix",
    "matrix_to_quat_wxyz",
    "quat_mul",
    "quat_rotate",
    "quat_rotate_inverse",
    "projected_gravity",
    "yaw_of_quat",
    "yaw_rotate_inverse",
]


def axis_rotation(axis: str, angle: float) -> np.ndarray:
    """(3, 3) rotation by ``angle`` [rad] about the unit axis "x", "y" or "z"."""
    c, s = np.cos(angle), np.sin(angle)
    if axis == "x":
        return np.array([[1, 0, 0], [0, c, -s], [0, s, c]])
    if axis == "y":
        return np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]])
    return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])


def euler_zyx_to_matrix(euler: Any) -> np.ndarray:
    """Rotation matrices from ZYX Euler angles: (..., 3) [yaw, pitch, roll] -> (..., 3, 3)."""
    e = np.asarray(euler, dtype=float)
    cy, sy = np.cos(e[..., 0]), np.sin(e[..., 0])
    cp, sp = np.cos(e[..., 1]), np.sin(e[..., 1])
    cr, sr = np.cos(e[..., 2]), np.sin(e[..., 2])
    R = np.empty(e.shape[:-1] + (3, 3))
    R[..., 0, 0] = cy * cp
    R[..., 0, 1] = cy * sp * sr - sy * cr
    R[..., 0, 2] = cy * sp * cr + sy * sr
    R[..., 1, 0] = sy * cp
    R[..., 1, 1] = sy * sp * sr + cy * cr
    R[..., 1, 2] = sy * sp * cr - cy * sr
    R[..., 2, 0] = -sp
    R[..., 2, 1] = cp * sr
    R[..., 2, 2] = cp * cr
    return R


def matrix_to_euler_zyx(R: Any) -> np.ndarray:
    """Inverse of :func:`euler_zyx_to_matrix` (pitch in [-pi/2, pi/2]).  (..., 3, 3) -> (..., 3)."""
    R = np.asarray(R, dtype=float)
    yaw = np.arctan2(R[..., 1, 0], R[..., 0, 0])
    pitch = np.arcsin(np.clip(-R[..., 2, 0], -1.0, 1.0))
    roll = np.arctan2(R[..., 2, 1], R[..., 2, 2])
    return np.stack([yaw, pitch, roll], axis=-1)


def euler_zyx_to_quat_wxyz(euler: Any) -> np.ndarray:
    """Unit quaternions (w, x, y, z) of ZYX Euler angles; (..., 3) -> (..., 4), w >= 0."""
    e = 0.5 * np.asarray(euler, dtype=float)
    cy, sy = np.cos(e[..., 0]), np.sin(e[..., 0])
    cp, sp = np.cos(e[..., 1]), np.sin(e[..., 1])
    cr, sr = np.cos(e[..., 2]), np.sin(e[..., 2])
    quat = np.stack(
        [
            cr * cp * cy + sr * sp * sy,
            sr * cp * cy - cr * sp * sy,
            cr * sp * cy + sr * cp * sy,
            cr * cp * sy - sr * sp * cy,
        ],
        axis=-1,
    )
    return np.where(quat[..., :1] < 0, -quat, quat)


def quat_wxyz_to_xyzw(q: Any) -> np.ndarray:
    """(..., 4) wxyz -> (..., 4) xyzw."""
    q = np.asarray(q, dtype=float)
    return np.concatenate([q[..., 1:4], q[..., :1]], axis=-1)


def quat_xyzw_to_wxyz(q: Any) -> np.ndarray:
    """(..., 4) xyzw -> (..., 4) wxyz."""
    q = np.asarray(q, dtype=float)
    return np.concatenate([q[..., 3:4], q[..., :3]], axis=-1)


def quat_to_matrix(q: Any) -> np.ndarray:
    """(..., 4) unit quaternions wxyz -> (..., 3, 3) rotation matrices (world <- body)."""
    q = np.asarray(q, dtype=float)
    w, x, y, z = q[..., 0], q[..., 1], q[..., 2], q[..., 3]
    R = np.empty(q.shape[:-1] + (3, 3))
    R[..., 0, 0] = 1 - 2 * (y * y + z * z)
    R[..., 0, 1] = 2 * (x * y - z * w)
    R[..., 0, 2] = 2 * (x * z + y * w)
    R[..., 1, 0] = 2 * (x * y + z * w)
    R[..., 1, 1] = 1 - 2 * (x * x + z * z)
    R[..., 1, 2] = 2 * (y * z - x * w)
    R[..., 2, 0] = 2 * (x * z - y * w)
    R[..., 2, 1] = 2 * (y * z + x * w)
    R[..., 2, 2] = 1 - 2 * (x * x + y * y)
    return R


def matrix_to_quat_wxyz(R: Any) -> np.ndarray:
    """(..., 3, 3) rotation matrices -> (..., 4) unit quaternions wxyz with w >= 0."""
    return euler_zyx_to_quat_wxyz(matrix_to_euler_zyx(R))


def quat_mul(a: Any, b: Any):
    """Hamilton product of (..., 4) wxyz quaternions (numpy or torch: :mod:`gaitopt.arrays`)."""
    xp, a, b = as_float(a, b)
    aw, ax, ay, az = a[..., 0], a[..., 1], a[..., 2], a[..., 3]
    bw, bx, by, bz = b[..., 0], b[..., 1], b[..., 2], b[..., 3]
    return xp.stack(
        [
            aw * bw - ax * bx - ay * by - az * bz,
            aw * bx + ax * bw + ay * bz - az * by,
            aw * by - ax * bz + ay * bw + az * bx,
            aw * bz + ax * by - ay * bx + az * bw,
        ],
        axis=-1,
    )


def quat_rotate(quat_wxyz: Any, v: Any):
    """Rotate body-frame vectors into the world frame: R(q) v.  (N, 4), (N, 3) or (3,) -> (N, 3)."""
    xp, q, v = as_float(quat_wxyz, v)
    w, u = q[:, 0:1], q[:, 1:4]
    v = xp.broadcast_to(v, u.shape)
    return v * (2.0 * w * w - 1.0) + 2.0 * w * xp.linalg.cross(u, v) + 2.0 * u * xp.sum(u * v, axis=1, keepdims=True)


def quat_rotate_inverse(quat_wxyz: Any, v: Any):
    """Rotate world-frame vectors into the body frame: R(q)^T v.  Shapes as :func:`quat_rotate`."""
    xp, q, v = as_float(quat_wxyz, v)
    w, u = q[:, 0:1], q[:, 1:4]
    v = xp.broadcast_to(v, u.shape)
    return v * (2.0 * w * w - 1.0) - 2.0 * w * xp.linalg.cross(u, v) + 2.0 * u * xp.sum(u * v, axis=1, keepdims=True)


def projected_gravity(quat_wxyz: Any):
    """(N, 3) unit gravity direction (0, 0, -1) expressed in the body frame."""
    xp, q = as_float(quat_wxyz)
    w, x, y, z = q[:, 0], q[:, 1], q[:, 2], q[:, 3]
    # R(q)^T (0, 0, -1) = -(third row of R(q))
    return xp.stack([-2.0 * (x * z - w * y), -2.0 * (y * z + w * x), -(1.0 - 2.0 * (x * x + y * y))], axis=1)


def yaw_of_quat(quat_wxyz: Any):
    """Heading (yaw about world z) [rad] of (..., 4) wxyz quaternions; (...,)."""
    xp, q = as_float(quat_wxyz)
    w, x, y, z = q[..., 0], q[..., 1], q[..., 2], q[..., 3]
    return xp.atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))


def yaw_rotate_inverse(quat_wxyz: Any, v: Any):
    """Rotate (N, ..., 3) world vectors by minus the heading (yaw) of (N, 4) quaternions only."""
    xp, q, v = as_float(quat_wxyz, v)
    yaw = xp.reshape(yaw_of_quat(q), (-1,) + (1,) * (v.ndim - 2))
    c, s = xp.cos(yaw), xp.sin(yaw)
    return xp.stack([c * v[..., 0] + s * v[..., 1], -s * v[..., 0] + c * v[..., 1], v[..., 2]], axis=-1)


def heading_velocity(quat_wxyz: Any, lin_vel_world: Any, ang_vel_body: Any = None):
    """Planar base velocity in the heading (yaw-only) frame, (forward, left), and the world yaw rate.

    What the walking tests judge and the tracking errors are logged in (rl.env, rl.walktest,
    eval.experiments). Numpy arrays or torch tensors (:mod:`gaitopt.arrays`).

    Args:
        quat_wxyz: (N, 4) base orientation, world <- body.
        lin_vel_world: (N, 3) linear velocity, world frame [m/s] (of the base, or of the CoM).
        ang_vel_body: (N, 3) base angular velocity, body frame [rad/s]; None: no yaw rate.

    Returns:
        (N, 3) (forward, left, yaw rate); (N, 2) (forward, left) where ``ang_vel_body`` is None.
    """
    if ang_vel_body is None:
        xp, q, v = as_float(quat_wxyz, lin_vel_world)
    else:
        xp, q, v, w = as_float(quat_wxyz, lin_vel_world, ang_vel_body)
    yaw = yaw_of_quat(q)
    c, s = xp.cos(yaw), xp.sin(yaw)
    planar = [c * v[:, 0] + s * v[:, 1], -s * v[:, 0] + c * v[:, 1]]
    if ang_vel_body is None:
        return xp.stack(planar, axis=1)
    return xp.stack(planar + [quat_rotate(q, w)[:, 2]], axis=1)


__all__ += ["heading_velocity"]
