"""The work of one cell, run in a worker process: solve (or mirror), verify, store.

Each worker keeps its ``GaitProblem`` (all variants it has built, their Ipopt instances)
alive across cells (:func:`_context`).  :func:`run_task` is the entry point of every engine
(:mod:`gaitopt.libbuild.engines`).
"""

from __future__ import annotations

import contextlib
import json
import os
import time
from pathlib import Path
from typing import Any, Mapping

import numpy as np

from gaitopt import _core as core
from gaitopt import solve as S
from gaitopt.gaits.metrics import gait_metrics
from gaitopt.gaits.mirror import mirror_gait
from gaitopt.gaits.naturalness import gait_naturalness, naturalness_attrs, robot_targets
from gaitopt.gaits.reader import read_gait
from gaitopt.gaits.writer import write_gait
from gaitopt.libbuild.plan import as_variant
from gaitopt.libbuild.plan import liftable as is_liftable
from gaitopt.libbuild.store import write_json_atomic
from gaitopt.robot.spec import load_robot
from gaitopt.verify import verify_gait

__all__ = ["solve_cell_task", "mirror_cell_task", "run_task", "worker_init", "REFINE_FACTOR", "REFINE_MAX_NODES"]

_THREAD_ENV = ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS")

_CTX: dict[str, Any] = {}


def worker_init() -> None:
    for k in _THREAD_ENV:
        os.environ.setdefault(k, "1")


def _context(robot: str | None, option_values: Mapping[str, Any]):
    """(core, spec, opts, problem) of this process, built once per (robot, options)."""
    key = json.dumps([robot, sorted(option_values.items())], default=str)
    ctx = _CTX.get(key)
    if ctx is None:
        spec = load_robot(robot)
        model = core.RobotModel.from_urdf(str(spec.urdf_path), list(spec.joint_names), spec.armature)
        opts = S.make_options(core, spec, option_values)
        ctx = (core, spec, opts, S.make_problem(core, model, spec, opts))
        _CTX.clear()
        _REFINED.clear()
        _CTX[key] = ctx
    return ctx


#: Refinement of a cell whose converged gait fails verification only by discretisation
#: error (mid-point dynamics): solved again with REFINE_FACTOR x the nodes (at most
#: REFINE_MAX_NODES), from its own trajectories.
REFINE_FACTOR = 1.5
REFINE_MAX_NODES = 40
_REFINED: dict = {}


def _refined_problem(robot: str | None, option_values: Mapping[str, Any], nodes: int):
    """(opts, problem) with `nodes` collocation nodes, kept per worker process."""
    key = json.dumps([robot, sorted(option_values.items()), nodes], default=str)
    if key not in _REFINED:
        core, spec, _, _ = _context(robot, option_values)
        model = core.RobotModel.from_urdf(str(spec.urdf_path), list(spec.joint_names), spec.armature)
        opts = S.make_options(core, spec, {**dict(option_values), "nodes": nodes})
        _REFINED[key] = (opts, S.make_problem(core, model, spec, opts))
    return _REFINED[key]


def _metrics_attrs(gait: Mapping, spec, mu: float) -> dict:
    try:
        m = gait_metrics(gait, spec, mu)
    except Exception:  # a vanished / bad neighbour: fall back
        return {}
    out = {k: float(m[k]) for k in ("step_length", "step_width", "C_et", "C_mt", "peak_friction_use")}
    for g, v in m["peak_torque_ratio"].items():
        out[f"peak_torque_{g}"] = float(v)
    out["peak_torque_ratio"] = float(max(m["peak_torque_ratio"].values()))
    try:
        out.update(
            naturalness_attrs(gait_naturalness(gait, spec=spec), gait.get("vx"), gait.get("vy"), robot_targets(spec))
        )
    except Exception:  # a vanished / bad neighbour: fall back
        pass
    return out


