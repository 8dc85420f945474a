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
    except Exception as exc:  # a failed trial is reported, not fatal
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
    blob = {
        "experiment": trial["experiment"],
        "version": int(trial.get("version", 1)),
        "controller": controller,
        "seed": int(trial["seed"]),
        "params": _canonical(trial["params"]),
        "backend": trial.get("backend"),
        "library": library_sha,
        "robot": robot_hash,
    }
    return hashlib.sha256(json.dumps(blob, sort_keys=True).encode()).hexdigest()


class JournalError(ValueError):
    """A trial journal that cannot be resumed: another plan's, corrupted, or not a journal (one line,
    naming the file and, for a corrupted record, its line)."""


JOURNAL_FORMAT = "eval-trial-journal"
JOURNAL_VERSION = 2  #: 2: every line sealed (gaitopt.integrity), the plan's record in the header


class TrialJournal:
    """The finished trials of one plan, one sealed JSON line each, appended as they finish.

    The first line is a header with the plan's record (:mod:`eval.experiments.plan`: its
    fingerprint, controllers, options, a digest per trial); each later line is a sitting's start
    ``{"sitting": k, "start": ..., **about}`` or a result ``{"sitting": k, "t": s, "result":
    {...}}``, ``t`` the seconds since that sitting started.  Every line carries the SHA-256 of its
    content (``gaitopt.integrity.seal``), so that a record changed on disk is refused by
    :meth:`load` naming the file and line; only the last line may be cut short (a kill while it
    was written): it is dropped (and cut off the file), with a note in :attr:`notes`.  Failed
    trials are recorded but not kept by :meth:`load`: a resumed run tries them again.

    ``root``: the output folder; paths inside it enter the plan relative to it, so that a journal
    moved with its folder resumes there.  ``options``: what the plan was made from (seed, ...),
    only to say what changed when a plan differs.
    """

    def __init__(
        self, path: str, trials: list[dict], extra=None, root: str | None = None, options: dict | None = None
    ) -> None:
        from eval.experiments import plan

        self.path = path
        self.extra = _jsonable(extra)  # what the plan shares besides its trials (recorded in results.json)
        self.plan = plan.describe(
            plan.rooted(_canonical(trials), root), plan.rooted(_canonical(extra), root), _jsonable(options)
        )
        self.fingerprint = self.plan["fingerprint"]
        self.n = len(trials)
        self.sitting = 0
        self.previous_wall_s = 0.0  # earlier sittings, each up to its last finished trial
        self.sittings: list[dict] = []  # what was recorded of each sitting (its start, commit, ...)
        self.notes: list[str] = []  # what load() did that the user should hear of (a dropped torn line)
        self._loaded = False
        self._torn: tuple[int, int] | None = None
        self._t0 = time.time()
        self._f = None

    @staticmethod
    def plan_fingerprint(trials: list[dict], extra=None, root: str | None = None) -> str:
        from eval.experiments import plan

        return plan.fingerprint(plan.rooted(_canonical(trials), root), plan.rooted(_canonical(extra), root))

    def _lines(self) -> list[tuple[int, dict]]:
        """The checked records of the file, [(line number, record)], without a torn last line
        (``self._torn``: its line number and the length of the file without it)."""
        from gaitopt.integrity import HASH_KEY, IntegrityError, unseal

        try:
            with open(self.path, "rb") as f:
                data = f.read()
        except OSError as exc:
            raise JournalError(f"{self.path}: unreadable ({exc.strerror or type(exc).__name__})") from None
        lines = data.split(b"\n")
        tail = lines.pop()  # b"" when the file ends with a newline
        self._torn = (len(lines) + 1, len(data) - len(tail)) if tail else None
        out = []
        for i, raw in enumerate(lines, 1):
            where = f"{self.path} line {i}"
            try:
                obj = json.loads(raw.decode("utf-8"))
            except (UnicodeDecodeError, ValueError):
                obj = None
            if i == 1 and (not isinstance(obj, dict) or obj.get("format") != JOURNAL_FORMAT):
                raise JournalError(f"{self.path} is not a trial journal (line 1 is not a journal's header)")
            if i == 1 and HASH_KEY not in obj:
                raise JournalError(
                    f"{self.path} is a trial journal of an older version (version "
                    f"{obj.get('version')}, no content hashes), which cannot be checked"
                )
            if obj is None:
                raise JournalError(f"{where}: not a JSON record (corrupted)")
            try:
                out.append((i, unseal(obj, where)))
            except IntegrityError as exc:
                raise JournalError(str(exc)) from None
        return out

    def load(self) -> dict[int, dict]:
        """{trial id: result} of the successful trials recorded for this plan ({} without a file);
        JournalError if the file holds another plan's trials (saying what changed) or a corrupted
        record (naming its line)."""
        self._loaded = True
        if not os.path.isfile(self.path):
            return {}
        recs = self._lines()
        if recs:
            self._check_header(recs[0][1])
        if self._torn:  # the file is this plan's, its records intact: cut off the line a kill cut short
            line, size = self._torn
            with open(self.path, "r+b") as f:
                f.truncate(size)
                os.fsync(f.fileno())
            self.notes.append(
                f"{self.path}: dropped its last line (line {line}), cut short by a kill; its trial runs again"
            )
        done: dict[int, dict] = {}
        walls: dict[int, float] = {}
        self.sittings = []
        for _, rec in recs[1:]:
            try:
                if "start" in rec and "result" not in rec:
                    self.sittings.append(rec)
                    walls.setdefault(int(rec["sitting"]), 0.0)
                    continue
                r = rec["result"]
                k, t = int(rec["sitting"]), float(rec["t"])
            except (KeyError, TypeError, ValueError):
                continue  # sealed, so written so: a record of another kind
            walls[k] = max(walls.get(k, 0.0), t)
            if isinstance(r, dict) and "error" not in r and 0 <= int(r["id"]) < self.n:
                done[int(r["id"])] = r
        self.sitting = max(walls, default=-1) + 1
        self.previous_wall_s = sum(walls.values())
        return done

    def _check_header(self, head: dict) -> None:
        from eval.experiments import plan

        if head.get("version") != JOURNAL_VERSION:
            raise JournalError(
                f"{self.path} is a trial journal of version {head.get('version')}, this is version {JOURNAL_VERSION}"
            )
        if head.get("fingerprint") != self.fingerprint:
            raise JournalError(
                f"{self.path} was recorded for another plan of trials: " + plan.changes(head.get("plan"), self.plan)
            )

    def open(self, **about) -> "TrialJournal":
        """Start this sitting (``about``: what to record of it, e.g. the commit): a new file gets
        its header; an existing one (which :meth:`load` must have checked) is appended to."""
        new = not os.path.isfile(self.path) or os.path.getsize(self.path) == 0
        if not new and not self._loaded:
            raise JournalError(f"{self.path} exists: load() it before appending to it")
        os.makedirs(os.path.dirname(os.path.abspath(self.path)), exist_ok=True)
        self._f = open(self.path, "ab")
        if new:
            self._f.truncate(0)
            self._write(
                {
                    "format": JOURNAL_FORMAT,
                    "version": JOURNAL_VERSION,
                    "fingerprint": self.fingerprint,
                    "trials": self.n,
                    "plan": self.plan,
                }
            )
        self._t0 = time.time()
        self.sittings.append(
            {"sitting": self.sitting, "start": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime()), **about}
        )
        self._write(self.sittings[-1])
        return self

    def _write(self, obj: dict) -> None:
        from gaitopt.integrity import canonical_json, seal

        data = json.loads(json.dumps(obj, allow_nan=False, default=lambda o: None))
        self._f.write(canonical_json(seal(data)) + b"\n")
        self._f.flush()
        os.fsync(self._f.fileno())

    def record(self, result: dict) -> None:
        self._write({"sitting": self.sitting, "t": round(time.time() - self._t0, 3), "result": _jsonable(result)})

    def close(self) -> None:
        if self._f is not None:
            self._f.close()
            self._f = None


