"""The build: plan the grid, dispatch ready cells to an engine, assemble the library.

:func:`build_library` solves (or resumes) the grid of a :class:`BuildConfig` into the cell
store (:mod:`gaitopt.libbuild.store`) and assembles the library file from it
(:mod:`gaitopt.libbuild.assembly`).  A cell is dispatched once its tree parent
(:mod:`gaitopt.libbuild.plan`) has finished; a vy < 0 cell whose +vy cell is in the grid is
mirrored from it instead of solved.
"""

from __future__ import annotations

import contextlib
import json
import time
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from gaitopt import _core as core
from gaitopt import solve as S
from gaitopt.libbuild.assembly import assemble_library
from gaitopt.libbuild.engines import make_engine
from gaitopt.libbuild.grid import cell_name
from gaitopt.libbuild.plan import plan_tree, sources
from gaitopt.libbuild.progress import Progress
from gaitopt.libbuild.store import BuildError, clean_temps, locked, prepare_store, valid_cell_file, write_json_atomic
from gaitopt.robot.spec import load_robot

__all__ = ["BuildConfig", "BuildResult", "build_library"]


@dataclass
class BuildConfig:
    output: str
    grid_vx: np.ndarray
    grid_vy: np.ndarray
    options: dict[str, Any] = field(default_factory=dict)  # GaitOptions overrides (None dropped)
    robot: str | None = None
    jobs: int = 1
    engine: str = "auto"  # auto: local for jobs == 1, else process
    scheduler: str | None = None
    mirror: bool = True
    retry_failed: bool = False
    step_time: float | None = None  #: cold-guess step duration [s]; None: the command's window middle
    num_samples: int = 100
    progress: bool | None = None  # None: a progress bar on a terminal, one line per cell otherwise
    solver_points: bool = True  # False (``--slim``): the library file omits the primal-dual points


@dataclass
class BuildResult:
    output: str
    store: str
    status: dict  # (ix, iy) -> "ok" / "mirror" / "failed"
    solved: list  # names solved in this run
    mirrored: list  # names mirrored in this run
    failed: list  # names that failed in this run
    skipped: int  # cells found in the store
    wall: float
    summaries: list


@dataclass
class _Plan:
    """The grid of a build: cell names, NLP variants, which cells are mirrored, the tree."""

    gx: np.ndarray
    gy: np.ndarray
    cells: list
    name: dict
    variant: dict
    mirror_of: dict  # mirrored cell -> its source cell
    to_solve: set
    parent: dict
    dist: dict


def _plan(gx: np.ndarray, gy: np.ndarray, probe, mirror: bool) -> _Plan:
    cells = [(ix, iy) for ix in range(len(gx)) for iy in range(len(gy))]
    variant = {c: probe.variant_for(gx[c[0]], gy[c[1]]) for c in cells}
    mirror_of: dict = {}  # vy < 0 with +|vy| in the grid
    if mirror:
        for ix, iy in cells:
            if gy[iy] < 0:
                j = np.flatnonzero(np.abs(gy + gy[iy]) < 1e-9)
                if j.size:
                    mirror_of[(ix, iy)] = (ix, int(j[0]))
    to_solve = {c for c in cells if c not in mirror_of}
    parent, dist = plan_tree(gx, gy, to_solve, variant)
    return _Plan(
        gx, gy, cells, {c: cell_name(gx[c[0]], gy[c[1]]) for c in cells}, variant, mirror_of, to_solve, parent, dist
    )


def _scan_store(store, plan: _Plan, retry_failed: bool) -> dict:
    """cell -> "ok" / "failed" of the cells already in the store (``retry_failed``: forget failures)."""
    state: dict = {}
    for c in plan.cells:
        f = store / f"{plan.name[c]}.h5"
        if f.exists() and valid_cell_file(f):
            state[c] = "ok"
        elif (store / f"{plan.name[c]}.failed.json").exists() and not retry_failed:
            state[c] = "failed"
        elif f.exists():  # unreadable (should not happen: writes are atomic)
            f.unlink()
    if retry_failed:
        for c in plan.cells:
            with contextlib.suppress(OSError):
                (store / f"{plan.name[c]}.failed.json").unlink()
    return state


def _compile_kernels(probe, plan: _Plan, pending_solve: set, log) -> None:
    """Compile the derivative kernels of the pending variants once here, not in every worker
    (they find the kernels in the cache)."""
    t0 = time.perf_counter()
    reps: dict = {}
    for c in sorted(pending_solve):
        reps.setdefault(plan.variant[c], c)
    try:
        n = sum(
            probe.compile_kernels(
                float(plan.gx[c[0]]), float(plan.gy[c[1]]), progress=lambda line: log(f"kernels    {line}")
            )
            for c in reps.values()
        )
    except core.ModelError as e:
        raise BuildError(str(e)) from e
    log(
        f"kernels    {n} node functions compiled in {time.perf_counter() - t0:.0f} s"
        if n
        else "kernels    compiled derivative kernels found in the cache"
    )


@dataclass
class _Run:
    """What the dispatch loop did."""

    summaries: list = field(default_factory=list)
    solved: list = field(default_factory=list)
    mirrored: list = field(default_factory=list)
    failed: list = field(default_factory=list)


