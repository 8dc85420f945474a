"""The robot layer: params.yaml, the robot spec, the mirror map, rotations, model generation.

Modules (each importable on its own; this layer imports nothing else of the project):

* :mod:`~gaitopt.robot.params` -- read, validate and expand ``params.yaml``;
* :mod:`~gaitopt.robot.spec` -- :func:`load_robot` -> :class:`RobotSpec`;
* :mod:`~gaitopt.robot.mirror` -- THE sagittal mirror map (joints, states, wrenches);
* :mod:`~gaitopt.robot.rotations` -- Euler angles, quaternions, rotation matrices;
* :mod:`~gaitopt.robot.pinmodel` -- the numeric Pinocchio model (imports pinocchio);
* :mod:`~gaitopt.robot.pybullet` -- loading the robot into PyBullet (imports pybullet lazily);
* :mod:`~gaitopt.robot.modelgen` -- URDF and MJCF generated from ``params.yaml``
  (``python -m gaitopt.robot.modelgen``);
* :mod:`~gaitopt.robot.describe`, :mod:`~gaitopt.robot.importer` -- a robot imported from
  its own URDF (``robot.yaml``: docs/robot.md "Bring your own robot"), with
  :mod:`~gaitopt.robot.urdfgen`, :mod:`~gaitopt.robot.mjcfgen` (imports mujoco when called),
  :mod:`~gaitopt.robot.symmetry` and ``python -m gaitopt.robot.regenerate``;
* :mod:`~gaitopt.robot.resolve` -- which robot a command means (``--robot``, a file's robot).

The names below are re-exported for ``from gaitopt.robot import load_robot``; this package's
``__init__`` imports numpy and PyYAML only.
"""

from gaitopt.robot.errors import RobotError
from gaitopt.robot.params import (
    AXES,
    PARAMS_FILE,
    BodyDesc,
    FrameDesc,
    JointDesc,
    ModelDesc,
    expand_params,
    forward_kinematics,
    read_params,
    standing_base_height,
)
from gaitopt.robot.spec import DEFAULT_ROBOT, ENV_ROBOTS, RobotSpec, default_robot_dir, load_robot

__all__ = [
    "RobotError",
    "RobotSpec",
    "ModelDesc",
    "BodyDesc",
    "FrameDesc",
    "JointDesc",
    "AXES",
    "PARAMS_FILE",
    "DEFAULT_ROBOT",
    "ENV_ROBOTS",
    "default_robot_dir",
    "read_params",
    "expand_params",
    "forward_kinematics",
    "standing_base_height",
    "load_robot",
]
