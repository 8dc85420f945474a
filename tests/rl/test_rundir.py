"""rl.rundir.RunDir: the walking-test log (trim_after drops exactly the rows past an iteration,
atomically; append_walk_row writes its header once), the sealed status.json, the checks of a
run folder before work, the checkpoint's state, and the policy a run folder means."""

import json
import os
import random
import time

import pytest

from gaitopt.integrity import IntegrityError, write_sealed_json
from rl.checkpoint import MAGIC, save_checkpoint
from rl.rundir import (
    RUN_FILES,
    RUN_FOLDERS,
    RunDir,
    RunFolderError,
    append_csv_row,
    policy_dir_of,
    read_csv_rows,
    trim_csv_after,
)


def _log_text(its, ends=("\r\n",), seed=0):
    """A walktest.csv of rows of iterations ``its`` (header first), each line ending with one of
    ``ends``; (text, [(iteration, line)])."""
    rng = random.Random(seed)
    head = "iteration,samples,wall_s,pass_fraction,walks" + rng.choice(ends)
    lines = [
        (i, f"{i},{i * 64},{i * 1.5:.1f},{rng.random():.3f},{rng.choice(['True', 'False'])}" + rng.choice(ends))
        for i in its
    ]
    return head + "".join(ln for _, ln in lines), head, lines


# ---------------------------------------------------------------------------- trim_after


@pytest.mark.parametrize("seed", range(6))
def test_trim_after_drops_exactly_the_rows_past_an_iteration(tmp_path, seed):
    """Random logs (a resumed sitting's repeated and out-of-order iterations, \\n and \\r\\n
    line ends): after trim_after(k) the file is the header and the rows of iterations <= k, in
    order, byte for byte; walk_rows(up_to=k) read the same rows before the trim."""
    rng = random.Random(seed)
    its = [rng.randint(1, 40) for _ in range(rng.randint(0, 25))]
    text, head, lines = _log_text(its, ends=("\n", "\r\n"), seed=seed)
    for k in sorted({0, 1, 20, 40, 41, *its[:5]}):
        rd = RunDir(tmp_path / f"run{k}")
        os.makedirs(rd.path)
        with open(rd.walktest, "w", encoding="utf-8", newline="") as f:
            f.write(text)
        want = [i for i, _ in lines if i <= k]
        assert [int(r["iteration"]) for r in rd.walk_rows(up_to=k)] == want
        rd.trim_after(k)
        with open(rd.walktest, encoding="utf-8", newline="") as f:
            assert f.read() == head + "".join(ln for i, ln in lines if i <= k)
        assert [int(r["iteration"]) for r in rd.walk_rows()] == want
        assert sorted(os.listdir(rd.path)) == ["walktest.csv"]  # no temporary file left


def test_trim_after_is_atomic_and_a_no_op_when_nothing_goes(tmp_path, monkeypatch):
    rd = RunDir(tmp_path)
    rd.trim_after(5)  # no log: nothing written
    assert not os.path.exists(rd.walktest)
    text, _, _ = _log_text([1, 2, 3, 4])
    with open(rd.walktest, "w", encoding="utf-8", newline="") as f:
        f.write(text)
    before = os.stat(rd.walktest)
    rd.trim_after(4)  # nothing past 4: the file is not rewritten
    after = os.stat(rd.walktest)
    assert (after.st_ino, after.st_mtime_ns) == (before.st_ino, before.st_mtime_ns)

    def boom(src, dst):  # the rename that would replace the log fails (a full disk, a kill)
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(os, "replace", boom)
    with pytest.raises(OSError):
        rd.trim_after(2)
    with open(rd.walktest, encoding="utf-8", newline="") as f:
        assert f.read() == text  # the log as it was, whole
    assert sorted(os.listdir(tmp_path)) == ["walktest.csv"]
    monkeypatch.undo()
    rd.trim_after(2)  # replaced in one rename: another file, never a half-written one
    assert os.stat(rd.walktest).st_ino != before.st_ino
    assert [r["iteration"] for r in rd.walk_rows()] == ["1", "2"]


