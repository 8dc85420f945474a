"""Training: a tiny PPO run end to end, resume, determinism, CLI errors."""

import os
import subprocess
import sys

import numpy as np
import pytest
import torch

from gaitopt.integrity import read_sealed_json
from rl.checkpoint import load_checkpoint
from rl.config import with_overrides
from rl.policy import load_policy
from rl.rundir import RunDir
from rl.train import TrainError, main, train

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


def test_tiny_run_end_to_end(tiny_run):
    out, summary = tiny_run
    assert summary["iterations"] == 2 and np.isfinite(summary["mean_step_reward"])
    assert (out / "checkpoints" / "last.pt").is_file() and any((out / "tb").iterdir())
    assert read_sealed_json(out / "config.json")["env"]["rewards"]["preset"] == "gait2"
    # checkpoints hold plain data only (loaded with weights_only=True), and the run config
    ck, header = load_checkpoint(out / "checkpoints" / "last.pt")
    assert ck["iteration"] == 1 and "alg" in ck and ck["weights"]["imitation_joints"] > 0
    assert header["iteration"] == 1 and header["config"] == read_sealed_json(out / "config.json")
    assert load_policy(summary["policy"]).metadata["iterations"] == 2


def test_resume_continues(tiny_run, library_path, tiny_cfg, tmp_path):
    import shutil

    out = tmp_path / "run"
    shutil.copytree(tiny_run[0], out)
    tiny = tiny_cfg
    with pytest.raises(TrainError, match="already holds a run"):
        train(tiny("gait2", out, library_path, auto_balance=True), progress=False)
    # walking-test rows past the checkpoint (iteration 2 done), left by a killed sitting, are dropped
    (out / "walktest.csv").write_text("iteration,samples,walks\n1,64,False\n2,128,False\n3,192,True\n")
    summary = train(tiny("gait2", out, library_path, iterations=3, auto_balance=True), resume=True, progress=False)
    assert summary["iterations"] == 3
    assert (out / "walktest.csv").read_text() == "iteration,samples,walks\n1,64,False\n2,128,False\n"
    assert load_checkpoint(out / "checkpoints" / "last.pt")[0]["iteration"] == 2
    with pytest.raises(TrainError, match="num_envs"):
        cfg = with_overrides(tiny("gait2", out, library_path, iterations=4), num_envs=16)
        train(cfg, resume=True, progress=False)
    # each sitting names its host and first iteration in the TensorBoard log
    from tensorboard.backend.event_processing.event_accumulator import EventAccumulator

    from gaitopt.provenance import machine

    sittings = []
    for f in sorted((out / "tb").glob("events.out.tfevents.*")):
        acc = EventAccumulator(str(f), size_guidance={"tensors": 0})
        acc.Reload()
        if "run/sitting/text_summary" in acc.Tags().get("tensors", []):
            sittings += [
                (e.step, e.tensor_proto.string_val[0].decode()) for e in acc.Tensors("run/sitting/text_summary")
            ]
    assert [s for s, _ in sorted(sittings)] == [0, 2]
    assert all(machine() in text for _, text in sittings) and sorted(sittings)[1][1].endswith("from iteration 2")


def test_resume_takes_the_new_rate_and_weights(tiny_run, library_path, tiny_cfg, tmp_path):
    """A run continued with another learning rate and reward weight trains with them (the
    optimiser's saved rate is replaced) and records them in config.json."""
    import shutil

    out = tmp_path / "run"
    shutil.copytree(tiny_run[0], out)
    cfg = with_overrides(
        tiny_cfg("gait2", out, library_path, iterations=3, auto_balance=True),
        learning_rate=1.25e-4,
        weights={"tracking_ang_vel": 3.5},
    )
    train(cfg, resume=True, progress=False)
    ck, header = load_checkpoint(out / "checkpoints" / "last.pt")
    assert [g["lr"] for g in ck["alg"]["optimizer_state_dict"]["param_groups"]] == [1.25e-4]
    saved = read_sealed_json(out / "config.json")
    assert header["config"] == saved  # the checkpoint holds the config of its sitting
    assert saved["ppo"]["learning_rate"] == 1.25e-4
    assert dict(map(tuple, saved["env"]["rewards"]["weights"]))["tracking_ang_vel"] == 3.5


