"""Fault injection on a training run's files (issue 44): corrupt, truncated, empty, foreign or
older checkpoints, an edited / deleted / foreign config.json, a --resume that contradicts its
run, two trainings in one folder, a killed training's stale lock, bad output folders, corrupt
exported policy files.  Every refusal is one line naming the file, exit status 2, and leaves
the run's files as they were."""

import json
import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
import torch

from gaitopt.integrity import read_sealed_json, write_sealed_json
from rl.checkpoint import MAGIC, load_checkpoint
from rl.train import main

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
#: a tiny gait3 run (no library): 4 envs, 1 thread, a checkpoint every iteration
ARGS = [
    "--preset",
    "gait3",
    "--envs",
    "4",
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


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    out = tmp_path_factory.mktemp("integrity") / "g3"
    assert main([*ARGS, "--iterations", "2", "--out", str(out)]) == 0
    return out


@pytest.fixture()
def copy(run, tmp_path):
    dst = tmp_path / "g3"
    shutil.copytree(run, dst)
    return dst


def files_of(d):
    """Every file of a run folder and its bytes (the lock file aside)."""
    return {str(p.relative_to(d)): p.read_bytes() for p in sorted(d.rglob("*")) if p.is_file() and p.name != ".lock"}


def resume(out, capsys, *extra, iterations=3):
    rc = main([*ARGS, "--iterations", str(iterations), "--out", str(out), "--resume", *extra])
    cap = capsys.readouterr()
    return rc, cap.out, cap.err.strip()


def refused(out, capsys, *extra):
    """--resume is refused: exit 2, one line, no traceback, nothing in the run folder changed; the message."""
    before = files_of(out)
    rc, _, err = resume(out, capsys, *extra)
    assert rc == 2 and len(err.splitlines()) == 1 and "Traceback" not in err, err
    assert err.startswith("python -m rl.train: error: ")
    assert files_of(out) == before
    return err


def flip(path, offset, n=64):
    data = bytearray(path.read_bytes())
    for i in range(offset, min(offset + n, len(data))):
        data[i] ^= 0x5A
    path.write_bytes(bytes(data))


@pytest.mark.parametrize("where", ["payload", "header", "magic"])
def test_flipped_bytes_in_the_checkpoint_are_refused(copy, capsys, where):
    ck = copy / "checkpoints" / "last.pt"
    size = ck.stat().st_size
    offset = {"payload": size // 2, "header": len(MAGIC) + 8 + 40, "magic": 0}[where]
    flip(ck, offset)
    err = refused(copy, capsys)
    assert f"{ck}: " in err
    assert {
        "payload": "checkpoint payload does not match its sha256 (corrupted)",
        "header": "checkpoint header",  # not JSON any more, or JSON that does not match its hash
        "magic": "not an rl.train checkpoint",
    }[where] in err


def test_edited_checkpoint_header_is_refused(copy, capsys):
    """A header that is still valid JSON but says another iteration does not match its own hash."""
    ck = copy / "checkpoints" / "last.pt"
    data = ck.read_bytes()
    assert data.count(b'"iteration":1,') == 1
    ck.write_bytes(data.replace(b'"iteration":1,', b'"iteration":7,'))
    assert f"{ck}: content does not match its hash (edited or corrupted)" in refused(copy, capsys)


@pytest.mark.parametrize(
    "how, msg",
    [
        ("half", "truncated checkpoint ("),
        ("header", "truncated checkpoint (header incomplete)"),
        ("empty", "empty file (0 bytes), not a checkpoint"),
        ("unsealed", "an unsealed checkpoint of an older rl.train (no content hash)"),
        ("trailing", "checkpoint has trailing bytes (corrupted)"),
    ],
)
def test_truncated_empty_and_older_checkpoints_are_refused(copy, capsys, how, msg):
    ck = copy / "checkpoints" / "last.pt"
    data = ck.read_bytes()
    if how == "unsealed":  # what rl.train wrote before checkpoints were sealed: a bare torch.save
        torch.save(load_checkpoint(ck)[0], ck)
    else:
        ck.write_bytes(
            {"half": data[: len(data) // 2], "header": data[: len(MAGIC) + 20], "empty": b"", "trailing": data + b"\0"}[
                how
            ]
        )
    assert f"{ck}: {msg}" in refused(copy, capsys)


def test_resume_that_contradicts_the_checkpoint_is_refused(copy, capsys, tmp_path):
    err = refused(copy, capsys, "--envs", "8")
    assert "--envs (env.num_envs): the run used 4, this command 8" in err
    err = refused(copy, capsys, "--seed", "7")
    assert "--seed (seed): the run used 1, this command 7" in err
    # another preset (its library given so that the command itself is valid)
    lib = os.path.join(REPO, "robots", "humanoid23", "library.h5")
    assert os.path.isfile(lib)
    err = refused(copy, capsys, "--preset", "gait1", "--library", lib)
    assert "--preset (env.rewards.preset): the run used 'gait3', this command 'gait1'" in err
    # the same preset with a gait library it was not trained with
    err = refused(copy, capsys, "--library", lib)
    assert err.endswith(f"differs from this command: --library (env.library): the run used None, this command {lib!r}")
    # a deleted config.json does not make a foreign command acceptable (the checkpoint decides)
    os.remove(copy / "config.json")
    assert "the run used 4, this command 8" in refused(copy, capsys, "--envs", "8")
    assert not (copy / "config.json").exists()


def test_resume_without_or_with_a_broken_config_json_takes_the_checkpoints(run, tmp_path, capsys):
    """config.json is a copy: deleted, edited or cut short, it is not trusted; the run resumes
    from its checkpoint, config.json is rewritten, and the result is that of an intact run."""
    outs = {}
    for case in ("intact", "deleted", "edited", "truncated"):
        d = tmp_path / case
        shutil.copytree(run, d)
        cj = d / "config.json"
        if case == "deleted":
            os.remove(cj)
        elif case == "edited":  # another number of envs typed in by hand
            cj.write_text(cj.read_text().replace('"num_envs": 4', '"num_envs": 16'))
        elif case == "truncated":
            cj.write_bytes(cj.read_bytes()[:100])
        rc, out, err = resume(d, capsys)
        assert rc == 0 and "done: 3 iterations" in out, err
        why = {
            "intact": None,
            "deleted": "missing",
            "edited": "content does not match its hash (edited or corrupted)",
            "truncated": "not valid JSON (truncated or corrupted)",
        }[case]
        assert err == (
            ""
            if why is None
            else f"python -m rl.train: {cj}: {why}; not trusted: the run's config "
            "comes from its checkpoint, config.json is rewritten"
        )
        saved = read_sealed_json(cj)
        assert saved["env"]["num_envs"] == 4 and saved["iterations"] == 3
        outs[case] = (torch.load(d / "policy" / "actor.pt", weights_only=True), {**saved, "out": ""})
    for case in ("deleted", "edited", "truncated"):  # the same training as with its config.json
        assert outs[case][1] == outs["intact"][1]
        assert all(torch.equal(outs[case][0][k], v) for k, v in outs["intact"][0].items())


def test_resume_with_another_runs_config_json_is_refused(copy, capsys):
    cj = copy / "config.json"
    other = read_sealed_json(cj)
    other["env"]["num_envs"] = 16  # sealed: a config.json of another run, copied in
    write_sealed_json(cj, other)
    err = refused(copy, capsys)
    assert f"{cj} is not the config of the run in {copy / 'checkpoints' / 'last.pt'}" in err
    assert "remove it to resume from the checkpoint" in err


#: paths inside a run folder that the run cannot write: (path, made a "dir" or a "file", the refusal)
INSIDE = {
    "policy folder is a file": ("policy", "file", "policy exists and is not a folder"),
    "checkpoints is a file": ("checkpoints", "file", "checkpoints exists and is not a folder"),
    "config.json is a folder": ("config.json", "dir", "config.json is a folder, where the run writes a file"),
    "policy.ts is a folder": ("policy/policy.ts", "dir", "policy/policy.ts is a folder, where the run writes a file"),
}


@pytest.mark.parametrize("case", ["file", "no parent", "unwritable", *INSIDE])
def test_bad_output_folder_is_refused_before_any_work(tmp_path, capsys, case, monkeypatch):
    """--out, and every path the run writes in it, is checked before an environment is built:
    a training would otherwise fail at its first checkpoint or at the export, after the work."""
    import rl.env

    def no_env(*a, **k):
        raise AssertionError("an environment was built")

    monkeypatch.setattr(rl.env, "HumanoidEnv", no_env)
    out = tmp_path / "out"
    if case == "file":
        out.write_text("mine")
    elif case == "no parent":
        out = tmp_path / "missing" / "run"
    elif case == "unwritable":  # a read-only folder; for root (who may write there) a virtual file system
        ro = tmp_path / "ro"
        ro.mkdir()
        ro.chmod(0o500)
        out = ro / "run" if os.geteuid() != 0 else Path("/proc") / "gaitopt-run"
    else:
        rel, kind, _ = INSIDE[case]
        (out / rel).parent.mkdir(parents=True)
        (out / rel).mkdir() if kind == "dir" else (out / rel).write_text("mine")
    before = files_of(out) if out.is_dir() else None
    rc = main([*ARGS, "--iterations", "1", "--out", str(out)])
    err = capsys.readouterr().err.strip()
    assert rc == 2 and len(err.splitlines()) == 1 and "Traceback" not in err
    assert err.startswith(f"python -m rl.train: error: --out {out}: ")
    want = {"file": "exists and is not a folder", "no parent": "does not exist", "unwritable": "is not writable"}
    assert (want[case] if case in want else f"{out / INSIDE[case][2]}") in err
    if case == "file":
        assert out.read_text() == "mine"
    elif before is not None:
        assert files_of(out) == before and sorted(p.name for p in out.iterdir()) == [INSIDE[case][0].split("/")[0]]
    else:
        assert not out.exists()


def _cli(out, *extra, iterations=100000):
    env = dict(os.environ, PYTHONPATH=os.path.join(REPO, "python"))
    return [sys.executable, "-m", "rl.train", *ARGS, "--iterations", str(iterations), "--out", str(out), *extra], env


def test_second_training_into_one_folder_is_refused_and_a_killed_ones_lock_is_taken_over(tmp_path, capsys):
    out = tmp_path / "busy"
    cmd, env = _cli(out)
    first = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True, env=env, cwd=REPO)
    try:
        ck = out / "checkpoints" / "last.pt"
        deadline = time.monotonic() + 90
        while not ck.is_file():  # the first has trained an iteration
            assert time.monotonic() < deadline and first.poll() is None
            time.sleep(0.2)
        config = (out / "config.json").read_bytes()
        for extra in ((), ("--resume",)):  # fresh or resume: refused before touching anything
            rc = main([*ARGS, "--iterations", "3", "--out", str(out), *extra])
            err = capsys.readouterr().err.strip()
            assert rc == 2 and len(err.splitlines()) == 1, err
            assert f"error: training run {out} is in use by pid {first.pid} on " in err
            assert "wait for it to end or choose another output" in err
        assert (out / "config.json").read_bytes() == config and first.poll() is None
        first.send_signal(signal.SIGKILL)  # no checkpoint, no export, the lock file left behind
        first.wait(timeout=30)
    finally:
        if first.poll() is None:
            first.kill()
            first.wait()
        first.stderr.close()
    assert first.returncode == -signal.SIGKILL
    done = load_checkpoint(ck)[0]["iteration"] + 1  # the last checkpoint is whole (atomic)
    rc, stdout, err = resume(out, capsys, iterations=done + 1)
    assert rc == 0 and f"done: {done + 1} iterations" in stdout
    assert err.startswith(f"taking over the stale lock of {out} left by pid {first.pid} on ")
    assert " --out " + str(out) in err and err.endswith("), which is no longer running")
    assert len(err.splitlines()) == 1
    assert load_checkpoint(ck)[0]["iteration"] == done


def test_corrupt_exported_policy_files_are_refused_by_the_rl_loaders(run, tmp_path, capsys):
    from rl.policy import PolicyError, load_policy, load_torchscript, onnx_path
    from rl.walktest import main as walktest_main

    for name in ("policy.ts", "policy.onnx", "actor.pt"):
        d = tmp_path / name
        shutil.copytree(run / "policy", d)
        flip(d / name, (d / name).stat().st_size // 2)
        for load in (load_policy, load_torchscript, onnx_path):  # one corrupt file: the folder is refused
            with pytest.raises(PolicyError) as ei:
                load(str(d))
            assert (
                str(ei.value)
                == f"{d / name}: sha256 differs from the one in {d / 'policy.json'} (corrupted or replaced)"
            )
        assert walktest_main(["--policy", str(d)]) == 2
        err = capsys.readouterr().err.strip()
        assert (
            err == f"python -m rl.walktest: error: {d / name}: sha256 differs from the one in "
            f"{d / 'policy.json'} (corrupted or replaced)"
        )
    d = tmp_path / "meta"
    shutil.copytree(run / "policy", d)
    pj = d / "policy.json"
    meta = json.loads(pj.read_text())
    meta["control"]["action_scale"] *= 10  # edited by hand: no longer matches its own hash
    pj.write_text(json.dumps(meta))
    with pytest.raises(PolicyError, match=f"^{pj}: content does not match its hash"):
        load_policy(str(d))


def test_walktest_output_is_checked_before_the_test_runs(run, tmp_path, capsys):
    from rl.walktest import main as walktest_main

    for bad, why in (
        (tmp_path, f"--json {tmp_path} is a directory; give a file name"),
        (
            tmp_path / "no" / "r.json",
            f"--json {tmp_path / 'no' / 'r.json'}: output directory {tmp_path / 'no'} does not exist",
        ),
    ):
        assert walktest_main(["--policy", str(run / "policy"), "--json", str(bad)]) == 2
        cap = capsys.readouterr()
        assert cap.out == "" and cap.err.strip() == f"python -m rl.walktest: error: {why}"  # no table: not run