def test_trim_after_drops_a_torn_line_and_refuses_a_foreign_file(tmp_path):
    rd = RunDir(tmp_path)
    with open(rd.walktest, "w", encoding="utf-8", newline="") as f:
        f.write("iteration,samples,walks\r\n1,64,False\r\n2,128,False\r\n3,1")  # killed while writing row 3
    assert [r["iteration"] for r in rd.walk_rows()] == ["1", "2"]  # the torn line is not a row
    rd.trim_after(5)
    with open(rd.walktest, encoding="utf-8", newline="") as f:
        assert f.read() == "iteration,samples,walks\r\n1,64,False\r\n2,128,False\r\n"
    with open(rd.walktest, "w", encoding="utf-8") as f:
        f.write("a,b\n1,2\n")
    with pytest.raises(RunFolderError) as ei:
        rd.trim_after(1)
    assert str(ei.value) == f"{rd.walktest}: no iteration column in its header; not a log of this toolkit"
    assert rd.walk_rows() == []  # read as no walking tests, not an error


# ---------------------------------------------------------------------------- append_walk_row


def test_append_walk_row_writes_the_header_once(tmp_path):
    rd = RunDir(tmp_path)
    rows = [{"iteration": i, "samples": 64 * i, "walks": i == 3, "pass_fraction": i / 4} for i in (1, 2, 3)]
    for r in rows:
        rd.append_walk_row(r)
    with open(rd.walktest, encoding="utf-8", newline="") as f:
        text = f.read()
    assert text.count("iteration") == 1 and text.startswith("iteration,samples,walks,pass_fraction\r\n")
    assert text.splitlines() == ["iteration,samples,walks,pass_fraction", "1,64,False,0.25", "2,128,False,0.5"] + [
        "3,192,True,0.75"
    ]
    assert rd.walk_rows(up_to=2) == [{k: str(v) for k, v in r.items()} for r in rows[:2]]
    # the same columns in another order go under the header's
    rd.append_walk_row({"walks": False, "iteration": 4, "pass_fraction": 0.0, "samples": 256})
    assert rd.walk_rows()[-1] == {"iteration": "4", "samples": "256", "walks": "False", "pass_fraction": "0.0"}


def test_append_walk_row_to_an_empty_or_torn_log_and_with_new_columns(tmp_path):
    rd = RunDir(tmp_path)
    open(rd.walktest, "w").close()  # created, then killed before the first row
    rd.append_walk_row({"iteration": 1, "walks": False})
    with open(rd.walktest, encoding="utf-8", newline="") as f:
        assert f.read() == "iteration,walks\r\n1,False\r\n"
    with open(rd.walktest, "a", encoding="utf-8", newline="") as f:
        f.write("2,Fa")  # a torn write
    rd.append_walk_row({"iteration": 2, "walks": True})  # on a line of its own
    assert [(r["iteration"], r["walks"]) for r in rd.walk_rows()] == [("1", "False"), ("2", "True")]
    # a later sitting's walking test with one more command: one header, every row kept
    rd.append_walk_row({"iteration": 3, "walks": True, "pass_0": 1})
    with open(rd.walktest, encoding="utf-8", newline="") as f:
        lines = f.read().splitlines()
    assert lines == ["iteration,walks,pass_0", "1,False,", "2,True,", "3,True,1"]
    assert sorted(os.listdir(tmp_path)) == ["walktest.csv"]


def test_csv_log_helpers_on_other_files(tmp_path):
    p = tmp_path / "pybullet.csv"
    assert read_csv_rows(p) == [] and trim_csv_after(p, 3) is None and not p.exists()
    p.write_text("iteration,walks\n1,False\n4,True\n")
    trim_csv_after(p, 3)
    assert p.read_text() == "iteration,walks\n1,False\n"
    other = tmp_path / "other.csv"  # another kind of CSV is never rewritten
    other.write_text("a,b\n1,2\n")
    with pytest.raises(RunFolderError, match="no iteration column"):
        append_csv_row(other, {"iteration": 1, "walks": True})
    assert other.read_text() == "a,b\n1,2\n"


