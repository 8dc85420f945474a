"""eval.benchmark's output folder under faults: one writer per folder, explicit resume, a sealed
journal and results.json, and no worker outliving a SIGKILLed benchmark (issue 44, cases 4 and 8)."""

import json
import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from eval import benchmark
from eval.experiments import runner
from eval.experiments.runner import JournalError, TrialJournal

PYTHON = os.path.join(os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__)))), "python")
#: the tiniest plan of tests/eval/test_runner.py with a few more pushes (10 trials, ~5 s on one core)
PLAN = ["--controller", "stand", "--quick", "--experiments", "push,walk", "--push-trials", "3", "--no-progress"]


def _args(out, *more, jobs=1):
    return [*PLAN, "--jobs", str(jobs), "--out", str(out), *more]


def _files(d: Path) -> dict:
    """Every file of a folder (but its lock file) with its bytes and modification time."""
    return {p.name: (p.read_bytes(), p.stat().st_mtime_ns) for p in sorted(d.iterdir()) if p.name != ".lock"}


def _records(results_json: Path) -> list[dict]:
    """The trial records of a results.json without their wall-clock time (the one thing a rerun changes)."""
    trials = json.loads(results_json.read_text())["trials"]
    for t in trials:
        t.get("result", {}).pop("wall_s", None)
    return trials


@pytest.fixture(scope="module")
def finished(tmp_path_factory):
    """A finished benchmark of PLAN (made once; tests copy it before changing it)."""
    out = tmp_path_factory.mktemp("finished") / "rep"
    assert benchmark.main(_args(out)) == 0
    return out


def _copy(finished, tmp_path, name="rep") -> Path:
    dst = tmp_path / name
    shutil.copytree(finished, dst)
    return dst


def _counting(monkeypatch) -> list:
    calls: list[int] = []
    real = runner.run_trial
    monkeypatch.setattr(runner, "run_trial", lambda trial: calls.append(trial["id"]) or real(trial))
    return calls


def test_a_finished_folder_is_left_as_it_is_unless_forced(finished, tmp_path, monkeypatch, capsys, zero_policy):
    out = _copy(finished, tmp_path)
    before = _files(out)
    calls = _counting(monkeypatch)
    capsys.readouterr()
    # --resume of the same plan: says it is finished, changes nothing
    assert benchmark.main(_args(out, "--resume")) == 0
    err = capsys.readouterr().err
    assert "is finished: its results.json holds all 10 trials of this plan; nothing to resume, nothing changed" in err
    # a fresh run: refused, not overwritten
    assert benchmark.main(_args(out)) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "holds a finished benchmark (results.json)" in err and "--force" in err
    # another policy list, another seed: refused, naming what changed
    assert benchmark.main(_args(out, "--resume", "--policy", zero_policy)) == 2
    err = capsys.readouterr().err.strip().splitlines()[-1]
    assert f"finished benchmark of another plan (controllers differ: added {zero_policy})" in err, err
    assert benchmark.main(_args(out, "--resume", "--seed", "4")) == 2
    assert "(options differ: seed 0 -> 4" in capsys.readouterr().err
    assert calls == [] and _files(out) == before
    # --force: everything runs again, the old run's files (a video of another controller) are gone
    (out / "video_gait9.gif").write_bytes(b"GIF89a old")
    assert benchmark.main(_args(out, "--resume", "--force")) == 0
    assert (
        f"--force: removed {len(before) + 1} file(s) of the earlier benchmark in {out} (results.json, "
        in capsys.readouterr().err
    )
    assert calls == list(range(10)) and not (out / "video_gait9.gif").exists()
    assert _records(out / "results.json") == _records(finished / "results.json")
    assert set(_files(out)) == set(before)


