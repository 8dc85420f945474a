"""examples/deploy_onnx.py: the ONNX + numpy deployment gives the TorchScript policy's actions."""

import importlib.util
import os
import subprocess
import sys

import numpy as np
import pytest
import torch

from rl.config import WalkTestConfig
from rl.policy import load_policy, load_torchscript
from rl.walktest import MujocoWalkTest, env_config_for_policy

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
EXAMPLE = os.path.join(ROOT, "examples", "deploy_onnx.py")
POLICIES = os.path.join(ROOT, "robots", "humanoid23", "policies")
COMMANDS = ((0.6, 0.15, 0.4), (-0.4, -0.25, -0.6))
STEPS = 60


def _example():
    spec = importlib.util.spec_from_file_location("deploy_onnx", EXAMPLE)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def _rollout(policy_dir):
    """States, observations and TorchScript actions of a short MuJoCo rollout (2 robots, 2 commands)."""
    meta = load_policy(policy_dir).metadata
    ts = load_torchscript(policy_dir)
    env = MujocoWalkTest(
        env_config_for_policy(meta), WalkTestConfig(commands=COMMANDS, envs_per_command=1, duration_s=STEPS * 0.02)
    ).env
    env.hold_commands(np.asarray(COMMANDS))
    obs = env.reset()
    o, v = env.index.base_qpos, env.index.base_qvel
    states, observations, actions, phases = [], [], [], []
    for _ in range(STEPS):
        states.append(
            {
                "base_quat": env._qpos[:, o + 3 : o + 7].copy(),
                "base_lin_vel": env._qvel[:, v : v + 3].copy(),
                "base_ang_vel": env._qvel[:, v + 3 : v + 6].copy(),
                "joint_pos": env.joint_q().copy(),
                "joint_vel": env.joint_dq().copy(),
            }
        )
        with torch.no_grad():
            a = ts(torch.from_numpy(obs)).numpy()
        observations.append(obs)
        actions.append(a)
        phases.append(env.phase.copy())
        res = env.step(a)
        assert not res.done.any()  # one episode: the example's clock runs from its reset
        obs = res.obs
    return meta, states, observations, actions, phases


@pytest.mark.parametrize("name", ["gait2", "gait3"])  # the library's clock table; a constant clock
def test_example_matches_torchscript(name):
    d = os.path.join(POLICIES, name)
    meta, states, observations, actions, phases = _rollout(d)
    ex = _example()
    assert ex.OnnxPolicy(d).clock["kind"] == ("bilinear" if name == "gait2" else "constant")
    for r, cmd in enumerate(COMMANDS):
        pol = ex.OnnxPolicy(d)
        for k in range(STEPS):
            state = {key: val[r] for key, val in states[k].items()}
            assert pol.phase == pytest.approx(phases[k][r], abs=1e-12)
            np.testing.assert_allclose(pol.observation(state, cmd), observations[k][r], rtol=0, atol=1e-5)
            a = pol.act(state, cmd)
            np.testing.assert_allclose(a, np.clip(actions[k][r], -10, 10), rtol=0, atol=1e-5)
    # targets follow policy.json's control rule
    pol = ex.OnnxPolicy(d)
    state = {key: val[0] for key, val in states[0].items()}
    np.testing.assert_allclose(
        pol.step(state, COMMANDS[0]),
        np.asarray(meta["standing_q"]) + meta["control"]["action_scale"] * actions[0][0],
        rtol=0,
        atol=1e-5,
    )


def test_example_imports_no_torch_mujoco_gaitopt(tmp_path):
    code = (
        "import sys, runpy\n"
        f"assert runpy.run_path({EXAMPLE!r})['main']([{os.path.join(POLICIES, 'gait2')!r}, '--steps', '2']) == 0\n"
        "bad = sorted(m for m in sys.modules if m.split('.')[0] in ('torch', 'mujoco', 'gaitopt', 'rl', 'eval'))\n"
        "print('IMPORTED', bad)\n"
    )
    env = {k: val for k, val in os.environ.items() if k != "PYTHONPATH"}
    r = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, cwd=str(tmp_path), env=env, timeout=60
    )
    assert r.returncode == 0, r.stderr
    assert "step 1: phase" in r.stdout and "IMPORTED []" in r.stdout


def test_example_refuses_a_tampered_table(tmp_path):
    import json
    import shutil

    d = tmp_path / "p"
    shutil.copytree(os.path.join(POLICIES, "gait2"), d)
    meta = json.loads((d / "policy.json").read_text())
    meta["clock"]["frequency"][3][3] = 2.0
    (d / "policy.json").write_text(json.dumps(meta))
    with pytest.raises(ValueError, match="content does not match its hash"):
        _example().OnnxPolicy(str(d))
