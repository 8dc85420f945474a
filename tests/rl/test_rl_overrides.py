"""Typed dotted overrides of the training config (rl.overrides)."""

import pytest

from rl.config import default_config, to_dict
from rl.overrides import ALIASES, OverrideError, apply_overrides, parse_assignment, paths, set_path


def test_term_weights_and_parameters_by_name():
    cfg = default_config("fast")
    c = set_path(cfg, "reward.tracking_lin_vel.weight", "3")
    assert (
        c.env.rewards.term("tracking_lin_vel").weight == 3.0 and cfg.env.rewards.term("tracking_lin_vel").weight == 2.0
    )
    c = set_path(c, "reward.tracking_lin_vel.kernel", "abs")
    assert c.env.rewards.term("tracking_lin_vel").kwargs["kernel"] == "abs"
    assert "torques" not in c.env.rewards.weight_dict() or c.env.rewards.weight_dict()["torques"] != -1e-5
    c = set_path(c, "reward.torques.weight", "-1e-5")  # a term the preset lacks is added
    assert c.env.rewards.term("torques").weight == -1e-5
    c = set_path(c, "termination.base_too_low.fraction", "0.5")
    assert next(t for t in c.env.termination.terms if t.name == "base_too_low").kwargs["fraction"] == 0.5
    c = set_path(c, "event.push_base.interval_s", "4")
    assert next(t for t in c.env.randomization.events if t.name == "push_base").interval_s == 4.0
    c = set_path(c, "event.randomize_physics.friction", "0.3,1.5")
    assert next(t for t in c.env.randomization.events if t.name == "randomize_physics").kwargs["friction"] == (0.3, 1.5)


def test_fields_are_parsed_to_their_types():
    c = apply_overrides(
        default_config("fast"),
        [
            ("env.num_envs", "64"),
            ("env.commands.vx", "-0.5, 0.5"),
            ("env.randomization.enabled", "false"),
            ("device", "none"),
            ("pd_hz", "500"),  # an alias
            ("env.balance.tracking", "tracking_lin_vel"),
        ],
    )
    assert c.env.num_envs == 64 and c.env.commands.vx == (-0.5, 0.5) and c.env.randomization.enabled is False
    assert c.device is None and c.env.control.pd_hz == 500.0 and isinstance(c.env.control.pd_hz, float)
    assert c.env.balance.tracking == ("tracking_lin_vel",)


@pytest.mark.parametrize(
    "path,value,match",
    [
        ("env.num_env", "3", "no field 'num_env'"),
        ("env.num_envs", "many", "'many' is not of type int"),
        ("env.commands", "1", "a group of settings"),
        ("env.commands.vx", "1", "is not of type tuple"),
        ("reward.not_a_term.weight", "1", "no reward term 'not_a_term'"),
        ("reward.tracking_lin_vel.sigmaa", "1", "no parameter 'sigmaa'"),
        ("reward.tracking_lin_vel", "1", "expected reward.<term>"),
        ("ppo.learning_rate", "nan", "is not of type float"),
    ],
)
def test_bad_paths_and_values_are_one_line_errors(path, value, match):
    with pytest.raises(OverrideError, match=match) as e:
        set_path(default_config("fast"), path, value)
    assert "\n" not in str(e.value) and str(e.value).startswith(path)


def test_every_path_round_trips():
    """Setting every listed path to its own current value, as text, gives back the same config."""
    cfg = default_config("fast")
    d = to_dict(cfg)
    listed = paths(cfg)
    assert "reward.tracking_lin_vel.weight" in listed and "env.commands.vx" in listed and "ppo.learning_rate" in listed
    for p in listed:
        parts = p.split(".")
        if parts[0] in ("reward", "termination", "event"):
            continue
        v = d
        for k in parts:
            v = v[k]
        if v is None or isinstance(v, (list, dict)) and not all(isinstance(x, (int, float, str)) for x in v):
            continue
        text = ",".join(str(x) for x in v) if isinstance(v, list) else str(v)
        assert set_path(cfg, p, text) == cfg, p


def test_aliases_are_paths():
    cfg = default_config("fast")
    for short, path in ALIASES.items():
        assert path in paths(cfg), short
    assert parse_assignment("a.b = 3") == ("a.b", "3")
    with pytest.raises(OverrideError):
        parse_assignment("a.b")
