"""Engines that run cell tasks: ``local`` (this process), ``process`` (``concurrent.futures``,
spawn), ``dask`` (``distributed``; optional) and ``ray`` (optional, untested here).

An engine has ``slots`` (how many tasks may run at once), ``submit(task) -> token``,
``wait(tokens) -> [(token, summary)]`` and ``close(cancel=False)``.
"""

from __future__ import annotations

import concurrent.futures as cf
import contextlib
import importlib.util
import multiprocessing as mp

from gaitopt.libbuild.tasks import run_task, worker_init

__all__ = ["available_engines", "make_engine"]


class _LocalEngine:
    """Runs tasks in this process, one at a time (``--jobs 1``)."""

    slots = 1

    def __init__(self):
        self._done: list = []

    def submit(self, task):
        token = object()
        self._done.append((token, run_task(task)))
        return token

    def wait(self, tokens):
        token, result = self._done.pop(0)
        return [(token, result)]

    def close(self, cancel=False):
        pass


class _ProcessEngine:
    def __init__(self, jobs: int):
        self.slots = jobs
        self._pool = cf.ProcessPoolExecutor(jobs, mp_context=mp.get_context("spawn"), initializer=worker_init)

    def submit(self, task):
        return self._pool.submit(run_task, dict(task))

    def wait(self, tokens):
        done, _ = cf.wait(list(tokens), return_when=cf.FIRST_COMPLETED)
        return [(f, f.result()) for f in done]

    def close(self, cancel=False):
        self._pool.shutdown(wait=not cancel, cancel_futures=cancel)


class _DaskEngine:
    def __init__(self, jobs: int, scheduler: str | None):
        import distributed  # optional dependency (pip install gaitopt[distributed])

        self._d = distributed
        if scheduler:
            self._cluster = None
            self._client = distributed.Client(scheduler)
            self.slots = max(1, sum(w.get("nthreads", 1) for w in self._client.scheduler_info()["workers"].values()))
        else:
            self._cluster = distributed.LocalCluster(
                n_workers=jobs, threads_per_worker=1, processes=True, dashboard_address=None, silence_logs=40
            )
            self._client = distributed.Client(self._cluster)
            self.slots = jobs
        self._client.run(worker_init)

    def submit(self, task):
        return self._client.submit(run_task, dict(task), pure=False)

    def wait(self, tokens):
        done = self._d.wait(list(tokens), return_when="FIRST_COMPLETED").done
        return [(f, f.result()) for f in done]

    def close(self, cancel=False):
        with contextlib.suppress(Exception):
            self._client.close()
        if self._cluster is not None:
            with contextlib.suppress(Exception):
                self._cluster.close()


class _RayEngine:  # pragma: no cover - ray is not installed in the development environment
    def __init__(self, jobs: int, scheduler: str | None):
        import ray  # optional dependency, not installed here

        self._ray = ray
        ray.init(address=scheduler, num_cpus=None if scheduler else jobs, ignore_reinit_error=True)
        self._fn = ray.remote(num_cpus=1)(run_task)
        self.slots = jobs

    def submit(self, task):
        return self._fn.remote(dict(task))

    def wait(self, tokens):
        done, _ = self._ray.wait(list(tokens), num_returns=1)
        return [(r, self._ray.get(r)) for r in done]

    def close(self, cancel=False):
        self._ray.shutdown()


def available_engines() -> list[str]:
    out = ["local", "process"]
    if importlib.util.find_spec("distributed") is not None:
        out.append("dask")
    if importlib.util.find_spec("ray") is not None:
        out.append("ray")
    return out


def make_engine(name: str, jobs: int, scheduler: str | None):
    if name == "local":
        return _LocalEngine()
    if name == "process":
        return _ProcessEngine(jobs)
    if name == "dask":
        return _DaskEngine(jobs, scheduler)
    if name == "ray":
        return _RayEngine(jobs, scheduler)
    raise ValueError(f"unknown engine {name!r}")
