"""The Controller protocol shared by every controller of the benchmark.

A controller is called at its own rate (``rate_hz``, 50 Hz by default; the
harness's physics loop runs at 1 kHz) with the measured :class:`RobotState`
and the command (vx [m/s], vy [m/s], yaw rate [rad/s]) in the heading frame.
It returns joint position targets ((n,) array: the harness uses the robot's
PD gains) or a :class:`~eval.sim.JointCommand` (targets, velocity targets,
feed-forward torques, own gains).
"""

from __future__ import annotations

import copy
from typing import Protocol, runtime_checkable

import numpy as np

from eval.sim import JointCommand, RobotState


@runtime_checkable
class Controller(Protocol):
    """Attributes:
    name: short label used in the report.
    rate_hz: the control rate [Hz] (divides the 1 kHz physics rate).
    phase: current gait-cycle phase in [0, 1) (NaN if the controller has none).
    frequency: current gait-cycle frequency [Hz] (NaN if none).
    """

    name: str
    rate_hz: float
    phase: float
    frequency: float

    def reset(self, state: RobotState, command: np.ndarray) -> None:
        """Start a trial from ``state`` with command (3,)."""

    def act(self, state: RobotState, command: np.ndarray, t: float) -> np.ndarray | JointCommand:
        """One control step at time ``t`` [s]: (n,) joint targets or a JointCommand."""


def controller_state(ctrl) -> dict | None:
    """A copy of what a controller changes while it runs, the attributes named by its
    ``STATE`` tuple; None for a controller without one (its episodes cannot be resumed
    from a snapshot). Everything else a controller holds must be fixed after ``reset``."""
    names = getattr(ctrl, "STATE", None)
    return None if names is None else {k: copy.deepcopy(getattr(ctrl, k)) for k in names}


def set_controller_state(ctrl, state: dict) -> None:
    """Put back a :func:`controller_state` copy (copied again: the snapshot is reused)."""
    for k, v in state.items():
        setattr(ctrl, k, copy.deepcopy(v))


class StandController:
    """PD to the standing pose with the robot's gains (no stepping, no phase).

    Args:
        robot: the :class:`gaitopt.robot.RobotSpec`.
        rate_hz: control rate.
    """

    name = "stand"
    STATE = ()  # nothing changes while it runs

    def __init__(self, robot, rate_hz: float = 50.0):
        self.robot = robot
        self.rate_hz = float(rate_hz)
        self.phase = float("nan")
        self.frequency = float("nan")
        self._target = np.asarray(robot.standing_q, dtype=float).copy()

    def reset(self, state: RobotState, command: np.ndarray) -> None:
        pass

    def act(self, state: RobotState, command: np.ndarray, t: float) -> np.ndarray:
        return self._target
