"""Config factory, functional presets application, and derived values."""

import dataclasses

import pytest

from rl.config import apply_preset, default_config, with_overrides


def test_default_config_is_fresh_and_frozen():
    a, b = default_config(), default_config()
    assert a == b and a is not b
    with pytest.raises(dataclasses.FrozenInstanceError):
        a.env.num_envs = 3


def test_apply_preset_returns_a_copy():
    base = default_config()
    g3 = apply_preset(base, "gait3")
    assert base.env.rewards.preset == "gait2" and dict(base.env.rewards.weights)["imitation_joints"] == 5.0
    assert g3.env.rewards.preset == "gait3" and dict(g3.env.rewards.weights)["imitation_joints"] == 0.0
    assert g3.env.control == base.env.control


def test_overrides_are_functional():
    base = default_config()
    c = with_overrides(base, num_envs=16, pd_hz=500, auto_balance=True, randomization=False, seed=None)
    assert (c.env.num_envs, c.env.control.pd_hz, c.env.balance.enabled, c.env.randomization.enabled) == (
        16, 500.0, True, False)
    assert c.env.control.decimation == 10 and base.env.control.decimation == 20
    assert base.env.num_envs == 512 and c.seed == base.seed
    with pytest.raises(TypeError):
        with_overrides(base, nonsense=1)


def test_bad_rates_rejected():
    c = dataclasses.replace(default_config().env.control, pd_hz=777.0)
    with pytest.raises(ValueError):
        _ = c.decimation
