"""Termination terms: when an episode ends, one small named function each.

Each returns (N,) bool, True where the episode ends; its parameters with defaults are constants
(set in the config entry ``rl.terms.TerminationTerm``), the others are the step's quantities of
the same names (``rl.quantities.StepQuantities``).  A term marked ``time_out`` ends an episode
without a fall (the value function bootstraps from it).
"""

from __future__ import annotations

import numpy as np

from gaitopt.arrays import namespace


def base_too_low(height, standing_height: float, fraction: float = 0.6):
    """The base (pelvis) height (N,) [m] below ``fraction`` of the standing base height [m]."""
    return height < fraction * standing_height


def base_tilted(projected_gravity, max_tilt: float = 1.0):
    """The angle between the body z axis and the world z axis above ``max_tilt`` [rad];
    projected_gravity (N, 3) the body-frame gravity direction."""
    return projected_gravity[:, 2] > -float(np.cos(max_tilt))


def illegal_contact(fall_contact, bodies: tuple[str, ...] | None = None, subtrees: tuple[str, ...] | None = None):
    """Any of ``bodies``, or any body of the ``subtrees``, touches the floor; fall_contact (N, k)
    the contact sensors the model has for them (``rl.model.build_model`` adds one per body).
    None: the robot's base, and the torso the arms hang from with all it carries
    (``rl.model.default_fall_bodies``: pelvis and chest on humanoid23, pelvis and torso_link on
    the G1)."""
    return namespace(fall_contact).any(fall_contact > 0.5, axis=1)


def time_out(episode_length, max_episode_length: int):
    """The episode has lasted ``max_episode_length`` policy steps; episode_length (N,) int."""
    return episode_length >= max_episode_length
