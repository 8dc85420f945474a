"""Terms as data (rl.terms, rl.managers): a new term is one function and one config entry."""

from dataclasses import replace

import numpy as np
import pytest

from gaitopt.arrays import namespace
from rl import rewards as R
from rl.env import EnvConfigError, HumanoidEnv
from rl.terms import Joints, Quantity, RewardTerm


def knee_velocity(dq, joints=Joints(include=("knee",))):  # noqa: B008 (the docs/rl.md example, as it stands)
    """sum over the knees of dq^2 [rad^2/s^2]."""
    return namespace(dq).sum(dq[:, joints] ** 2, axis=1)


def _cfg(make_env_cfg, terms, n=4):
    cfg = make_env_cfg("gait3", library=False, num_envs=n, recipe="fast")
    return replace(cfg, rewards=replace(cfg.rewards, terms=terms))


def test_a_new_term_is_one_function_and_one_entry(make_env_cfg, robot):
    base = make_env_cfg("gait3", library=False, num_envs=4, recipe="fast")
    cfg = _cfg(make_env_cfg, (*base.rewards.terms, RewardTerm(knee_velocity, -1e-3)))
    env = HumanoidEnv(cfg, seed=1)
    knees = env.reward_manager.params("knee_velocity")["joints"]
    assert sorted(robot.joint_names[i] for i in knees) == ["left_knee_pitch", "right_knee_pitch"]
    for _ in range(3):
        env.step(np.full((4, env.num_actions), 0.3))
    before = env.reward_manager.episode_sums["knee_velocity"].copy()
    env.step(np.full((4, env.num_actions), -0.3))
    dq = env.joint_dq()
    added = env.reward_manager.episode_sums["knee_velocity"] - before
    np.testing.assert_allclose(added, -1e-3 * env.dt * np.sum(dq[:, knees] ** 2, axis=1), rtol=1e-12)
    assert np.all(added < 0)


def test_the_reward_does_not_depend_on_the_order_of_the_entries(make_env_cfg):
    base = make_env_cfg("gait3", library=False, num_envs=4, recipe="fast")
    terms = base.rewards.terms
    a = HumanoidEnv(_cfg(make_env_cfg, terms), seed=2)
    b = HumanoidEnv(_cfg(make_env_cfg, tuple(reversed(terms))), seed=2)
    assert a.reward_manager.active_terms == b.reward_manager.active_terms
    act = np.random.default_rng(0).normal(0, 0.5, (5, 4, a.num_actions))
    for x in act:
        ra, rb = a.step(x), b.step(x)
        assert np.array_equal(ra.reward, rb.reward) and np.array_equal(ra.obs, rb.obs)


def test_a_quantity_parameter_reads_another_quantity(make_env_cfg):
    """tracking_ang_vel on the 0.5 s low-pass yaw rate (the fast recipe) differs from the body rate's."""
    base = make_env_cfg("gait3", library=False, num_envs=4, recipe="fast")
    term = base.rewards.term("tracking_ang_vel")
    assert term.kwargs["yaw_rate"] == Quantity("yaw_rate_lp")
    body = term.with_params(yaw_rate=Quantity("yaw_rate"))
    envs = [HumanoidEnv(_cfg(make_env_cfg, (t,)), seed=3) for t in (term, body)]
    for e in envs:
        for _ in range(5):
            e.step(np.full((4, e.num_actions), 0.2))
    lp, inst = (e.reward_manager.episode_sums["tracking_ang_vel"] for e in envs)
    assert not np.allclose(lp, inst)


def test_terms_that_cannot_be_bound_are_refused(make_env_cfg):
    def needs_wind(wind_speed):
        return wind_speed

    with pytest.raises(EnvConfigError, match="needs \\['wind_speed'\\]"):
        HumanoidEnv(_cfg(make_env_cfg, (RewardTerm(needs_wind, 1.0),)), seed=0)
    with pytest.raises(EnvConfigError, match="more than once"):
        HumanoidEnv(_cfg(make_env_cfg, (RewardTerm(R.alive, 1.0), RewardTerm(R.alive, 2.0))), seed=0)
    with pytest.raises(ValueError, match="no parameter"):
        RewardTerm(R.alive, 1.0, sigma=0.3)


def test_entries_are_frozen_and_derive_copies():
    t = RewardTerm(R.tracking_lin_vel, 1.5, kernel="square")
    u = t.with_weight(2.0).with_params(sigma=0.5)
    assert (t.weight, dict(t.params)) == (1.5, {"kernel": "square"})
    assert (u.weight, u.kwargs["sigma"], u.kwargs["kernel"]) == (2.0, 0.5, "square") and u.name == "tracking_lin_vel"
    with pytest.raises(AttributeError):
        t.weight = 3.0
