"""The behaviour lock of the RL layer: two tiny PPO iterations of each preset give the recorded
observations, per-term rewards and PPO losses (tests/rl/data/, written by
tests/rl/make_behaviour_fixture.py: regenerate only for an intended behaviour change)."""

import make_behaviour_fixture as lock
import numpy as np
import pytest


@pytest.fixture(scope="module")
def lock_library(tmp_path_factory):
    return lock.write_library(str(tmp_path_factory.mktemp("lock") / "synthetic.h5"))


@pytest.fixture(scope="module")
def gait3_run(lock_library):
    return lock.run("gait3", lock_library)


@pytest.mark.parametrize("preset", lock.PRESETS)
def test_training_reproduces_the_record(preset, lock_library, gait3_run):
    got = gait3_run if preset == "gait3" else lock.run(preset, lock_library)
    want = lock.load(preset)
    assert got["obs"].shape == (2 * lock.STEPS, lock.OBS_ENVS, want["obs"].shape[2])
    assert want["done"][lock.STEPS :].any()  # the record covers episodes that end and restart
    problems = lock.compare(got, want)
    assert not problems, f"{preset}: the RL layer's behaviour changed:\n" + "\n".join(problems)


def test_a_repeated_run_is_bitwise_identical(lock_library, gait3_run):
    again = lock.run("gait3", lock_library)
    assert all(np.array_equal(again[k], gait3_run[k]) for k in gait3_run)


def test_the_lock_catches_a_changed_reward_weight(lock_library):
    want = lock.load("gait3")
    alive = dict(lock.lock_config("gait3", "unused", None).env.rewards.weights)["alive"]
    got = lock.run("gait3", lock_library, weights={"alive": alive * 1.01})
    problems = lock.compare(got, want)
    assert any(p.startswith("terms:") for p in problems) and any(p.startswith("reward:") for p in problems)
    # and the other terms of the first step, before the policy has learnt from the change, are untouched
    names = list(want["term_names"])
    others = [i for i, n in enumerate(names) if n != "alive"]
    assert np.array_equal(got["terms"][0][:, others], want["terms"][0][:, others])
    assert not np.allclose(got["terms"][0][:, names.index("alive")], want["terms"][0][:, names.index("alive")])
