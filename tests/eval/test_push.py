"""eval.experiments.push: a trial ends once its outcome is decided, and the early end changes
no outcome."""

import numpy as np
import pytest

from eval.experiments import common, push


def _trial(J, L=(0.0, 0.0, 0.0), u_phase=0.3):
    return {
        "id": 0,
        "experiment": "push",
        "controller": "stand",
        "seed": 0,
        "robot_dir": None,
        "library": None,
        "backend": "weights",
        "params": {
            "kind": "linear",
            "J": list(J),
            "L": list(L),
            "u_phase": u_phase,
            "settle": 0.5,
            "observe": 1.0,
            "duration": push.DURATION,
        },
    }


@pytest.mark.parametrize("J, recovers", [((4.0, 0.0, 0.0), True), ((0.0, 60.0, 0.0), False)])
def test_trial_ends_when_decided_with_the_outcome_of_the_full_horizon(J, recovers, monkeypatch):
    early = push.run(_trial(J))
    assert early["recovered"] is recovers  # a small push is stood, a 60 N s one is not
    full_run = common.run_episode

    def full(*a, **kw):  # the same episode, run to its horizon
        kw.pop("stop")
        return full_run(*a, **kw)

    monkeypatch.setattr(push, "run_episode", full)
    late = push.run(_trial(J))
    assert early["recovered"] == late["recovered"] and early["t_push"] == late["t_push"]
    dt = common.get_sim(None).dt
    horizon = 0.5 + 1.0 + push.DURATION + 1.0
    if early["recovered"]:  # stopped at the end of the window, not at the horizon
        t_end = early["t_push"] + push.DURATION + 1.0
        assert early["sim_steps"] * dt == pytest.approx(t_end + 0.02, abs=0.021)
        assert late["sim_steps"] * dt == pytest.approx(horizon, abs=0.021) and np.isnan(late["fall_time"])
    else:  # a fall ends both at the same step
        assert early["sim_steps"] == late["sim_steps"] and early["fall_time"] == late["fall_time"]


def test_a_settled_start_continues_the_episode_bit_for_bit():
    """settled_start + run_episode(start=...) gives the rows of the whole episode from the
    saved time on, again on reuse, and a fresh episode afterwards is the first one again."""
    import os

    from eval import EvalError

    root = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
    spec = "policy:" + os.path.join(root, "robots", "humanoid23", "policies", "gait1")
    sim = common.get_sim(None)
    ctrl = common.get_controller(spec, None, os.path.join(root, "robots", "humanoid23", "library.h5"))

    def cmd(t):
        return np.array([0.5, 0.0, 0.0])

    full = common.run_episode(sim, ctrl, cmd, 1.5)
    start = common.settled_start(sim, ctrl, cmd, 1.0)
    assert start is not None and common.settled_start(sim, ctrl, cmd, 1.0) is start  # run once, cached
    k0 = int(round(1.0 * ctrl.rate_hz))
    for _ in range(2):
        part = common.run_episode(sim, ctrl, cmd, 1.5, start=start)
        for key in ("t", "q", "dq", "base_pos", "phase", "tau"):
            np.testing.assert_array_equal(part[key], full[key][k0:], err_msg=key)
        assert part["sim_steps"] == full["sim_steps"]
    again = common.run_episode(sim, ctrl, cmd, 1.5)
    np.testing.assert_array_equal(again["q"], full["q"])
    assert np.abs(full["q"][-1] - full["q"][k0]).max() > 0.05  # it walked: the rows compared are not constant
    sim.schedule_impulse(sim.torso, [10.0, 0.0, 0.0], None, 0.1)
    with pytest.raises(EvalError, match="pending impulses"):
        sim.snapshot()
