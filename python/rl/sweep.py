"""Sweeps: several independent ``rl.train`` runs (seeds x reward weights), resumable, one table.

    python -m rl.sweep --preset gait3 --out runs/sweep [--seeds 1 2 3]
                       [--weight TERM=V1,V2,...]... [--iterations N] [-j K]
                       [--devices cpu | cuda:0,cuda:1 ...] [--dry-run] [--no-progress]
                       [-- EXTRA rl.train ARGS ...]

The grid is the product of ``--seeds`` (default 1, rl.train's default) and the values of every
``--weight`` (repeatable, one reward term each).  Every grid point is one ``python -m rl.train``
process with its own run directory ``<out>/<name>``, e.g. ``seed1_imitation_joints=2.5``.
Everything after ``--`` goes unchanged to every rl.train call (``-- --envs 512 -j 1``);
the sweep owns ``--preset``, ``--out``, ``--seed``, ``--iterations`` and ``--resume``, and a
swept term may not also be set there.  All arguments are checked with rl.train's own parser
before anything starts: bad input is a one-line error and exit status 2.

Re-running the same command continues the sweep: a run whose checkpoint
(``checkpoints/last.pt``, verified: rl.checkpoint) has reached ``--iterations`` (default: the
target recorded in the checkpoint's config) and whose exported policy is of that iteration is
skipped; one with a checkpoint short of it is continued with ``--resume`` (also when only the
export is missing); one without a checkpoint starts fresh.  A run directory that holds a
different run (preset, seed or swept weight in its checkpoint's config differ) or a corrupt
checkpoint is refused, not overwritten.  The sweep holds the lock of ``--out`` while it runs
(a second sweep into it is refused), and each training the lock of its run directory
(gaitopt.locks, taken by rl.train itself): a run directory in which another process trains
(a hand-started rl.train, another sweep) is reported busy and not trained in.

The trainings run on a Dask ``distributed`` LocalCluster, one single-threaded worker process
per concurrent training: ``-j/--jobs`` (default 1 on ``--devices cpu``, one per listed GPU).
Worker i trains on device i (round robin when there are more workers than devices); a
``cuda:N`` device reaches its trainings as ``CUDA_VISIBLE_DEVICES=N`` (pass rl.train's own
device flag, if it has one, after ``--``).  On the CPU nothing is set: rl.train's defaults use
all cores for MuJoCo, so with ``-j 2`` or more pass ``-- -j N``.  A training's
stdout and stderr are appended to ``<run>/sweep.log``.  SIGTERM or Ctrl-C stops the sweep: the
running trainings get SIGTERM, checkpoint and exit, and the next sweep resumes them.

At the end ``<out>/summary.csv`` (written atomically) and a markdown table on stdout give per
run: seed and swept weights, what this sweep did (fresh / resume / export / skip), status,
iterations done, training wall-clock (all sittings), the mean step reward and episode length
over the last 5 % of the logged iterations (TensorBoard ``tb/``), and, where the run has a
``walktest.csv``, the last walking test's pass fraction and the first iteration that walked.
The exit status is 0 when every run is done, 1 otherwise (a failed training does not stop the
others).

This module is the command line and the driver (plan, run, summarise); the grid is
:mod:`rl.sweep_grid`, what each run folder holds and the command started there
:mod:`rl.sweep_state`, the summary :mod:`rl.sweep_summary`, the Dask runner
:mod:`rl.sweep_jobs`, the run folder's layout :mod:`rl.rundir`.
"""

from __future__ import annotations

import argparse
import os
import re
import shlex
import signal
import sys
import threading
from dataclasses import dataclass, field

from gaitopt.cliargs import Parser, add_jobs, add_out
from rl.rundir import LOG, RunDir, RunFolderError
from rl.sweep_grid import Point, SweepError, expand_grid
from rl.sweep_jobs import Job, run_jobs
from rl.sweep_state import check_extra, run_state, train_args, train_command, train_parse
from rl.sweep_summary import last_log_line, markdown_table, summary_rows, write_summary

__all__ = ["PROG", "SUMMARY", "Sweep", "parse_devices", "parse_sweep", "run_sweep", "next_commands", "main"]

PROG = "python -m rl.sweep"
SUMMARY = "summary.csv"


