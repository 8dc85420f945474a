"""The quantities of one environment step, named as the reward terms' parameters (:mod:`rl.rewards`).

:class:`StepQuantities` is built by :meth:`rl.env.HumanoidEnv.step` from what the step measured
anyway; every other quantity a term asks for is computed on first access, at most once per step.
"""

from __future__ import annotations

import functools
from typing import Any

from gaitopt.robot.rotations import yaw_rotate_inverse
from rl import rewards as R

__all__ = ["StepQuantities"]


class StepQuantities:
    """The quantities of one step, named as the reward terms' parameters.

    Those measured anyway are passed in; the others are computed on first access
    (``functools.cached_property``) and at most once per step.  Shapes: (N, ...).
    """

    #: passed in by :meth:`HumanoidEnv.step` (measured for the terminations anyway)
    MEASURED = frozenset(
        {
            "q",
            "dq",
            "lin_body",
            "ang_vel_body",
            "projected_gravity",
            "foot_force",
            "contact",
            "air_time",
            "first_contact",
            "terminated",
            "height",
        }
    )

    def __init__(self, env: Any, **known) -> None:
        expected = self.MEASURED - {"terminated"}  # set by the env once the terminations are known
        if set(known) != expected:
            raise TypeError(f"step quantities {sorted(set(known) ^ expected)} missing or unexpected")
        self._env = env
        self.__dict__.update(known)

    @functools.cached_property
    def _reference(self):
        e = self._env
        need = [
            f
            for t, f in (
                ("imitation_joints", "q"),
                ("imitation_feet", "feet_rel_com"),
                ("imitation_com_vel", "com_vel"),
            )
            if t in e.reward_manager.active_terms
        ]
        return e.library.reference(e.phase, e.commands[:, 0], e.commands[:, 1], fields=need)

    @functools.cached_property
    def q_ref(self):
        """(N, n) the library's joint reference at the phase and command (the robot's joint order)."""
        e = self._env
        return e.backend.asarray(self._reference.q[:, e._lib_cols])

    @functools.cached_property
    def feet_ref(self):
        return self._env.backend.asarray(self._reference.feet_rel_com)

    @functools.cached_property
    def com_vel_ref(self):
        """(N, 3) the library's CoM velocity at the phase and command, heading-frame axes."""
        return self._env.backend.asarray(self._reference.com_vel)

    @functools.cached_property
    def feet_rel_com(self):
        e = self._env
        feet = e._site_xpos[:, e._sole_sites] - e._subtree_com[:, e.index.root_body][:, None]
        return yaw_rotate_inverse(e.base_quat(), feet)

    @functools.cached_property
    def command_xy(self):
        return self._env.commands[:, :2]

    @functools.cached_property
    def command_yaw(self):
        return self._env.commands[:, 2]

    @functools.cached_property
    def vel_xy(self):
        return self.lin_body[:, :2]

    @functools.cached_property
    def vel_z(self):
        return self.lin_body[:, 2]

    @functools.cached_property
    def yaw_rate(self):
        """(N,) the body yaw rate [rad/s]."""
        return self.ang_vel_body[:, 2]

    @functools.cached_property
    def yaw_rate_lp(self):
        """(N,) the 0.5 s low-pass of the world yaw rate [rad/s]."""
        return self._env._vel_lp[:, 2]

    @functools.cached_property
    def action(self):
        return self._env.actions

    @functools.cached_property
    def prev_action(self):
        return self._env.prev_actions

    @functools.cached_property
    def prev_prev_action(self):
        return self._env.prev_prev_actions

    @functools.cached_property
    def v_max(self):
        return self._env.v_max

    @functools.cached_property
    def q_min(self):
        return self._env.q_min

    @functools.cached_property
    def q_max(self):
        return self._env.q_max

    @functools.cached_property
    def tau(self):
        e = self._env
        return e._act_force if e._ctrl_is_joint_order else e._act_force[:, e._cj]

    @functools.cached_property
    def standing_q(self):
        """(n,) the standing pose [rad]."""
        return self._env.standing_q

    @functools.cached_property
    def standing_height(self):
        """The robot's standing base height [m]."""
        return self._env.robot.standing_base_height

    @functools.cached_property
    def episode_length(self):
        """(N,) int64 policy steps since the episode started."""
        return self._env.episode_length

    @functools.cached_property
    def max_episode_length(self):
        """Policy steps of the episode-length limit."""
        return self._env.max_episode_length

    @functools.cached_property
    def fall_contact(self):
        """(N, k) the floor-contact sensors of the bodies whose contact ends an episode."""
        e = self._env
        return e._sensordata[:, e._fall_adr]

    @functools.cached_property
    def stance(self):
        e = self._env
        xp = e.xp
        standing = (xp.linalg.vector_norm(e.commands[:, :2], axis=1) < 0.1) & (xp.abs(e.commands[:, 2]) < 0.1)
        return R.stance_mask(e.phase, standing, e.cfg.rewards.double_support)

    @functools.cached_property
    def _sole(self):
        return self._env._site_xpos[:, self._env._sole_sites]  # a copy (index array)

    @functools.cached_property
    def sole_z(self):
        return self._sole[:, :, 2]

    @functools.cached_property
    def sole_vel_xy(self):
        e = self._env
        vel = (self._sole[:, :, :2] - e._prev_sole[:, :, :2]) / e.dt
        return e.xp.where(e.xp.isnan(vel), 0.0, vel)

    @functools.cached_property
    def lateral(self):
        d = (self._sole[:, 0] - self._sole[:, 1])[:, None]
        return yaw_rotate_inverse(self._env.base_quat(), d)[:, 0, 1]
