"""The sagittal mirror of the policy's observation and action, for rsl-rl's symmetry extension.

Built from the robot's one mirror map (``RobotSpec.mirror_perm`` / ``mirror_sign``,
:mod:`gaitopt.robot.mirror`) and the observation layout of :mod:`rl.observation`:

* ``clock``: the other foot's half-cycle, phase + 0.5 (sin and cos change sign);
* ``base_lin_vel``, ``projected_gravity``: (x, -y, z); ``base_ang_vel``: (-x, y, -z);
* ``command``: (vx, -vy, -yaw rate);
* ``joint_pos``, ``joint_vel``, ``prev_action`` and the action: ``sign * x[perm]``
  (joint positions are relative to the standing pose, which is mirror-symmetric).

``mirror_observation(mirror_observation(o)) == o`` and the same for actions.
"""

from __future__ import annotations

import numpy as np
import torch

from rl.observation import layout_slices


class ObservationMirror:
    """Index and sign maps of the mirror on (..., D) observations and (..., n) actions.

    Args:
        layout: the observation layout ``[(name, size), ...]``.
        perm, sign: the robot's joint mirror map, (n,) each.
        standing_q: (n,) standing pose (checked to be mirror-symmetric).
    """

    def __init__(self, layout, perm, sign, standing_q) -> None:
        perm, sign = np.array(perm, dtype=np.int64), np.array(sign, dtype=np.float64)
        sq = np.asarray(standing_q, dtype=np.float64)
        if not np.allclose(sign * sq[perm], sq, atol=1e-9):
            raise ValueError("the standing pose is not mirror-symmetric: joint offsets do not mirror")
        sl = layout_slices(layout)
        D = sl[layout[-1][0]].stop
        idx, sgn = np.arange(D), np.ones(D)
        vec_signs = {
            "base_lin_vel": (1, -1, 1),
            "projected_gravity": (1, -1, 1),
            "base_ang_vel": (-1, 1, -1),
            "command": (1, -1, -1),
        }
        for name, s in sl.items():
            if name in vec_signs:
                sgn[s] = vec_signs[name]
            elif name in ("joint_pos", "joint_vel", "prev_action"):
                idx[s] = s.start + perm
                sgn[s] = sign
            elif name == "clock":
                sgn[s.start + 1 : s.start + 3] = -1.0  # sin, cos of phase + 0.5
            else:
                raise ValueError(f"no mirror rule for observation block {name!r}")
        self._clock = sl["clock"].start
        self.obs_index, self.obs_sign = torch.as_tensor(idx), torch.as_tensor(sgn, dtype=torch.float32)
        self.act_index, self.act_sign = torch.as_tensor(perm), torch.as_tensor(sign, dtype=torch.float32)
        self._on_device: dict[str, tuple] = {}

    def _maps(self, device) -> tuple:
        """(obs_index, obs_sign, act_index, act_sign) on ``device`` (copied there once)."""
        key = str(device)
        if key not in self._on_device:
            self._on_device[key] = tuple(
                t.to(device) for t in (self.obs_index, self.obs_sign, self.act_index, self.act_sign)
            )
        return self._on_device[key]

    def observation(self, obs: torch.Tensor) -> torch.Tensor:
        """(..., D) -> (..., D) mirrored observations."""
        index, sign, _, _ = self._maps(obs.device)
        out = obs[..., index] * sign
        c = self._clock
        out[..., c] = torch.remainder(obs[..., c] + 0.5, 1.0)
        return out

    def action(self, act: torch.Tensor) -> torch.Tensor:
        """(..., n) -> (..., n) mirrored actions."""
        _, _, index, sign = self._maps(act.device)
        return act[..., index] * sign


def for_env(env) -> ObservationMirror:
    """The mirror of an :class:`rl.env.HumanoidEnv` (its robot and observation layout)."""
    rb = env.robot
    return ObservationMirror(env.observation_layout, rb.mirror_perm, rb.mirror_sign, rb.standing_q)


def augment(env, obs=None, actions=None):
    """rsl-rl ``data_augmentation_func``: (original, mirrored) stacked along the batch.

    Args:
        env: the :class:`rl.vecenv.RslRlVecEnv` (its ``mirror`` attribute is used).
        obs: TensorDict of (B, D) observation groups, or None.
        actions: (B, n) tensor, or None.
    Returns:
        (obs (2B, D) TensorDict or None, actions (2B, n) or None).
    """
    m = env.mirror
    out_obs = out_act = None
    if obs is not None:
        out_obs = obs.apply(lambda t: torch.cat([t, m.observation(t)], dim=0), batch_size=[2 * obs.batch_size[0]])
    if actions is not None:
        out_act = torch.cat([actions, m.action(actions)], dim=0)
    return out_obs, out_act
