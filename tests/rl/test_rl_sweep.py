"""rl.sweep: grid and run names (rl.sweep_grid), run-state detection and commands
(rl.sweep_state), the Dask runner (rl.sweep_jobs: failures, devices, locks), walking-test
summary (rl.sweep_summary), a real two-run sweep end to end (skip and resume on re-runs), CLI
errors (rl.sweep)."""

import csv
import json
import math
import os
import shutil
import signal
import subprocess
import sys
import time

import pytest
import torch

from gaitopt.locks import output_lock
from rl import sweep as S
from rl.checkpoint import load_checkpoint
from rl.rundir import RunDir
from rl.sweep_grid import Point, SweepError, expand_grid
from rl.sweep_jobs import Job, run_jobs
from rl.sweep_state import RunState, run_state, train_command
from rl.sweep_summary import format_wall, markdown_table, read_run, read_walktest, summary_rows, write_summary

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
#: pass-through args of a tiny training (as the rl.train tests: 8 envs, 1 thread, no walking test)
TINY = [
    "--envs",
    "8",
    "-j",
    "1",
    "--torch-threads",
    "1",
    "--walk-test-every",
    "0",
    "--save-interval",
    "1",
    "--no-progress",
]


def sweep_cli(out, *args, timeout=240):
    env = dict(os.environ, PYTHONPATH=os.path.join(REPO, "python"))
    return subprocess.run(
        [sys.executable, "-m", "rl.sweep", "--preset", "gait3", "--out", str(out), "--no-progress", *args],
        capture_output=True,
        text=True,
        env=env,
        cwd=REPO,
        timeout=timeout,
    )


def _log(run):
    """The sweep's log of its trainings in a run folder."""
    with open(RunDir(run).log, encoding="utf-8") as f:
        return f.read()


def read_summary(out):
    with open(os.path.join(out, "summary.csv"), encoding="utf-8", newline="") as f:
        return {r["run"]: r for r in csv.DictReader(f)}


@pytest.fixture(scope="module")
def swept(tmp_path_factory):
    """A real sweep of seeds 1 and 2, 2 iterations each, on two workers; (out, process, summary)."""
    out = tmp_path_factory.mktemp("sweep") / "s"
    r = sweep_cli(out, "--seeds", "1", "2", "--iterations", "2", "-j", "2", "--", *TINY)
    return out, r, read_summary(out) if (out / "summary.csv").is_file() else {}


# ------------------------------------------------------------------------------ grid and names


def test_grid_is_the_product_with_deterministic_names():
    pts = expand_grid([1, 2], ["imitation_joints=2.5,1", "tracking_ang_vel=3"])
    assert [p.name for p in pts] == [
        "seed1_imitation_joints=2.5_tracking_ang_vel=3",
        "seed1_imitation_joints=1_tracking_ang_vel=3",
        "seed2_imitation_joints=2.5_tracking_ang_vel=3",
        "seed2_imitation_joints=1_tracking_ang_vel=3",
    ]
    assert pts[1] == Point(1, (("imitation_joints", 1.0), ("tracking_ang_vel", 3.0)))
    assert [p.name for p in expand_grid([3, 3, 1], [])] == ["seed3", "seed1"]  # repeats count once
    assert len(expand_grid([1], ["alive=1,1.0,1e-5"])) == 2
    assert expand_grid([1], ["alive=1e-5"])[0].name == "seed1_alive=1e-05"
    # the name spells the value exactly: distinct values, distinct run directories
    assert Point(1, (("alive", 0.1234567),)).name != Point(1, (("alive", 0.1234568),)).name


@pytest.mark.parametrize(
    "specs, msg",
    [
        (["tracking_yaw=1"], "unknown reward term"),
        (["tracking_ang_vel=1,x"], "expected TERM=V1,V2"),
        (["tracking_ang_vel="], "expected TERM=V1,V2"),
        (["tracking_ang_vel=1,,2"], "expected TERM=V1,V2"),
        (["tracking_ang_vel=1,nan"], "not a finite number"),
        (["=1"], "expected TERM=V1,V2"),
        (["tracking_ang_vel=1", "tracking_ang_vel=2"], "more than once"),
    ],
)
def test_bad_weight_specs(specs, msg):
    with pytest.raises(SweepError, match=msg):
        expand_grid([1], specs)


