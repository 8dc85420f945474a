"""What a sweep (:mod:`rl.sweep`) does with each run folder, and the ``rl.train`` command it
starts there.

:func:`run_state` reads a run folder (:class:`rl.rundir.RunDir`: its lock, its verified
checkpoint, its exported policy) and decides: ``fresh``, ``resume``, ``export``, ``skip``, or
``refuse`` (another run's folder, an unreadable checkpoint) / ``busy`` (a training holds its
lock).  :func:`train_command` is the process for that; :func:`check_extra` and
:func:`train_parse` check the pass-through arguments with rl.train's own parser.
"""

from __future__ import annotations

import argparse
import contextlib
import io
import math
import re
import sys
from dataclasses import dataclass

from rl.rundir import RunDir
from rl.sweep_grid import Point, SweepError, format_value

__all__ = [
    "OWNED",
    "RunState",
    "config_conflict",
    "run_state",
    "train_args",
    "train_command",
    "train_parse",
    "check_extra",
]

#: rl.train options the sweep sets itself (not allowed after ``--``)
OWNED = ("--preset", "--out", "-o", "--seed", "--iterations", "--resume")


@dataclass
class RunState:
    """What a run directory holds and what the sweep does with it.

    action: ``fresh`` (no checkpoint), ``resume`` (checkpoint short of the target),
    ``export`` (target reached, policy not exported for it: ``--resume`` only exports),
    ``skip`` (finished), ``refuse`` (the directory holds another run, or an unreadable
    checkpoint), ``busy`` (a training holds its lock).
    """

    action: str
    done: int = 0  # iterations in the checkpoint
    target: int | None = None  # iterations the run trains to (None: rl.train's default)
    wall_s: float | None = None  # training wall-clock of all sittings [s]
    reason: str = ""


def config_conflict(saved: dict, preset: str, point: Point) -> str:
    """Why the run whose checkpoint holds config ``saved`` is not ``point`` of this sweep ("" if it is)."""
    try:
        was_preset = saved["env"]["rewards"]["preset"]
        was_seed = int(saved["seed"])
        was_w = {k: float(v) for k, v in saved["env"]["rewards"]["weights"]}
    except (KeyError, TypeError, ValueError):
        return "its checkpoint's config is not an rl.train config"
    if was_preset != preset:
        return f"it holds a run of preset {was_preset}, not {preset}"
    if was_seed != point.seed:
        return f"it holds a run with seed {was_seed}, not {point.seed}"
    for t, v in point.weights:
        if t not in was_w or not math.isclose(was_w[t], v, rel_tol=1e-12, abs_tol=0.0):
            return f"it holds a run with {t}={format_value(was_w[t]) if t in was_w else 'unset'}, not {format_value(v)}"
    return ""


def run_state(run_dir: str, preset: str, point: Point, iterations: int | None) -> RunState:
    """Decide fresh / resume / export / skip (or refuse / busy) from the run directory's files."""
    rd = RunDir(run_dir)
    busy = rd.busy_reason()
    if busy:
        return RunState("busy", reason=busy)
    try:
        ck = rd.checkpoint_state()
    except ValueError as exc:
        return RunState("refuse", reason=str(exc))
    if ck is None:
        return RunState("fresh", target=iterations)
    saved = ck["config"]  # config.json is a copy: rl.train --resume rewrites a broken one
    why = config_conflict(saved, preset, point)
    if why:
        return RunState("refuse", done=ck["done"], wall_s=ck["wall_s"], reason=f"{run_dir}: {why}")
    target = iterations if iterations is not None else int(saved.get("iterations", 0)) or None
    state = RunState("resume", done=ck["done"], target=target, wall_s=ck["wall_s"])
    if target is not None and ck["done"] >= target:
        from rl.policy import PolicyError, read_policy_json, verify_files

        try:  # a missing, corrupt or older export is exported again
            meta = read_policy_json(rd.policy)
            verify_files(rd.policy, meta)
        except PolicyError:
            meta = {}
        state.action = "skip" if meta.get("iterations") == ck["done"] else "export"
    return state


def train_args(preset: str, point: Point, run_dir: str, iterations: int | None, extra, resume: bool) -> list[str]:
    """The ``rl.train`` arguments of one run (extra args last, unchanged)."""
    args = ["--preset", preset, "--out", run_dir, "--seed", str(point.seed)]
    if iterations is not None:
        args += ["--iterations", str(iterations)]
    for t, v in point.weights:
        args += ["--weight", f"{t}={format_value(v)}"]
    if resume:
        args.append("--resume")
    return args + list(extra)


def train_command(
    preset: str, point: Point, run_dir: str, iterations: int | None, extra, state: RunState
) -> list[str] | None:
    """The process to start for ``state`` (None: nothing to run)."""
    if state.action not in ("fresh", "resume", "export"):
        return None
    return [
        sys.executable,
        "-m",
        "rl.train",
        *train_args(preset, point, run_dir, iterations, extra, resume=state.action != "fresh"),
    ]


def train_parse(args: list[str]) -> argparse.Namespace:
    """rl.train's own parser on ``args``; SweepError with its one-line message."""
    from rl.train import parse_args

    out, err = io.StringIO(), io.StringIO()
    try:
        with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
            return parse_args(args)
    except SystemExit:
        msg = (err.getvalue().strip() or "--help is not a training argument").splitlines()[-1]
        msg = re.sub(r"^python -m rl\.train: error: ", "", msg)
        raise SweepError(f"rl.train arguments: {msg}") from None


def check_extra(preset: str, extra: list[str], swept_terms) -> None:
    """Refuse pass-through args that set what the sweep sets (abbreviations included)."""
    a = train_parse(["--preset", preset, *extra])
    owned = [
        f
        for f, bad in (
            ("--preset", a.preset != preset),
            ("--out", a.out is not None),
            ("--seed", a.seed is not None),
            ("--iterations", a.iterations is not None),
            ("--resume", a.resume),
        )
        if bad
    ]
    if owned:
        raise SweepError(f"{owned[0]} after -- : the sweep sets it (use the sweep's own option)")
    both = sorted(set(a.weight or {}) & set(swept_terms))
    if both:
        raise SweepError(f"--weight {both[0]} after -- : the term is swept")