def _dispatch(
    engine,
    slots: int,
    plan: _Plan,
    state: dict,
    pending_solve: set,
    pending_mirror: set,
    base_task: dict,
    store,
    bar: Progress,
) -> _Run:
    """Run every pending cell once its source (tree parent, or mirror source) has finished."""
    run = _Run()
    gx, gy, name, mirror_of = plan.gx, plan.gy, plan.name, plan.mirror_of
    in_flight: dict = {}
    while pending_solve or pending_mirror or in_flight:
        ready_m = sorted(c for c in pending_mirror if state.get(mirror_of[c]) is not None)
        for c in ready_m:  # a failed source: the mirror fails too (no extra solve)
            if state[mirror_of[c]] == "failed":
                pending_mirror.discard(c)
                state[c] = "failed"
                s = {
                    "name": name[c],
                    "vx": gx[c[0]],
                    "vy": gy[c[1]],
                    "status": "failed",
                    "reason": f"mirror source {name[mirror_of[c]]} failed",
                    "start": "mirror",
                    "iterations": 0,
                    "solve_time": 0.0,
                }
                write_json_atomic(store / f"{name[c]}.failed.json", s)
                run.failed.append(name[c])
                run.summaries.append(s)
                bar.update(s)
        ready_m = [c for c in ready_m if c in pending_mirror]
        ready_s = sorted(
            (c for c in pending_solve if plan.parent[c] is None or state.get(plan.parent[c]) is not None),
            key=lambda c: (plan.dist[c], abs(gx[c[0]]) + abs(gy[c[1]]), c),
        )
        for c in ready_m + ready_s:
            if len(in_flight) >= slots:
                break
            if c in pending_mirror:
                task = {
                    **base_task,
                    "kind": "mirror",
                    "name": name[c],
                    "vx": gx[c[0]],
                    "vy": gy[c[1]],
                    "source": name[mirror_of[c]],
                }
                pending_mirror.discard(c)
            else:
                task = {
                    **base_task,
                    "kind": "solve",
                    "name": name[c],
                    "vx": float(gx[c[0]]),
                    "vy": float(gy[c[1]]),
                    "sources": sources(c, plan.parent, state, plan.variant, name, len(gx), len(gy), plan.to_solve),
                }
                pending_solve.discard(c)
            in_flight[engine.submit(task)] = c
        if not in_flight:
            break  # nothing runnable (cannot happen: roots are always ready)
        for token, summary in engine.wait(in_flight.keys()):
            c = in_flight.pop(token)
            ok = summary.get("status") == "ok"
            state[c] = "ok" if ok else "failed"
            (run.mirrored if c in mirror_of else run.solved).append(name[c])
            if not ok:
                run.failed.append(name[c])
            run.summaries.append(summary)
            bar.update(summary)
    return run


def build_library(cfg: BuildConfig, log=print) -> BuildResult:
    """Solve (or resume) the grid of ``cfg`` into the store and assemble ``cfg.output``."""
    t_start = time.perf_counter()
    spec = load_robot(cfg.robot)
    model = core.RobotModel.from_urdf(str(spec.urdf_path), list(spec.joint_names), spec.armature)
    opts = S.make_options(core, spec, cfg.options)
    opts_dict = S.options_dict(opts)
    probe = core.GaitProblem(model, opts)  # variant names (and the kernels' compile, below)
    gx, gy = np.asarray(cfg.grid_vx, float), np.asarray(cfg.grid_vy, float)
    plan = _plan(gx, gy, probe, cfg.mirror)
    nx, ny = len(gx), len(gy)

    store = prepare_store(cfg.output, spec, opts_dict, cfg.step_time, cfg.num_samples)
    jobs = max(1, int(cfg.jobs))
    engine_name = cfg.engine if cfg.engine != "auto" else ("local" if jobs == 1 else "process")
    with locked(store):
        n_tmp = clean_temps(store)
        state = _scan_store(store, plan, cfg.retry_failed)
        skipped = len(state)
        pending_solve = {c for c in plan.to_solve if c not in state}
        pending_mirror = {c for c in plan.mirror_of if c not in state}
        total = len(pending_solve) + len(pending_mirror)
        log(
            f"library    {nx} x {ny} = {nx * ny} commands ({len(plan.to_solve)} solved, "
            f"{len(plan.mirror_of)} mirrored); store {store}: {skipped} cells done"
            f"{f', {n_tmp} stray temp files removed' if n_tmp else ''}"
            f"; to do: {len(pending_solve)} solves, {len(pending_mirror)} mirrors; engine {engine_name}, "
            f"jobs {jobs}"
        )
        if opts.derivatives == "compiled" and pending_solve:
            _compile_kernels(probe, plan, pending_solve, log)
        base_task = {
            "robot": None if cfg.robot is None else str(cfg.robot),
            "options": {k: v for k, v in cfg.options.items() if v is not None},
            "store": str(store),
            "step_time": cfg.step_time,
        }
        bar = Progress(total, cfg.progress)
        engine = make_engine(engine_name, jobs, cfg.scheduler) if total else None
        try:
            run = _dispatch(
                engine,
                getattr(engine, "slots", jobs),
                plan,
                state,
                pending_solve,
                pending_mirror,
                base_task,
                store,
                bar,
            )
        except BaseException:
            if engine is not None:
                engine.close(cancel=True)
                engine = None
            raise
        finally:
            bar.close()
            if engine is not None:
                engine.close()
        status = {
            c: ("mirror" if c in plan.mirror_of else "ok") if state[c] == "ok" else "failed"
            for c in plan.cells
            if state.get(c) in ("ok", "failed")
        }
        assemble_library(
            cfg.output,
            store,
            gx,
            gy,
            spec,
            extra_attrs={
                "build_options": json.dumps(opts_dict, sort_keys=True, default=str),
                "build_engine": engine_name,
                "build_jobs": jobs,
            },
            solver_points=cfg.solver_points,
        )
    return BuildResult(
        output=str(cfg.output),
        store=str(store),
        status=status,
        solved=run.solved,
        mirrored=run.mirrored,
        failed=run.failed,
        skipped=skipped,
        wall=time.perf_counter() - t_start,
        summaries=run.summaries,
    )
