"""Trials: one episode of one controller, run in worker processes.

A trial is a JSON-able dict::

    {"id": int, "experiment": str, "controller": spec, "seed": int,
     "params": {...}, "robot_dir": str, "library": str | None, "backend": str}

This module holds what the experiments share (the per-process caches of the
simulator, controllers and libraries, and :func:`run_episode`);
:mod:`eval.experiments.runner` runs trials over processes.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import Callable

import numpy as np

from eval.controllers.base import controller_state, set_controller_state
from eval.sim import PyBulletSim, RobotState, SimSnapshot
from gaitopt.robot.rotations import heading_velocity

_CACHE: dict = {}


def _robot(robot_dir: str | None):
    from gaitopt.robot import load_robot

    key = ("robot", robot_dir)
    if key not in _CACHE:
        _CACHE[key] = load_robot(robot_dir)
    return _CACHE[key]


def get_sim(robot_dir: str | None, record: bool = False) -> PyBulletSim:
    """The process's simulator for a robot (created once; again after it was closed)."""
    key = ("sim", robot_dir)
    if key not in _CACHE or not _CACHE[key].p.isConnected(physicsClientId=_CACHE[key].cid):
        _CACHE[key] = PyBulletSim(_robot(robot_dir))
    sim = _CACHE[key]
    sim.record = record
    return sim


def get_controller(
    spec: str, robot_dir: str | None, library: str | None, backend: str = "weights", reload: bool = False
):
    """The process's controller for a spec (created once; ``reload``: again from its files,
    e.g. a policy directory that was exported anew)."""
    from eval.controllers import make_controller

    key = ("ctrl", spec, robot_dir, library, backend)
    if reload or key not in _CACHE:
        _CACHE[key] = make_controller(spec, _robot(robot_dir), library=library, backend=backend)
    return _CACHE[key]


@dataclass(frozen=True)
class Settled:
    """An episode of a controller run from the standing pose to time ``t`` without a fall and
    saved there (:func:`settled_start`): ``sim`` the harness, ``ctrl`` the controller's
    :func:`~eval.controllers.base.controller_state`."""

    t: float
    sim: SimSnapshot
    ctrl: dict


def settled_start(sim: PyBulletSim, ctrl, command_fn: Callable[[float], np.ndarray], t: float) -> Settled | None:
    """The process's saved episode of ``ctrl`` under ``command_fn`` from the standing pose up to
    ``t`` s, run once and reused by every trial that starts the same way (the pushes: every
    trial of a controller is the same episode until its push, at ``settle`` s or later).
    None where the controller has no ``STATE`` or falls before ``t`` (those trials run whole).
    ``command_fn`` must be the same for every caller of one (sim, ctrl, t)."""
    key = ("settled", id(sim), id(ctrl), round(float(t) * 1e6))
    hit = _CACHE.get(key)
    if hit is not None and hit[0] is sim and hit[1] is ctrl:
        return hit[2]
    settled = None
    if getattr(ctrl, "STATE", None) is not None and not sim.record:
        log = run_episode(sim, ctrl, command_fn, t)
        if not np.isfinite(log["fall_time"]):
            settled = Settled(float(t), sim.snapshot(), controller_state(ctrl))
    _CACHE[key] = (sim, ctrl, settled)
    return settled


