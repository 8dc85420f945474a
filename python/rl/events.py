"""Event terms: what changes the simulation besides the policy, one small named function each.

An event is ``func(env, ids, rng, **params)``: it changes the simulation of environments ``ids``
((k,) int64 indices in the env's array namespace), drawing from ``rng`` (``rl.backend``'s
generator; a numpy Generator for startup events).  Its config entry ``rl.terms.EventTerm`` says
when it runs: "startup" (once, all envs, when the env is built), or "interval" (each env at
random times, a Poisson process).
"""

from __future__ import annotations

import numpy as np


def randomize_physics(
    env,
    ids,
    rng: np.random.Generator,
    friction: tuple[float, float] = (0.5, 1.25),
    added_base_mass: tuple[float, float] = (-3.0, 3.0),
    link_mass_scale: tuple[float, float] = (0.95, 1.05),
    armature_scale: tuple[float, float] = (1.0, 1.0),
) -> None:
    """Per-env friction, masses and armature, drawn on the host (startup: ``ids`` are all envs).

    friction: sliding friction coefficient of all contacts, uniform.  added_base_mass: mass
    added to the pelvis [kg], uniform.  link_mass_scale: scale of every link mass (inertias
    alike), uniform.  armature_scale: scale of every joint's armature (reflected rotor inertia),
    per joint, uniform; (0, 1) spans the robot's value down to none, as PyBullet simulates it.
    Sets ``env.friction`` and ``env.added_base_mass`` (N,).
    """
    N, m = env.num_envs, env.model
    mu = rng.uniform(*friction, size=N)
    scale = rng.uniform(*link_mass_scale, size=(N, 1))
    mass = m.body_mass[None, :] * scale
    inertia = m.body_inertia[None, :, :] * scale[:, :, None]
    root = env.index.root_body
    added = rng.uniform(*added_base_mass, size=N)
    base_mass = m.body_mass[root] * scale[:, 0]
    mass[:, root] = np.maximum(base_mass + added, 0.2 * base_mass)
    inertia[:, root] *= (mass[:, root] / base_mass)[:, None]
    env.friction = mu
    env.added_base_mass = mass[:, root] - base_mass
    armature = None
    if tuple(armature_scale) != (1.0, 1.0):
        armature = m.dof_armature[None, :] * rng.uniform(*armature_scale, size=(N, m.nv))
    env.backend.set_params(mu, mass, inertia, armature)


def push_base(env, ids, rng, lin_vel: float = 0.5, ang_vel: float = 0.4, curriculum: bool = False) -> None:
    """An instantaneous base velocity change: uniform in +-``lin_vel`` [m/s] in x and y and in
    +-``ang_vel`` [rad/s] about each axis; with ``curriculum`` scaled by the command curriculum's
    level (gentle pushes while the command ranges are narrow)."""
    k = ids.shape[0]
    v = env.index.base_qvel
    scale = env.commands_manager.level if curriculum else 1.0
    dv = env._zeros((k, 6))
    dv[:, :2] = rng.uniform(-lin_vel, lin_vel, (k, 2)) * scale
    dv[:, 3:6] = rng.uniform(-ang_vel, ang_vel, (k, 3)) * scale
    env._qvel[ids, v : v + 6] += env.xp.astype(dv, env._qvel.dtype)
