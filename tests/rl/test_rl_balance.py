"""Automatic reward balancing."""

import numpy as np

from rl.balance import RewardBalancer
from rl.config import BalanceConfig
from rl.presets import preset_weights


def test_balancer_equalises_imitation_and_tracking():
    base = dict(preset_weights("gait2"))
    bal = RewardBalancer(BalanceConfig(enabled=True, interval=1, rate=0.5), base)
    assert bal.active and bal.imitation == ["imitation_joints"]
    m_imit, m_lin, m_ang = 0.8, 0.1, 0.05  # unweighted per-step means the "env" produces
    ratios = []
    for it in range(40):
        w = bal.weights()
        log = {
            "episode/num_done": 10,
            "episode/imitation_joints": w["imitation_joints"] * 0.02 * m_imit,
            "episode/tracking_lin_vel": w["tracking_lin_vel"] * 0.02 * m_lin,
            "episode/tracking_ang_vel": w["tracking_ang_vel"] * 0.02 * m_ang,
        }
        ratios.append(
            log["episode/imitation_joints"] / (log["episode/tracking_lin_vel"] + log["episode/tracking_ang_vel"])
        )
        bal.observe(log)
        assert bal.update(it)
    assert ratios[0] > 5 and abs(ratios[-1] - 1.0) < 0.1
    w = bal.weights()
    assert w["imitation_joints"] < base["imitation_joints"] and w["tracking_lin_vel"] > base["tracking_lin_vel"]
    # penalties untouched, tracking weights keep their ratio
    assert w["torques"] == base["torques"]
    assert np.isclose(w["tracking_lin_vel"] / w["tracking_ang_vel"], 1.0)
    # state round trip
    other = RewardBalancer(BalanceConfig(enabled=True), base)
    other.load_state_dict(bal.state_dict())
    assert other.weights() == w


def test_balancer_inactive_without_both_groups():
    assert not RewardBalancer(BalanceConfig(enabled=True), dict(preset_weights("gait3"))).active
    assert not RewardBalancer(BalanceConfig(enabled=True), dict(preset_weights("gait1"))).active
    assert not RewardBalancer(BalanceConfig(enabled=False), dict(preset_weights("gait2"))).active


def test_balancer_holds_the_preset_weights_until_the_curriculum_is_complete():
    base = dict(preset_weights("gait2"))
    bal = RewardBalancer(BalanceConfig(enabled=True, interval=1), base)
    # a resumed run whose balancer had moved the weights while the ranges were still narrow
    bal.load_state_dict({"scale_imitation": 1.4, "scale_tracking": 0.7, "mean_imitation": 0.05, "mean_tracking": 0.06})
    log = {
        "episode/num_done": 10,
        "episode/imitation_joints": 0.5,
        "episode/tracking_lin_vel": 0.01,
        "episode/tracking_ang_vel": 0.01,
    }
    bal.observe(log)
    assert bal.update(0, command_level=0.5)  # the weights changed back to the preset's
    assert bal.weights() == base
    bal.observe(log)
    assert not bal.update(1, command_level=0.9)  # held, nothing to change
    assert bal.weights() == base and bal.mean_imitation is None
    bal.observe(log)  # at the full ranges it balances again: imitation dominates, so it is lowered
    assert bal.update(2, command_level=1.0)
    assert bal.weights()["imitation_joints"] < base["imitation_joints"]
    # without after_curriculum it balances at any level
    free = RewardBalancer(BalanceConfig(enabled=True, interval=1, after_curriculum=False), base)
    free.observe(log)
    assert free.update(0, command_level=0.5) and free.weights()["imitation_joints"] < base["imitation_joints"]


def test_balancer_with_lin_vel_tracking_only_keeps_the_yaw_weight():
    base = dict(preset_weights("gait2"))
    bal = RewardBalancer(BalanceConfig(enabled=True, interval=1, rate=0.5, tracking=("tracking_lin_vel",)), base)
    assert bal.tracking == ["tracking_lin_vel"]
    for it in range(40):
        w = bal.weights()
        log = {
            "episode/num_done": 10,
            "episode/imitation_joints": w["imitation_joints"] * 0.02 * 0.1,
            "episode/tracking_lin_vel": w["tracking_lin_vel"] * 0.02 * 0.8,
            "episode/tracking_ang_vel": w["tracking_ang_vel"] * 0.02 * 0.8,
        }
        bal.observe(log)
        bal.update(it)
    w = bal.weights()
    # imitation and lin-vel tracking equalised; the yaw-rate term is not in the balance
    assert abs(w["imitation_joints"] * 0.1 / (w["tracking_lin_vel"] * 0.8) - 1.0) < 0.1
    assert w["tracking_ang_vel"] == base["tracking_ang_vel"]
    # a run balanced on both terms resumed with lin-vel only: the scales go on, the means restart
    both = RewardBalancer(BalanceConfig(enabled=True), base)
    both.load_state_dict(
        {"scale_imitation": 1.6, "scale_tracking": 0.63, "mean_imitation": 0.05, "mean_tracking": 0.06}
    )
    lin = RewardBalancer(BalanceConfig(enabled=True, tracking=("tracking_lin_vel",)), base)
    lin.load_state_dict(both.state_dict())
    assert lin.mean_tracking is None and lin.scale_tracking == 0.63
    assert lin.weights()["tracking_ang_vel"] == base["tracking_ang_vel"]
    assert np.isclose(lin.weights()["tracking_lin_vel"], 0.63 * base["tracking_lin_vel"])
