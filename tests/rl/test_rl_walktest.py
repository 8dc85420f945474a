"""The walking test: its criterion on hand-made runs, its frames, and a real run in MuJoCo."""

import numpy as np
import pytest

from rl.walktest import WALK_COMMANDS, MujocoWalkTest, WalkTestConfig, heading_velocity, judge, run_commands


def test_the_issue_commands():
    assert WALK_COMMANDS == ((0.5, 0, 0), (1.0, 0, 0), (-0.5, 0, 0), (0, 0.3, 0), (0.5, 0, 1.0), (0, 0, 0))
    cfg = WalkTestConfig(envs_per_command=3)
    cmd = run_commands(cfg)
    assert cmd.shape == (18, 3) and np.array_equal(cmd[3], WALK_COMMANDS[1])


def test_judge_tolerances_and_falls():
    cfg = WalkTestConfig(commands=((0.5, 0.0, 0.0), (0.0, 0.0, 1.0)), envs_per_command=2)
    cmd = run_commands(cfg)
    vel = np.array([[0.45, 0.05, 0.0], [0.58, 0.0, 0.1], [0.0, 0.0, 0.85], [0.0, 0.0, 1.1]])
    res = judge(cfg, cmd, np.zeros(4, bool), vel)
    assert [r.passed for r in res.results] == [True, True] and res.walks
    # |(0.08, 0.07)| = 0.106 > 0.1: the first command fails
    vel2 = vel.copy()
    vel2[0] = [0.58, 0.07, 0.0]
    res2 = judge(cfg, cmd, np.zeros(4, bool), vel2)
    assert [r.passed for r in res2.results] == [False, True] and res2.pass_fraction == 0.5
    assert res2.results[0].lin_error == pytest.approx(np.hypot(0.08, 0.07))
    # a yaw-rate error of 0.25 > 0.2 fails; a fall fails whatever the velocity
    vel3 = vel.copy()
    vel3[3, 2] = 1.25
    assert not judge(cfg, cmd, np.zeros(4, bool), vel3).results[1].passed
    fell = np.array([False, True, False, False])
    res4 = judge(cfg, cmd, fell, vel)
    assert res4.results[0].falls == 1 and not res4.results[0].passed and not res4.walks


def test_heading_velocity_removes_yaw_only():
    yaw = 0.7
    q = np.array([[np.cos(yaw / 2), 0.0, 0.0, np.sin(yaw / 2)]])
    v_world = np.array([[np.cos(yaw) * 0.5, np.sin(yaw) * 0.5, 0.1]])  # 0.5 m/s straight ahead
    out = heading_velocity(q, v_world, np.array([[0.0, 0.0, 0.3]]))
    np.testing.assert_allclose(out, [[0.5, 0.0, 0.3]], atol=1e-12)
    # without the angular velocity: the planar part alone (what eval.experiments logs for the CoM)
    assert np.array_equal(heading_velocity(q, v_world), out[:, :2])
    # pitched 90 deg nose down: the body z axis points forward (world x), so a body-z rate is a world roll rate
    qp = np.array([[np.cos(np.pi / 4), 0.0, np.sin(np.pi / 4), 0.0]])
    np.testing.assert_allclose(
        heading_velocity(qp, np.zeros((1, 3)), np.array([[0.0, 0.0, 1.0]]))[0, 2], 0.0, atol=1e-12
    )


def test_mujoco_walk_test_standing_policy(make_env_cfg):
    """Zero actions hold the standing pose: the zero command passes, walking commands fail (no motion)."""
    cfg = WalkTestConfig(commands=((0.0, 0.0, 0.0), (0.5, 0.0, 0.0)), duration_s=2.0, window_s=1.0, envs_per_command=2)
    wt = MujocoWalkTest(make_env_cfg("gait3", library=False), cfg)
    res = wt.run(lambda obs: np.zeros((obs.shape[0], wt.env.num_actions), dtype=np.float32))
    stand, walk = res.results
    assert stand.passed and stand.falls == 0 and abs(stand.mean_velocity[0]) < 0.05
    assert not walk.passed and walk.lin_error > 0.4
    assert not res.walks and res.pass_fraction == 0.5
    # the env is left sampling commands again
    assert wt.env.commands_manager.held is None


def test_walktest_cli_on_an_exported_policy(tiny_run, capsys):
    from rl.walktest import main

    _, summary = tiny_run
    rc = main(["--policy", summary["policy"]])
    out = capsys.readouterr().out
    assert rc in (0, 1) and "pass fraction" in out and out.count("\n(") == len(WALK_COMMANDS)
    assert main(["--policy", "/nonexistent"]) == 2
    assert "error" in capsys.readouterr().err
