"""eval.experiments.runner: the trial journal, a killed benchmark resumed, an earlier run's trials reused."""

import json

import pytest

from eval.experiments import runner
from eval.experiments.runner import JournalError, TrialJournal, run_trials


def _plan(n=5):
    return [{"id": i, "experiment": "x", "controller": "c", "seed": i, "params": {"k": i}} for i in range(n)]


def _fake(calls, fail=()):
    def run(trial):
        calls.append(trial["id"])
        out = {k: trial[k] for k in ("id", "experiment", "controller", "seed", "params")}
        if trial["id"] in fail:
            out["error"] = "RuntimeError: boom"
        else:
            out["result"] = {"value": 10 * trial["id"]}
        return out

    return run


def test_journal_resumes_only_the_missing_trials(tmp_path, monkeypatch):
    trials, path = _plan(), str(tmp_path / "trials.jsonl")
    calls: list[int] = []
    monkeypatch.setattr(runner, "run_trial", _fake(calls, fail={3}))
    j = TrialJournal(path, trials, extra={"policy": "abc"}).open(commit="c1")
    first = run_trials(trials[:4], progress=False, journal=j)
    j.close()
    assert calls == [0, 1, 2, 3] and "error" in first[3]
    with open(path, "a", encoding="utf-8") as f:
        f.write('{"sitting": 0, "t": 1.0, "result": {"id": 4, "resu')  # a line cut short by a kill
    size = len((tmp_path / "trials.jsonl").read_bytes().rsplit(b"\n", 1)[0]) + 1  # the file up to the cut line
    j2 = TrialJournal(path, trials, extra={"policy": "abc"})
    done = j2.load()
    assert sorted(done) == [0, 1, 2]  # the failed trial and the cut line are not kept
    assert "dropped its last line (line 7)" in j2.notes[0] and (tmp_path / "trials.jsonl").stat().st_size == size
    assert j2.sitting == 1 and j2.previous_wall_s >= 0.0 and j2.sittings[0]["commit"] == "c1"
    calls.clear()
    monkeypatch.setattr(runner, "run_trial", _fake(calls))
    j2.open(commit="c2")
    res = run_trials(trials, progress=False, journal=j2, done=done)
    j2.close()
    assert calls == [3, 4]
    assert [r["result"]["value"] for r in res] == [0, 10, 20, 30, 40]
    j3 = TrialJournal(path, trials, extra={"policy": "abc"})
    assert sorted(j3.load()) == [0, 1, 2, 3, 4] and [s["commit"] for s in j3.sittings] == ["c1", "c2"]


def test_journal_of_another_plan_is_refused_saying_what_changed(tmp_path):
    trials, path = _plan(), str(tmp_path / "trials.jsonl")
    TrialJournal(path, trials, extra={"policy": "abc"}).open().close()
    with pytest.raises(JournalError, match="another plan of trials: changed: policy$"):
        TrialJournal(path, trials, extra={"policy": "other"}).load()
    other = _plan()
    other[2]["params"] = {"k": 99}
    with pytest.raises(JournalError, match=r"first differing trial: #2, x of c, seed 2 \(other parameters\)$"):
        TrialJournal(path, other, extra={"policy": "abc"}).load()
    more = _plan(6)
    for t in more[5:]:
        t["controller"] = "policy:runs/new"
    with pytest.raises(JournalError, match="controllers differ: added runs/new$"):
        TrialJournal(path, more, extra={"policy": "abc"}).load()
    opts = str(tmp_path / "opts.jsonl")
    TrialJournal(opts, trials, options={"seed": 0}).open().close()
    with pytest.raises(JournalError, match=r"options differ: seed 0 -> 1$"):
        TrialJournal(opts, [{**t, "seed": t["seed"] + 1} for t in trials], options={"seed": 1}).load()
    (tmp_path / "junk.jsonl").write_text("not json\n")
    with pytest.raises(JournalError, match="not a trial journal"):
        TrialJournal(str(tmp_path / "junk.jsonl"), trials).load()
    # a journal of the version before content hashes: refused, not trusted
    (tmp_path / "v1.jsonl").write_text(
        json.dumps({"format": "eval-trial-journal", "version": 1, "fingerprint": "f", "trials": 5}) + "\n"
    )
    with pytest.raises(JournalError, match="older version .*no content hashes"):
        TrialJournal(str(tmp_path / "v1.jsonl"), trials).load()


def test_keys_ignore_the_last_bits_of_a_float_but_not_a_real_change():
    # an angular impulse computed from the standing inertia on two hosts: one ULP apart
    a, b = 0.330492860450536, 0.3304928604505359
    assert a != b
    far = a * (1 + 1e-6)

    def trial(x):
        return {"id": 0, "experiment": "push", "seed": 3, "params": {"kind": "angular", "L": [0.0, x, 0.0]}}

    key = runner.trial_key(trial(a), "policy-sha", "lib", "robot")
    assert runner.trial_key(trial(b), "policy-sha", "lib", "robot") == key
    assert runner.trial_key(trial(far), "policy-sha", "lib", "robot") != key
    fp = TrialJournal.plan_fingerprint([trial(a)], extra={"m": a})
    assert TrialJournal.plan_fingerprint([trial(b)], extra={"m": b}) == fp
    assert TrialJournal.plan_fingerprint([trial(far)], extra={"m": a}) != fp
    assert TrialJournal.plan_fingerprint([trial(a)], extra={"m": far}) != fp