def test_same_seed_same_training(tmp_path, tiny_cfg):
    tiny = tiny_cfg
    w = []
    for i, seed in enumerate((5, 5, 6)):
        s = train(tiny("gait3", tmp_path / f"r{i}", None, iterations=1, seed=seed), progress=False)
        w.append(torch.load(os.path.join(s["policy"], "actor.pt"), weights_only=True)["mlp.0.weight"])
    assert torch.equal(w[0], w[1]) and not torch.equal(w[0], w[2])


def test_walking_test_during_training_and_stop(tmp_path, tiny_cfg):
    """The walking test runs at its interval, is logged to walktest.csv, and max_wall_s stops the run."""
    import csv
    from dataclasses import replace

    from rl.walktest import WalkTestConfig

    wt = WalkTestConfig(commands=((0.0, 0.0, 0.0), (0.5, 0.0, 0.0)), duration_s=1.0, window_s=0.5, envs_per_command=1)
    cfg = replace(tiny_cfg("gait3", tmp_path / "w", None, iterations=3), walk_test_interval=1, walk_test=wt)
    s = train(cfg, progress=False)
    with open(tmp_path / "w" / "walktest.csv", encoding="utf-8") as f:
        rows = list(csv.DictReader(f))
    assert [int(r["iteration"]) for r in rows] == [1, 2, 3] and len(s["walk_tests"]) == 3
    assert all(int(r["samples"]) == int(r["iteration"]) * 8 * cfg.ppo.num_steps_per_env for r in rows)
    assert all(r["pass_1"] == "0" for r in rows)  # a barely trained policy does not walk at 0.5 m/s
    assert float(rows[-1]["wall_s"]) >= float(rows[0]["wall_s"]) > 0
    # resuming keeps counting the training wall-clock; a budget already spent stops after one iteration
    s2 = train(replace(cfg, iterations=10), resume=True, progress=False, max_wall_s=0.0)
    assert s2["iterations"] == 4 and s2["wall_s"] > float(rows[-1]["wall_s"])


def test_a_pass_counts_only_when_confirmed(tmp_path, tiny_cfg, monkeypatch):
    """With confirm_walk (the benchmark's PyBullet test), a MuJoCo pass stops the run only
    once the exported policy of that iteration is confirmed."""
    from dataclasses import replace

    import rl.walktest as W

    passing = W.WalkTestResult([W.CommandResult((0.0, 0.0, 0.0), True, 0, 1, (0.0, 0.0, 0.0), 0.0, 0.0)])
    monkeypatch.setattr(W.MujocoWalkTest, "run", lambda self, actor: passing)
    asked = []

    def confirm(policy_dir, row):
        asked.append((int(row["iteration"]), load_policy(policy_dir).metadata["iterations"]))
        return len(asked) == 2  # the second pass is confirmed

    cfg = replace(tiny_cfg("gait3", tmp_path / "c", None, iterations=5), walk_test_interval=1)
    s = train(cfg, progress=False, stop_when_walks=True, confirm_walk=confirm)
    assert asked == [(1, 1), (2, 2)]  # each check sees the policy of its own iteration
    assert s["iterations"] == 2 and int(s["walked_at"]["iteration"]) == 2
    assert (tmp_path / "c" / "policy_check" / "policy.json").is_file()