def solve_cell_task(task: Mapping[str, Any]) -> dict:
    """Solve, verify and store one cell (runs in a worker; the GaitProblem is kept alive).

    ``task``: ``robot``, ``options`` (GaitOptions overrides), ``store`` (directory), ``vx``,
    ``vy``, ``name`` (file stem), ``sources``: ordered list of ``[stem, kind]`` (kind
    ``"warm"`` or ``"guess"``) converged neighbours to start from, ``step_time`` (cold guess).
    Writes ``<store>/<name>.h5`` (ok) or ``<name>.failed.json`` and returns a summary dict.
    """
    t_start = time.perf_counter()
    core, spec, opts, problem = _context(task["robot"], task["options"])
    vx, vy = float(task["vx"]), float(task["vy"])
    store = Path(task["store"])
    target_variant = problem.variant_for(vx, vy)
    starts: list[tuple[str, Any, Any, bool]] = []  # (label, warm, guess, direct)
    for stem, _kind in task.get("sources", [])[:1]:
        try:
            prev = read_gait(store / f"{stem}.h5")
        except Exception:  # a vanished / bad neighbour: fall back
            continue
        warm, guess = S.warm_from_gait(core, prev)
        prev_nodes = (prev.get("options") or {}).get("nodes", opts.nodes)
        # a one-step neighbour of the same phase starts a two-domain cell through its lift
        liftable = warm is not None and is_liftable(warm.variant, target_variant)
        if warm is not None and not liftable and (warm.variant != target_variant or int(prev_nodes) != opts.nodes):
            warm = None  # another NLP (variant or a refined neighbour): its trajectories guess
        if liftable and int(prev_nodes) != opts.nodes:
            warm = None
        # a neighbour's trajectories of the same kind (one-step / two-domain) start this variant
        # directly; across kinds the solver's own pre-solve path is used
        same_kind = as_variant(prev.get("variant", "")).domains == target_variant.domains
        starts.append((("warm:" if warm is not None else "guess:") + stem, warm, guess, same_kind))
    starts.append(("cold", None, None, False))
    attempts, reason, res, gait, label = [], "", None, None, "cold"
    refine_nodes = min(REFINE_MAX_NODES, int(np.ceil(REFINE_FACTOR * opts.nodes)))

    def attempt(label, prob, o, guess, warm, direct=False):
        """One solve + verification: (result, verified gait or None, failed check names)."""
        nonlocal reason
        r = prob.solve(vx, vy, guess=guess, warm=warm, standing_q=spec.standing_q, direct=direct)
        attempts.append(
            {"start": label, "status": r.status, "iterations": int(r.iterations), "solve_time": float(r.solve_time)}
        )
        if not r.success:
            reason = f"{r.status}; worst constraint {r.worst_constraint} violated by {r.max_violation:.3g}"
            return r, None, None
        g = S.result_to_gait(r, spec)
        g["options"] = S.options_dict(o)
        failed = verify_gait(g, spec).failed()
        if failed:
            reason = "verify failed: " + ", ".join(failed)
            attempts[-1]["verify"] = reason
            return r, None, failed
        return r, g, []

    for label, warm, guess, direct in starts:
        if guess is None:
            guess = S.guess_for(core, spec, vx, vy, opts.nodes, S.guess_step_time(opts, vx, task.get("step_time"), vy))
        res, gait, failed = attempt(label, problem, opts, guess, warm, direct=direct and warm is None)
        if gait is not None:
            break
        if failed == ["dynamics (mid-points)"] and refine_nodes > opts.nodes:
            # converged, but the discretisation is too coarse for this gait: refine it
            ropts, rproblem = _refined_problem(task["robot"], task["options"], refine_nodes)
            rguess = [core.DomainGuess(d.t, d.q, d.v, d.a) for d in res.domains]
            label = f"refine{refine_nodes}:{label}"
            res, gait, _ = attempt(label, rproblem, ropts, rguess, None, direct=True)
            if gait is not None:
                break
    summary = {
        "name": task["name"],
        "vx": vx,
        "vy": vy,
        "variant": str(target_variant),
        "attempts": attempts,
        "wall": time.perf_counter() - t_start,
        "pid": os.getpid(),
    }
    if gait is None:
        summary.update(
            status="failed",
            reason=reason,
            start=starts[0][0],
            iterations=sum(a["iterations"] for a in attempts),
            solve_time=sum(a["solve_time"] for a in attempts),
        )
        write_json_atomic(store / f"{task['name']}.failed.json", summary)
        return summary
    extra = _metrics_attrs(gait, spec, opts.mu)
    extra.update(
        {
            "start": label,
            "attempts": len(attempts),
            "source": "solved",
            "total_solve_time": float(sum(a["solve_time"] for a in attempts)),
        }
    )
    gait["extra"] = extra
    options = gait.pop("options")
    write_gait(store / f"{task['name']}.h5", gait, spec, options, created_by="gaitopt library")
    summary.update(
        status="ok", reason="", start=label, iterations=int(res.iterations), solve_time=float(res.solve_time)
    )
    return summary


def mirror_cell_task(task: Mapping[str, Any]) -> dict:
    """Mirror a stored (vx, vy) cell into (vx, -vy), verify and store it (see :func:`mirror_gait`)."""
    t_start = time.perf_counter()
    spec = _CTX.get("spec:" + str(task["robot"])) or load_robot(task["robot"])
    _CTX["spec:" + str(task["robot"])] = spec
    store = Path(task["store"])
    src = read_gait(store / f"{task['source']}.h5")
    gait = mirror_gait(src, spec)
    report = verify_gait(gait, spec)
    summary = {
        "name": task["name"],
        "vx": gait["vx"],
        "vy": gait["vy"],
        "variant": str(src.get("variant", "")),
        "start": "mirror:" + task["source"],
        "iterations": 0,
        "solve_time": 0.0,
        "pid": os.getpid(),
    }
    if report.failed():
        summary.update(
            status="failed",
            reason="mirror of " + task["source"] + " fails verify: " + ", ".join(report.failed()),
            wall=time.perf_counter() - t_start,
        )
        write_json_atomic(store / f"{task['name']}.failed.json", summary)
        return summary
    extra = _metrics_attrs(gait, spec, float(gait["options"].get("mu", spec.friction)))
    extra.update(
        {
            "start": "mirror:" + task["source"],
            "source": "mirror",
            "mirror_of": task["source"],
            "attempts": 0,
            "total_solve_time": 0.0,
        }
    )
    gait["extra"] = extra
    options = gait.pop("options")
    write_gait(store / f"{task['name']}.h5", gait, spec, options, created_by="gaitopt library (mirror)")
    summary.update(status="ok", reason="", wall=time.perf_counter() - t_start)
    return summary


def run_task(task: Mapping[str, Any]) -> dict:
    """Dispatch entry point of every engine; never raises (an exception becomes a failed cell)."""
    try:
        return (mirror_cell_task if task["kind"] == "mirror" else solve_cell_task)(task)
    except Exception as exc:
        summary = {
            "name": task["name"],
            "vx": task.get("vx"),
            "vy": task.get("vy"),
            "status": "failed",
            "reason": f"{type(exc).__name__}: {' '.join(str(exc).split())}"[:500],
            "iterations": 0,
            "solve_time": 0.0,
            "start": task["kind"],
            "pid": os.getpid(),
        }
        with contextlib.suppress(Exception):
            write_json_atomic(Path(task["store"]) / f"{task['name']}.failed.json", summary)
        return summary