# ---------------------------------------------------------------------------- status.json


def _status(rd, **kw):
    args = dict(preset="gait3", iterations=20, samples=20 * 192, wall_s=61.04, walk_tests=[], walked_at=None)
    rd.write_status(**{**args, **kw})


def test_status_round_trip_and_absent(tmp_path):
    rd = RunDir(tmp_path)
    assert rd.status() is None  # a run of an older rl.train: read all the same
    tests = [{"iteration": 10, "wall_s": 30.0, "pass_fraction": 0.5, "walks": False, "pass_0": 1}]
    _status(rd, walk_tests=tests, walked_at=None, finished=True)
    st = rd.status()
    assert (st["preset"], st["iterations"], st["samples"], st["wall_s"], st["finished"]) == (
        "gait3",
        20,
        3840,
        61.0,
        True,
    )
    assert st["walk_tests"] == [{"iteration": 10, "wall_s": 30.0, "pass_fraction": 0.5, "walks": False}]
    assert time.strptime(st["updated"], "%Y-%m-%dT%H:%M:%SZ")


def test_status_refuses_an_edited_file_and_a_foreign_format(tmp_path):
    rd = RunDir(tmp_path)
    _status(rd)
    with open(rd.status_file, encoding="utf-8") as f:
        text = f.read()
    with open(rd.status_file, "w", encoding="utf-8") as f:
        f.write(text.replace('"iterations": 20', '"iterations": 2000'))  # by hand, without resealing
    with pytest.raises(IntegrityError) as ei:
        rd.status()
    assert str(ei.value) == f"{rd.status_file}: content does not match its hash (edited or corrupted)"
    write_sealed_json(rd.status_file, {"format": "rl-checkpoint", "iterations": 20})  # sealed, but not a status
    with pytest.raises(IntegrityError) as ei:
        rd.status()
    assert str(ei.value) == f"{rd.status_file}: not a run status (format 'rl-checkpoint')"
    write_sealed_json(rd.status_file, {"format": "rl-run-status", "version": 99})
    with pytest.raises(IntegrityError, match="run status version 99"):
        rd.status()
    for text in ('{"format": "rl-run-status"}', "[1, 2]", '{"format": "rl-run'):  # unsealed, not an object, cut
        with open(rd.status_file, "w", encoding="utf-8") as f:
            f.write(text)
        with pytest.raises(IntegrityError) as ei:
            rd.status()
        msg = str(ei.value)
        assert msg.startswith(f"{rd.status_file}: ") and len(msg.splitlines()) == 1


# ---------------------------------------------------------------------------- check_writable


@pytest.mark.parametrize("rel", [*RUN_FOLDERS, ""])
def test_check_writable_refuses_a_file_where_a_folder_goes(tmp_path, rel):
    run = tmp_path / "run"
    bad = run / rel if rel else run
    bad.parent.mkdir(parents=True, exist_ok=True)
    bad.write_text("mine")
    with pytest.raises(RunFolderError) as ei:
        RunDir(run).check_writable()
    want = f"--out {run}: exists and is not a folder" if not rel else f"--out {run}: {bad} exists and is not a folder"
    assert str(ei.value) == want
    assert bad.read_text() == "mine"


@pytest.mark.parametrize("rel", [*RUN_FILES, "sweep.log"])
def test_check_writable_refuses_a_folder_where_a_file_goes(tmp_path, rel):
    run = tmp_path / "run"
    (run / rel).mkdir(parents=True)
    also = ("sweep.log",) if rel == "sweep.log" else ()
    with pytest.raises(RunFolderError) as ei:
        RunDir(run).check_writable("run folder", also=also)
    assert str(ei.value) == f"run folder {run}: {run / rel} is a folder, where the run writes a file"
    RunDir(run).check_writable(run=False)  # the folder itself is fine
    if rel == "sweep.log":
        RunDir(run).check_writable()  # a training alone does not write there


