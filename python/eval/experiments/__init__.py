"""Experiments of the benchmark.  Each has ``make_trials``, ``run(trial)`` (in a
worker), ``analyze(results)`` and usually ``plot``.  :data:`EXPERIMENTS` maps a
trial's ``experiment`` field to the object whose ``run`` executes it.

An experiment's ``VERSION`` (default 1) names what its ``run`` returns: bump it when a
metric is added or computed differently.  Each trial carries it (``version``) and
``eval.benchmark --reuse`` matches it, so an earlier run's trials of an older version are
made again instead of mixing old and new results."""

from __future__ import annotations

from types import SimpleNamespace

from eval.experiments import push
from eval.experiments.locomotion import Tracking, VelocityStep, Walk, YawRate

EXPERIMENTS = {
    push.NAME: SimpleNamespace(run=push.run, VERSION=push.VERSION),
    VelocityStep.NAME: VelocityStep,
    Tracking.NAME: Tracking,
    YawRate.NAME: YawRate,
    Walk.NAME: Walk,
    "video": SimpleNamespace(run=lambda trial: __import__("eval.video", fromlist=["render_walk"]).render_walk(trial)),
}


def result_version(experiment: str) -> int:
    """The ``VERSION`` of an experiment's results (1 where none is set)."""
    return int(getattr(EXPERIMENTS.get(experiment), "VERSION", 1))


ORDER = ("velocity_step", "tracking", "yaw", "push", "walk")
