"""The observation/action mirror: an involution that matches the physics of the mirrored robot."""

import numpy as np
import torch

from rl.env import HumanoidEnv
from rl.symmetry import for_env


def test_mirror_is_an_involution_and_maps_blocks(make_env_cfg, robot):
    env = HumanoidEnv(make_env_cfg("gait3", library=False, num_envs=4), seed=0)
    m = for_env(env)
    obs = torch.as_tensor(env.observe())
    obs[:, 0] = torch.tensor([0.1, 0.3, 0.6, 0.9])
    back = m.observation(m.observation(obs))
    torch.testing.assert_close(back, obs)
    a = torch.randn(4, env.num_actions)
    torch.testing.assert_close(m.action(m.action(a)), a)
    # left hip roll <-> right hip roll with a sign flip; pitch joints swap without one
    names = list(robot.joint_names)
    li, ri = names.index("left_hip_roll"), names.index("right_hip_roll")
    lp, rp = names.index("left_hip_pitch"), names.index("right_hip_pitch")
    ma = m.action(a)
    assert torch.allclose(ma[:, ri], -a[:, li]) and torch.allclose(ma[:, rp], a[:, lp])
    # commands: vy and the yaw rate change sign, vx does not; the clock moves half a cycle
    mo = m.observation(obs)
    from rl.observation import layout_slices

    sl = layout_slices(env.observation_layout)
    c = sl["command"]
    torch.testing.assert_close(mo[:, c], obs[:, c] * torch.tensor([1.0, -1.0, -1.0]))
    torch.testing.assert_close(mo[:, 0], torch.remainder(obs[:, 0] + 0.5, 1.0))


def test_mirrored_state_gives_mirrored_observation(make_env_cfg):
    """Mirror the simulated state (joints, base roll, lateral velocity, yaw rate): the observation mirrors."""
    from dataclasses import replace

    cfg = make_env_cfg("gait3", library=False, num_envs=2)
    env = HumanoidEnv(replace(cfg, randomization=replace(cfg.randomization, enabled=False)), seed=1)
    m = for_env(env)
    rb = env.robot
    rng = np.random.default_rng(0)
    q = rb.standing_q + rng.uniform(-0.2, 0.2, rb.nu)
    ix = env.index
    o, v = ix.base_qpos, ix.base_qvel
    roll = 0.1
    quat = np.array([np.cos(roll / 2), np.sin(roll / 2), 0.0, 0.0])
    qm = rb.mirror(q)
    env._qpos[0, ix.qpos_joint], env._qpos[1, ix.qpos_joint] = q, qm
    env._qpos[0, o + 3 : o + 7], env._qpos[1, o + 3 : o + 7] = quat, quat * np.array([1, -1, 1, -1])
    env._qvel[:, :] = 0.0
    env._qvel[0, v : v + 6] = [0.3, 0.2, 0.0, 0.1, 0.2, 0.5]
    env._qvel[1, v : v + 6] = [0.3, -0.2, 0.0, -0.1, 0.2, -0.5]
    env.commands[0], env.commands[1] = [0.5, 0.2, 0.4], [0.5, -0.2, -0.4]
    env.phase[:] = [0.2, 0.7]
    obs = torch.as_tensor(env.observe())
    torch.testing.assert_close(m.observation(obs[:1]), obs[1:], atol=1e-5, rtol=1e-5)