class _Stop(KeyboardInterrupt):
    """SIGTERM of the sweep process (handled like Ctrl-C)."""


# ------------------------------------------------------------------------------------------- CLI


@dataclass
class Sweep:
    preset: str
    out: str
    points: list[Point]
    iterations: int | None
    workers: int
    devices: list[str]
    extra: list[str] = field(default_factory=list)
    dry_run: bool = False
    progress: bool = True


def parse_devices(items: list[str]) -> list[str]:
    devs = [d.strip() for item in items for d in item.split(",") if d.strip()]
    for d in devs:
        if not re.fullmatch(r"cpu|cuda(:\d+)?", d):
            raise SweepError(f"--devices {d!r}: expected cpu, cuda or cuda:N")
    if not devs:
        raise SweepError("--devices: none given")
    if "cpu" in devs and len(devs) > 1:
        raise SweepError("--devices: cpu cannot be combined with GPUs")
    return devs


def parse_sweep(argv: list[str]) -> Sweep:
    """The sweep of a command line (SystemExit 2 with a one-line message on bad input)."""
    from rl.presets import preset_names

    argv = list(argv)
    extra: list[str] = []
    if "--" in argv:
        i = argv.index("--")
        argv, extra = argv[:i], argv[i + 1 :]
    p = Parser(prog=PROG, description="Several rl.train runs (seeds x reward weights), resumable, one summary.")
    p.add_argument("--preset", required=True, choices=preset_names(), help="reward preset (as rl.train)")
    add_out(p, "sweep directory: one run directory per grid point, summary.csv", required=True)
    p.add_argument("--seeds", type=int, nargs="+", default=[1], help="seeds (default 1)")
    p.add_argument(
        "--weight",
        action="append",
        default=[],
        metavar="TERM=V1,V2,...",
        help="values of a reward term's weight (repeatable; the grid is the product)",
    )
    p.add_argument("--iterations", type=int, default=None, help="PPO iterations of every run (default rl.train's)")
    add_jobs(p, "concurrent trainings (default 1 on cpu, one per listed GPU)")
    p.add_argument("--workers", dest="jobs", type=int, default=None, help=argparse.SUPPRESS)  # old spelling
    p.add_argument("--devices", nargs="+", default=["cpu"], help="cpu (default) or GPUs: cuda:0,cuda:1 ...")
    p.add_argument("--dry-run", action="store_true", help="print what each run would do, run nothing")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    a = p.parse_args(argv)
    try:
        if a.iterations is not None and a.iterations < 1:
            raise SweepError(f"--iterations must be >= 1, got {a.iterations}")
        if a.jobs is not None and a.jobs < 1:
            raise SweepError(f"--jobs must be >= 1, got {a.jobs}")
        devices = parse_devices(a.devices)
        points = expand_grid(a.seeds, a.weight)
        check_extra(a.preset, extra, [t for t, _ in points[0].weights])
        for pt in points:  # every command as rl.train will parse it (e.g. --library exists)
            train_parse(train_args(a.preset, pt, os.path.join(a.out, pt.name), a.iterations, extra, False))
    except SweepError as exc:
        p.error(str(exc))
    workers = a.jobs if a.jobs is not None else (1 if devices == ["cpu"] else len(devices))
    return Sweep(a.preset, a.out, points, a.iterations, workers, devices, extra, a.dry_run, not a.no_progress)


def run_sweep(sw: Sweep) -> int:
    """Plan, run, summarise, holding the lock of the sweep folder (not for a dry run); the exit
    status (0 all done, 1 otherwise, 130/143 stopped).  RunFolderError, OutputPathError: a bad
    ``--out`` or path in it; LockError: another sweep runs in it."""
    from gaitopt.atomic import check_output_path
    from gaitopt.locks import output_lock

    out = os.path.abspath(sw.out)
    if sw.dry_run:
        return _plan_and_run(sw, out)
    RunDir(out).check_writable(run=False)  # every path the sweep and its trainings write, before anything starts
    for p in sw.points if os.path.isdir(out) else ():  # (a new --out holds nothing to check)
        RunDir(os.path.join(out, p.name)).check_writable("run folder", also=(LOG,))
    os.makedirs(out, exist_ok=True)
    check_output_path(os.path.join(out, SUMMARY), "summary")
    with output_lock(out, "sweep"):
        return _plan_and_run(sw, out)