def run_episode(
    sim: PyBulletSim,
    ctrl,
    command_fn: Callable[[float], np.ndarray],
    duration: float,
    on_control: Callable[[float, RobotState], None] | None = None,
    stop_on_fall: bool = True,
    q0: np.ndarray | None = None,
    stop: Callable[[float], bool] | None = None,
    start: Settled | None = None,
) -> dict:
    """Run one episode from the standing pose (or from a saved ``start``).

    Args:
        sim: the simulator (reset here).
        ctrl: a Controller; its rate sets the harness's control rate.
        command_fn: t -> (3,) command (vx, vy, yaw rate).
        duration: episode length [s].
        on_control: called before every control step with (t, state) (to schedule pushes).
        stop_on_fall: end the episode at the first fall.
        q0: (n,) initial joint angles (default: the standing pose).
        stop: t -> True ends the episode at that control step, after its fall test (an
            experiment whose outcome is decided before ``duration``).
        start: continue the episode saved by :func:`settled_start` (same ``command_fn``; no
            ``q0``): the result is the one of the whole episode, but the log starts at
            ``start.t`` and ``wall_s`` counts only the part run here.
    Returns:
        a log of (K,)-sample arrays at the control rate: t, com (K, 3), com_vel
        (K, 3), v_heading (K, 2) (CoM velocity in the heading frame), yaw_rate
        (K,) (world z), base_pos (K, 3), base_quat (K, 4), q, dq (K, n),
        contact (K, 2), foot_force (K, 2), phase (K,), command (K, 3); and
        "fall_time" (s, NaN if none), "fall_reason", "energy": (E_m, E_m+) if
        sim.record, "distance" (horizontal CoM displacement), "wall_s".
    """
    wall0 = time.perf_counter()
    sim.set_control_rate(ctrl.rate_hz)
    k0 = 0
    if start is None:
        state = sim.reset(q=q0)
        ctrl.reset(state, command_fn(0.0))
    else:
        if q0 is not None:
            raise ValueError("run_episode: q0 and start exclude each other")
        sim.restore(start.sim)
        set_controller_state(ctrl, start.ctrl)
        k0 = int(round(start.t * ctrl.rate_hz))
    K = int(round(duration * ctrl.rate_hz))
    n = sim.n
    log = {
        k: np.full((K,) + s, np.nan)
        for k, s in {
            "t": (),
            "com": (3,),
            "com_vel": (3,),
            "v_heading": (2,),
            "yaw_rate": (),
            "base_pos": (3,),
            "base_quat": (4,),
            "q": (n,),
            "dq": (n,),
            "contact": (2,),
            "foot_force": (2,),
            "soles": (2, 3),
            "phase": (),
            "command": (3,),
            "tau": (n,),
        }.items()
    }
    fall_time, reason = float("nan"), ""
    k_end = K
    for k in range(k0, K):
        t = sim.t
        state = sim.state(with_com=True)
        cmd = np.asarray(command_fn(t), float)
        log["t"][k] = t
        log["com"][k] = state.com
        log["com_vel"][k] = state.com_vel
        log["v_heading"][k] = heading_velocity(state.base_quat[None], state.com_vel[None])[0]  # (forward, left)
        log["yaw_rate"][k] = (state.rotation @ state.base_ang_vel)[2]
        log["base_pos"][k] = state.base_pos
        log["base_quat"][k] = state.base_quat
        log["q"][k] = state.q
        log["dq"][k] = state.dq
        log["contact"][k] = state.contact
        log["soles"][k] = state.soles
        log["foot_force"][k] = state.foot_force
        log["command"][k] = cmd
        why = sim.fallen(state)
        if why:
            fall_time, reason = t, why
            if stop_on_fall:
                k_end = k + 1
                break
        if stop is not None and stop(t):
            k_end = k + 1
            break
        if on_control is not None:
            on_control(t, state)
        log["phase"][k] = ctrl.phase  # the phase this control step acts at
        action = ctrl.act(state, cmd, t)
        sim.step(action)
        log["tau"][k] = sim.last_tau
    log = {k: v[k0:k_end] for k, v in log.items()}
    log["fall_time"] = fall_time
    log["fall_reason"] = reason
    log["wall_s"] = time.perf_counter() - wall0
    log["sim_steps"] = sim.step_count
    return log


def get_library(path: str | None):
    """The process's GaitLibrary for a path (None -> None)."""
    if path is None:
        return None
    key = ("lib", path)
    if key not in _CACHE:
        from gaitopt.gaits.library import GaitLibrary

        _CACHE[key] = GaitLibrary.open(path)
    return _CACHE[key]


def initial_joints(robot, seed: int, noise: float = 0.01) -> np.ndarray:
    """Standing pose plus U(-noise, noise) rad per joint (seeded): the trial's initial state."""
    rng = np.random.default_rng(seed)
    return np.asarray(robot.standing_q) + rng.uniform(-noise, noise, len(robot.standing_q))