def test_check_writable_accepts_a_new_or_a_real_run_folder(tmp_path):
    RunDir(tmp_path / "new").check_writable()
    run = tmp_path / "run"
    for d in RUN_FOLDERS:
        (run / d).mkdir(parents=True)
    for f in RUN_FILES:
        (run / f).write_text("x")
    RunDir(run).check_writable(also=("sweep.log",))
    with pytest.raises(RunFolderError, match="does not exist"):
        RunDir(tmp_path / "no" / "run").check_writable()


# ---------------------------------------------------------------------------- checkpoint_state


def _checkpoint(rd, iteration=4, wall_s=12.5, config=None):
    os.makedirs(rd.checkpoints, exist_ok=True)
    config = {"seed": 3, "env": {"num_envs": 8}} if config is None else config
    save_checkpoint(rd.checkpoint, {"x": 1}, config, iteration=iteration, wall_s=wall_s)


def test_checkpoint_state_none_without_a_checkpoint(tmp_path):
    assert RunDir(tmp_path / "nothing").checkpoint_state() is None
    rd = RunDir(tmp_path)
    os.makedirs(rd.checkpoints)
    assert rd.checkpoint_state() is None and not rd.has_checkpoint()
    _checkpoint(rd)
    assert rd.checkpoint_state() == {"done": 5, "wall_s": 12.5, "config": {"seed": 3, "env": {"num_envs": 8}}}


@pytest.mark.parametrize("how", ["flipped byte", "truncated", "empty", "foreign", "folder"])
def test_checkpoint_state_refuses_a_corrupt_checkpoint(tmp_path, how):
    rd = RunDir(tmp_path)
    _checkpoint(rd)
    with open(rd.checkpoint, "rb") as f:
        data = bytearray(f.read())
    if how == "folder":
        os.remove(rd.checkpoint)
        os.makedirs(rd.checkpoint)
    else:
        if how == "flipped byte":
            data[-3] ^= 0xFF
        new = {"flipped byte": data, "truncated": data[:-10], "empty": b"", "foreign": b"PK\x03\x04zip"}[how]
        with open(rd.checkpoint, "wb") as f:
            f.write(bytes(new))
    with pytest.raises(IntegrityError) as ei:
        rd.checkpoint_state()
    msg = str(ei.value)
    assert msg.startswith(f"{rd.checkpoint}: ") and len(msg.splitlines()) == 1
    assert isinstance(ei.value, ValueError)  # (rl.sweep reports it as a refusal)
    assert data.startswith(MAGIC)


# ---------------------------------------------------------------------------- readers' helpers


def test_policy_dir_of_and_event_files(tmp_path):
    rd = RunDir(tmp_path / "run")
    os.makedirs(rd.policy)
    assert policy_dir_of(rd.path) == rd.path  # no export yet: the folder as given
    with open(os.path.join(rd.policy, "policy.json"), "w") as f:
        json.dump({}, f)
    assert policy_dir_of(rd.path) == rd.policy == os.path.join(rd.path, "policy")
    assert policy_dir_of(rd.policy) == rd.policy
    assert rd.event_files() == []
    os.makedirs(rd.tb)
    names = ["events.out.tfevents.2.host", "events.out.tfevents.1.host", "notes.txt"]
    for k, n in enumerate(names):
        with open(os.path.join(rd.tb, n), "w") as f:
            f.write("x")
        os.utime(os.path.join(rd.tb, n), (1000 + k, 1000 + k))
    assert rd.event_files() == [os.path.join(rd.tb, n) for n in names[:2]]  # oldest first
    assert os.fspath(rd) == rd.path and repr(rd) == f"RunDir({rd.path!r})"
