"""Running trials: one episode of one controller each, over worker processes.

A trial is a JSON-able dict::

    {"id": int, "experiment": str, "controller": spec, "seed": int,
     "params": {...}, "robot_dir": str, "library": str | None, "backend": str}

:func:`run_trial` runs it (in any process: the simulator and controllers are
cached per process, :mod:`eval.experiments.common`) and returns a JSON-able
result dict; :func:`run_trials` runs a list of trials over ``jobs`` processes
with a progress bar.  Results carry the trial's seed so that every trial can be
re-run alone.
"""

from __future__ import annotations

import os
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


def run_trial(trial: dict) -> dict:
    """Run one trial (any process); returns {"id", "experiment", "controller", "seed",
    "params", "result" | "error"}.  Never raises."""
    out = {k: trial[k] for k in ("id", "experiment", "controller", "seed", "params")}
    try:
        exp = EXPERIMENTS[trial["experiment"]]
        out["result"] = _jsonable(exp.run(trial))
    except Exception as exc:  # noqa: BLE001 - a failed trial is reported, not fatal
        out["error"] = f"{type(exc).__name__}: {' '.join(str(exc).split())}"
        out["traceback"] = traceback.format_exc(limit=6)
    return out


def _init_worker():
    os.environ.setdefault("OMP_NUM_THREADS", "1")  # torch (policies) sets its threads to 1 when imported


def run_trials(trials: list[dict], jobs: int = 1, progress: bool = True, desc: str = "trials") -> list[dict]:
    """Run trials over ``jobs`` processes (1: in this process); results in trial order."""
    from tqdm import tqdm

    results: list[dict | None] = [None] * len(trials)
    bar = tqdm(total=len(trials), desc=desc, disable=not progress, unit="trial", dynamic_ncols=True)
    if jobs <= 1 or len(trials) <= 1:
        for i, tr in enumerate(trials):
            results[i] = run_trial(tr)
            bar.update(1)
    else:
        import multiprocessing as mp
        from concurrent.futures import ProcessPoolExecutor, as_completed

        ctx = mp.get_context("spawn")
        with ProcessPoolExecutor(max_workers=jobs, mp_context=ctx, initializer=_init_worker) as ex:
            futs = {ex.submit(run_trial, tr): i for i, tr in enumerate(trials)}
            for f in as_completed(futs):
                results[futs[f]] = f.result()
                bar.update(1)
    bar.close()
    return results  # type: ignore[return-value]
