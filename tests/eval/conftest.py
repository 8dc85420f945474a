"""Fixtures of the benchmark tests: the robot, a PyBullet harness, a do-nothing exported policy."""

import os
import sys

import pytest

sys.path.insert(0, os.path.join(os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__)))), "python"))


@pytest.fixture(scope="package")
def robot():
    from gaitopt.robot import load_robot

    return load_robot()


@pytest.fixture()
def sim(robot):
    from eval.sim import PyBulletSim

    s = PyBulletSim(robot)
    yield s
    s.close()


def policy_metadata(robot, hidden=(16,)):
    from rl.observation import observation_layout, observation_size

    lay = observation_layout(robot.nu)
    return {
        "preset": "test",
        "num_obs": observation_size(lay),
        "num_actions": robot.nu,
        "observation_layout": [[n, s] for n, s in lay],
        "observation_scales": {"lin_vel": 2.0, "ang_vel": 0.25, "joint_pos": 1.0, "joint_vel": 0.05, "clip": 100.0},
        "joint_names": list(robot.joint_names),
        "standing_q": [float(x) for x in robot.standing_q],
        "pd_gains": {"kp": [float(x) for x in robot.kp], "kd": [float(x) for x in robot.kd]},
        "torque_limit": [float(x) for x in robot.torque_limit],
        "control": {"policy_hz": 50, "pd_hz": 1000, "decimation": 20, "action_scale": 0.25, "action_clip": 100.0},
        "gait_frequency": 1.0,
        "library": None,
        "robot": {"name": robot.name, "model_hash": robot.model_hash},
        "network": {"hidden_dims": list(hidden), "activation": "elu"},
    }


@pytest.fixture(scope="package")
def zero_policy(robot, tmp_path_factory):
    """An exported policy (rl.policy.export_policy) whose action is always 0: it holds the standing pose."""
    import torch

    from rl.policy import PolicyNet, export_policy

    meta = policy_metadata(robot)
    net = PolicyNet(meta["num_obs"], robot.nu, meta["network"]["hidden_dims"])
    with torch.no_grad():
        net.mlp[-1].weight.zero_()
        net.mlp[-1].bias.zero_()
    d = tmp_path_factory.mktemp("policy") / "gait2"
    export_policy(net, str(d), meta)
    return str(d)


@pytest.fixture()
def metadata_for():
    """policy_metadata(robot, hidden=(16,)) as a fixture (test modules cannot import a conftest)."""
    return policy_metadata