def test_leftovers_and_bad_output_paths_are_refused_before_any_work(tmp_path, monkeypatch, capsys):
    def no_trial(trial):
        raise AssertionError("a trial ran")

    monkeypatch.setattr(runner, "run_trial", no_trial)
    cases = []
    part = tmp_path / "part"  # a report without its results.json
    part.mkdir()
    (part / "index.html").write_text("old")
    cases.append((_args(part), "holds files of an earlier benchmark (index.html) but no results.json"))
    cases.append((_args(part, "--resume"), "holds files of an earlier benchmark"))
    (tmp_path / "file").write_text("x")
    cases.append((_args(tmp_path / "file"), "is a file, not a folder"))
    cases.append((_args(tmp_path / "file" / "sub"), "is a file, not a folder"))
    taken = tmp_path / "taken"
    (taken / "push.png").mkdir(parents=True)
    cases.append((_args(taken, "--force"), "push.png: is a directory; the benchmark writes its push figure there"))
    cases.append(
        (_args(tmp_path / "new", "--results-md", str(tmp_path / "new" / "index.html")), "would both be written to")
    )
    for args, msg in cases:
        capsys.readouterr()
        assert benchmark.main(args) == 2, args
        err = capsys.readouterr().err.strip()
        assert len(err.splitlines()) == 1 and err.startswith("python -m eval.benchmark: error:") and msg in err, err
    assert (part / "index.html").read_text() == "old" and (taken / "push.png").is_dir()


def _children(pid: int) -> dict[int, str]:
    """{pid: start time} of every descendant of ``pid`` (from /proc)."""
    kids: dict[int, list[int]] = {}
    start: dict[int, str] = {}
    for d in os.listdir("/proc"):
        if d.isdigit():
            try:
                fields = Path(f"/proc/{d}/stat").read_text().rsplit(")", 1)[1].split()
            except OSError:
                continue
            kids.setdefault(int(fields[1]), []).append(int(d))
            start[int(d)] = fields[19]
    out, todo = {}, [pid]
    while todo:
        for c in kids.get(todo.pop(), []):
            out[c] = start[c]
            todo.append(c)
    return out


def _alive(procs: dict[int, str]) -> list[int]:
    """Those of ``procs`` still running (the same process: same start time; a zombie is dead)."""
    alive = []
    for pid, t0 in procs.items():
        try:
            fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
        except OSError:
            continue
        if fields[19] == t0 and fields[0] != "Z":
            alive.append(pid)
    return alive


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="reads /proc")
def test_kill9_leaves_no_worker_and_resume_of_the_moved_folder_gives_the_same_trials(finished, tmp_path, capsys):
    out = tmp_path / "killed"
    env = dict(os.environ, PYTHONPATH=PYTHON)
    with subprocess.Popen(
        [sys.executable, "-m", "eval.benchmark", *_args(out, jobs=2)],
        env=env,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    ) as p:
        journal = out / benchmark.JOURNAL
        deadline = time.time() + 90
        while time.time() < deadline and p.poll() is None:
            if journal.is_file() and journal.read_bytes().count(b'"result"') >= 1:
                break
            time.sleep(0.02)
        kids = _children(p.pid)
        # a second benchmark into the folder meanwhile: refused, naming the first
        capsys.readouterr()
        assert benchmark.main(_args(out)) == 2
        err = capsys.readouterr().err
        assert f"benchmark folder {out} is in use by pid {p.pid}" in err, err
        p.send_signal(signal.SIGKILL)
        p.wait()
    assert p.returncode == -signal.SIGKILL, "the benchmark ended before it was killed"
    assert len(kids) >= 3, kids  # two workers and the resource tracker
    deadline = time.time() + 15
    while _alive(kids) and time.time() < deadline:
        time.sleep(0.05)
    survivors = _alive(kids)
    for pid in survivors:  # a failing run leaves no orphan behind
        os.kill(pid, signal.SIGKILL)
    assert survivors == [], "processes of the killed benchmark survive it"

    moved = tmp_path / "moved"  # the folder moved elsewhere, a record cut short by the kill
    os.rename(out, moved)
    with open(moved / benchmark.JOURNAL, "ab") as f:
        f.write(b'{"result":{"id":9,"experiment":"wa')
    assert benchmark.main(_args(moved, "--resume")) == 0
    err = capsys.readouterr().err
    assert f"taking over the stale lock of {moved} left by pid {p.pid}" in err
    assert f"{moved / benchmark.JOURNAL}: dropped its last line" in err
    assert f" of 10 trials recorded in {moved / benchmark.JOURNAL}\n" in err, err  # the journal read, where it lies
    res = json.loads((moved / "results.json").read_text())
    assert res["meta"]["resumed_trials"] >= 1 and len(res["meta"]["sittings"]) == 2
    assert _records(moved / "results.json") == _records(finished / "results.json")
    assert not (moved / benchmark.JOURNAL).exists()


