"""Controllers of the benchmark and the factory :func:`make_controller`.

Specs (strings, so that they travel to worker processes):

* ``"stand"`` -- PD to the standing pose (:class:`StandController`);
* ``"qp"`` -- the gait library tracked by a whole-body QP (:mod:`eval.controllers.qp`);
* ``"step"`` -- the same QP walking with ALIP foot placement and stance switched on measured
  touchdown (:mod:`eval.controllers.step`);
* ``"policy:DIR"`` (or a directory) -- an exported RL policy (:mod:`eval.controllers.policy`).
"""

from __future__ import annotations

import os

from eval import EvalError
from eval.controllers.base import Controller, StandController

__all__ = ["Controller", "StandController", "make_controller", "controller_label", "MODEL_BASED"]

#: The specs of the controllers that are not policies.
MODEL_BASED = ("stand", "qp", "step")


def controller_label(spec: str) -> str:
    """Short name for a controller spec ('stand', 'qp', 'step', or the policy directory's name)."""
    if spec in MODEL_BASED:
        return spec
    path = os.path.normpath(spec[len("policy:") :] if spec.startswith("policy:") else spec)
    name = os.path.basename(path)
    if name == "policy" and os.path.basename(os.path.dirname(path)):  # runs/<name>/policy (rl.train --out)
        name = os.path.basename(os.path.dirname(path))
    return name


def make_controller(spec: str, robot, library: str | None = None, backend: str = "weights") -> Controller:
    """Build the controller named by ``spec`` (see the module docstring).

    Args:
        spec: 'stand', 'qp', 'step' or 'policy:DIR'.
        robot: :class:`gaitopt.robot.RobotSpec`.
        library: gait library file (the QP's reference; the policy's gait frequency).
        backend: policy inference backend: 'weights' (rl.policy.load_policy), 'torchscript' or 'onnx'.
    Raises:
        EvalError: unknown spec, bad policy directory, metadata/robot mismatch.
    """
    if spec == "stand":
        return StandController(robot)
    if spec == "qp":
        from eval.controllers.qp import QPController

        if library is None:
            raise EvalError("the qp controller needs a gait library (--library FILE)")
        return QPController(robot, library)
    if spec == "step":
        from eval.controllers.step import StepController

        if library is None:
            raise EvalError("the step controller needs a gait library (--library FILE)")
        return StepController(robot, library)
    path = spec[len("policy:") :] if spec.startswith("policy:") else spec
    if not os.path.isdir(path):
        raise EvalError(f"unknown controller {spec!r}: not 'stand', 'qp', 'step' or a policy directory")
    from eval.controllers.policy import PolicyController

    return PolicyController(path, robot, library=library, backend=backend)
