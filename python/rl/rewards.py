"""Reward terms of the paper (Table II, Eq. 1-2), one small named function each.

A term is used by a config entry ``rl.terms.RewardTerm(func, weight, **params)``: its
parameters with defaults are constants (set in the entry), the others are the step's
quantities of the same names (``rl.quantities.StepQuantities``).

Every term returns the *unweighted* value, an (N,) floating array over the N
environments (numpy arrays in, numpy out; torch tensors in, tensors on their device out:
each function takes its array namespace from its inputs, :mod:`gaitopt.arrays`); the environment multiplies it by the
preset's weight (and by the
policy period dt, legged_gym style, see :func:`combine`).  Sign conventions:
penalties are returned positive and get negative weights.

``TERMS`` lists them by name (the function's), for ``--weight TERM=W`` and the logs.
"""

from __future__ import annotations

from typing import Any, Callable, Mapping

import numpy as np

from gaitopt.arrays import float_dtype, namespace
from rl.terms import Joints

#: the joints kept near the standing pose by :func:`joint_deviation` (an env resolves a
#: ``rl.terms.Joints`` to indices; called directly, a term takes an index array)
POSTURE_JOINTS = Joints(include=("hip_roll", "torso", "shoulder_roll", "shoulder_yaw", "elbow"))


def imitation_joints(q, q_ref, command_yaw, joints=None, sigma: float = 0.2, turn_rate: float | None = None):
    """Eq. 1: exp(-sum_i (q_i - q*_i)^2 / sigma) over the imitated ``joints`` (indices; None: all);
    q, q_ref (N, n) the joint positions and the library's reference [rad].

    With ``turn_rate`` [rad/s] the value is scaled by :func:`turn_fade` of the commanded yaw
    rate command_yaw (N,): the library has straight gaits only.  None: Eq. 1 as it stands.
    """
    xp = namespace(q, q_ref)
    if joints is not None:
        q, q_ref = q[:, joints], q_ref[:, joints]
    return xp.exp(-xp.sum(xp.square(q - q_ref), axis=1) / sigma) * turn_fade(command_yaw, turn_rate)


def imitation_feet(feet_rel_com, feet_ref, command_yaw, sigma: float = 0.1, turn_rate: float | None = None):
    """Eq. 2: exp(-sum_{i=0..1} |x_i - x*_i| / sigma); feet (N, 2, 3) sole positions relative to the CoM [m].

    |.| is the Euclidean distance of each foot's 3-vector.  ``turn_rate``: as :func:`imitation_joints`.
    """
    xp = namespace(feet_rel_com, feet_ref)
    value = xp.exp(-xp.sum(xp.linalg.vector_norm(feet_rel_com - feet_ref, axis=2), axis=1) / sigma)
    return value * turn_fade(command_yaw, turn_rate)


def imitation_com_vel(vel_xy, com_vel_ref, sigma: float = 0.25, kernel: str = "abs"):
    """The reference's CoM velocity: k(|V_xy - V*_xy|) with the tracking kernel k (:func:`_kernel`).

    vel_xy (N, 2) the base velocity in the base frame [m/s]; com_vel_ref (N, 3) the library's
    CoM velocity at the env's phase and command, heading-frame axes
    (``gaitopt.gaits.library.com_velocity``: the stance sole's motion; its mean over a cycle
    is the command).  DeepMimic's centre-of-mass term: what the imitation of joints and feet
    relative to the CoM leaves free is how fast the body moves over the ground.  Not faded
    under turning commands: the straight gait's velocity is the turn's too.
    """
    return tracking_lin_vel(com_vel_ref[:, :2], vel_xy, sigma, kernel)  # the reference's velocity as the target


