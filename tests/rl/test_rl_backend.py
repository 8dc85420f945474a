"""The MuJoCo Warp backend against the CPU MuJoCo backend (rl.backend, rl.env).

On Warp's CPU device with a few worlds: from the same states and actions both backends
give the same observations, rewards and terminations (float32 vs float64 physics, so
within tolerances); a policy trained on the CPU backend walks on the Warp one, and one
trained on Warp runs in the CPU walking test.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from rl import events as E
from rl.config import event_params

torch = pytest.importorskip("torch")
pytest.importorskip("mujoco_warp")

from rl.backend import BackendError, make_backend  # noqa: E402
from rl.config import apply_preset, default_config  # noqa: E402
from rl.env import HumanoidEnv, heading_velocity  # noqa: E402

COMMANDS = np.array([(0.5, 0.0, 0.0), (1.0, 0.0, 0.0), (0.0, 0.3, 0.0), (0.5, 0.0, 1.0)])
#: the simulation state and the env's per-env buffers that one step reads
STATE = ("_qpos", "_qvel", "_ctrl", "_warm")
BUFFERS = (
    "actions",
    "prev_actions",
    "commands",
    "phase",
    "gait_frequency",
    "feet_air_time",
    "last_contact",
    "_prev_sole",
    "_vel_lp",
    "episode_length",
    "resample_at",
)


def _cfg(preset="gait2", n=4):
    cfg = apply_preset(default_config(), preset).env
    return replace(cfg, num_envs=n, randomization=replace(cfg.randomization, enabled=False))


@pytest.fixture(scope="module")
def pair():
    cfg = _cfg()
    cpu = HumanoidEnv(cfg, seed=0)
    warp = HumanoidEnv(cfg, seed=0, backend="warp", device="cpu")
    for env in (cpu, warp):
        env.hold_commands(COMMANDS)
    return cpu, warp


def _sync(src: HumanoidEnv, dst: HumanoidEnv) -> None:
    """Copy the CPU env's state into the warp env."""
    with torch.inference_mode():
        for name in STATE:
            getattr(dst, name)[:] = torch.from_numpy(np.asarray(getattr(src, name))).to(getattr(dst, name).dtype)
        for name in BUFFERS:
            setattr(dst, name, torch.from_numpy(np.array(getattr(src, name))).to(getattr(dst, name).dtype))


def _actions(rng, env):
    return rng.normal(size=(env.num_envs, env.num_actions)) * 0.3


def test_warp_env_arrays_are_torch_on_its_device(pair):
    _, warp = pair
    obs = warp.observe()
    assert isinstance(obs, torch.Tensor) and obs.dtype == torch.float32 and obs.shape == (4, warp.num_obs)
    assert warp.device == "cpu" and str(obs.device) == "cpu"
    res = warp.step(torch.zeros(4, warp.num_actions))
    assert res.reward.shape == (4,) and res.done.dtype == torch.bool and res.time_out.dtype == torch.bool


def test_one_step_parity_from_the_same_states(pair):
    """Each step starts both backends from the same state: the results agree to float32 physics."""
    cpu, warp = pair
    cpu.reset()
    rng = np.random.default_rng(0)
    obs_err, rew_err = [], []
    for _ in range(20):
        _sync(cpu, warp)
        a = _actions(rng, cpu)
        r1 = cpu.step(a)
        r2 = warp.step(torch.from_numpy(a).float())
        obs_err.append(np.abs(r1.obs - r2.obs.numpy()).max())
        rew_err.append(np.abs(r1.reward - r2.reward.numpy()).max())
        np.testing.assert_array_equal(r1.done, r2.done.numpy())
        np.testing.assert_array_equal(r1.time_out, r2.time_out.numpy())
        assert set(r1.log) == set(r2.log)
    assert max(obs_err) < 0.05 and np.median(obs_err) < 1e-4, obs_err
    assert max(rew_err) < 1e-3 and np.median(rew_err) < 1e-5, rew_err


def test_free_rollout_parity(pair):
    """From one common state, 10 policy steps (0.2 s) without re-synchronising stay close."""
    cpu, warp = pair
    cpu.reset()
    _sync(cpu, warp)
    rng = np.random.default_rng(1)
    for _ in range(10):
        a = _actions(rng, cpu)
        r1 = cpu.step(a)
        r2 = warp.step(torch.from_numpy(a).float())
        np.testing.assert_allclose(r2.obs.numpy(), r1.obs, atol=0.25)
        np.testing.assert_allclose(r2.reward.numpy(), r1.reward, atol=0.02)
        np.testing.assert_array_equal(r1.done, r2.done.numpy())


