"""Loading the robot into PyBullet: one place for the URDF flags and the joint / link indices.

Used by the benchmark simulator (``eval.sim``) and the library video (``gaitopt inspect
--video``).  PyBullet is passed in (``import pybullet as p``; this module does not import it),
so that the robot layer stays importable without it.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from gaitopt.robot.errors import RobotError
from gaitopt.robot.spec import RobotSpec

__all__ = ["PyBulletBody", "load_body"]


@dataclass(frozen=True)
class PyBulletBody:
    """A robot loaded into a PyBullet client.

    Attributes:
        body: the multibody id.
        joints: (n,) PyBullet joint indices of ``spec.joint_names`` (canonical order).
        link_index: link name -> PyBullet link index (the base link -> -1).
        base_inertial: (position (3,), quaternion xyzw (4,)) of the base's inertial frame in
            the base link frame: PyBullet places a base by its inertial frame.
    """

    body: int
    joints: tuple[int, ...]
    link_index: dict[str, int]
    base_inertial: tuple[np.ndarray, np.ndarray]


def load_body(p: Any, spec: RobotSpec, client: int, *, fixed_base: bool = False) -> PyBulletBody:
    """Load ``spec.urdf_path`` into PyBullet client ``client`` (inertias from the URDF).

    Args:
        p: the ``pybullet`` module.
        spec: the robot.
        client: the physics client id (``p.connect(...)``).
        fixed_base: fix the base in the world.
    Raises:
        RobotError: the URDF lacks some of ``spec.joint_names`` as revolute joints.
    """
    p.setAdditionalSearchPath(str(spec.urdf_path.parent), physicsClientId=client)
    body = p.loadURDF(
        str(spec.urdf_path), useFixedBase=fixed_base, flags=p.URDF_USE_INERTIA_FROM_FILE, physicsClientId=client
    )
    link_index: dict[str, int] = {spec.base_link: -1}
    revolute: dict[str, int] = {}
    for i in range(p.getNumJoints(body, physicsClientId=client)):
        info = p.getJointInfo(body, i, physicsClientId=client)
        link_index[info[12].decode()] = i
        if info[2] == p.JOINT_REVOLUTE:
            revolute[info[1].decode()] = i
    missing = [n for n in spec.joint_names if n not in revolute]
    if missing:
        raise RobotError(f"URDF {spec.urdf_path} lacks joints {missing}")
    dyn = p.getDynamicsInfo(body, -1, physicsClientId=client)
    return PyBulletBody(
        body=body,
        joints=tuple(revolute[n] for n in spec.joint_names),
        link_index=link_index,
        base_inertial=(np.asarray(dyn[3], dtype=float), np.asarray(dyn[4], dtype=float)),
    )
