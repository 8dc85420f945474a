"""A training run's folder: its layout, its state, and the checks before anything is written.

One class owns what ``rl.train`` writes under ``--out`` and what everyone else reads there
(``rl.sweep``, ``rl.curves``, ``benchmarks/time_to_walk.py``, ``eval``)::

    <run>/config.json            sealed JSON: the config of the latest sitting (for people and tools)
    <run>/status.json            sealed JSON, rewritten at each save: iteration, samples, wall-clock,
                                 the walking tests' verdicts (:meth:`RunDir.write_status`)
    <run>/checkpoints/last.pt    the self-checking checkpoint (rl.checkpoint)
    <run>/walktest.csv           one row per walking test (:meth:`RunDir.append_walk_row`)
    <run>/tb/                    TensorBoard event files
    <run>/policy/                the exported policy (rl.policy)
    <run>/policy_check/          the policy a walking-test pass is confirmed with
    <run>/sweep.log              rl.sweep's log of the trainings it started here

The checkpoint is the truth of where a run stands; ``--resume`` trims what a killed sitting
wrote past it (:meth:`RunDir.trim_after`).
"""

from __future__ import annotations

import csv
import io
import os
import tempfile
import time
from typing import Any

from gaitopt.atomic import atomic_path
from gaitopt.integrity import IntegrityError, read_sealed_json, write_sealed_json
from rl.checkpoint import config_differences, read_checkpoint_header

__all__ = ["RunDir", "RunFolderError", "RUN_FOLDERS", "RUN_FILES", "STATUS_FORMAT", "append_csv_row", "as_run_dir"]

CONFIG = "config.json"
STATUS = "status.json"
CHECKPOINT = os.path.join("checkpoints", "last.pt")
WALKTEST = "walktest.csv"
TB = "tb"
POLICY = "policy"
POLICY_CHECK = "policy_check"
LOG = "sweep.log"
STATUS_FORMAT = "rl-run-status"

#: what a training writes in its folder: sub-folders, and files (each in a folder of the first list or at the top)
RUN_FOLDERS = ("checkpoints", TB, POLICY, POLICY_CHECK)
RUN_FILES = (
    CONFIG,
    STATUS,
    CHECKPOINT,
    WALKTEST,
    *(
        os.path.join(d, f)
        for d in (POLICY, POLICY_CHECK)
        for f in ("policy.json", "actor.pt", "policy.ts", "policy.onnx")
    ),
)


class RunFolderError(ValueError):
    """An output folder that cannot hold a run, or holds another one (one-line message)."""


