"""Which robot a command means: ``--robot NAME|DIR``, else the robot a gait file names.

``--robot`` takes a robot folder or the name of a bundled one (``g1``, ``talos``,
``humanoid23``: :func:`gaitopt.robot.spec.load_robot` resolves it).  A command that reads a
gait file or library (``gaitopt verify``, ``gaitopt inspect``) without ``--robot`` uses the
bundled robot named by the file's ``robot_name`` attribute when there is one, so that
``gaitopt verify g1.h5`` checks a G1 gait against the G1.
"""

from __future__ import annotations

import os

import h5py

from gaitopt.robot.spec import DEFAULT_ROBOT, default_robot_dir

__all__ = ["robot_for_file"]


def robot_for_file(path: str | os.PathLike, robot: str | None) -> str | None:
    """``robot`` if given; else the bundled robot the gait file ``path`` was made for (its
    root attribute ``robot_name``), or None (the default robot) when the file names none,
    names the default one or one that is not bundled, or cannot be read (the command that
    reads it reports that)."""
    if robot is not None:
        return robot
    try:
        with h5py.File(path, "r") as f:
            name = f.attrs.get("robot_name")
    except (OSError, ValueError, TypeError):
        return None
    if isinstance(name, bytes):
        name = name.decode("utf-8", errors="replace")
    if not isinstance(name, str) or not name or name == DEFAULT_ROBOT or os.sep in name:
        return None
    return (
        name
        if (default_robot_dir(name) / "robot.yaml").is_file() or (default_robot_dir(name) / "params.yaml").is_file()
        else None
    )
