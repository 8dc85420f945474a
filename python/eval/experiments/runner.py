"""Running trials: one episode of one controller each, over worker processes.

A trial is a JSON-able dict::

    {"id": int, "experiment": str, "controller": spec, "seed": int,
     "params": {...}, "robot_dir": str, "library": str | None, "backend": str}

:func:`run_trial` runs it (in any process: the simulator and controllers are
cached per process, :mod:`eval.experiments.common`) and returns a JSON-able
result dict; :func:`run_trials` runs a list of trials over ``jobs`` processes
with a progress bar.  Results carry the trial's seed so that every trial can be
re-run alone.  A :class:`TrialJournal` records every finished trial on disk as it
finishes, so that a killed run resumes where it stopped.
"""

from __future__ import annotations

import hashlib
import json
import os
import time
import traceback

import numpy as np

from eval.experiments import EXPERIMENTS


def _jsonable(x):
    if isinstance(x, dict):
        return {k: _jsonable(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_jsonable(v) for v in x]
    if isinstance(x, np.ndarray):
        return _jsonable(x.tolist())
    if isinstance(x, (np.floating, float)):
        return None if not np.isfinite(x) else float(x)
    if isinstance(x, np.integer):
        return int(x)
    if isinstance(x, np.bool_):
        return bool(x)
    return x


KEY_DIGITS = 12  #: significant digits of a float in a trial's key and a plan's fingerprint


def _canonical(x):
    """``x`` as JSON data with every float rounded to KEY_DIGITS significant digits: trial
    parameters computed from physics (the angular pushes scale with the standing inertia)
    differ in their last bits between hosts and builds, and must still name one trial."""
    def rounded(v):
        if isinstance(v, dict):
            return {k: rounded(w) for k, w in v.items()}
        if isinstance(v, list):
            return [rounded(w) for w in v]
        if isinstance(v, float):
            return float(f"{v:.{KEY_DIGITS}g}")
        return v

    return rounded(_jsonable(x))


def run_trial(trial: dict) -> dict:
    """Run one trial (any process); returns {"id", "experiment", "controller", "seed",
    "params", "version", "result" | "error"}.  Never raises."""
    out = {k: trial[k] for k in ("id", "experiment", "controller", "seed", "params")}
    out["version"] = int(trial.get("version", 1))
    try:
        exp = EXPERIMENTS[trial["experiment"]]
        out["result"] = _jsonable(exp.run(trial))
    except Exception as exc:  # noqa: BLE001 - a failed trial is reported, not fatal
        out["error"] = f"{type(exc).__name__}: {' '.join(str(exc).split())}"
        out["traceback"] = traceback.format_exc(limit=6)
    return out


def trial_key(trial: dict, controller: str, library_sha: str | None, robot_hash: str | None) -> str:
    """What decides a trial's outcome, apart from its id and the plan around it, as a SHA-256.

    ``controller``: what the controller is, not where it was found (a policy's policy.json
    SHA-256, which names the SHA-256 of each of its files; a built-in's name); ``library_sha``
    the gait library's SHA-256; ``robot_hash`` the robot model's.  The seed, the experiment, its
    parameters, the version of its results (eval.experiments.result_version; 1 where a record
    has none) and the backend complete it: seeds do not depend on the trial's id or on the
    other controllers of a plan (eval.experiments), so one trial of two plans has one key.
    Floats enter rounded to KEY_DIGITS significant digits, so a parameter computed from the
    physics on another host (the angular pushes) still names the same trial.
    """
    blob = {"experiment": trial["experiment"], "version": int(trial.get("version", 1)),
            "controller": controller, "seed": int(trial["seed"]),
            "params": _canonical(trial["params"]), "backend": trial.get("backend"), "library": library_sha,
            "robot": robot_hash}
    return hashlib.sha256(json.dumps(blob, sort_keys=True).encode()).hexdigest()


def _init_worker():
    os.environ.setdefault("OMP_NUM_THREADS", "1")  # torch (policies) sets its threads to 1 when imported


class JournalError(ValueError):
    """A trial journal that belongs to another plan of trials (or is not a journal)."""


class TrialJournal:
    """The finished trials of one plan, one JSON line each, appended as they finish.

    The first line is a header with the plan's fingerprint (:meth:`fingerprint`: the trials
    and the extra data the caller names, e.g. the policies' metadata); each later line is
    ``{"sitting": k, "t": s, "result": {...}}``, ``t`` the seconds since that sitting
    started.  A line cut short by a kill is ignored.  Failed trials are not kept: a resumed
    run tries them again.
    """

    def __init__(self, path: str, trials: list[dict], extra=None) -> None:
        self.path = path
        self.extra = _jsonable(extra)  # what the plan shares besides its trials (recorded in results.json)
        self.fingerprint = self.plan_fingerprint(trials, extra)
        self.n = len(trials)
        self.sitting = 0
        self.previous_wall_s = 0.0  # earlier sittings, each up to its last finished trial
        self.sittings: list[dict] = []  # what was recorded of each sitting (its start, commit, ...)
        self._t0 = time.time()
        self._f = None

    @staticmethod
    def plan_fingerprint(trials: list[dict], extra=None) -> str:
        blob = json.dumps({"trials": _canonical(trials), "extra": _canonical(extra)}, sort_keys=True)
        return hashlib.sha256(blob.encode()).hexdigest()

    def load(self) -> dict[int, dict]:
        """{trial id: result} of the successful trials recorded for this plan ({} without a file);
        JournalError if the file holds another plan's trials."""
        if not os.path.isfile(self.path):
            return {}
        done: dict[int, dict] = {}
        walls: dict[int, float] = {}
        with open(self.path, encoding="utf-8") as f:
            lines = f.read().splitlines()
        try:
            head = json.loads(lines[0]) if lines else {}
        except json.JSONDecodeError:
            head = {}
        if head.get("format") != "eval-trial-journal":
            raise JournalError(f"{self.path} is not a trial journal")
        if head.get("fingerprint") != self.fingerprint:
            raise JournalError(f"{self.path} holds the trials of another plan (other controllers, options or "
                               "policy files); use another --out")
        self.sittings = []
        for line in lines[1:]:
            try:
                rec = json.loads(line)
                if "start" in rec and "result" not in rec:
                    self.sittings.append(rec)
                    walls.setdefault(int(rec["sitting"]), 0.0)
                    continue
                r = rec["result"]
                k, t = int(rec["sitting"]), float(rec["t"])
            except (json.JSONDecodeError, KeyError, TypeError, ValueError):
                continue  # the line a kill cut short
            walls[k] = max(walls.get(k, 0.0), t)
            if "error" not in r and 0 <= int(r["id"]) < self.n:
                done[int(r["id"])] = r
        self.sitting = max(walls, default=-1) + 1
        self.previous_wall_s = sum(walls.values())
        return done

    def open(self, **about) -> "TrialJournal":
        """Start this sitting (``about``: what to record of it, e.g. the commit): a new file gets
        its header; an existing one is appended to."""
        new = not os.path.isfile(self.path)
        os.makedirs(os.path.dirname(os.path.abspath(self.path)), exist_ok=True)
        cut = False  # a line cut short by a kill: end it, so that the next record starts a line
        if not new and os.path.getsize(self.path):
            with open(self.path, "rb") as f:
                f.seek(-1, os.SEEK_END)
                cut = f.read(1) != b"\n"
        self._f = open(self.path, "a", encoding="utf-8")
        if cut:
            self._f.write("\n")
        if new:
            self._write({"format": "eval-trial-journal", "version": 1, "fingerprint": self.fingerprint,
                         "trials": self.n})
        self._t0 = time.time()
        self.sittings.append({"sitting": self.sitting, "start": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime()),
                              **about})
        self._write(self.sittings[-1])
        return self

    def _write(self, obj: dict) -> None:
        self._f.write(json.dumps(obj, allow_nan=False, default=lambda o: None) + "\n")
        self._f.flush()
        os.fsync(self._f.fileno())

    def record(self, result: dict) -> None:
        self._write({"sitting": self.sitting, "t": round(time.time() - self._t0, 3), "result": _jsonable(result)})

    def close(self) -> None:
        if self._f is not None:
            self._f.close()
            self._f = None