def turn_fade(command_yaw, turn_rate: float | None):
    """1 / (1 + (w*_z / turn_rate)^2) of the commanded yaw rate w*_z (N,) [rad/s]; 1 for ``turn_rate`` None.

    The weight the imitation terms keep under a turning command: the gait library holds
    straight gaits (vx, vy) only, and imitating them while turning fights the turn (a step of a
    turn at 1 rad/s and 0.5 m/s has the inner foot at 0.4 m/s and the outer at 0.6 m/s).
    """
    if turn_rate is None:
        return 1.0
    xp = namespace(command_yaw)
    return 1.0 / (1.0 + xp.square(command_yaw / turn_rate))


#: Tracking kernels: "abs" is the paper's exp(-|e| / sigma), "square" legged_gym's exp(-e^2 / sigma).
TRACKING_KERNELS = ("abs", "square")


def _kernel(err, sigma: float, kernel: str):
    xp = namespace(err)
    if kernel == "abs":
        return xp.exp(-err / sigma)
    if kernel == "square":
        return xp.exp(-xp.square(err) / sigma)
    raise ValueError(f"unknown tracking kernel {kernel!r}; choose one of {TRACKING_KERNELS}")


def tracking_lin_vel(command_xy, vel_xy, sigma: float = 0.25, kernel: str = "abs"):
    """exp(-||V*_xy - V_xy|| / sigma) ("abs") or exp(-||.||^2 / sigma) ("square"); (N, 2) [m/s]."""
    xp = namespace(command_xy, vel_xy)
    return _kernel(xp.linalg.vector_norm(command_xy - vel_xy, axis=1), sigma, kernel)


def tracking_ang_vel(command_yaw, yaw_rate, sigma: float = 0.25, kernel: str = "abs"):
    """exp(-|w*_z - w_z| / sigma) ("abs") or exp(-|.|^2 / sigma) ("square"); (N,) yaw rates [rad/s].

    In an env ``yaw_rate`` is the body's (the paper); the fast recipe takes the 0.5 s low-pass of
    the world yaw rate instead (``yaw_rate=Quantity("yaw_rate_lp")``)."""
    xp = namespace(command_yaw, yaw_rate)
    return _kernel(xp.abs(command_yaw - yaw_rate), sigma, kernel)


def no_fly(foot_force, threshold: float = 0.1):
    """[sum_i [F_i > threshold] == 1]: 1 when exactly one foot is loaded; foot_force (N, 2) [N]."""
    xp = namespace(foot_force)
    return xp.astype(xp.sum(xp.astype(foot_force > threshold, xp.int64), axis=1) == 1, float_dtype(xp, foot_force))


def feet_air_time(air_time, first_contact, command_xy, target: float = 0.5):
    """sum_i (t_air,i - target) * [foot i touches down now], zero for |command_xy| < 0.1.

    The paper's "sum_i t_i [F_i < 0]" is read as legged_gym's ``feet_air_time``
    (the formulation the paper cites): reward long steps, paid at touchdown.

    Args:
        air_time: (N, 2) time each foot has been in the air until this step [s].
        first_contact: (N, 2) bool, the foot touched down this step.
        command_xy: (N, 2) commanded planar velocity [m/s].
        target: air time that earns zero [s].
    """
    xp = namespace(air_time, command_xy)
    dtype = float_dtype(xp, air_time)
    rew = xp.sum((air_time - target) * xp.astype(first_contact, dtype), axis=1)
    return rew * xp.astype(xp.linalg.vector_norm(command_xy, axis=1) > 0.1, dtype)


def action_rate(action, prev_action):
    """||a_t - a_{t-1}||^2; (N, n) raw policy actions."""
    xp = namespace(action, prev_action)
    return xp.sum(xp.square(action - prev_action), axis=1)


def action_smoothness(action, prev_action, prev_prev_action):
    """||a_t - 2 a_{t-1} + a_{t-2}||^2; (N, n) raw policy actions.

    The second difference: targets that alternate between control steps (chatter) cost
    16 a^2 per joint, where a 1 Hz gait stride costs about (2 pi / 50)^4 of its amplitude^2,
    so it damps chatter while leaving the gait's own motion nearly free (action_rate
    charges that motion (2 pi / 50)^2).
    """
    xp = namespace(action, prev_action, prev_prev_action)
    return xp.sum(xp.square(action - 2.0 * prev_action + prev_prev_action), axis=1)