def _partial(tmp_path, monkeypatch, name="part", args=None, n=2) -> Path:
    """A benchmark (of PLAN, or ``args`` without --out) stopped after ``n`` trials (its journal holds them)."""
    out = tmp_path / name
    real, calls = runner.run_trial, []

    def stopped(trial):
        if len(calls) == n:
            raise KeyboardInterrupt
        calls.append(trial["id"])
        return real(trial)

    monkeypatch.setattr(runner, "run_trial", stopped)
    with pytest.raises(KeyboardInterrupt):
        benchmark.main(_args(out) if args is None else [*args, "--out", str(out)])
    monkeypatch.setattr(runner, "run_trial", real)
    return out


def test_a_moved_folder_resumes_with_its_video_where_it_lies_now(tmp_path, monkeypatch, capsys):
    """The plan names the video's GIF inside the folder: relative to it, so the moved journal is still this plan's."""
    args = ["--controller", "stand", "--quick", "--experiments", "video,walk", "--no-progress", "--jobs", "1"]
    out = _partial(tmp_path, monkeypatch, "first", args=args, n=1)  # the video made, the walk not
    gif = (out / "video_stand.gif").read_bytes()
    moved = tmp_path / "elsewhere" / "second"
    moved.parent.mkdir()
    os.rename(out, moved)
    lost = tmp_path / "lost"  # a copy whose GIF is gone: its video is made again, not reported from the journal
    shutil.copytree(moved, lost)
    (lost / "video_stand.gif").unlink()
    calls = _counting(monkeypatch)
    capsys.readouterr()
    assert benchmark.main([*args, "--resume", "--out", str(moved)]) == 0
    err = capsys.readouterr().err
    assert f"resuming: 1 of 2 trials recorded in {moved / benchmark.JOURNAL}\n" in err, err
    assert calls == [1]  # only the walk
    video = json.loads((moved / "results.json").read_text())["trials"][0]
    assert video["experiment"] == "video" and video["result"]["path"] == video["params"]["path"] == str(
        moved / "video_stand.gif"
    )
    assert (moved / "video_stand.gif").read_bytes() == gif and not out.exists()
    calls.clear()
    assert benchmark.main([*args, "--resume", "--out", str(lost)]) == 0
    assert (
        f"{lost / 'video_stand.gif'}: the video recorded in {lost / benchmark.JOURNAL} is missing; it is made "
        "again" in capsys.readouterr().err
    )
    assert calls == [0, 1] and (lost / "video_stand.gif").is_file()  # the video and the walk (never made)


