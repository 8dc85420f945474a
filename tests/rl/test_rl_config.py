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
    assert g3.env.rewards.preset == "gait3" and "imitation_joints" not in dict(g3.env.rewards.weights)
    assert g3.env.control == base.env.control


def test_overrides_are_functional():
    base = default_config()
    c = with_overrides(base, num_envs=16, pd_hz=500, auto_balance=True, randomization=False, seed=None)
    assert (c.env.num_envs, c.env.control.pd_hz, c.env.balance.enabled, c.env.randomization.enabled) == (
        16,
        500.0,
        True,
        False,
    )
    assert c.env.control.decimation == 10 and base.env.control.decimation == 5
    assert base.env.num_envs == 1024 and c.seed == base.seed
    with pytest.raises(TypeError):
        with_overrides(base, nonsense=1)
    lin = with_overrides(base, balance_tracking=("tracking_lin_vel",))
    assert lin.env.balance.tracking == ("tracking_lin_vel",) and len(base.env.balance.tracking) == 2
    with pytest.raises(ValueError, match="balance tracking terms"):
        with_overrides(base, balance_tracking=("imitation_joints",))


def test_weight_and_learning_rate_overrides():
    base = default_config()
    c = with_overrides(base, weights={"tracking_ang_vel": 4.0, "imitation_feet": 1.5}, learning_rate=1e-4)
    w, w0 = dict(c.env.rewards.weights), dict(base.env.rewards.weights)
    assert w["tracking_ang_vel"] == 4.0 and w["imitation_feet"] == 1.5 and c.ppo.learning_rate == 1e-4
    # the other terms and their order are the preset's (a term it lacked comes last); the base is untouched
    assert [k for k, _ in c.env.rewards.weights] == [k for k, _ in base.env.rewards.weights] + [
        k for k in ("tracking_ang_vel", "imitation_feet") if k not in w0
    ]
    assert {k: v for k, v in w.items() if k not in ("tracking_ang_vel", "imitation_feet")} == {
        k: v for k, v in w0.items() if k not in ("tracking_ang_vel", "imitation_feet")
    }
    assert w0["tracking_ang_vel"] == 3.0 and base.ppo.learning_rate == 3e-4
    with pytest.raises(ValueError, match="unknown reward term"):
        with_overrides(base, weights={"tracking_yaw": 1.0})
    with pytest.raises(ValueError, match="> 0"):
        with_overrides(base, learning_rate=0.0)


def test_bad_rates_rejected():
    c = dataclasses.replace(default_config().env.control, pd_hz=777.0)
    with pytest.raises(ValueError):
        _ = c.decimation


def test_paper_recipe_is_the_paper_and_fast_adds_shaping():
    from rl.config import paper_config
    from rl.presets import preset_weights

    paper, fast = apply_preset(default_config("paper"), "gait3"), apply_preset(default_config("fast"), "gait3")
    assert paper == apply_preset(paper_config(), "gait3") and paper.recipe == "paper"
    # paper Table III / the paper's setup
    assert paper.ppo.actor_hidden_dims == (512, 256, 128) and paper.env.control.pd_hz == 1000.0
    kernel = lambda c, t: c.env.rewards.term(t).kwargs["kernel"]  # noqa: E731
    assert kernel(paper, "tracking_lin_vel") == "abs" and paper.env.rewards.only_positive
    assert paper.env.commands.curriculum_start == 1.0 and paper.walk_test_interval == 0
    assert {k: w for k, w in preset_weights("gait3") if w} == {k: w for k, w in paper.env.rewards.weights if w}
    # fast = the paper's weights with the preset's shaping on top
    w_fast, w_paper = dict(fast.env.rewards.weights), dict(paper.env.rewards.weights)
    assert w_fast["feet_contact_phase"] > 0 and "feet_contact_phase" not in w_paper
    assert w_fast["termination"] == w_paper["termination"]
    assert kernel(fast, "tracking_lin_vel") == "square" and fast.env.commands.curriculum_start < 1.0
    # Eq. 1-2 as they stand in the paper; the fast recipe fades them under turning commands
    g2p, g2f = (
        apply_preset(paper, "gait2").env.rewards.term("imitation_joints"),
        apply_preset(fast, "gait2").env.rewards.term("imitation_joints"),
    )
    assert g2p.kwargs["turn_rate"] is None and g2p.kwargs["joints"] is None
    assert g2f.kwargs["turn_rate"] == 1.0 and g2f.kwargs["joints"].exclude == ("hip_yaw",)
    # the curriculum widens on velocity tracking: gait1 (no tracking reward) starts at full range,
    # and going back to a tracking preset restores the curriculum
    g1 = apply_preset(fast, "gait1")
    assert dict(g1.env.rewards.weights).get("tracking_lin_vel", 0.0) == 0.0 and g1.env.commands.curriculum_start == 1.0
    assert apply_preset(g1, "gait2").env.commands.curriculum_start == fast.env.commands.curriculum_start
    with pytest.raises(ValueError, match="recipe"):
        default_config("slow")


def test_each_fast_preset_trains_long_enough_for_its_shipped_policy():
    """One command from scratch reproduces a shipped policy: its iterations are the preset's."""
    import json
    import os

    from rl.presets import preset_names

    root = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "robots", "humanoid23", "policies")
    for name in preset_names():
        cfg = apply_preset(default_config("fast"), name)
        with open(os.path.join(root, name, "policy.json")) as f:
            shipped = json.load(f)["iterations"]
        assert shipped <= cfg.iterations <= 1.5 * shipped, name
        assert apply_preset(default_config("paper"), name).iterations == 1500  # the paper recipe keeps TrainConfig's