def test_status_is_written_at_each_save_and_agrees_with_the_checkpoint(tmp_path, tiny_cfg, monkeypatch):
    """status.json is rewritten at each save with the iterations and samples done (``finished`` at
    the final one); after a resume it agrees with the checkpoint and keeps the earlier walking tests."""
    from dataclasses import replace

    import rl.walktest as W

    calls = []

    def fake_test(self, actor):  # the second and the fifth test of the run walk
        calls.append(1)
        walks = len(calls) in (2, 5)
        return W.WalkTestResult([W.CommandResult((0.0, 0.0, 0.0), walks, 0, 1, (0.0,) * 3, 0.0, 0.0)])

    monkeypatch.setattr(W.MujocoWalkTest, "run", fake_test)
    rd = RunDir(tmp_path / "s")
    seen = []
    write_status = RunDir.write_status

    def spy(self, **kw):  # each status, with the checkpoint written just before it
        write_status(self, **kw)
        seen.append((self.status(), load_checkpoint(self.checkpoint)[1]))

    monkeypatch.setattr(RunDir, "write_status", spy)
    cfg = replace(tiny_cfg("gait3", rd.path, None, iterations=3), save_interval=2, walk_test_interval=1)
    per_it = cfg.env.num_envs * cfg.ppo.num_steps_per_env

    def agrees(st, header):
        done = header["iteration"] + 1
        assert st["iterations"] == done and st["samples"] == done * per_it
        assert st["wall_s"] == round(header["wall_s"], 1) and st["preset"] == "gait3"
        assert [t["iteration"] for t in st["walk_tests"]] == list(range(1, done + 1))

    train(cfg, progress=False)
    assert [(st["iterations"], st["finished"]) for st, _ in seen] == [(2, False), (3, True)]
    for st, header in seen:
        agrees(st, header)
    assert seen[-1][0]["walked_at"] == 2 and [t["walks"] for t in seen[-1][0]["walk_tests"]] == [False, True, False]

    seen.clear()
    train(replace(cfg, iterations=5), resume=True, progress=False)
    st, header = seen[-1]
    assert rd.status() == st and st["iterations"] == 5 and st["finished"]
    agrees(st, header)
    assert st["walked_at"] == 2  # the first pass, of the first sitting
    assert [t["walks"] for t in st["walk_tests"]] == [False, True, False, False, True]


@pytest.mark.parametrize(
    "args, msg",
    [
        (["--preset", "gait9"], "invalid choice"),
        (["--preset", "gait3", "--envs", "0"], "--envs must be >= 1"),
        (["--preset", "gait2", "--library", "/nonexistent.h5"], "no such file"),
        (["--preset", "gait3", "--iterations", "x"], "invalid int value"),
        (["--preset", "gait3", "--weight", "tracking_yaw=2"], "unknown reward term"),
        (["--preset", "gait3", "--weight", "tracking_ang_vel"], "expected TERM=NUMBER"),
        (["--preset", "gait3", "--learning-rate", "-1"], "--learning-rate must be > 0"),
        (["--preset", "gait3", "--learning-rate", "inf"], "--learning-rate must be > 0 and finite"),
        (["--preset", "gait3", "--weight", "alive=nan"], "not a finite number"),  # the run config is strict JSON
    ],
)
def test_cli_bad_input_one_line_exit_2(args, msg, capsys):
    with pytest.raises(SystemExit) as e:
        main(args)
    assert e.value.code == 2
    err = capsys.readouterr().err.strip()
    assert msg in err and len(err.splitlines()) == 1 and "Traceback" not in err


def test_cli_missing_library_for_imitation_preset(tmp_path):
    env = dict(os.environ, PYTHONPATH=os.path.join(REPO, "python"))
    import shutil

    from gaitopt.robot import default_robot_dir

    rdir = tmp_path / "robot"  # the robot without its bundled library.h5
    shutil.copytree(default_robot_dir(), rdir, ignore=shutil.ignore_patterns("library.h5", "*.cells"))
    r = subprocess.run(
        [
            sys.executable,
            "-m",
            "rl.train",
            "--preset",
            "gait1",
            "--envs",
            "2",
            "--iterations",
            "1",
            "--robot",
            str(rdir),
            "--out",
            str(tmp_path / "x"),
            "--no-progress",
        ],
        capture_output=True,
        text=True,
        env=env,
        cwd=REPO,
        timeout=120,
    )
    assert r.returncode == 2
    assert "needs a gait library" in r.stderr and len(r.stderr.strip().splitlines()) == 1


