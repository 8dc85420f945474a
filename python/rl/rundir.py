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
wrote past it (:meth:`RunDir.trim_after`).  A run without ``status.json`` (one of an older
rl.train) is read all the same: :meth:`RunDir.status` is then None.

The CSV logs (``walktest.csv``, and the benchmarks' own logs written with :func:`append_csv_row`)
are read line by line: a row is one whole line (ending with its line end) with as many fields
as the header and an integer ``iteration``; another line (the last line of a write cut short
by a kill, say) is not a row.
"""

from __future__ import annotations

import csv
import io
import os
import tempfile
import time
from typing import Any

from gaitopt.atomic import atomic_write_bytes, atomic_write_text
from gaitopt.integrity import IntegrityError, read_sealed_json, write_sealed_json
from rl.checkpoint import config_differences, read_checkpoint_header

__all__ = [
    "RunDir",
    "RunFolderError",
    "RUN_FOLDERS",
    "RUN_FILES",
    "STATUS_FORMAT",
    "STATUS_VERSION",
    "CONFIG",
    "STATUS",
    "CHECKPOINTS",
    "CHECKPOINT",
    "WALKTEST",
    "TB",
    "POLICY",
    "POLICY_CHECK",
    "LOG",
    "append_csv_row",
    "read_csv_rows",
    "trim_csv_after",
    "policy_dir_of",
    "as_run_dir",
]

#: the names inside a run folder (relative paths); read them through a RunDir's attributes
CONFIG = "config.json"
STATUS = "status.json"
CHECKPOINTS = "checkpoints"
CHECKPOINT = os.path.join(CHECKPOINTS, "last.pt")
WALKTEST = "walktest.csv"
TB = "tb"
POLICY = "policy"
POLICY_CHECK = "policy_check"
LOG = "sweep.log"
STATUS_FORMAT = "rl-run-status"
STATUS_VERSION = 1
_POLICY_JSON = "policy.json"  # (the policy format's own file: rl.policy)
_EVENTS = "events.out.tfevents."  # (TensorBoard's event-file prefix)

#: what a training writes in its folder: sub-folders, and files (each in a folder of the first list or at the top)
RUN_FOLDERS = (CHECKPOINTS, TB, POLICY, POLICY_CHECK)
RUN_FILES = (
    CONFIG,
    STATUS,
    CHECKPOINT,
    WALKTEST,
    *(
        os.path.join(d, f)
        for d in (POLICY, POLICY_CHECK)
        for f in (_POLICY_JSON, "actor.pt", "policy.ts", "policy.onnx")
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
        self.checkpoints = j(CHECKPOINTS)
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
        files ``also`` (relative to the folder) that are folders or not regular files, folders
        without write permission)."""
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
        checkpoint's header (no torch); None without one.  IntegrityError (a ValueError, one
        line naming the file) if it is corrupt, truncated, foreign or not a file."""
        if not self.has_checkpoint():
            return None
        h = read_checkpoint_header(self.checkpoint)
        try:
            state = {"done": int(h["iteration"]) + 1, "wall_s": float(h["wall_s"]), "config": h["config"]}
        except (KeyError, TypeError, ValueError):
            raise IntegrityError(f"{self.checkpoint}: checkpoint header lacks iteration, wall_s or config") from None
        if not isinstance(state["config"], dict) or state["done"] < 1:
            raise IntegrityError(f"{self.checkpoint}: checkpoint header holds no run config or iteration")
        return state

    def read_config(self, *, require: bool = True) -> dict | None:
        """The sealed ``config.json`` (None if absent; IntegrityError, naming the file, if edited,
        corrupt or, with ``require``, unsealed).  A copy for people and tools: the checkpoint's
        config (:meth:`checkpoint_state`) is the run's."""
        if not os.path.lexists(self.config):
            return None
        return read_sealed_json(self.config, require=require)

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
                "version": STATUS_VERSION,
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
        """The sealed ``status.json`` (None if absent: a run of an older rl.train, or one killed
        before its first save).  IntegrityError, one line naming the file, if it is edited,
        corrupt, unsealed, or not a run status of this version.  Written after the checkpoint,
        it can lag behind it by one save (a kill in between): the checkpoint is the truth."""
        if not os.path.lexists(self.status_file):
            return None
        st = read_sealed_json(self.status_file)
        if st.get("format") != STATUS_FORMAT:
            raise IntegrityError(f"{self.status_file}: not a run status (format {st.get('format')!r})")
        if st.get("version", STATUS_VERSION) != STATUS_VERSION:
            raise IntegrityError(
                f"{self.status_file}: run status version {st.get('version')!r}, this rl reads {STATUS_VERSION}"
            )
        return st

    def event_files(self) -> list[str]:
        """The TensorBoard event files under ``tb/``, oldest first (a resumed sitting's last)."""
        try:
            names = [n for n in os.listdir(self.tb) if n.startswith(_EVENTS)]
        except OSError:
            return []
        paths = [os.path.join(self.tb, n) for n in names]
        return sorted((p for p in paths if os.path.isfile(p)), key=lambda p: (os.stat(p).st_mtime, p))

    # ------------------------------------------------------------------ walking tests
    def walk_rows(self, up_to: int | None = None) -> list[dict]:
        """The rows of ``walktest.csv`` (str values, as written), in file order; those past
        iteration ``up_to`` are left out (:func:`read_csv_rows`); [] without the file."""
        return read_csv_rows(self.walktest, up_to)

    def append_walk_row(self, row: dict) -> None:
        """Append one row to ``walktest.csv`` (:func:`append_csv_row`)."""
        append_csv_row(self.walktest, row)

    def trim_after(self, iteration: int) -> None:
        """Drop what a killed sitting wrote past ``iteration`` (the checkpoint's iterations done):
        the walking-test rows of later iterations (:func:`trim_csv_after`: atomic, no-op if none)."""
        trim_csv_after(self.walktest, iteration)


