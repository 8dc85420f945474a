"""The trainings of a sweep (:mod:`rl.sweep`), run as jobs on a Dask cluster of worker processes.

Each job is one ``python -m rl.train`` process started by a worker; a worker's training dies
with it (Linux ``PR_SET_PDEATHSIG``), and a stopped sweep stops its trainings, which save and
exit.
"""

from __future__ import annotations

import contextlib
import os
import re
import shlex
import signal
import subprocess
import sys
import time
from dataclasses import dataclass

from rl.rundir import RunDir

__all__ = ["STOP_GRACE_S", "Job", "device_env", "run_job", "run_jobs"]

_PYTHON_DIR = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))  # holds the rl package
#: seconds the running trainings get to checkpoint after a stop
STOP_GRACE_S = 600.0


@dataclass
class Job:
    name: str
    run_dir: str
    command: list[str]
    cwd: str


_CHILDREN: dict[int, subprocess.Popen] = {}  # in a worker process: its running training


def device_env(device: str, base: dict | None = None) -> dict:
    """The environment of a training on ``device``: rl's python dir on PYTHONPATH, unbuffered
    output, ``CUDA_VISIBLE_DEVICES=N`` for ``cuda:N``."""
    env = dict(os.environ if base is None else base)
    env["PYTHONPATH"] = os.pathsep.join(p for p in (_PYTHON_DIR, env.get("PYTHONPATH", "")) if p)
    env["PYTHONUNBUFFERED"] = "1"
    m = re.fullmatch(r"cuda:(\d+)", device)
    if m:
        env["CUDA_VISIBLE_DEVICES"] = m.group(1)
    return env


def run_job(job: Job, devices: list[str]) -> dict:
    """Run one training (in a Dask worker), not where another process trains (rl.train holds
    the run directory's lock itself); appends its output to the run folder's ``sweep.log``
    (:attr:`rl.rundir.RunDir.log`).

    Returns ``{"name", "returncode" (None: not started), "device", "elapsed_s", "error"}``.
    """
    from distributed import get_worker

    try:
        index = int(get_worker().name)
    except (ValueError, TypeError):
        index = 0
    device = devices[index % len(devices)]
    res = {"name": job.name, "returncode": None, "device": device, "elapsed_s": 0.0, "error": ""}
    os.makedirs(job.run_dir, exist_ok=True)
    rd = RunDir(job.run_dir)
    busy = rd.busy_reason()
    if busy:  # (one that starts after this check is refused by the training's own lock)
        res["error"] = busy
        return res
    with open(rd.log, "a", encoding="utf-8") as log:
        log.write(f"=== {time.strftime('%Y-%m-%d %H:%M:%S')} rl.sweep on {device}: {shlex.join(job.command)}\n")
        log.flush()
        t0 = time.perf_counter()
        proc = subprocess.Popen(
            job.command,
            stdout=log,
            stderr=subprocess.STDOUT,
            stdin=subprocess.DEVNULL,
            cwd=job.cwd,
            env=device_env(device),
            preexec_fn=die_with_parent(),
        )
        _CHILDREN[proc.pid] = proc
        try:
            rc = proc.wait()
        finally:
            _CHILDREN.pop(proc.pid, None)
        res.update(returncode=rc, elapsed_s=time.perf_counter() - t0)
        log.write(f"=== exit status {rc} after {res['elapsed_s']:.1f} s\n")
    return res


def die_with_parent():
    """A ``preexec_fn`` that makes the child get SIGTERM (rl.train: checkpoint, exit 143) when
    the process that started it dies, however (SIGKILL of the sweep, hence of its Dask workers,
    included): Linux ``PR_SET_PDEATHSIG``; None (no such guard) elsewhere."""
    if not sys.platform.startswith("linux"):
        return None
    import ctypes

    prctl, parent = ctypes.CDLL(None, use_errno=True).prctl, os.getpid()

    def arm() -> None:
        prctl(1, int(signal.SIGTERM))  # PR_SET_PDEATHSIG
        if os.getppid() != parent:  # the parent died before the guard was set
            os.kill(os.getpid(), signal.SIGTERM)

    return arm


def _stop_children() -> int:
    """SIGTERM to the trainings of this worker process (rl.train checkpoints and exits 143)."""
    for proc in list(_CHILDREN.values()):
        with contextlib.suppress(OSError):
            proc.send_signal(signal.SIGTERM)
    return len(_CHILDREN)


def run_jobs(
    jobs: list[Job], workers: int, devices: list[str], on_done=None, results: dict | None = None
) -> dict[str, dict]:
    """Run ``jobs`` on a LocalCluster of ``workers`` single-thread worker processes, at most one
    training per worker, in order; ``on_done(job, result)`` as each ends.  Returns (and fills
    ``results``) name -> :func:`run_job`'s result.  A stop (Ctrl-C, SIGTERM) sends SIGTERM to
    the running trainings, waits for them (their results are kept), and re-raises."""
    import logging

    import dask
    import distributed

    results = {} if results is None else results
    if not jobs:
        return results
    workers = max(1, min(workers, len(jobs)))
    with dask.config.set({"distributed.scheduler.worker-saturation": 1.0}):
        cluster = distributed.LocalCluster(
            n_workers=workers,
            threads_per_worker=1,
            processes=True,
            dashboard_address=None,
            silence_logs=logging.ERROR,
            memory_limit=0,
        )
        client = distributed.Client(cluster)
    pending = list(jobs)
    running: dict = {}

    def submit():
        job = pending.pop(0)
        fut = client.submit(run_job, job, list(devices), pure=False, key=f"train-{job.name}")
        running[fut] = job
        return fut

    def finish(fut) -> None:
        job = running.pop(fut)
        try:
            res = fut.result()
        except Exception as exc:  # a lost worker fails this run only
            res = {
                "name": job.name,
                "returncode": None,
                "device": "",
                "elapsed_s": 0.0,
                "error": f"{type(exc).__name__}: {exc}".splitlines()[0],
            }
        results[job.name] = res
        if on_done is not None:
            on_done(job, res)

    try:
        done_iter = distributed.as_completed([submit() for _ in range(min(workers, len(pending)))])
        for fut in done_iter:
            finish(fut)
            if pending:
                done_iter.add(submit())
    except KeyboardInterrupt:
        pending.clear()
        with contextlib.suppress(Exception):
            client.run(_stop_children)
        with contextlib.suppress(Exception):
            distributed.wait(list(running), timeout=STOP_GRACE_S)
        for fut in [f for f in running if f.done()]:
            finish(fut)
        raise
    finally:
        with contextlib.suppress(Exception):
            client.close()
        with contextlib.suppress(Exception):
            cluster.close()
    return results
