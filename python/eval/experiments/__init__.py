"""Experiments of the benchmark.  Each has ``make_trials``, ``run(trial)`` (in a
worker), ``analyze(results)`` and usually ``plot``.  :data:`EXPERIMENTS` maps a
trial's ``experiment`` field to the object whose ``run`` executes it."""

from __future__ import annotations

from types import SimpleNamespace

from eval.experiments import push
from eval.experiments.locomotion import Tracking, VelocityStep, Walk, YawRate

EXPERIMENTS = {
    push.NAME: SimpleNamespace(run=push.run),
    VelocityStep.NAME: VelocityStep,
    Tracking.NAME: Tracking,
    YawRate.NAME: YawRate,
    Walk.NAME: Walk,
    "video": SimpleNamespace(run=lambda trial: __import__("eval.video", fromlist=["render_walk"]).render_walk(trial)),
}

ORDER = ("velocity_step", "tracking", "yaw", "push", "walk")