class RunDir:
    """The folder of one training run (``path``); nothing is read or written on construction.

    Attributes (paths, str): ``path``, ``config``, ``status_file``, ``checkpoint``, ``checkpoints``,
    ``walktest``, ``tb``, ``policy``, ``policy_check``, ``log``.
    """

    def __init__(self, path: str | os.PathLike) -> None:
        self.path = os.fspath(path)
        j = lambda *p: os.path.join(self.path, *p)  # noqa: E731
        self.config = j(CONFIG)
        self.status_file = j(STATUS)
        self.checkpoint = j(CHECKPOINT)
        self.checkpoints = j("checkpoints")
        self.walktest = j(WALKTEST)
        self.tb = j(TB)
        self.policy = j(POLICY)
        self.policy_check = j(POLICY_CHECK)
        self.log = j(LOG)

    def __repr__(self) -> str:
        return f"RunDir({self.path!r})"

    def __fspath__(self) -> str:
        return self.path

    # ------------------------------------------------------------------ checks before work
    def check_writable(self, option: str = "--out", *, run: bool = True, also: tuple = ()) -> None:
        """Refuse a folder that cannot be this run's (RunFolderError, one line): a file, a missing
        parent folder, no write permission; with ``run``, also a training's paths inside it that
        cannot be written (:data:`RUN_FOLDERS` that are not folders, :data:`RUN_FILES` and the
        files ``also`` that are folders or not regular files, folders without write permission)."""
        p = self.path
        if not p:
            raise RunFolderError(f"{option}: empty path")
        if os.path.lexists(p) and not os.path.isdir(p):
            raise RunFolderError(f"{option} {p}: exists and is not a folder")
        parent = os.path.dirname(os.path.abspath(p))
        if not os.path.isdir(p) and not os.path.isdir(parent):
            raise RunFolderError(f"{option} {p}: its parent folder {parent} does not exist")
        where = p if os.path.isdir(p) else parent
        try:  # a real probe, as the run writes (os.access says yes to root on /proc, say)
            os.rmdir(tempfile.mkdtemp(prefix=".probe.", dir=where))
        except OSError as exc:
            raise RunFolderError(
                f"{option} {p}: {where} is not writable ({exc.strerror or type(exc).__name__})"
            ) from None
        if not run or not os.path.isdir(p):
            return
        for d in (os.path.join(p, d) for d in RUN_FOLDERS):
            if os.path.lexists(d) and not os.path.isdir(d):
                raise RunFolderError(f"{option} {p}: {d} exists and is not a folder")
            if os.path.isdir(d) and not os.access(d, os.W_OK | os.X_OK):
                raise RunFolderError(f"{option} {p}: {d} is not writable")
        for f in (os.path.join(p, f) for f in (*RUN_FILES, *also)):
            if os.path.isdir(f):
                raise RunFolderError(f"{option} {p}: {f} is a folder, where the run writes a file")
            if os.path.lexists(f) and not os.path.isfile(f):
                raise RunFolderError(f"{option} {p}: {f} exists and is not a regular file")

    def busy_reason(self) -> str:
        """Who trains here now (the lock's holder, ``gaitopt.locks``), "" if nobody."""
        from gaitopt.locks import holder, is_locked, lock_file_of

        if not os.path.isdir(self.path) or not is_locked(self.path):
            return ""
        h = holder(lock_file_of(self.path)) or {}
        return (
            f"another process is training in {self.path} (pid {h.get('pid', '?')} on {h.get('host', '?')}: "
            f"{h.get('command', '?')})"
        )

    def check_resume(self, saved: dict, now: dict) -> str | None:
        """Check a ``--resume`` of this run, whose checkpoint holds the config ``saved``, with the
        config ``now`` of the command line.

        The checkpoint decides: an identity field (``rl.checkpoint.IDENTITY``) of ``now`` that
        differs, or a sealed config.json that is another run's, is refused (:class:`RunFolderError`).
        A config.json that is missing, edited, corrupt or unsealed is not trusted: the returned
        note says so, and the caller rewrites it (from ``now``, which agrees with the checkpoint).
        None if all agree.
        """
        diffs = config_differences(saved, now)
        if diffs:
            raise RunFolderError(
                f"--resume: the checkpoint in {self.path} differs from this command: {'; '.join(diffs)}"
            )
        try:
            copy = read_sealed_json(self.config)
        except IntegrityError as exc:
            return f"{exc}; not trusted: the run's config comes from its checkpoint, {CONFIG} is rewritten"
        foreign = config_differences(saved, copy)
        if foreign:
            raise RunFolderError(
                f"{self.config} is not the config of the run in {self.checkpoint} "
                f"({foreign[0]}); remove it to resume from the checkpoint"
            )
        return None

    # ------------------------------------------------------------------ state
    def has_checkpoint(self) -> bool:
        return os.path.lexists(self.checkpoint)

    def checkpoint_state(self) -> dict | None:
        """``{"done": iterations, "wall_s": s, "config": the run config}`` from the verified
        checkpoint's header (no torch); None without one.  IntegrityError (a ValueError, naming
        the file) if it is corrupt."""
        if not self.has_checkpoint():
            return None
        h = read_checkpoint_header(self.checkpoint)
        return {"done": int(h["iteration"]) + 1, "wall_s": float(h["wall_s"]), "config": h["config"]}

    def write_status(
        self,
        *,
        preset: str,
        iterations: int,
        samples: int,
        wall_s: float,
        walk_tests: list[dict],
        walked_at: int | None,
        finished: bool = False,
    ) -> None:
        """Rewrite ``status.json`` (sealed, atomic): where the run stands at its latest save.

        ``iterations`` done, ``samples`` collected, training ``wall_s`` of all sittings,
        ``walk_tests`` (one ``{"iteration", "wall_s", "pass_fraction", "walks"}`` per test up to
        now), ``walked_at`` (the first iteration whose walking test passed and was confirmed).
        """
        write_sealed_json(
            self.status_file,
            {
                "format": STATUS_FORMAT,
                "preset": preset,
                "iterations": int(iterations),
                "samples": int(samples),
                "wall_s": round(float(wall_s), 1),
                "walk_tests": [
                    {k: t[k] for k in ("iteration", "wall_s", "pass_fraction", "walks") if k in t} for t in walk_tests
                ],
                "walked_at": walked_at,
                "finished": bool(finished),
                "updated": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime()),
            },
        )

    def status(self) -> dict | None:
        """The sealed ``status.json`` (None if absent; IntegrityError if edited or corrupt)."""
        if not os.path.lexists(self.status_file):
            return None
        st = read_sealed_json(self.status_file)
        if st.get("format") != STATUS_FORMAT:
            raise IntegrityError(f"{self.status_file}: not a run status (format {st.get('format')!r})")
        return st

    # ------------------------------------------------------------------ walking tests
    def walk_rows(self, up_to: int | None = None) -> list[dict]:
        """The rows of ``walktest.csv`` (str values, as written), in file order; those past
        iteration ``up_to`` are left out; [] without the file or with an unreadable one."""
        try:
            with open(self.walktest, encoding="utf-8", newline="") as f:
                rows = list(csv.DictReader(f))
            its = [int(r["iteration"]) for r in rows]
        except (OSError, KeyError, ValueError, TypeError):
            return []
        return [r for r, i in zip(rows, its) if up_to is None or i <= up_to]

    def append_walk_row(self, row: dict) -> None:
        """Append one row to ``walktest.csv`` (:func:`append_csv_row`)."""
        append_csv_row(self.walktest, row)

    def trim_after(self, iteration: int) -> None:
        """Drop what a killed sitting wrote past ``iteration`` (the checkpoint's iterations done):
        the walking-test rows of later iterations (atomic rewrite; no-op if none)."""
        if not os.path.isfile(self.walktest):
            return
        with open(self.walktest, encoding="utf-8") as f:
            lines = f.read().splitlines(keepends=True)
        if not lines:
            return
        col = lines[0].rstrip("\r\n").split(",").index("iteration")
        keep = [lines[0]] + [ln for ln in lines[1:] if ln.strip() and int(ln.split(",")[col]) <= iteration]
        if len(keep) == len(lines):
            return
        with atomic_path(self.walktest) as tmp, open(tmp, "w", encoding="utf-8") as f:
            f.writelines(keep)


def append_csv_row(path: str | os.PathLike, row: dict) -> None:
    """Append one row to a CSV file (header first if the file is new); a line is written whole or
    not at all."""
    new = not os.path.isfile(path)
    buf = io.StringIO()
    w = csv.DictWriter(buf, fieldnames=list(row))
    if new:
        w.writeheader()
    w.writerow(row)
    with open(path, "a", encoding="utf-8") as f:
        f.write(buf.getvalue())


def as_run_dir(run: Any) -> RunDir:
    """``run`` as a :class:`RunDir` (a path or a RunDir)."""
    return run if isinstance(run, RunDir) else RunDir(run)