# --------------------------------------------------------------------------------------- CLI


@pytest.mark.parametrize(
    "args, msg",
    [
        (["--out", "X"], "required: --preset"),
        (["--preset", "gait9", "--out", "X"], "invalid choice"),
        (["--preset", "gait3", "--out", "X", "--weight", "tracking_yaw=1,2"], "unknown reward term"),
        (["--preset", "gait3", "--out", "X", "--weight", "tracking_ang_vel"], "expected TERM=V1,V2"),
        (["--preset", "gait3", "--out", "X", "--seeds", "one"], "invalid int value"),
        (["--preset", "gait3", "--out", "X", "-j", "0"], "--jobs must be >= 1"),
        (["--preset", "gait3", "--out", "X", "--devices", "gpu0"], "expected cpu, cuda or cuda:N"),
        (["--preset", "gait3", "--out", "X", "--", "--envs", "0"], "rl.train arguments: --envs must be >= 1"),
        (["--preset", "gait3", "--out", "X", "--", "--bogus"], "unrecognized arguments: --bogus"),
        (["--preset", "gait3", "--out", "X", "--", "--seed", "4"], "--seed after --"),
        (["--preset", "gait3", "--out", "X", "--", "--iter", "4"], "--iterations after --"),  # an abbreviation
        (["--preset", "gait3", "--out", "X", "--", "--preset=gait2"], "--preset after --"),
        (
            ["--preset", "gait3", "--out", "X", "--weight", "alive=1,2", "--", "--weight", "alive=3"],
            "the term is swept",
        ),
    ],
)
def test_cli_bad_input_one_line_exit_2(args, msg, capsys, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    with pytest.raises(SystemExit) as e:
        S.main(args)
    assert e.value.code == 2
    err = capsys.readouterr().err.strip()
    assert msg in err and len(err.splitlines()) == 1 and "Traceback" not in err
    assert not (tmp_path / "X").exists()  # nothing was started


def test_cli_error_from_a_shell_has_no_traceback(tmp_path):
    r = sweep_cli(tmp_path / "o", "--weight", "tracking_ang_vel=2,oops")
    assert r.returncode == 2 and r.stdout == ""
    assert r.stderr.strip().splitlines() == [
        "python -m rl.sweep: error: --weight 'tracking_ang_vel=2,oops': expected TERM=V1,V2,... (numbers)"
    ]


# -------------------------------------------------------------------- a real sweep end to end


def test_sweep_end_to_end(swept):
    out, r, rows = swept
    assert r.returncode == 0, r.stderr
    assert sorted(rows) == ["seed1", "seed2"]
    for name, row in rows.items():
        assert row["status"] == "done" and row["action"] == "fresh" and row["returncode"] == "0"
        assert row["iterations"] == "2" and row["target_iterations"] == "2"
        assert float(row["wall_s"]) > 0 and math.isfinite(float(row["mean_step_reward"]))
        assert row["walk_pass_fraction"] == "" and row["walked_at_iteration"] == ""  # --walk-test-every 0
        run = out / name
        assert load_checkpoint(run / "checkpoints" / "last.pt")[0]["iteration"] == 1
        cfg = json.loads((run / "config.json").read_text())
        assert cfg["seed"] == int(row["seed"]) == int(name[4:]) and cfg["env"]["num_envs"] == 8  # pass-through
        log = (run / "sweep.log").read_text()
        assert log.startswith("=== ") and f"--out {run} --seed {row['seed']} --iterations 2" in log
        assert "done: 2 iterations" in log and "=== exit status 0" in log
    # each training got its own seed
    a1, a2 = (torch.load(out / n / "policy" / "actor.pt", weights_only=True)["mlp.0.weight"] for n in rows)
    assert not torch.equal(a1, a2)
    table = [ln for ln in r.stdout.splitlines() if ln.startswith("|")]
    assert len(table) == 4 and table[0].startswith("| run | seed | this sweep | iterations |")
    assert table[2].startswith("| seed1 | 1 | fresh | 2 |") and table[3].endswith("| done |")
    assert not list(out.glob("*.tmp"))


def test_rerun_skips_finished_runs(swept):
    out, first, _ = swept
    assert first.returncode == 0, first.stderr
    files = [
        out / n / f
        for n in ("seed1", "seed2")
        for f in ("checkpoints/last.pt", "policy/policy.json", "sweep.log", "config.json")
    ]
    before = {f: f.stat().st_mtime_ns for f in files}
    r = sweep_cli(out, "--seeds", "1", "2", "--iterations", "2", "-j", "2", "--", *TINY)
    assert r.returncode == 0, r.stderr
    assert {f: f.stat().st_mtime_ns for f in files} == before  # nothing retrained, nothing logged
    rows = read_summary(out)
    assert [(rows[n]["action"], rows[n]["status"], rows[n]["iterations"]) for n in ("seed1", "seed2")] == [
        ("skip", "done", "2")
    ] * 2


def test_rerun_with_more_iterations_resumes(swept, tmp_path):
    out = tmp_path / "s"
    shutil.copytree(swept[0], out)
    r = sweep_cli(out, "--seeds", "1", "--iterations", "3", "--", *TINY)
    assert r.returncode == 0, r.stderr
    row = read_summary(out)["seed1"]
    assert (row["action"], row["status"], row["iterations"]) == ("resume", "done", "3")
    assert float(row["wall_s"]) > float(read_summary(swept[0])["seed1"]["wall_s"])  # all sittings
    assert load_checkpoint(out / "seed1" / "checkpoints" / "last.pt")[0]["iteration"] == 2
    headers = [ln for ln in (out / "seed1" / "sweep.log").read_text().splitlines() if ln.startswith("=== 20")]
    assert len(headers) == 2 and "--resume" not in headers[0] and "--iterations 3 --resume" in headers[1]


# ----------------------------------------------------------------- run state and commands


def test_run_state_and_commands(swept, tmp_path):
    d = str(tmp_path / "seed1")
    shutil.copytree(swept[0] / "seed1", d)
    p1 = Point(1)
    st = run_state(d, "gait3", p1, 2)
    assert (st.action, st.done, st.target) == ("skip", 2, 2) and st.wall_s > 0
    assert train_command("gait3", p1, d, 2, TINY, st) is None
    assert run_state(d, "gait3", p1, None).action == "skip"  # the target recorded in config.json
    assert run_state(d, "gait3", p1, 1).action == "skip"  # past the target

    st = run_state(d, "gait3", p1, 5)
    cmd = train_command("gait3", p1, d, 5, ["--envs", "8"], st)
    assert st.action == "resume" and cmd[:3] == [sys.executable, "-m", "rl.train"]
    assert cmd[3:] == ["--preset", "gait3", "--out", d, "--seed", "1", "--iterations", "5", "--resume", "--envs", "8"]

    pw = Point(1, (("tracking_ang_vel", 2.5),))
    for preset, point, why in (
        ("gait3", Point(2), "seed 1, not 2"),
        ("gait2", p1, "preset gait3, not gait2"),
        ("gait3", pw, "tracking_ang_vel=1, not 2.5"),
    ):
        st = run_state(d, preset, point, 2)
        assert st.action == "refuse" and why in st.reason and train_command(preset, point, d, 2, [], st) is None

    os.remove(os.path.join(d, "policy", "policy.json"))  # killed between the last save and the export
    st = run_state(d, "gait3", p1, 2)
    assert st.action == "export" and "--resume" in train_command("gait3", p1, d, 2, [], st)

    with output_lock(d, "training run"):  # a training (a hand-started rl.train, another sweep's) in there
        st = run_state(d, "gait3", p1, 2)
        assert st.action == "busy" and train_command("gait3", p1, d, 2, [], st) is None
        assert f"another process is training in {d} (pid {os.getpid()} on " in st.reason
    assert run_state(d, "gait3", p1, 2).action == "export"  # released

    os.remove(os.path.join(d, "config.json"))  # the run's config comes from its checkpoint
    assert run_state(d, "gait3", p1, 2).action == "export"
    assert run_state(d, "gait3", Point(2), 2).action == "refuse"

    ck = os.path.join(d, "checkpoints", "last.pt")
    with open(ck, "rb") as f:
        data = bytearray(f.read())
    data[-200] ^= 0xFF  # one flipped byte in the training state
    with open(ck, "wb") as f:
        f.write(bytes(data))
    st = run_state(d, "gait3", p1, 2)
    assert st.action == "refuse" and st.reason == f"{ck}: checkpoint payload does not match its sha256 (corrupted)"
    with open(ck, "wb") as f:
        f.write(b"not a checkpoint")
    st = run_state(d, "gait3", p1, 2)
    assert st.action == "refuse" and st.reason == f"{ck}: not an rl.train checkpoint"

    os.remove(ck)  # config.json, tb/ of a sitting killed before its first checkpoint
    st = run_state(d, "gait3", p1, 2)
    cmd = train_command("gait3", p1, d, 2, [], st)
    assert st.action == "fresh" and "--resume" not in cmd and cmd[-2:] == ["--iterations", "2"]
    assert run_state(str(tmp_path / "nothing"), "gait3", p1, None).action == "fresh"
    assert "--iterations" not in train_command("gait3", p1, d, None, [], RunState("fresh"))


# ------------------------------------------------------------------------------ the runner


def _fake(run_dir, code, msg, sleep=0.0):
    script = (
        f"import os, sys, time; print('CVD=' + os.environ.get('CUDA_VISIBLE_DEVICES', '-')); "
        f"time.sleep({sleep}); print({msg!r}); sys.exit({code})"
    )
    return Job(os.path.basename(run_dir), str(run_dir), [sys.executable, "-c", script], str(run_dir))


def test_runner_keeps_going_after_a_failure_and_assigns_devices(tmp_path):
    """Two workers on cuda:0 and cuda:1: the first two jobs run at once, one per device; a
    failure does not stop the others; a locked run directory is not trained in."""
    jobs = [
        _fake(tmp_path / "seed1", 2, "python -m rl.train: error: boom", sleep=2.0),
        _fake(tmp_path / "seed2", 0, "fine", sleep=2.0),
        _fake(tmp_path / "seed3", 0, "fine too"),
        _fake(tmp_path / "seed4", 0, "never printed"),
    ]
    os.makedirs(tmp_path / "seed4")
    seen = []
    with output_lock(tmp_path / "seed4", "training run"):
        res = run_jobs(jobs, 2, ["cuda:0", "cuda:1"], on_done=lambda job, r: seen.append(job.name))
    assert sorted(seen) == sorted(res) == ["seed1", "seed2", "seed3", "seed4"]
    assert [res[n]["returncode"] for n in ("seed1", "seed2", "seed3", "seed4")] == [2, 0, 0, None]
    assert f"is training in {tmp_path / 'seed4'} (pid {os.getpid()} on " in res["seed4"]["error"]
    assert not os.path.exists(RunDir(tmp_path / "seed4").log)
    assert {res["seed1"]["device"], res["seed2"]["device"]} == {"cuda:0", "cuda:1"}
    for n in ("seed1", "seed2", "seed3"):
        log = _log(tmp_path / n)
        assert f"rl.sweep on {res[n]['device']}:" in log
        assert f"CVD={res[n]['device'][-1]}" in log
    log1 = _log(tmp_path / "seed1")
    assert "boom" in log1 and log1.rstrip().splitlines()[-1].startswith("=== exit status 2")
    assert res["seed1"]["elapsed_s"] >= 2.0

    # the summary of those runs: the failure with its message, exit 0 without a checkpoint is not done
    pts = [Point(i) for i in (1, 2, 3, 4)]
    states = {p.name: RunState("fresh", target=2) for p in pts[:3]}
    states["seed4"] = RunState("busy", reason="x")
    rows = summary_rows(
        pts, {p.name: str(tmp_path / p.name) for p in pts}, states, {k: v for k, v in res.items() if k != "seed4"}
    )
    assert [(r["status"], r["returncode"]) for r in rows] == [
        ("failed", 2),
        ("incomplete", 0),
        ("incomplete", 0),
        ("busy", None),
    ]
    assert rows[0]["note"] == "python -m rl.train: error: boom"
    table = markdown_table(rows, [])
    assert "| failed (rc 2): python -m rl.train: error: boom |" in table


def test_walktest_columns_and_atomic_summary(swept, tmp_path):
    run = tmp_path / "seed1"
    shutil.copytree(swept[0] / "seed1", run)  # 2 iterations done
    rows = [
        {"iteration": 1, "walks": False, "pass_fraction": 0.25},
        {"iteration": 2, "walks": True, "pass_fraction": 0.5},  # later row of a resumed sitting wins:
        {"iteration": 2, "walks": True, "pass_fraction": 1.0},
        {"iteration": 3, "walks": False, "pass_fraction": 0.0},
    ]  # past the checkpoint: ignored
    with open(run / "walktest.csv", "w", encoding="utf-8", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    info = read_run(str(run))
    assert info["iterations"] == 2 and info["walk_pass_fraction"] == 1.0 and info["walked_at_iteration"] == 2
    assert read_walktest(str(run), 1) == (0.25, None)
    out = tmp_path / "summary.csv"
    out.write_text("old\n")
    srows = summary_rows([Point(1)], {"seed1": str(run)}, {"seed1": RunState("skip", 2, 2)}, {})
    write_summary(str(out), srows)
    got = read_summary(tmp_path)["seed1"]
    assert (got["status"], got["walk_pass_fraction"], got["walked_at_iteration"]) == ("done", "1", "2")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["seed1", "summary.csv"]  # no temp file left
    table = markdown_table(srows, [])
    assert "| seed1 | 1 | skip | 2 |" in table and "| 1.00 | 2 | done |" in table


def test_second_sweep_into_one_folder_is_refused(tmp_path):
    """A sweep holds the lock of its folder: another one is refused before anything, naming it;
    a bad --out is refused before anything too."""
    out = tmp_path / "s"
    out.mkdir()
    with output_lock(out, "sweep"):
        r = sweep_cli(out, "--iterations", "1", "--", *TINY)
    assert r.returncode == 2 and r.stdout == "" and "Traceback" not in r.stderr
    assert r.stderr.strip().splitlines() == [r.stderr.strip()]
    assert f"sweep {out} is in use by pid {os.getpid()} on " in r.stderr
    assert sorted(p.name for p in out.iterdir()) == [".lock"]  # nothing planned, nothing written
    (tmp_path / "file").write_text("x")
    for bad, msg in ((tmp_path / "file", "exists and is not a folder"), (tmp_path / "no" / "s", "does not exist")):
        r = sweep_cli(bad, "--iterations", "1", "--", *TINY)
        assert r.returncode == 2 and msg in r.stderr and len(r.stderr.strip().splitlines()) == 1
    assert not (tmp_path / "no").exists() and (tmp_path / "file").read_text() == "x"


@pytest.mark.parametrize("case", ["run folder is a file", "policy is a file", "summary is a folder"])
def test_bad_paths_in_the_sweep_folder_are_refused_before_anything(tmp_path, capsys, case):
    """Every path the sweep and its trainings write is checked first: no training fails at its
    export, no sweep at its summary, after the work."""
    out = tmp_path / "s"
    bad = {
        "run folder is a file": out / "seed2",
        "policy is a file": out / "seed1" / "policy",
        "summary is a folder": out / "summary.csv",
    }[case]
    bad.parent.mkdir(parents=True, exist_ok=True)
    bad.mkdir() if case == "summary is a folder" else bad.write_text("mine")
    rc = S.main(
        ["--preset", "gait3", "--out", str(out), "--seeds", "1", "2", "--iterations", "1", "--no-progress", "--", *TINY]
    )
    err = capsys.readouterr().err.strip()
    assert rc == 2 and len(err.splitlines()) == 1 and "Traceback" not in err
    assert (
        err
        == "python -m rl.sweep: error: "
        + {
            "run folder is a file": f"run folder {bad}: exists and is not a folder",
            "policy is a file": f"run folder {out / 'seed1'}: {bad} exists and is not a folder",
            "summary is a folder": f"summary {bad} is a directory; give a file name",
        }[case]
    )
    assert not (out / ".lock").exists() and not (out / "seed1" / "checkpoints").exists()


def _alive(pid: int) -> bool:
    """Whether process ``pid`` still runs (a zombie, exited but not yet reaped, does not)."""
    try:
        with open(f"/proc/{pid}/stat") as f:
            return f.read().rsplit(")", 1)[1].split()[0] != "Z"
    except OSError:
        return False


def test_trainings_die_with_a_killed_sweep(tmp_path):
    """kill -9 of the sweep: its Dask workers go, and their trainings get SIGTERM (they save a
    whole checkpoint and exit) instead of training on, unowned; the sweep's lock is left stale."""
    from gaitopt.locks import holder, is_locked, lock_file_of

    out = tmp_path / "k"
    env = dict(os.environ, PYTHONPATH=os.path.join(REPO, "python"))
    sweep = subprocess.Popen(
        [
            sys.executable,
            "-m",
            "rl.sweep",
            "--preset",
            "gait3",
            "--out",
            str(out),
            "--no-progress",
            "--iterations",
            "100000",
            "--",
            *TINY,
        ],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
        env=env,
        cwd=REPO,
    )
    run, training = out / "seed1", None
    try:
        deadline = time.monotonic() + 120
        while not (run / "checkpoints" / "last.pt").is_file() or not is_locked(run):  # it trains
            assert time.monotonic() < deadline and sweep.poll() is None
            time.sleep(0.2)
        training = holder(lock_file_of(run))["pid"]
        assert training != sweep.pid and f"--out {run}" in holder(lock_file_of(run))["command"]
        sweep.kill()
        sweep.wait(timeout=30)
        deadline = time.monotonic() + 60
        while is_locked(run) or _alive(training):  # the training has ended (lock released, then it exits)
            assert time.monotonic() < deadline, f"training {training} outlived its sweep"
            time.sleep(0.2)
    finally:
        if sweep.poll() is None:
            sweep.kill()
            sweep.wait()
        if training is not None and is_locked(run):  # a failed test leaves no orphan training behind
            os.kill(training, signal.SIGKILL)
    log = _log(run)
    assert "python -m rl.train: stopped by SIGTERM after " in log  # the guard's signal: it checkpointed
    assert "=== exit status" not in log  # its worker was gone: nobody waited for it
    done = load_checkpoint(run / "checkpoints" / "last.pt")[0]["iteration"] + 1
    assert run_state(str(run), "gait3", Point(1), done + 1).action == "resume"
    assert holder(lock_file_of(out))["pid"] == sweep.pid and not is_locked(out)  # stale: the next sweep takes it
    said = []
    with output_lock(out, "sweep", on_stale=said.append):
        pass
    assert len(said) == 1 and said[0].startswith(f"taking over the stale lock of {out} left by pid {sweep.pid} on ")


def test_format_wall():
    assert [format_wall(s) for s in (None, 42.4, 750.0, 11520.0)] == ["", "42 s", "12.5 min", "3.2 h"]


def test_next_commands_benchmark_the_runs_and_a_weight_sweep_gets_its_tradeoff():
    import shlex

    from eval.benchmark import parse_args

    cmds = S.next_commands("runs/sw", expand_grid([1], ["imitation_joints=0,1"]))
    assert len(cmds) == 2
    a = parse_args(shlex.split(cmds[0])[3:])  # the benchmark's own parser takes it
    assert a.policy == ["runs/sw/*/policy"] and a.controller == ["qp"] and a.out == "runs/sw_report"
    exps = [e for item in a.experiments for e in item.split(",")]  # "push,walk" or "push walk": both are taken
    assert "push" in exps and "walk" in exps
    assert shlex.split(cmds[1])[3:6] == ["runs/sw_report/results.json", "--term", "imitation_joints"]
    assert S.next_commands("runs/sw", expand_grid([1, 2], [])) == cmds[:1]  # seeds only: no trade-off