def motor_velocity_limit(dq, v_max, soft: float = 0.9):
    """sum_i max(|dq_i| - soft * dq_max,i, 0); dq (N, n), v_max (n,) [rad/s]."""
    xp = namespace(dq, v_max)
    return xp.sum(xp.clip(xp.abs(dq) - soft * v_max, min=0.0), axis=1)


def termination(terminated):
    """[t < t_max]: 1 where the episode ended by a fall (not by the time-out); (N,) bool."""
    xp = namespace(terminated)
    return xp.astype(terminated, float_dtype(xp))


def motor_position_limit(q, q_min, q_max, soft: float = 0.9):
    """sum_i distance of q_i outside the soft range (the central ``soft`` fraction of [q_min, q_max]) [rad]."""
    xp = namespace(q, q_min, q_max)
    mid, half = 0.5 * (q_min + q_max), 0.5 * (q_max - q_min) * soft
    return xp.sum(xp.clip(q - (mid + half), min=0.0) + xp.clip((mid - half) - q, min=0.0), axis=1)


def orientation(projected_gravity):
    """||g_xy||^2 of the body-frame gravity direction (N, 3): zero when upright."""
    xp = namespace(projected_gravity)
    return xp.sum(xp.square(projected_gravity[:, :2]), axis=1)


def lin_vel_z(vel_z):
    """V_z^2; (N,) base vertical velocity in the base frame [m/s]."""
    return namespace(vel_z).square(vel_z)


def torques(tau):
    """||tau||^2; (N, n) actuator torques [N m]."""
    xp = namespace(tau)
    return xp.sum(xp.square(tau), axis=1)


def alive(height):
    """1 for every env (a constant per-step bonus; with the positive clip it keeps penalties active);
    ``height`` (N,) only gives the shape and kind of the result."""
    return namespace(height).ones_like(height)


def ang_vel_xy(ang_vel_body):
    """||w_xy||^2 of the base angular velocity (N, 3) in the body frame [rad/s]: roll and pitch rates."""
    xp = namespace(ang_vel_body)
    return xp.sum(xp.square(ang_vel_body[:, :2]), axis=1)


def base_height(height, standing_height: float, fraction: float = 0.97):
    """(z_base - fraction * standing_height)^2; (N,) base height above the floor [m], the
    robot's standing base height [m]."""
    return namespace(height).square(height - fraction * standing_height)


def feet_contact_phase(contact, stance):
    """Mean over the feet of +1 where the contact state matches the clock's stance mask, else -0.3.

    The clock-driven gait pattern of humanoid-gym (``feet_contact_number``).

    Args:
        contact: (N, 2) bool, foot loaded (left, right).
        stance: (N, 2) bool, the foot should be in stance at this phase (:func:`stance_mask`).
    """
    xp = namespace(contact, stance)
    match = xp.astype(contact == stance, float_dtype(xp))
    return xp.mean(1.3 * match - 0.3, axis=1)


def stance_mask(phase, standing, double_support: float = 0.05):
    """(N, 2) bool (left, right) stance schedule of the clock: right foot in [0, 0.5), left in [0.5, 1).

    The gait library's convention (phase 0 starts the right-stance domain).  Both feet
    are in stance within ``double_support`` (phase units) of each switch and when
    ``standing`` (N,) bool (a zero planar and yaw command).
    """
    xp = namespace(phase, standing)
    ph = xp.remainder(phase, 1.0)
    right = ph < 0.5
    near_switch = (xp.abs(ph - 0.5) < double_support) | (ph < double_support) | (ph > 1.0 - double_support)
    both = near_switch | standing
    return xp.stack([~right | both, right | both], axis=1)