@pytest.mark.parametrize("sig,rc", [("SIGTERM", 143), ("SIGINT", 130)])
def test_signal_checkpoints_exports_and_resumes(tmp_path, sig, rc):
    """A SIGTERM'd (or once Ctrl-C'd) run finishes its iteration, saves, exports, exits 143
    (130); --resume goes on from there."""
    import signal
    import time

    env = dict(os.environ, PYTHONPATH=os.path.join(REPO, "python"))
    out = tmp_path / "g3"
    cmd = [
        sys.executable,
        "-m",
        "rl.train",
        "--preset",
        "gait3",
        "--envs",
        "4",
        "--iterations",
        "100000",
        "-j",
        "1",
        "--save-interval",
        "1000",
        "--walk-test-every",
        "0",
        "--out",
        str(out),
        "--no-progress",
    ]
    p = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env, cwd=REPO)
    ck = out / "checkpoints" / "last.pt"
    deadline = time.monotonic() + 90
    while not ((out / "tb").exists() and any((out / "tb").glob("events.*"))):  # training has started
        assert time.monotonic() < deadline and p.poll() is None
        time.sleep(0.2)
    time.sleep(2.0)  # a few iterations
    p.send_signal(getattr(signal, sig))
    _, err = p.communicate(timeout=60)
    assert p.returncode == rc, err
    assert f"stopped by {sig}" in err and len(err.strip().splitlines()) == 1
    done = load_checkpoint(ck)[0]["iteration"] + 1
    assert done >= 1 and load_policy(str(out / "policy")).metadata["iterations"] == done
    status = RunDir(out).status()
    assert status["iterations"] == done and not status["finished"]  # stopped: to be resumed
    again = [str(done + 1) if a == "100000" else a for a in cmd] + ["--resume"]
    r = subprocess.run(again, capture_output=True, text=True, env=env, cwd=REPO, timeout=120)
    assert r.returncode == 0, r.stderr
    assert load_checkpoint(ck)[0]["iteration"] == done
    assert RunDir(out).status()["iterations"] == done + 1 and RunDir(out).status()["finished"]


@pytest.mark.parametrize("mode", ["augment", "loss"])
def test_symmetry_modes_train(tmp_path, tiny_cfg, mode):
    from dataclasses import replace

    cfg = tiny_cfg("gait3", tmp_path / mode, None, iterations=1)
    s = train(replace(cfg, ppo=replace(cfg.ppo, symmetry=mode)), progress=False)
    assert s["iterations"] == 1 and np.isfinite(s["mean_step_reward"])


def test_dotted_overrides_on_the_command_line():
    """--PATH VALUE sets any config field or term by name, after the flags, in command-line order."""
    from rl.train import config_from_args, parse_args

    a = parse_args(
        ["--preset", "gait3", "--envs", "64", "--reward.tracking_lin_vel.weight", "3", "--env.commands.vx=-0.5,0.5"]
        + ["--reward.torques.weight=-1e-5", "--env.num_envs", "32", "--ppo.entropy_coef", "0.004"]
    )
    cfg = config_from_args(a)
    assert cfg.env.rewards.term("tracking_lin_vel").weight == 3.0 and cfg.env.rewards.term("torques").weight == -1e-5
    assert cfg.env.commands.vx == (-0.5, 0.5) and cfg.env.num_envs == 32 and cfg.ppo.entropy_coef == 0.004
    assert cfg.iterations == 2000  # the preset's


@pytest.mark.parametrize(
    "args,msg",
    [
        (["--reward.tracking_lin_vel.wieght", "3"], "has no parameter 'wieght'"),
        (["--env.num_envs", "lots"], "'lots' is not of type int"),
        (["--ppo.learning_rate", "-1"], "learning rate must be > 0"),
        (["--env.num_envs"], "expected a value"),
        (["--bogus"], "unrecognized arguments: --bogus"),
    ],
)
def test_bad_dotted_overrides_are_one_line_errors(args, msg):
    r = subprocess.run(
        [sys.executable, "-m", "rl.train", "--preset", "gait3", *args], capture_output=True, text=True, cwd=REPO
    )
    assert r.returncode == 2 and msg in r.stderr and len(r.stderr.strip().splitlines()) == 1, r.stderr
