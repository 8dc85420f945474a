"""rsl-rl ``VecEnv`` adapter around :class:`rl.env.HumanoidEnv`.

On the mujoco backend the env's numpy arrays are wrapped as CPU tensors without copies
(``torch.from_numpy``); on the warp backend they already are tensors on the env's device,
which is also the device of PPO.

Shapes (N = num_envs, D = num_obs, n = num_actions):

* ``get_observations()`` -> TensorDict ``{"policy": (N, D) float32}``, batch_size [N];
  the actor and the critic both read group ``"policy"``.
* ``step(actions (N, n) float32)`` -> (obs TensorDict, rewards (N,) float32,
  dones (N,) bool, extras) with ``extras["time_outs"]`` (N,) bool and
  ``extras["log"]`` a dict of floats (per-episode means of the reward terms of
  the episodes that ended during the step, keys ``episode/<term>``).
"""

from __future__ import annotations

import numpy as np
import torch
from rsl_rl.env import VecEnv
from tensordict import TensorDict

from rl.config import to_dict
from rl.env import HumanoidEnv
from rl.symmetry import for_env

OBS_GROUP = "policy"


class RslRlVecEnv(VecEnv):
    """Exposes a HumanoidEnv to rsl-rl's PPO (``rsl_rl.env.VecEnv`` interface)."""

    def __init__(self, env: HumanoidEnv, device: str | None = None) -> None:
        self.env = env
        self._numpy = env.backend.name == "mujoco"
        self.num_envs = env.num_envs
        self.num_actions = env.num_actions
        self.num_obs = env.num_obs
        self.max_episode_length = env.max_episode_length
        self.device = env.device if device is None else device
        self.cfg = to_dict(env.cfg)
        #: the sagittal mirror of observations and actions (rl.symmetry), for rsl-rl's symmetry extension
        self.mirror = for_env(env)
        self._obs = self._wrap(env.observe())

    @property
    def episode_length_buf(self) -> torch.Tensor:
        """(N,) int64 current episode lengths in policy steps (shares memory with the env)."""
        return self._tensor(self.env.episode_length)

    @episode_length_buf.setter
    def episode_length_buf(self, value: torch.Tensor) -> None:
        if self._numpy:
            self.env.episode_length[:] = np.asarray(value.cpu().numpy(), dtype=np.int64)
        else:
            self.env.episode_length[:] = value.to(self.env.episode_length)

    def _tensor(self, x) -> torch.Tensor:
        return (torch.from_numpy(x) if self._numpy else x).to(self.device)

    def _wrap(self, obs) -> TensorDict:
        return TensorDict({OBS_GROUP: self._tensor(obs)}, batch_size=[self.num_envs])

    def get_observations(self) -> TensorDict:
        """TensorDict {"policy": (N, D)} of the current state."""
        return self._obs

    def reset(self) -> TensorDict:
        self._obs = self._wrap(self.env.reset())
        return self._obs

    def step(self, actions: torch.Tensor) -> tuple[TensorDict, torch.Tensor, torch.Tensor, dict]:
        """Step all envs with (N, n) actions; see the module docstring for the returned shapes."""
        res = self.env.step(actions.detach().cpu().numpy() if self._numpy else actions.detach())
        self._obs = self._wrap(res.obs)
        extras = {"time_outs": self._tensor(res.time_out), "log": res.log}
        return self._obs, self._tensor(res.reward), self._tensor(res.done), extras