def _plan_and_run(sw: Sweep, out: str) -> int:
    from tqdm import tqdm

    run_dirs = {p.name: os.path.join(out, p.name) for p in sw.points}
    states = {p.name: run_state(run_dirs[p.name], sw.preset, p, sw.iterations) for p in sw.points}
    jobs = []
    for p in sw.points:
        cmd = train_command(sw.preset, p, run_dirs[p.name], sw.iterations, sw.extra, states[p.name])
        if cmd is not None:
            jobs.append(Job(p.name, run_dirs[p.name], cmd, os.getcwd()))
    if sw.dry_run:
        cmds = {j.name: j.command for j in jobs}
        for p in sw.points:
            st = states[p.name]
            what = shlex.join(cmds[p.name]) if p.name in cmds else st.reason or f"{st.done} iterations done"
            print(f"{p.name}: {st.action}: {what}")
        return 0
    bar = tqdm(
        total=len(sw.points),
        initial=len(sw.points) - len(jobs),
        desc="sweep",
        unit="run",
        disable=not sw.progress,
        dynamic_ncols=True,
        file=sys.stderr,
    )
    failed = []

    def on_done(job: Job, res: dict) -> None:
        rc = res["returncode"]
        if rc != 0:
            failed.append(job.name)
            what = "stopped" if rc in (130, 143) else "failed"
            why = res["error"] or last_log_line(job.run_dir)
            bar.write(
                f"{job.name}: {what} (exit status {rc}){': ' + why if why else ''}; log {RunDir(job.run_dir).log}",
                file=sys.stderr,
            )
        bar.update(1)
        bar.set_postfix(failed=len(failed))

    stopped = None
    old = None
    if threading.current_thread() is threading.main_thread():

        def _on_term(signum, frame):
            raise _Stop()

        old = signal.signal(signal.SIGTERM, _on_term)
    results: dict[str, dict] = {}
    try:
        run_jobs(jobs, sw.workers, sw.devices, on_done, results)
    except _Stop:
        stopped = 143
    except KeyboardInterrupt:
        stopped = 130
    finally:
        bar.close()
        if old is not None:
            signal.signal(signal.SIGTERM, old)
    rows = summary_rows(sw.points, run_dirs, states, results)
    write_summary(os.path.join(out, SUMMARY), rows)
    print(markdown_table(rows, [t for t, _ in sw.points[0].weights]))
    if stopped is not None:
        print(f"{PROG}: stopped; run the same command again to continue", file=sys.stderr)
        return stopped
    if all(r["status"] == "done" for r in rows):
        print(
            f"{PROG}: every run is done; to benchmark them (docs/benchmark-protocol.md):\n  "
            + "\n  ".join(next_commands(out, sw.points))
        )
        return 0
    return 1


def next_commands(out: str, points) -> list[str]:
    """The commands that benchmark a finished sweep in ``out``: the PyBullet pushes and walks
    of every run's policy beside the QP tracker, and for a weight sweep its trade-off table
    and figure (on the first swept term)."""
    rep = os.path.normpath(out) + "_report"
    cmds = [
        f"python -m eval.benchmark --policy {RunDir(os.path.join(out, '*')).policy} --controller qp "
        f"--experiments push walk --jobs 2 --out {rep}"
    ]
    if points and points[0].weights:
        cmds.append(
            f"python -m eval.tradeoff {os.path.join(rep, 'results.json')} "
            f"--term {points[0].weights[0][0]} --out docs/img/tradeoff"
        )
    return cmds


def main(argv=None) -> int:
    from gaitopt.atomic import OutputPathError
    from gaitopt.locks import LockError

    sw = parse_sweep(sys.argv[1:] if argv is None else argv)
    try:
        return run_sweep(sw)
    except (LockError, RunFolderError, OutputPathError, OSError) as exc:
        print(f"{PROG}: error: {str(exc).splitlines()[0] if str(exc) else type(exc).__name__}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    # run as rl.sweep, not __main__: the Dask workers must import run_job and _CHILDREN by name
    # (cloudpickle would copy a __main__ function with its own globals)
    from rl.sweep import main as _main

    sys.exit(_main())