def feet_swing_height(sole_z, stance, target: float = 0.08):
    """sum over the feet the clock puts in swing of (z_sole - target)^2; sole_z (N, 2) [m], stance (N, 2) bool.

    The swing foot is asked to be at ``target`` above the floor during its swing half of
    the cycle (:func:`stance_mask`), so the term teaches when to lift a foot, not only how
    high (unitree_rl_gym's variant penalises the height of feet that happen to be in the air).
    """
    xp = namespace(sole_z, stance)
    return xp.sum(xp.square(sole_z - target) * xp.astype(~stance, sole_z.dtype), axis=1)


def feet_slip(sole_vel_xy, contact):
    """sum over loaded feet of ||v_xy||^2; sole_vel_xy (N, 2, 2) [m/s], contact (N, 2) bool."""
    xp = namespace(sole_vel_xy, contact)
    return xp.sum(xp.sum(xp.square(sole_vel_xy), axis=2) * xp.astype(contact, sole_vel_xy.dtype), axis=1)


def feet_distance(lateral, min_dist: float = 0.14, max_dist: float = 0.35):
    """Distance of the feet's lateral separation (N,) [m] outside [min_dist, max_dist]."""
    xp = namespace(lateral)
    return xp.clip(min_dist - lateral, min=0.0) + xp.clip(lateral - max_dist, min=0.0)


def joint_deviation(q, standing_q, joints=POSTURE_JOINTS):
    """sum_i |q_i - q0_i| over the posture ``joints``; q (N, n), standing_q (n,) [rad]."""
    xp = namespace(q, standing_q)
    return xp.sum(xp.abs(q[:, joints] - standing_q[joints]), axis=1)


#: The reward terms, name (the function's) -> function, in the order their weighted values are
#: summed (``rl.managers.RewardManager``: a config's order does not change the reward).
TERMS: dict[str, Callable[..., Any]] = {
    f.__name__: f
    for f in (
        imitation_joints,
        imitation_feet,
        imitation_com_vel,
        tracking_lin_vel,
        tracking_ang_vel,
        no_fly,
        feet_air_time,
        action_rate,
        action_smoothness,
        motor_velocity_limit,
        termination,
        motor_position_limit,
        orientation,
        lin_vel_z,
        torques,
        alive,
        ang_vel_xy,
        base_height,
        feet_contact_phase,
        feet_swing_height,
        feet_slip,
        feet_distance,
        joint_deviation,
    )
}

#: Terms that read the gait library's reference.
IMITATION_TERMS = tuple(f.__name__ for f in (imitation_joints, imitation_feet, imitation_com_vel))
#: Terms of command-velocity tracking.
TRACKING_TERMS = tuple(f.__name__ for f in (tracking_lin_vel, tracking_ang_vel))


def check_terms(names) -> None:
    """ValueError naming those of ``names`` that are not reward terms (:data:`TERMS`)."""
    bad = sorted(k for k in names if k not in TERMS)
    if bad:
        raise ValueError(f"unknown reward term(s) {bad}; known: {', '.join(sorted(TERMS))}")


def combine(
    terms: Mapping[str, np.ndarray],
    weights: Mapping[str, float],
    dt: float,
    only_positive: bool = True,
) -> tuple[np.ndarray, dict[str, np.ndarray]]:
    """Weighted sum of the terms, legged_gym style.

    r = sum_{k != termination} w_k * dt * term_k, clipped at 0 if
    ``only_positive``; then + w_termination * dt * termination (the
    termination penalty is never clipped away).

    Args:
        terms: name -> (N,) unweighted values (only those to be summed).
        weights: name -> weight (missing = 0).
        dt: policy period [s].
        only_positive: clip the sum of the non-termination terms at zero.

    Returns:
        (total (N,), weighted: name -> (N,) w_k * dt * term_k).
    """
    weighted = {k: weights.get(k, 0.0) * dt * v for k, v in terms.items()}
    if not terms:
        return np.zeros(0), weighted
    first = next(iter(weighted.values()))
    xp = namespace(first)
    total = xp.zeros_like(first)
    for k, v in weighted.items():
        if k != "termination":
            total = total + v
    if only_positive:
        total = xp.clip(total, min=0.0)
    if "termination" in weighted:
        total = total + weighted["termination"]
    return total, weighted