def test_a_corrupted_journal_or_results_json_is_refused_naming_where(finished, tmp_path, monkeypatch, capsys):
    out = _partial(tmp_path, monkeypatch)
    journal = out / benchmark.JOURNAL
    lines = journal.read_bytes().split(b"\n")
    assert len(lines) == 5 and lines[-1] == b""  # header, sitting, two results
    before = _files(out)
    capsys.readouterr()
    # the journal of another plan: refused, naming what changed, nothing touched
    assert benchmark.main(_args(out, "--resume", "--push-trials", "2")) == 2
    err = capsys.readouterr().err.strip()
    assert (
        len(err.splitlines()) == 1
        and f"{journal} was recorded for another plan of trials: options differ: push_trials 3 -> 2" in err
    ), err
    assert _files(out) == before
    line = bytearray(lines[2])
    i = line.index(b'"seed":') + len(b'"seed":')
    line[i] ^= 0x01  # a digit flipped: still JSON, another seed
    journal.write_bytes(b"\n".join([*lines[:2], bytes(line), *lines[3:]]))
    before = _files(out)
    assert benchmark.main(_args(out, "--resume")) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and f"{journal} line 3: content does not match its hash" in err, err
    assert _files(out) == before
    # --force discards it and runs the plan
    assert benchmark.main(_args(out, "--force")) == 0
    assert _records(out / "results.json") == _records(finished / "results.json")

    # results.json: a flipped byte is refused by --reuse and eval.report; an unsealed (legacy) one is read
    bad = tmp_path / "bad.json"
    data = bytearray((finished / "results.json").read_bytes())
    data[data.index(b'"n_trials": 10') + len(b'"n_trials": ')] ^= 0x02
    bad.write_bytes(bytes(data))
    capsys.readouterr()
    assert benchmark.main(_args(tmp_path / "r", "--reuse", str(bad))) == 2
    err = capsys.readouterr().err
    assert f"{bad}: content does not match its hash" in err and err.count("\n") == 1
    r = subprocess.run(
        [sys.executable, "-m", "eval.report", str(bad), "--html", str(tmp_path / "i.html")],
        env=dict(os.environ, PYTHONPATH=PYTHON),
        capture_output=True,
        text=True,
    )
    assert r.returncode == 2 and "content does not match its hash" in r.stderr and r.stderr.count("\n") == 1
    from eval.report import load_results

    legacy = json.loads((finished / "results.json").read_text())
    del legacy["sha256"]
    (tmp_path / "legacy.json").write_text(json.dumps(legacy))
    assert load_results(str(tmp_path / "legacy.json"))["meta"]["n_trials"] == 10


def test_resume_without_a_journal_says_so_and_names_no_file(tmp_path, monkeypatch, capsys):
    def stop(trial):
        raise KeyboardInterrupt

    monkeypatch.setattr(runner, "run_trial", stop)
    out = tmp_path / "fresh"
    capsys.readouterr()
    with pytest.raises(KeyboardInterrupt):
        benchmark.main(_args(out, "--resume"))
    err = capsys.readouterr().err
    assert f"nothing to resume in {out} (no trials.jsonl there): running all 10 trials" in err, err
    assert "resuming:" not in err


def test_journal_torn_last_line_dropped_corrupted_middle_line_refused(tmp_path):
    trials = [{"id": i, "experiment": "x", "controller": "c", "seed": i, "params": {"k": i}} for i in range(4)]
    path = tmp_path / "trials.jsonl"
    j = TrialJournal(str(path), trials).open(commit="c1")
    for i in range(3):
        j.record({"id": i, "experiment": "x", "controller": "c", "seed": i, "params": {"k": i}, "result": {"v": i}})
    j.close()
    good = path.read_bytes()
    path.write_bytes(good + good.split(b"\n")[3][:-9])  # a record cut short
    j = TrialJournal(str(path), trials)
    assert sorted(j.load()) == [0, 1, 2] and path.read_bytes() == good
    assert j.notes == [f"{path}: dropped its last line (line 6), cut short by a kill; its trial runs again"]
    # a byte changed in a middle line, and in the last whole line: refused, naming the line; the file untouched
    for n, (was, now) in {2: (b'"commit":"c1"', b'"commit":"c7"'), 5: (b'"v":2', b'"v":3')}.items():
        lines = good.split(b"\n")
        assert was in lines[n - 1]
        lines[n - 1] = lines[n - 1].replace(was, now)
        path.write_bytes(b"\n".join(lines))
        with pytest.raises(JournalError, match=f"^{path} line {n}: content does not match its hash"):
            TrialJournal(str(path), trials).load()
        assert path.read_bytes() == b"\n".join(lines)
    path.write_bytes(good[:40])  # only a header cut short: nothing was recorded
    j = TrialJournal(str(path), trials)
    assert j.load() == {} and path.read_bytes() == b""
    j.open().close()
    assert TrialJournal(str(path), trials).load() == {}