def test_killed_benchmark_resumes(tmp_path, monkeypatch, capsys):
    """A benchmark killed after two trials continues with --resume: only the rest run."""
    from eval import benchmark

    out = tmp_path / "rep"
    args = [
        "--controller",
        "stand",
        "--quick",
        "--experiments",
        "push,walk",
        "--push-trials",
        "1",
        "--jobs",
        "1",
        "--no-progress",
        "--out",
        str(out),
    ]
    real = runner.run_trial
    calls: list[int] = []

    def killed_after_two(trial):
        if len(calls) == 2:
            raise KeyboardInterrupt
        calls.append(trial["id"])
        return real(trial)

    monkeypatch.setattr(runner, "run_trial", killed_after_two)
    with pytest.raises(KeyboardInterrupt):
        benchmark.main(args)
    journal = out / benchmark.JOURNAL
    recorded = [json.loads(x)["result"] for x in journal.read_text().splitlines()[1:] if '"result"' in x]
    assert [r["id"] for r in recorded] == calls == [0, 1]
    # without --resume the unfinished run is not overwritten
    assert benchmark.main(args) == 2 and "--resume" in capsys.readouterr().err

    calls.clear()

    def counting(trial):
        calls.append(trial["id"])
        return real(trial)

    monkeypatch.setattr(runner, "run_trial", counting)
    assert benchmark.main(args + ["--resume"]) == 0
    res = json.loads((out / "results.json").read_text())
    n = res["meta"]["n_trials"]
    assert n > 2 and calls == list(range(2, n)) and res["meta"]["resumed_trials"] == 2
    assert [t["id"] for t in res["trials"]] == list(range(n)) and res["trials"][:2] == recorded
    assert len(res["meta"]["sittings"]) == 2 and not journal.exists()


def test_benchmark_reuses_the_trials_an_earlier_run_made(tmp_path, monkeypatch, capsys, zero_policy):
    """--reuse: a run with one controller more takes the first run's trials (same results) and runs only the new
    controller's; a plan with another seed matches none; a results.json without the plan's hashes is refused."""
    from eval import benchmark

    base = ["--quick", "--experiments", "push,walk", "--push-trials", "1", "--jobs", "1", "--no-progress"]
    a = tmp_path / "a"
    assert benchmark.main(["--controller", "stand", *base, "--out", str(a)]) == 0
    first = json.loads((a / "results.json").read_text())
    real = runner.run_trial
    calls: list[str] = []

    def counting(trial):
        calls.append(trial["controller"])
        return real(trial)

    monkeypatch.setattr(runner, "run_trial", counting)
    b = tmp_path / "b"
    assert (
        benchmark.main(
            [
                "--controller",
                "stand",
                "--policy",
                zero_policy,
                *base,
                "--out",
                str(b),
                "--reuse",
                str(a / "results.json"),
            ]
        )
        == 0
    )
    second = json.loads((b / "results.json").read_text())
    n = first["meta"]["n_trials"]
    stand = [t for t in second["trials"] if t["controller"] == "stand"]
    assert set(calls) == {f"policy:{zero_policy}"} and len(calls) == second["meta"]["n_trials"] - n
    assert second["meta"]["reused_trials"] == len(stand) == n and second["meta"]["reused_from"][0]["trials"] == n
    assert [(t["experiment"], t["seed"], t["params"], t["result"]) for t in stand] == [
        (t["experiment"], t["seed"], t["params"], t["result"]) for t in first["trials"]
    ]
    assert [t["id"] for t in second["trials"]] == list(range(second["meta"]["n_trials"]))
    assert "reused" in (b / "results.md").read_text()

    calls.clear()
    assert (
        benchmark.main(
            [
                "--controller",
                "stand",
                *base,
                "--seed",
                "1",
                "--out",
                str(tmp_path / "c"),
                "--reuse",
                str(b / "results.json"),
            ]
        )
        == 0
    )
    assert len(calls) == n and json.loads((tmp_path / "c" / "results.json").read_text())["meta"]["reused_trials"] == 0

    # a new version of the walk's results: its trials are made again, the pushes reused
    from eval.experiments.locomotion import Walk

    monkeypatch.setattr(Walk, "VERSION", Walk.VERSION + 1)
    made: list[str] = []
    monkeypatch.setattr(runner, "run_trial", lambda trial: made.append(trial["experiment"]) or real(trial))
    assert (
        benchmark.main(
            ["--controller", "stand", *base, "--out", str(tmp_path / "v"), "--reuse", str(a / "results.json")]
        )
        == 0
    )
    walks = [t for t in first["trials"] if t["experiment"] == "walk"]
    assert walks and made == ["walk"] * len(walks)
    assert {
        t["version"]
        for t in json.loads((tmp_path / "v" / "results.json").read_text())["trials"]
        if t["experiment"] == "walk"
    } == {Walk.VERSION}

    del first["meta"]["plan_extra"], first["sha256"]  # a results.json of before both (a legacy, unsealed file)
    (tmp_path / "old.json").write_text(json.dumps(first))
    capsys.readouterr()
    assert (
        benchmark.main(
            ["--controller", "stand", *base, "--out", str(tmp_path / "d"), "--reuse", str(tmp_path / "old.json")]
        )
        == 2
    )
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "hashes" in err