def run_trials(
    trials: list[dict],
    jobs: int = 1,
    progress: bool = True,
    desc: str = "trials",
    journal: TrialJournal | None = None,
    done: dict[int, dict] | None = None,
) -> list[dict]:
    """Run trials over ``jobs`` processes (1: in this process); results in trial order.

    ``done``: results already known by trial id (a resumed run's), not run again;
    ``journal``: every new result is recorded there as it finishes.
    """
    from tqdm import tqdm

    done = done or {}
    results: list[dict | None] = [done.get(tr["id"]) for tr in trials]
    todo = [i for i, r in enumerate(results) if r is None]
    bar = tqdm(
        total=len(trials),
        initial=len(trials) - len(todo),
        desc=desc,
        disable=not progress,
        unit="trial",
        dynamic_ncols=True,
    )

    def finish(i: int, r: dict) -> None:
        results[i] = r
        if journal is not None:
            journal.record(r)
        bar.update(1)

    if jobs <= 1 or len(todo) <= 1:
        for i in todo:
            finish(i, run_trial(trials[i]))
    else:
        from concurrent.futures import as_completed

        from eval.experiments.workers import pool

        # torch (policies) sets its threads to 1 when imported; the workers die with this process
        ex = pool(jobs, env={"OMP_NUM_THREADS": "1"})
        try:
            futs = {ex.submit(run_trial, trials[i]): i for i in todo}
            for f in as_completed(futs):
                finish(futs[f], f.result())
        finally:  # interrupted: the queued trials are dropped, not run first
            ex.shutdown(wait=True, cancel_futures=True)
    bar.close()
    return results  # type: ignore[return-value]
