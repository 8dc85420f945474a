"""The rsl-rl VecEnv adapter's shapes and types."""

import torch

from rl.env import HumanoidEnv
from rl.vecenv import RslRlVecEnv


def test_vecenv_shapes(make_env_cfg):
    venv = RslRlVecEnv(HumanoidEnv(make_env_cfg("gait2", num_envs=4), seed=0))
    obs = venv.get_observations()
    assert obs["policy"].shape == (4, 84) and obs["policy"].dtype == torch.float32
    o, r, d, extras = venv.step(torch.zeros(4, 23))
    assert o["policy"].shape == (4, 84) and r.shape == (4,) and d.dtype == torch.bool
    assert extras["time_outs"].shape == (4,) and isinstance(extras["log"], dict)
    assert venv.episode_length_buf.tolist() == [1, 1, 1, 1]
