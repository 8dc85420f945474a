"""The numeric Pinocchio model of a robot, in the optimizer's configuration convention.

Convention (identical to the C++ HZD core, ``cpp/hzd/src/robot_model.cpp``): the
floating base is the Pinocchio composite joint ``Translation + SphericalZYX``
named ``"root"``, so for a robot with ``n`` actuated joints

* ``q = [x, y, z, yaw, pitch, roll, q_joints (n)]``, ``nq = 6 + n``;
* ``v = dq/dt`` (``nv = nq``): base linear velocity in the world frame, then the
  Euler-angle rates (yaw, pitch, roll rates), then the joint rates.

The base orientation is ``R = Rz(yaw) Ry(pitch) Rx(roll)``
(:func:`gaitopt.robot.rotations.euler_zyx_to_matrix`).  ``pinocchio.integrate``
and ``pinocchio.difference`` are plain ``+``/``-`` in this chart.

Rotor armature (not representable in URDF) is put on ``model.armature[6:]``;
``pinocchio.rnea`` and ``pinocchio.crba`` include it.  The actuation matrix is
``B = [0 (6, n); I (n, n)]`` (:func:`actuation_matrix`).
"""

from __future__ import annotations

import numpy as np
import pinocchio

from gaitopt.robot.errors import RobotError
from gaitopt.robot.spec import RobotSpec

__all__ = [
    "ROOT_JOINT",
    "NB",
    "build_model",
    "actuation_matrix",
    "frame_id",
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
        raise RobotError(
            f"{spec.urdf_path}: joints {list(names)} differ from params.yaml joint_order {list(spec.joint_names)}"
        )
    if model.nv != NB + spec.nu or model.nq != NB + spec.nu:
        raise RobotError(
            f"{spec.urdf_path}: expected nq = nv = {NB + spec.nu}, got "
            f"nq = {model.nq}, nv = {model.nv} (non-revolute joints?)"
        )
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