def test_per_world_randomisation_reaches_the_warp_model():
    cfg = _cfg(n=3)
    events = event_params(cfg.randomization.events, E.randomize_physics, armature_scale=(0.0, 1.0))
    cfg = replace(cfg, randomization=replace(cfg.randomization, enabled=True, events=events))
    cpu = HumanoidEnv(cfg, seed=5)
    warp = HumanoidEnv(cfg, seed=5, backend="warp", device="cpu")
    m = warp.backend.m
    root = cpu.index.root_body
    np.testing.assert_allclose(m.body_mass.numpy()[:, root], cpu.batch.expanded("body_mass")[:, root], rtol=1e-6)
    np.testing.assert_allclose(m.geom_friction.numpy()[:, cpu.index.floor_geom, 0], cpu.friction, rtol=1e-6)
    np.testing.assert_allclose(m.dof_armature.numpy(), cpu.batch.expanded("dof_armature"), rtol=1e-5, atol=1e-9)
    # set_const derived the per-world subtree masses: the robot's total mass differs per world
    total = m.body_subtreemass.numpy()[:, root]
    assert total.shape == (3,) and np.ptp(total) > 0.1
    np.testing.assert_allclose(total, cpu.batch.expanded("body_mass").sum(axis=1), rtol=1e-5)


def test_cpu_trained_policy_walks_on_warp():
    """The shipped gait3 policy (trained on the CPU backend) walks at 0.5 m/s on MuJoCo Warp."""
    from rl.policy import load_policy
    from rl.walktest import env_config_for_policy, policy_actor

    pol = load_policy("robots/humanoid23/policies/gait3")
    ecfg = env_config_for_policy(pol.metadata)
    ecfg = replace(ecfg, num_envs=2, randomization=replace(ecfg.randomization, enabled=False))
    env = HumanoidEnv(ecfg, seed=0, backend="warp", device="cpu")
    env.hold_commands(np.array([(0.5, 0.0, 0.0)] * 2))
    obs = env.reset()
    act = policy_actor(pol)
    o, v = env.index.base_qpos, env.index.base_qvel
    vel, fell = [], np.zeros(2, bool)
    for k in range(150):  # 3 s
        res = env.step(torch.from_numpy(act(obs.numpy())))
        obs = res.obs
        fell |= res.done.numpy()
        if k >= 75:
            vel.append(
                heading_velocity(
                    env._qpos[:, o + 3 : o + 7], env._qvel[:, v : v + 3], env._qvel[:, v + 3 : v + 6]
                ).numpy()
            )
    assert not fell.any()
    vx = np.mean(vel, axis=0)[:, 0]
    assert np.all(np.abs(vx - 0.5) < 0.2), vx


def test_warp_trained_policy_runs_on_cpu(tmp_path):
    """rl.train --backend warp writes a policy that the CPU walking test loads and runs."""
    from rl.config import with_overrides
    from rl.observation import observation_layout, observation_size
    from rl.policy import load_policy
    from rl.train import train
    from rl.walktest import MujocoWalkTest, WalkTestConfig, env_config_for_policy, policy_actor

    cfg = apply_preset(default_config(), "gait3")
    cfg = with_overrides(cfg, num_envs=8, iterations=2, out=str(tmp_path / "run"), backend="warp", device="cpu")
    cfg = replace(cfg, walk_test_interval=0, ppo=replace(cfg.ppo, num_steps_per_env=8))
    summary = train(cfg, progress=False)
    pol = load_policy(summary["policy"])
    assert pol.metadata["num_obs"] == observation_size(observation_layout(pol.metadata["num_actions"]))
    wt = MujocoWalkTest(
        env_config_for_policy(pol.metadata), WalkTestConfig(duration_s=1.0, window_s=0.5, envs_per_command=1)
    )
    res = wt.run(policy_actor(pol))
    assert len(res.results) == len(WalkTestConfig().commands)
    assert all(np.isfinite(r.lin_error) for r in res.results)


def test_unknown_backend_and_device_are_one_line_errors():
    import mujoco

    model = mujoco.MjModel.from_xml_string("<mujoco><worldbody/></mujoco>")
    with pytest.raises(BackendError, match="unknown backend"):
        make_backend("isaac", model, 1)
    with pytest.raises(BackendError, match="runs on the CPU"):
        make_backend("mujoco", model, 1, device="cuda")
    with pytest.raises(BackendError, match="Warp device"):
        make_backend("warp", model, 1, device="tpu")
