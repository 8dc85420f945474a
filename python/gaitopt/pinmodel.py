"""The numeric Pinocchio model of a robot, in the optimizer's configuration convention.

Convention (identical to the C++ HZD core, ``cpp/hzd/src/robot_model.cpp``): the
floating base is the Pinocchio composite joint ``Translation + SphericalZYX``
named ``"root"``, so for a robot with ``n`` actuated joints

* ``q = [x, y, z, yaw, pitch, roll, q_joints (n)]``, ``nq = 6 + n``;
* ``v = dq/dt`` (``nv = nq``): base linear velocity in the world frame, then the
  Euler-angle rates (yaw, pitch, roll rates), then the joint rates.

The base orientation is ``R = Rz(yaw) Ry(pitch) Rx(roll)``.  ``pinocchio.integrate``
and ``pinocchio.difference`` are plain ``+``/``-`` in this chart.

Rotor armature (not representable in URDF) is put on ``model.armature[6:]``;
``pinocchio.rnea`` and ``pinocchio.crba`` include it.  The actuation matrix is
``B = [0 (6, n); I (n, n)]`` (:func:`actuation_matrix`).
"""

from __future__ import annotations

import numpy as np
import pinocchio

from gaitopt.robot import RobotError, RobotSpec

__all__ = [
    "ROOT_JOINT",
    "NB",
    "build_model",
    "actuation_matrix",
    "frame_id",
    "euler_zyx_to_matrix",
    "matrix_to_euler_zyx",
    "euler_zyx_to_quat_wxyz",
]

#: Name of the floating-base joint (same as the C++ core).
ROOT_JOINT = "root"
#: Number of floating-base coordinates (3 translation + 3 ZYX Euler angles).
NB = 6


def build_model(spec: RobotSpec) -> tuple[pinocchio.Model, pinocchio.Data]:
    """Build the Pinocchio model of ``spec`` with the Translation + SphericalZYX base.

    Args:
        spec: the loaded robot (its ``urdf_path``, ``joint_names``, ``armature``).
    Returns:
        ``(model, data)``; ``model.nq == model.nv == 6 + spec.nu``, joints in
        ``spec.joint_names`` order, ``model.armature[6:] == spec.armature``.
    Raises:
        RobotError: unreadable URDF, or its actuated joints differ from
            ``spec.joint_names`` (one-line message).
    """
    root = pinocchio.JointModelComposite()
    root.addJoint(pinocchio.JointModelTranslation())
    root.addJoint(pinocchio.JointModelSphericalZYX())
    try:
        model = pinocchio.buildModelFromUrdf(str(spec.urdf_path), root, ROOT_JOINT)
    except (ValueError, RuntimeError, OSError) as exc:
        raise RobotError(f"cannot build the Pinocchio model from {spec.urdf_path}: {exc}") from None
    names = tuple(model.names[i] for i in range(2, model.njoints))
    if names != tuple(spec.joint_names):
        raise RobotError(f"{spec.urdf_path}: joints {list(names)} differ from params.yaml "
                         f"joint_order {list(spec.joint_names)}")
    if model.nv != NB + spec.nu or model.nq != NB + spec.nu:
        raise RobotError(f"{spec.urdf_path}: expected nq = nv = {NB + spec.nu}, got "
                         f"nq = {model.nq}, nv = {model.nv} (non-revolute joints?)")
    arm = np.zeros(model.nv)
    arm[NB:] = spec.armature
    model.armature = arm
    return model, model.createData()


def actuation_matrix(model: pinocchio.Model) -> np.ndarray:
    """B (nv, nv - 6): maps joint torques u (n,) to generalised forces (base rows zero)."""
    B = np.zeros((model.nv, model.nv - NB))
    B[NB:, :] = np.eye(model.nv - NB)
    return B


def frame_id(model: pinocchio.Model, name: str) -> int:
    """Index of frame ``name``; RobotError (one line) if absent."""
    if not model.existFrame(name):
        raise RobotError(f"frame '{name}' not in the Pinocchio model")
    return int(model.getFrameId(name))


def euler_zyx_to_matrix(euler: np.ndarray) -> np.ndarray:
    """Rotation matrices from ZYX Euler angles.

    Args:
        euler: (..., 3) [yaw, pitch, roll] in rad.
    Returns:
        (..., 3, 3) ``Rz(yaw) Ry(pitch) Rx(roll)``.
    """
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


def matrix_to_euler_zyx(R: np.ndarray) -> np.ndarray:
    """Inverse of :func:`euler_zyx_to_matrix` (pitch in [-pi/2, pi/2]).  (..., 3, 3) -> (..., 3)."""
    R = np.asarray(R, dtype=float)
    yaw = np.arctan2(R[..., 1, 0], R[..., 0, 0])
    pitch = np.arcsin(np.clip(-R[..., 2, 0], -1.0, 1.0))
    roll = np.arctan2(R[..., 2, 1], R[..., 2, 2])
    return np.stack([yaw, pitch, roll], axis=-1)


def euler_zyx_to_quat_wxyz(euler: np.ndarray) -> np.ndarray:
    """Unit quaternions (w, x, y, z) of ZYX Euler angles; (..., 3) -> (..., 4), w >= 0."""
    e = 0.5 * np.asarray(euler, dtype=float)
    cy, sy = np.cos(e[..., 0]), np.sin(e[..., 0])
    cp, sp = np.cos(e[..., 1]), np.sin(e[..., 1])
    cr, sr = np.cos(e[..., 2]), np.sin(e[..., 2])
    quat = np.stack([
        cr * cp * cy + sr * sp * sy,
        sr * cp * cy - cr * sp * sy,
        cr * sp * cy + sr * cp * sy,
        cr * cp * sy - sr * sp * cy,
    ], axis=-1)
    return np.where(quat[..., :1] < 0, -quat, quat)