def run_trials(trials: list[dict], jobs: int = 1, progress: bool = True, desc: str = "trials",
               journal: TrialJournal | None = None, done: dict[int, dict] | None = None) -> list[dict]:
    """Run trials over ``jobs`` processes (1: in this process); results in trial order.

    ``done``: results already known by trial id (a resumed run's), not run again;
    ``journal``: every new result is recorded there as it finishes.
    """
    from tqdm import tqdm

    done = done or {}
    results: list[dict | None] = [done.get(tr["id"]) for tr in trials]
    todo = [i for i, r in enumerate(results) if r is None]
    bar = tqdm(total=len(trials), initial=len(trials) - len(todo), desc=desc, disable=not progress, unit="trial",
               dynamic_ncols=True)

    def finish(i: int, r: dict) -> None:
        results[i] = r
        if journal is not None:
            journal.record(r)
        bar.update(1)

    if jobs <= 1 or len(todo) <= 1:
        for i in todo:
            finish(i, run_trial(trials[i]))
    else:
        import multiprocessing as mp
        from concurrent.futures import ProcessPoolExecutor, as_completed

        ctx = mp.get_context("spawn")
        with ProcessPoolExecutor(max_workers=jobs, mp_context=ctx, initializer=_init_worker) as ex:
            futs = {ex.submit(run_trial, trials[i]): i for i in todo}
            for f in as_completed(futs):
                finish(futs[f], f.result())
    bar.close()
    return results  # type: ignore[return-value]