# ---------------------------------------------------------------------------- CSV logs


def _lines(text: str) -> list[str]:
    """``text`` split after each ``\\n`` only (a field may hold any other character)."""
    parts = text.split("\n")
    out = [p + "\n" for p in parts[:-1]]
    return out + [parts[-1]] if parts[-1] else out


def _fields(line: str) -> list[str] | None:
    """The fields of one CSV line (None if it is not one)."""
    try:
        return next(csv.reader([line.rstrip("\r\n")]), [])
    except csv.Error:
        return None


def _records(path: str | os.PathLike) -> tuple[str, list[str], list[tuple[dict | None, str]]]:
    """(header line, header, [(row, or None for a line that is not one; the line as written)])
    of a CSV log; ("", [], []) without the file or with an empty one.  RunFolderError (one line)
    if it cannot be read or has no ``iteration`` column."""
    try:
        with open(path, encoding="utf-8", newline="") as f:
            text = f.read()
    except FileNotFoundError:
        return "", [], []
    except (OSError, UnicodeDecodeError) as exc:
        raise RunFolderError(f"{os.fspath(path)}: unreadable ({type(exc).__name__})") from None
    lines = _lines(text)
    if not lines:
        return "", [], []
    header = _fields(lines[0].lstrip("\ufeff")) or []  # (a byte-order mark: a spreadsheet's save)
    if "iteration" not in header:
        raise RunFolderError(f"{os.fspath(path)}: no iteration column in its header; not a log of this toolkit")
    out: list[tuple[dict | None, str]] = []
    for ln in lines[1:]:
        if not ln.strip():
            continue
        f = _fields(ln)
        # (a line without its line end is a write cut short: its last field may be too)
        row = dict(zip(header, f)) if f is not None and len(f) == len(header) and ln.endswith("\n") else None
        if row is not None:
            try:
                int(row["iteration"])
            except ValueError:
                row = None
        out.append((row, ln))
    return lines[0], header, out


def read_csv_rows(path: str | os.PathLike, up_to: int | None = None) -> list[dict]:
    """The rows of a CSV log (header -> str value), in file order, leaving out those of
    iterations past ``up_to`` and the lines that are not rows; [] without the file, or with one
    that cannot be read as such a log."""
    try:
        recs = _records(path)[2]
    except RunFolderError:
        return []
    return [r for r, _ in recs if r is not None and (up_to is None or int(r["iteration"]) <= up_to)]


def trim_csv_after(path: str | os.PathLike, iteration: int) -> None:
    """Rewrite a CSV log (atomically) without the rows of iterations past ``iteration`` and the
    lines that are not rows (a torn write); the header and the rows kept stay byte for byte.
    No-op without the file or when nothing goes.  RunFolderError (one line) for a file that
    cannot be read as such a log."""
    if not os.path.isfile(path):
        return
    head, _, recs = _records(path)
    keep = [ln for r, ln in recs if r is not None and int(r["iteration"]) <= iteration]
    if len(keep) < len(recs):
        atomic_write_text(path, "".join([head, *keep]))


def append_csv_row(path: str | os.PathLike, row: dict) -> None:
    """Append one row to a CSV log: the header first if the file is new or empty; a line is
    written in one write (a last line cut short by a kill, which is not a row, is dropped first).

    A row with columns the header lacks (a later sitting's walking test with more commands,
    say) rewrites the file atomically with the new columns added at the end (empty in the
    older rows); the row's values go in the header's order.  RunFolderError (one line) if the
    file is another kind of CSV (no ``iteration`` column), which is not rewritten."""
    path = os.fspath(path)
    header: list[str] = []
    if os.path.isfile(path) and os.path.getsize(path) > 0:
        with open(path, "rb") as f:
            f.seek(-1, os.SEEK_END)
            torn = f.read(1) != b"\n"
        if torn:
            with open(path, "rb") as f:
                data = f.read()
            atomic_write_bytes(path, data[: data.rfind(b"\n") + 1])
        with open(path, encoding="utf-8", newline="") as f:
            header = _fields(f.readline().lstrip("\ufeff")) or []
    fields = header + [k for k in row if k not in header]
    if header and fields != header:
        old = [r for r, _ in _records(path)[2] if r is not None]  # (RunFolderError: another kind of file)
        buf = io.StringIO()
        w = csv.DictWriter(buf, fieldnames=fields, restval="")
        w.writeheader()
        w.writerows([*old, row])
        atomic_write_text(path, buf.getvalue())
        return
    buf = io.StringIO()
    w = csv.DictWriter(buf, fieldnames=fields or list(row), restval="")
    if not header:
        w.writeheader()
    w.writerow(row)
    with open(path, "a", encoding="utf-8", newline="") as f:
        f.write(buf.getvalue())


# ---------------------------------------------------------------------------- helpers


def policy_dir_of(path: str | os.PathLike) -> str:
    """The exported policy a command means by ``path``: the folder itself when it holds a
    ``policy.json``, else a training run's ``policy/`` (:attr:`RunDir.policy`) when that does."""
    path = os.fspath(path)
    inner = RunDir(path).policy
    if not os.path.isfile(os.path.join(path, _POLICY_JSON)) and os.path.isfile(os.path.join(inner, _POLICY_JSON)):
        return inner
    return path


def as_run_dir(run: Any) -> RunDir:
    """``run`` as a :class:`RunDir` (a path or a RunDir)."""
    return run if isinstance(run, RunDir) else RunDir(run)
