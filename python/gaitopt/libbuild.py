"""``gaitopt library``: solve a whole grid of commands into one gait library file.

Design (docs/gait-format.md, section "Library build"):

* **Grid.** ``--vx A:B:STEP`` / ``--vy A:B:STEP`` (inclusive; or a single value, or a comma
  list); the default is the paper's grid, vx -1.0..1.0 and vy -0.4..0.4 in 0.1 m/s steps
  (21 x 9 = 189 commands).
* **Continuation.** Only the vy >= 0 half is solved (the vy < 0 half is the mirror image,
  :func:`mirror_gait`, when the grid holds -vy).  The solved cells form a shortest-path tree
  from the cell nearest (0, 0) (in-place stepping) over the 4-neighbour grid (Dijkstra):
  an edge between cells of the same NLP variant costs 1 (primal-dual warm start, cheap), as
  does an edge from a one-step cell to a two-domain cell of the same phase (the one-step
  gait's lift is a primal-dual point of the two-domain problem); any other edge across
  variants (time <-> state phase) costs :data:`CROSS_VARIANT_COST` (only the neighbour's
  trajectories can serve as the initial guess).  A cell is solved
  once its tree parent has finished; it starts from its best converged neighbour (the tree
  parent, else a same-variant neighbour, else any neighbour's trajectories) or, with none,
  from the cold heuristic guess.  A failed start is retried once from the cold guess.
* **Parallel.** The scheduler (this process) dispatches ready cells to ``--jobs`` workers;
  each worker process keeps its ``GaitProblem`` (all variants it has built, their Ipopt
  instances) alive across cells.  Engines: ``local`` (in this process; ``--jobs 1``),
  ``process`` (``concurrent.futures``, spawn), ``dask`` (``distributed.LocalCluster``, or a
  running scheduler with ``--scheduler ADDR``) and ``ray`` (if importable; untested here).
* **Resumable store.** Every finished cell is written atomically (temp + ``os.replace``,
  :func:`gaitopt.gaitfile.write_gait`) to ``<output>.cells/<name>.h5``; a failed cell to
  ``<name>.failed.json``.  The store's ``manifest.json`` pins the robot hash and the solver
  options; a restart skips every stored cell, removes stray temp files, and a lock file
  keeps two builds off one store.  The library file is assembled from the store at the end,
  atomically (:func:`assemble_library`): mirrored cells by reference to their source cell,
  the solver's primal-dual points optional (``--slim`` leaves them out; the store keeps them).
* **Verified.** A cell is stored as ``ok`` only if :func:`gaitopt.verify.verify_gait`
  passes; otherwise it is recorded as failed with the reason.
"""

from __future__ import annotations

import contextlib
import heapq
import json
import math
import os
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Iterable, Mapping, Sequence

import numpy as np

from gaitopt.atomic import atomic_path

__all__ = ["parse_grid", "GridError", "cell_name", "mirror_gait", "plan_tree", "BuildConfig",
           "build_library", "assemble_library", "solve_cell_task", "mirror_cell_task",
           "CROSS_VARIANT_COST", "DEFAULT_VX", "DEFAULT_VY"]

DEFAULT_VX = "-1.0:1.0:0.1"
DEFAULT_VY = "-0.4:0.4:0.1"
#: Dijkstra weight of a grid edge between different NLP variants (a same-variant edge is 1).
CROSS_VARIANT_COST = 8.0
MANIFEST = "manifest.json"
LOCK = "build.lock"
BUILD_VERSION = 1
_THREAD_ENV = ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS")


class GridError(ValueError):
    """A malformed grid specification (one line)."""


# ---------------------------------------------------------------------- grid
def parse_grid(text: str, what: str = "grid", limit: float = 6.0) -> np.ndarray:
    """Grid values from ``"A:B:STEP"`` (inclusive, ascending), ``"V"`` or ``"V1,V2,..."``.

    Values are rounded to 1e-9 (so 0.1 steps are exact decimals) and ``-0.0`` becomes 0.
    Raises GridError for a bad spec (non-numeric, step <= 0, B < A, B - A not a multiple of
    STEP, |value| > limit, not strictly ascending, more than 1000 values).
    """
    s = str(text).strip()
    try:
        if ":" in s:
            parts = s.split(":")
            if len(parts) != 3:
                raise GridError(f"{what} {text!r}: expected START:STOP:STEP")
            a, b, step = (float(p) for p in parts)
            if not (math.isfinite(a) and math.isfinite(b) and math.isfinite(step)):
                raise GridError(f"{what} {text!r}: non-finite value")
            if step <= 0:
                raise GridError(f"{what} {text!r}: STEP must be > 0")
            if b < a:
                raise GridError(f"{what} {text!r}: STOP < START (the grid would be empty)")
            n = (b - a) / step
            if abs(n - round(n)) > 1e-6:
                raise GridError(f"{what} {text!r}: STOP - START is not a multiple of STEP")
            if round(n) + 1 > 1000:
                raise GridError(f"{what} {text!r}: more than 1000 values")
            values = a + step * np.arange(int(round(n)) + 1)
        else:
            values = np.array([float(p) for p in s.split(",") if p.strip() != ""])
    except ValueError as exc:
        if isinstance(exc, GridError):
            raise
        raise GridError(f"{what} {text!r}: not a number (expected START:STOP:STEP, V or V1,V2,...)") from None
    values = np.round(values, 9) + 0.0
    if values.size == 0:
        raise GridError(f"{what} {text!r}: empty grid")
    if not np.all(np.isfinite(values)) or np.any(np.abs(values) > limit):
        raise GridError(f"{what} {text!r}: values must be finite with |v| <= {limit:g} m/s")
    if np.any(np.diff(values) <= 0):
        raise GridError(f"{what} {text!r}: values must be strictly ascending")
    return values


def _fmt(v: float) -> str:
    s = f"{v:+.4f}".rstrip("0")
    head, _, tail = s.partition(".")
    return f"{head}.{tail:0<2}"


def cell_name(vx: float, vy: float) -> str:
    """Store file stem of a command, e.g. ``vx+0.30_vy+0.10``."""
    return f"vx{_fmt(vx + 0.0)}_vy{_fmt(vy + 0.0)}"


# -------------------------------------------------------------------- mirror
_BASE_SIGN = np.array([1.0, -1.0, 1.0, -1.0, 1.0, -1.0])  # x, y, z, yaw, pitch, roll
_WRENCH_SIGN = np.array([1.0, -1.0, 1.0, -1.0, 1.0, -1.0])  # fx, fy, fz, mx, my, mz


def _mirror_states(spec, X: np.ndarray) -> np.ndarray:
    """Mirror (..., nq) configurations / velocities / accelerations (base y, yaw, roll negated)."""
    X = np.asarray(X, dtype=float)
    out = np.empty_like(X)
    out[..., :6] = X[..., :6] * _BASE_SIGN
    out[..., 6:] = spec.mirror(X[..., 6:])
    return out


def _mirror_domain(spec, dom: Mapping, shift_xy: np.ndarray, stance: str) -> dict:
    t0 = float(np.asarray(dom["t"])[0])
    out: dict[str, Any] = {"t": np.asarray(dom["t"], float) - t0, "stance": stance,
                           "phase_type": dom.get("phase_type", "time"),
                           "phase_min": float(dom.get("phase_min", 0.0)),
                           "phase_max": float(dom.get("phase_max", 1.0))}
    for k in ("q", "v", "a"):
        out[k] = _mirror_states(spec, dom[k])
    out["q"][:, :2] += shift_xy
    out["u"] = spec.mirror(np.asarray(dom["u"], float))
    out["wrench"] = np.asarray(dom["wrench"], float) * _WRENCH_SIGN
    if dom.get("t_mid") is not None:
        out["t_mid"] = np.asarray(dom["t_mid"], float) - t0
        for k in ("q_mid", "v_mid", "a_mid"):
            out[k] = _mirror_states(spec, dom[k])
        out["q_mid"][:, :2] += shift_xy
        out["u_mid"] = spec.mirror(np.asarray(dom["u_mid"], float))
        out["wrench_mid"] = np.asarray(dom["wrench_mid"], float) * _WRENCH_SIGN
    if dom.get("bezier") is not None:
        b = np.asarray(dom["bezier"], float)
        oj = np.asarray(dom.get("output_joints", np.arange(b.shape[0])), dtype=np.int64)
        row = {int(j): r for r, j in enumerate(oj)}
        perm, sign = np.asarray(spec.mirror_perm), np.asarray(spec.mirror_sign)
        new_j = [i for i in range(spec.nu) if int(perm[i]) in row]
        out["output_joints"] = np.array(new_j, dtype=np.int64)
        out["bezier"] = np.array([sign[i] * b[row[int(perm[i])]] for i in new_j]).reshape(len(new_j), -1)
    imp = dom["impact"]
    out["impact"] = {"v_minus": _mirror_states(spec, imp["v_minus"]),
                     "v_plus": _mirror_states(spec, imp["v_plus"]),
                     "impulse": np.asarray(imp["impulse"], float) * _WRENCH_SIGN}
    return out


def mirror_gait(gait: Mapping, spec) -> dict:
    """The gait for (vx, -vy) from the gait for (vx, vy), by the sagittal mirror map.

    The mirrored cycle starts with the right-stance domain again: its domain0 is the mirror
    of the original domain1 (left stance) and its domain1 the mirror of the original domain0,
    translated by the mirrored cycle displacement so that the cycle is continuous; the whole
    cycle is then translated so that the domain0 stance sole starts at x = y = 0.  Positions,
    velocities and accelerations: base y, yaw, roll negated, joints by ``spec.mirror``;
    torques by ``spec.mirror``; sole-LOCAL wrenches and impulses ``(fx, -fy, fz, -mx, my,
    -mz)``; times start at 0 in each domain.  The solver's primal-dual point is not mirrored
    (it is not needed: mirrored cells are never warm-start sources).  Deterministic: the
    library stores a mirrored cell by reference and :func:`gaitopt.gaitfile.read_gait`
    rebuilds it with this function.
    """
    import pinocchio

    from gaitopt.pinmodel import build_model, frame_id

    d0, d1 = gait["domain0"], gait["domain1"]
    disp = np.asarray(d1["q"])[-1, :2] - np.asarray(d0["q"])[0, :2]
    disp_m = disp * np.array([1.0, -1.0])
    new0 = _mirror_domain(spec, d1, np.zeros(2), "right")
    new1 = _mirror_domain(spec, d0, disp_m, "left")
    model, data = build_model(spec)
    pinocchio.framesForwardKinematics(model, data, new0["q"][0])
    anchor = data.oMf[frame_id(model, spec.sole_frames[1])].translation[:2].copy()
    for dom in (new0, new1):
        dom["q"][:, :2] -= anchor
        if "q_mid" in dom:
            dom["q_mid"][:, :2] -= anchor
    out = {k: gait[k] for k in ("period", "objective", "max_violation", "two_domain", "variant",
                                "worst_constraint") if k in gait}
    out.update({"vx": float(gait["vx"]), "vy": -float(gait["vy"]) + 0.0, "status": "ok",
                "valid": True, "reason": "", "iterations": 0, "solve_time": 0.0, "eval_time": 0.0,
                "domain0": new0, "domain1": new1})
    out["period"] = float(sum(d["t"][-1] - d["t"][0] for d in (new0, new1)))
    if "options" in gait:
        out["options"] = dict(gait["options"])
    return out


# ----------------------------------------------------------------- planning
def _neighbours(ix: int, iy: int, nx: int, ny: int) -> Iterable[tuple[int, int]]:
    for dx, dy in ((1, 0), (-1, 0), (0, 1), (0, -1)):
        jx, jy = ix + dx, iy + dy
        if 0 <= jx < nx and 0 <= jy < ny:
            yield jx, jy


def plan_tree(gx: np.ndarray, gy: np.ndarray, solve: set[tuple[int, int]],
              variant: Mapping[tuple[int, int], str], cross_cost: float = CROSS_VARIANT_COST
              ) -> tuple[dict, dict]:
    """Shortest-path continuation tree over the cells to solve.

    Returns (parent, dist): parent[c] is the cell c is warm-started from (None for roots:
    the cell nearest (0, 0) of each connected component), dist[c] its path cost.  Ties are
    broken toward a same-variant parent, then a one-step gait to lift, then toward the
    smaller |v| of the parent.
    """
    nx, ny = len(gx), len(gy)
    parent: dict = {}
    dist: dict = {}
    remaining = set(solve)
    while remaining:
        root = min(remaining, key=lambda c: (gx[c[0]] ** 2 + gy[c[1]] ** 2, abs(gy[c[1]]), c))
        dist[root], parent[root] = 0.0, None
        heap = [(0.0, 0, root)]
        done = set()
        while heap:
            d, _, c = heapq.heappop(heap)
            if c in done:
                continue
            done.add(c)
            for n in _neighbours(*c, nx, ny):
                if n not in solve or n in done:
                    continue
                same = variant[n] == variant[c]
                rank = _edge_rank(variant[c], variant[n])
                nd = d + (1.0 if rank < 2 else cross_cost)
                old = dist.get(n)
                better = old is None or nd < old - 1e-9
                if not better and abs(nd - old) <= 1e-9 and parent[n] is not None:
                    # tie: same variant, then a one-step gait to lift, then a trajectory
                    # guess (at the phase switch (0.2, 0.1) from the lifted (0.2, 0), not
                    # from the time-phase (0.1, 0.1): 353-398 iterations from that guess)
                    better = rank < _edge_rank(variant[parent[n]], variant[n])
                if better:
                    dist[n], parent[n] = nd, c
                    heapq.heappush(heap, (nd, 0 if same else 1, n))
        remaining -= done
    return parent, dist


def _edge_rank(parent_variant: str, child_variant: str) -> int:
    """0: same variant (primal-dual warm start), 1: a one-step parent lifted to a two-domain
    child (primal-dual), 2: another variant (its trajectories as the guess)."""
    if parent_variant == child_variant:
        return 0
    return 1 if _liftable(parent_variant, child_variant) else 2


def _liftable(parent_variant: str, child_variant: str) -> bool:
    """A one-step parent starts a two-domain child of the same phase with a primal-dual
    point (its lift, GaitProblem.two_domain_start): as good an edge as a same-variant one."""
    return (parent_variant.startswith("1d-") and child_variant.startswith("2d-")
            and parent_variant[3:] == child_variant[3:])


# ------------------------------------------------------------------ workers
_CTX: dict[str, Any] = {}


def _worker_init() -> None:
    for k in _THREAD_ENV:
        os.environ.setdefault(k, "1")


def _context(robot: str | None, option_values: Mapping[str, Any]):
    """(core, spec, opts, problem) of this process, built once per (robot, options)."""
    key = json.dumps([robot, sorted(option_values.items())], default=str)
    ctx = _CTX.get(key)
    if ctx is None:
        from gaitopt import _core as core
        from gaitopt import solve as S
        from gaitopt.robot import load_robot

        spec = load_robot(robot)
        model = core.RobotModel.from_urdf(str(spec.urdf_path), list(spec.joint_names), spec.armature)
        opts = S.make_options(core, spec, option_values)
        ctx = (core, spec, opts, core.GaitProblem(model, opts))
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
        from gaitopt import solve as S

        model = core.RobotModel.from_urdf(str(spec.urdf_path), list(spec.joint_names), spec.armature)
        opts = S.make_options(core, spec, {**dict(option_values), "nodes": nodes})
        _REFINED[key] = (opts, core.GaitProblem(model, opts))
    return _REFINED[key]


def _metrics_attrs(gait: Mapping, spec, mu: float) -> dict:
    from gaitopt.solve import gait_metrics

    try:
        m = gait_metrics(gait, spec, mu)
    except Exception:  # noqa: BLE001 - metrics are informative only
        return {}
    out = {k: float(m[k]) for k in ("step_length", "step_width", "C_et", "C_mt", "peak_friction_use")}
    for g, v in m["peak_torque_ratio"].items():
        out[f"peak_torque_{g}"] = float(v)
    out["peak_torque_ratio"] = float(max(m["peak_torque_ratio"].values()))
    return out


def _write_json_atomic(path: Path, obj: Any) -> None:
    with atomic_path(path) as tmp, open(tmp, "w") as f:
        json.dump(obj, f, indent=1, sort_keys=True)


def solve_cell_task(task: Mapping[str, Any]) -> dict:
    """Solve, verify and store one cell (runs in a worker; the GaitProblem is kept alive).

    ``task``: ``robot``, ``options`` (GaitOptions overrides), ``store`` (directory), ``vx``,
    ``vy``, ``name`` (file stem), ``sources``: ordered list of ``[stem, kind]`` (kind
    ``"warm"`` or ``"guess"``) converged neighbours to start from, ``step_time`` (cold guess).
    Writes ``<store>/<name>.h5`` (ok) or ``<name>.failed.json`` and returns a summary dict.
    """
    from gaitopt import solve as S
    from gaitopt.gaitfile import write_gait, read_gait
    from gaitopt.verify import verify_gait

    t_start = time.perf_counter()
    core, spec, opts, problem = _context(task["robot"], task["options"])
    vx, vy = float(task["vx"]), float(task["vy"])
    store = Path(task["store"])
    target_variant = problem.variant_for(vx, vy)
    starts: list[tuple[str, Any, Any, bool]] = []  # (label, warm, guess, direct)
    for stem, kind in task.get("sources", [])[:1]:
        try:
            prev = read_gait(store / f"{stem}.h5")
        except Exception:  # noqa: BLE001 - a vanished / bad neighbour: fall back
            continue
        warm, guess = S.warm_from_gait(core, prev)
        prev_nodes = (prev.get("options") or {}).get("nodes", opts.nodes)
        # a one-step neighbour of the same phase starts a two-domain cell through its lift
        liftable = warm is not None and _liftable(warm.variant, target_variant)
        if warm is not None and not liftable and (warm.variant != target_variant
                                                  or int(prev_nodes) != opts.nodes):
            warm = None  # another NLP (variant or a refined neighbour): its trajectories guess
        if liftable and int(prev_nodes) != opts.nodes:
            warm = None
        # a neighbour's trajectories of the same kind (one-step / two-domain) start this variant
        # directly; across kinds the solver's own pre-solve path is used
        same_kind = str(prev.get("variant", ""))[:2] == target_variant[:2]
        starts.append((("warm:" if warm is not None else "guess:") + stem, warm, guess, same_kind))
    starts.append(("cold", None, None, False))
    attempts, reason, res, gait, label = [], "", None, None, "cold"
    refine_nodes = min(REFINE_MAX_NODES, int(np.ceil(REFINE_FACTOR * opts.nodes)))

    def attempt(label, prob, o, guess, warm, direct=False):
        """One solve + verification: (result, verified gait or None, failed check names)."""
        nonlocal reason
        r = prob.solve(vx, vy, guess=guess, warm=warm, standing_q=spec.standing_q, direct=direct)
        attempts.append({"start": label, "status": r.status, "iterations": int(r.iterations),
                         "solve_time": float(r.solve_time)})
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
            guess = S.guess_for(core, spec, vx, vy, opts.nodes, float(task.get("step_time", 0.45)))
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
    summary = {"name": task["name"], "vx": vx, "vy": vy, "variant": target_variant,
               "attempts": attempts, "wall": time.perf_counter() - t_start, "pid": os.getpid()}
    if gait is None:
        summary.update(status="failed", reason=reason, start=starts[0][0],
                       iterations=sum(a["iterations"] for a in attempts),
                       solve_time=sum(a["solve_time"] for a in attempts))
        _write_json_atomic(store / f"{task['name']}.failed.json", summary)
        return summary
    extra = _metrics_attrs(gait, spec, opts.mu)
    extra.update({"start": label, "attempts": len(attempts), "source": "solved",
                  "total_solve_time": float(sum(a["solve_time"] for a in attempts))})
    gait["extra"] = extra
    options = gait.pop("options")
    write_gait(store / f"{task['name']}.h5", gait, spec, options, created_by="gaitopt library")
    summary.update(status="ok", reason="", start=label, iterations=int(res.iterations),
                   solve_time=float(res.solve_time))
    return summary


def mirror_cell_task(task: Mapping[str, Any]) -> dict:
    """Mirror a stored (vx, vy) cell into (vx, -vy), verify and store it (see :func:`mirror_gait`)."""
    from gaitopt.gaitfile import read_gait, write_gait
    from gaitopt.robot import load_robot
    from gaitopt.verify import verify_gait

    t_start = time.perf_counter()
    spec = _CTX.get("spec:" + str(task["robot"])) or load_robot(task["robot"])
    _CTX["spec:" + str(task["robot"])] = spec
    store = Path(task["store"])
    src = read_gait(store / f"{task['source']}.h5")
    gait = mirror_gait(src, spec)
    report = verify_gait(gait, spec)
    summary = {"name": task["name"], "vx": gait["vx"], "vy": gait["vy"], "variant": src.get("variant", ""),
               "start": "mirror:" + task["source"], "iterations": 0, "solve_time": 0.0,
               "pid": os.getpid()}
    if report.failed():
        summary.update(status="failed", reason="mirror of " + task["source"] + " fails verify: "
                       + ", ".join(report.failed()), wall=time.perf_counter() - t_start)
        _write_json_atomic(store / f"{task['name']}.failed.json", summary)
        return summary
    extra = _metrics_attrs(gait, spec, float(gait["options"].get("mu", spec.friction)))
    extra.update({"start": "mirror:" + task["source"], "source": "mirror", "mirror_of": task["source"],
                  "attempts": 0, "total_solve_time": 0.0})
    gait["extra"] = extra
    options = gait.pop("options")
    write_gait(store / f"{task['name']}.h5", gait, spec, options, created_by="gaitopt library (mirror)")
    summary.update(status="ok", reason="", wall=time.perf_counter() - t_start)
    return summary


def _run_task(task: Mapping[str, Any]) -> dict:
    """Dispatch entry point of every engine; never raises (an exception becomes a failed cell)."""
    try:
        return (mirror_cell_task if task["kind"] == "mirror" else solve_cell_task)(task)
    except Exception as exc:  # noqa: BLE001
        summary = {"name": task["name"], "vx": task.get("vx"), "vy": task.get("vy"), "status": "failed",
                   "reason": f"{type(exc).__name__}: {' '.join(str(exc).split())}"[:500],
                   "iterations": 0, "solve_time": 0.0, "start": task["kind"], "pid": os.getpid()}
        with contextlib.suppress(Exception):
            _write_json_atomic(Path(task["store"]) / f"{task['name']}.failed.json", summary)
        return summary


# ------------------------------------------------------------------ engines
class _LocalEngine:
    """Runs tasks in this process, one at a time (``--jobs 1``)."""

    slots = 1

    def __init__(self):
        self._done: list = []

    def submit(self, task):
        token = object()
        self._done.append((token, _run_task(task)))
        return token

    def wait(self, tokens):
        token, result = self._done.pop(0)
        return [(token, result)]

    def close(self, cancel=False):
        pass


class _ProcessEngine:
    def __init__(self, jobs: int):
        import concurrent.futures as cf
        import multiprocessing as mp

        self._cf = cf
        self.slots = jobs
        self._pool = cf.ProcessPoolExecutor(jobs, mp_context=mp.get_context("spawn"),
                                            initializer=_worker_init)

    def submit(self, task):
        return self._pool.submit(_run_task, dict(task))

    def wait(self, tokens):
        done, _ = self._cf.wait(list(tokens), return_when=self._cf.FIRST_COMPLETED)
        return [(f, f.result()) for f in done]

    def close(self, cancel=False):
        self._pool.shutdown(wait=not cancel, cancel_futures=cancel)


class _DaskEngine:
    def __init__(self, jobs: int, scheduler: str | None):
        import distributed

        self._d = distributed
        if scheduler:
            self._cluster = None
            self._client = distributed.Client(scheduler)
            self.slots = max(1, sum(w.get("nthreads", 1) for w in
                                    self._client.scheduler_info()["workers"].values()))
        else:
            self._cluster = distributed.LocalCluster(n_workers=jobs, threads_per_worker=1, processes=True,
                                                     dashboard_address=None, silence_logs=40)
            self._client = distributed.Client(self._cluster)
            self.slots = jobs
        self._client.run(_worker_init)

    def submit(self, task):
        return self._client.submit(_run_task, dict(task), pure=False)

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
        import ray

        self._ray = ray
        ray.init(address=scheduler, num_cpus=None if scheduler else jobs, ignore_reinit_error=True)
        self._fn = ray.remote(num_cpus=1)(_run_task)
        self.slots = jobs

    def submit(self, task):
        return self._fn.remote(dict(task))

    def wait(self, tokens):
        done, _ = self._ray.wait(list(tokens), num_returns=1)
        return [(r, self._ray.get(r)) for r in done]

    def close(self, cancel=False):
        self._ray.shutdown()


def available_engines() -> list[str]:
    import importlib.util

    out = ["local", "process"]
    if importlib.util.find_spec("distributed") is not None:
        out.append("dask")
    if importlib.util.find_spec("ray") is not None:
        out.append("ray")
    return out


def _make_engine(name: str, jobs: int, scheduler: str | None):
    if name == "local":
        return _LocalEngine()
    if name == "process":
        return _ProcessEngine(jobs)
    if name == "dask":
        return _DaskEngine(jobs, scheduler)
    if name == "ray":
        return _RayEngine(jobs, scheduler)
    raise ValueError(f"unknown engine {name!r}")


# -------------------------------------------------------------------- build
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
    step_time: float = 0.45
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


class BuildError(ValueError):
    """Unusable build setup (options differ from the store's, store locked, ...); one line."""


def store_dir(output: str | os.PathLike) -> Path:
    return Path(os.fspath(output) + ".cells")


@contextlib.contextmanager
def _locked(store: Path):
    import fcntl

    fh = open(store / LOCK, "w")
    try:
        try:
            fcntl.flock(fh, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            raise BuildError(f"another build is using the cell store {store}") from None
        fh.write(f"{os.getpid()}\n")
        fh.flush()
        yield
    finally:
        fh.close()


def _manifest(cfg: BuildConfig, spec, opts_dict: Mapping) -> dict:
    return {"format": "gaitopt-library-cells", "version": BUILD_VERSION, "robot_name": spec.name,
            "robot_hash": spec.model_hash, "options": {k: opts_dict[k] for k in sorted(opts_dict)},
            "step_time": cfg.step_time, "num_samples": cfg.num_samples}


def _prepare_store(cfg: BuildConfig, spec, opts_dict: Mapping) -> Path:
    store = store_dir(cfg.output)
    out_dir = store.parent
    if not out_dir.is_dir():
        raise BuildError(f"output directory {out_dir} does not exist")
    store.mkdir(exist_ok=True)
    want = json.loads(json.dumps(_manifest(cfg, spec, opts_dict), default=str))
    mpath = store / MANIFEST
    if mpath.exists():
        try:
            have = json.loads(mpath.read_text())
        except (OSError, ValueError):
            raise BuildError(f"{mpath} is unreadable; remove the cell store {store} to start afresh") from None
        if have != want:
            diff = sorted(k for k in set(have.get("options", {})) | set(want["options"])
                          if have.get("options", {}).get(k) != want["options"].get(k))
            what = ("for another robot model" if have.get("robot_hash") != want["robot_hash"]
                    else f"with other solver options ({', '.join(diff)} differ)" if diff
                    else "with other build settings")
            raise BuildError(f"the cell store {store} was made {what}; "
                             "use another --output or remove the store")
    else:
        _write_json_atomic(mpath, want)
    return store


def _clean_temps(store: Path) -> int:
    n = 0
    for p in store.iterdir():
        if p.name.endswith(".tmp") or ".tmp." in p.name:
            with contextlib.suppress(OSError):
                p.unlink()
                n += 1
    return n


def _valid_cell_file(path: Path) -> bool:
    import h5py

    try:
        with h5py.File(path, "r") as f:
            return bool(f["cells/0_0"].attrs.get("valid", False)) and "reference/q" in f
    except Exception:  # noqa: BLE001
        return False


def build_library(cfg: BuildConfig, log=print) -> BuildResult:
    """Solve (or resume) the grid of ``cfg`` into the store and assemble ``cfg.output``."""
    from gaitopt import _core as core
    from gaitopt import solve as S
    from gaitopt.robot import load_robot

    t_start = time.perf_counter()
    spec = load_robot(cfg.robot)
    model = core.RobotModel.from_urdf(str(spec.urdf_path), list(spec.joint_names), spec.armature)
    opts = S.make_options(core, spec, cfg.options)
    opts_dict = S.options_dict(opts)
    probe = core.GaitProblem(model, opts)  # variant names (and the kernels' compile, below)
    gx, gy = np.asarray(cfg.grid_vx, float), np.asarray(cfg.grid_vy, float)
    nx, ny = len(gx), len(gy)
    cells = [(ix, iy) for ix in range(nx) for iy in range(ny)]
    name = {c: cell_name(gx[c[0]], gy[c[1]]) for c in cells}
    variant = {c: probe.variant_for(gx[c[0]], gy[c[1]]) for c in cells}
    # which cells are mirrored: vy < 0 with +|vy| in the grid
    mirror_of: dict = {}
    if cfg.mirror:
        for ix, iy in cells:
            if gy[iy] < 0:
                j = np.flatnonzero(np.abs(gy + gy[iy]) < 1e-9)
                if j.size:
                    mirror_of[(ix, iy)] = (ix, int(j[0]))
    to_solve_all = {c for c in cells if c not in mirror_of}
    parent, dist = plan_tree(gx, gy, to_solve_all, variant)

    store = _prepare_store(cfg, spec, opts_dict)
    jobs = max(1, int(cfg.jobs))
    engine_name = cfg.engine if cfg.engine != "auto" else ("local" if jobs == 1 else "process")
    with _locked(store):
        n_tmp = _clean_temps(store)
        state: dict = {}  # cell -> "ok" / "failed"
        for c in cells:
            f = store / f"{name[c]}.h5"
            if f.exists() and _valid_cell_file(f):
                state[c] = "ok"
            elif (store / f"{name[c]}.failed.json").exists() and not cfg.retry_failed:
                state[c] = "failed"
            elif f.exists():  # unreadable (should not happen: writes are atomic)
                f.unlink()
        skipped = len(state)
        if cfg.retry_failed:
            for c in cells:
                with contextlib.suppress(OSError):
                    (store / f"{name[c]}.failed.json").unlink()
        pending_solve = {c for c in to_solve_all if c not in state}
        pending_mirror = {c for c in mirror_of if c not in state}
        total = len(pending_solve) + len(pending_mirror)
        log(f"library    {nx} x {ny} = {nx * ny} commands ({len(to_solve_all)} solved, {len(mirror_of)} mirrored)"
            f"; store {store}: {skipped} cells done{f', {n_tmp} stray temp files removed' if n_tmp else ''}"
            f"; to do: {len(pending_solve)} solves, {len(pending_mirror)} mirrors; engine {engine_name}, "
            f"jobs {jobs}")
        if opts.derivatives == "compiled" and pending_solve:
            # Once here, not in every worker (they find the kernels in the cache).
            t0 = time.perf_counter()
            reps = {}
            for c in sorted(pending_solve):
                reps.setdefault(variant[c], c)
            try:
                n = sum(probe.compile_kernels(float(gx[c[0]]), float(gy[c[1]]),
                                              progress=lambda line: log(f"kernels    {line}"))
                        for c in reps.values())
            except core.ModelError as e:
                raise BuildError(str(e)) from e
            log(f"kernels    {n} node functions compiled in {time.perf_counter() - t0:.0f} s"
                if n else "kernels    compiled derivative kernels found in the cache")
        base_task = {"robot": None if cfg.robot is None else str(cfg.robot),
                     "options": {k: v for k, v in cfg.options.items() if v is not None},
                     "store": str(store), "step_time": cfg.step_time}
        summaries: list = []
        solved, mirrored, failed = [], [], []
        bar = _progress(total, cfg.progress)
        engine = _make_engine(engine_name, jobs, cfg.scheduler) if total else None
        in_flight: dict = {}
        try:
            while pending_solve or pending_mirror or in_flight:
                slots = getattr(engine, "slots", jobs)
                ready_m = sorted(c for c in pending_mirror if state.get(mirror_of[c]) is not None)
                for c in ready_m:  # a failed source: the mirror fails too (no extra solve)
                    if state[mirror_of[c]] == "failed":
                        pending_mirror.discard(c)
                        state[c] = "failed"
                        s = {"name": name[c], "vx": gx[c[0]], "vy": gy[c[1]], "status": "failed",
                             "reason": f"mirror source {name[mirror_of[c]]} failed", "start": "mirror",
                             "iterations": 0, "solve_time": 0.0}
                        _write_json_atomic(store / f"{name[c]}.failed.json", s)
                        failed.append(name[c])
                        summaries.append(s)
                        bar.update(s)
                ready_m = [c for c in ready_m if c in pending_mirror]
                ready_s = sorted((c for c in pending_solve
                                  if parent[c] is None or state.get(parent[c]) is not None),
                                 key=lambda c: (dist[c], abs(gx[c[0]]) + abs(gy[c[1]]), c))
                for c in ready_m + ready_s:
                    if len(in_flight) >= slots:
                        break
                    if c in pending_mirror:
                        task = {**base_task, "kind": "mirror", "name": name[c], "vx": gx[c[0]],
                                "vy": gy[c[1]], "source": name[mirror_of[c]]}
                        pending_mirror.discard(c)
                    else:
                        task = {**base_task, "kind": "solve", "name": name[c], "vx": float(gx[c[0]]),
                                "vy": float(gy[c[1]]), "sources": _sources(c, parent, state, variant, name,
                                                                            nx, ny, to_solve_all)}
                        pending_solve.discard(c)
                    in_flight[engine.submit(task)] = c
                if not in_flight:
                    break  # nothing runnable (cannot happen: roots are always ready)
                for token, summary in engine.wait(in_flight.keys()):
                    c = in_flight.pop(token)
                    ok = summary.get("status") == "ok"
                    state[c] = "ok" if ok else "failed"
                    (mirrored if c in mirror_of else solved).append(name[c])
                    if not ok:
                        failed.append(name[c])
                    summaries.append(summary)
                    bar.update(summary)
        except BaseException:
            if engine is not None:
                engine.close(cancel=True)
                engine = None
            raise
        finally:
            bar.close()
            if engine is not None:
                engine.close()
        status = {}
        for c in cells:
            if state.get(c) == "ok":
                status[c] = "mirror" if c in mirror_of else "ok"
            elif state.get(c) == "failed":
                status[c] = "failed"
        assemble_library(cfg.output, store, gx, gy, spec,
                         extra_attrs={"build_options": json.dumps(opts_dict, sort_keys=True, default=str),
                                      "build_engine": engine_name, "build_jobs": jobs},
                         solver_points=cfg.solver_points)
    return BuildResult(output=str(cfg.output), store=str(store), status=status, solved=solved,
                       mirrored=mirrored, failed=failed, skipped=skipped,
                       wall=time.perf_counter() - t_start, summaries=summaries)


def _sources(c, parent, state, variant, name, nx, ny, solve_set) -> list:
    """Converged neighbours of c to start from, best first: the tree parent, same-variant
    neighbours, then any neighbour (its trajectories as the guess)."""
    cands = []
    p = parent.get(c)
    if p is not None and state.get(p) == "ok":
        cands.append(p)
    nbrs = [n for n in _neighbours(*c, nx, ny) if n in solve_set and state.get(n) == "ok" and n != p]
    nbrs.sort(key=lambda n: (variant[n] != variant[c], n))
    cands += nbrs
    return [[name[n], "warm" if variant[n] == variant[c] or _liftable(variant[n], variant[c])
             else "guess"] for n in cands]


class _Progress:
    def __init__(self, total: int, mode: bool | None):
        self.total, self.n, self.ok = total, 0, 0
        self._bar = None
        tty = sys.stderr.isatty()
        self._lines = (mode is None and not tty) or mode is False
        if total and ((mode is None and tty) or mode is True):
            try:
                from tqdm import tqdm

                self._bar = tqdm(total=total, unit="cell", file=sys.stderr, dynamic_ncols=True)
            except ImportError:  # pragma: no cover
                self._lines = True

    def update(self, s: Mapping) -> None:
        self.n += 1
        self.ok += s.get("status") == "ok"
        line = (f"[{self.n}/{self.total}] {s['name']} {s.get('status'):<6} {str(s.get('start', '')):<28} "
                f"it {s.get('iterations', 0):>4} {s.get('solve_time', 0.0):6.1f} s"
                + (f"  ({s.get('reason')})" if s.get("status") != "ok" else ""))
        if self._bar is not None:
            self._bar.set_postfix(ok=self.ok, failed=self.n - self.ok, refresh=False)
            self._bar.update(1)
        elif self._lines:
            print(line, flush=True)

    def close(self) -> None:
        if self._bar is not None:
            self._bar.close()


def _progress(total: int, mode: bool | None) -> _Progress:
    return _Progress(total, mode)


# ----------------------------------------------------------------- assembly
#: Datasets of a cell's ``solver`` group (the primal-dual point) that ``--slim`` leaves out.
SOLVER_POINTS = ("x", "lam_g", "lam_x")
#: Datasets larger than this (bytes) are gzip-compressed (chunked); smaller ones contiguous.
COMPRESS_MIN_BYTES = 4096


def _libver():
    """HDF5 format bounds (h5py ``libver``) of the library file: the newest object formats up to
    HDF5 1.14 (v2 object headers, compact groups: much less per-dataset overhead than the
    default "earliest").  Not HDF5 2.0's "latest": its datatype messages (e.g. of bool
    attributes) cannot be read by HDF5 1.x, i.e. by h5py wheels older than 3.16."""
    import h5py

    return ("v110", "v114") if h5py.version.hdf5_version_tuple[:2] >= (1, 14) else "latest"


def _copy_compressed(src, dst, exclude: Iterable[str] = (), _prefix: str = "") -> None:
    """Recursively copy an h5py group (attributes too), gzip-compressing datasets larger than
    :data:`COMPRESS_MIN_BYTES`; the others are contiguous and uncompressed (a chunked, filtered
    dataset costs several KB of B-tree and header: most cell datasets are tiny).  ``exclude``:
    dataset paths relative to ``src`` (e.g. ``"solver/x"``) not to copy."""
    import h5py

    exclude = set(exclude)
    for k, v in src.attrs.items():
        dst.attrs[k] = v
    for key, item in src.items():
        rel = _prefix + key
        if isinstance(item, h5py.Group):
            _copy_compressed(item, dst.create_group(key), exclude, rel + "/")
        elif rel not in exclude:
            data = item[()]
            kw = {}
            if getattr(data, "nbytes", 0) > COMPRESS_MIN_BYTES and data.dtype.kind in "fiub":
                kw = {"compression": "gzip", "compression_opts": 4, "shuffle": True}
            ds = dst.create_dataset(key, data=data, **kw)
            for a, av in item.attrs.items():
                ds.attrs[a] = av


def _same_arrays(a: Mapping, b: Mapping, keys: Iterable[str]) -> bool:
    for k in keys:
        x, y = a.get(k), b.get(k)
        if (x is None) != (y is None):
            return False
        if x is None:
            continue
        x, y = np.asarray(x), np.asarray(y)
        if x.shape != y.shape or not np.allclose(x, y, rtol=1e-12, atol=1e-12):
            return False
    return True


def _is_mirror_of(mirrored: Mapping, source: Mapping, spec) -> bool:
    """True if ``mirrored`` (a stored cell) is :func:`mirror_gait` of ``source`` with ``spec``
    (so that the library may store it by reference; a stale mirror is copied in full)."""
    from gaitopt.gaitfile import DOMAINS, MID_FIELDS, NODE_FIELDS

    try:
        expect = mirror_gait(source, spec)
    except Exception:  # noqa: BLE001 - not mirrorable: keep the full copy
        return False
    if dict(expect.get("options") or {}) != dict(mirrored.get("options") or {}):
        return False
    for d in DOMAINS:
        e, m = expect[d], mirrored[d]
        if set(k for k in e if k != "impact") != set(k for k in m if k != "impact"):
            return False
        if any(str(e[k]) != str(m[k]) for k in ("stance", "phase_type")):
            return False
        if not _same_arrays(e, m, ("t",) + NODE_FIELDS + MID_FIELDS
                            + ("bezier", "output_joints", "phase_min", "phase_max")):
            return False
        if set(e["impact"]) != set(m["impact"]) or not _same_arrays(e["impact"], m["impact"], e["impact"]):
            return False
    return True


def _mirror_source_cell(store: Path, stem: str, cell_of: Mapping[str, str], spec) -> str | None:
    """Library group name of the source of the mirrored store cell ``stem``, if the library can
    store it by reference (source in the grid and stored, trajectories exactly its mirror)."""
    from gaitopt.gaitfile import GaitFileError, read_gait

    try:
        mirrored = read_gait(store / f"{stem}.h5")
        src_stem = str(mirrored.get("mirror_of", ""))
        if (mirrored.get("source") != "mirror" or src_stem not in cell_of
                or mirrored["attrs"].get("robot_hash") != spec.model_hash):
            return None
        source = read_gait(store / f"{src_stem}.h5")
    except GaitFileError:
        return None
    if source.get("source") == "mirror" or source["attrs"].get("robot_hash") != spec.model_hash:
        return None
    return cell_of[src_stem] if _is_mirror_of(mirrored, source, spec) else None


def assemble_library(output: str | os.PathLike, store: str | os.PathLike, gx: Sequence[float],
                     gy: Sequence[float], spec, *, extra_attrs: Mapping[str, Any] | None = None,
                     solver_points: bool = True) -> dict:
    """Write the library file from the cell store, atomically (temp + ``os.replace``).

    Per grid cell: an ok cell's whole group (attributes, both domains with impacts, options,
    solver record) from its store file, its dense reference row; a mirrored cell whose
    trajectories are exactly :func:`mirror_gait` of its source cell is stored by reference:
    its attributes plus ``mirror_of_cell = "<ix>_<iy>"`` (the source's group), no domain /
    options / solver groups (:func:`gaitopt.gaitfile.read_gait` rebuilds it); a failed cell:
    a group with ``status = "failed"``, ``valid = False``, the ``reason`` and the solver
    statistics; a cell absent from the store is recorded as failed (``reason = "not
    solved"``).  ``solver_points=False`` (``--slim``): the ``solver`` groups keep their
    attributes but not the primal-dual point (:data:`SOLVER_POINTS`; the store keeps it).
    Dense references are float32, gzip-compressed, chunked per cell; other datasets are
    compressed only above :data:`COMPRESS_MIN_BYTES`.  Returns coverage counts.
    """
    import h5py

    from gaitopt.library import FORMAT_NAME, FORMAT_VERSION, REFERENCE_FIELDS

    store = Path(store)
    gx, gy = np.asarray(gx, float), np.asarray(gy, float)
    nx, ny, n = len(gx), len(gy), spec.nu
    ref: dict[str, np.ndarray] | None = None
    phase = None
    counts = {"ok": 0, "mirror": 0, "failed": 0}
    cell_of = {cell_name(gx[ix], gy[iy]): f"{ix}_{iy}" for ix in range(nx) for iy in range(ny)}
    exclude = () if solver_points else tuple(f"solver/{k}" for k in SOLVER_POINTS)
    output = os.fspath(output)
    with atomic_path(output) as tmp:
        with h5py.File(tmp, "w", libver=_libver()) as f:
            f.attrs["format"] = FORMAT_NAME
            f.attrs["version"] = FORMAT_VERSION
            f.attrs["robot_name"] = spec.name
            f.attrs["robot_hash"] = spec.model_hash
            f.attrs["created_by"] = "gaitopt library"
            f.attrs["configuration"] = ("q = [x, y, z, yaw, pitch, roll, joints]; "
                                        "v = dq/dt (base linear in world)")
            f.attrs["solver_points"] = bool(solver_points)
            for k, v in (extra_attrs or {}).items():
                f.attrs[k] = v
            f.create_dataset("joint_names", data=np.array(list(spec.joint_names), dtype=h5py.string_dtype()))
            f.create_dataset("grid/vx", data=gx)
            f.create_dataset("grid/vy", data=gy)
            cells_g = f.create_group("cells")
            valid = np.zeros((nx, ny), bool)
            freq = np.full((nx, ny), np.nan)
            for ix in range(nx):
                for iy in range(ny):
                    stem = cell_name(gx[ix], gy[iy])
                    cf = store / f"{stem}.h5"
                    gname = f"{ix}_{iy}"
                    if cf.exists():
                        with h5py.File(cf, "r") as src:
                            g = cells_g.create_group(gname)
                            cell = src["cells/0_0"]
                            source_cell = (_mirror_source_cell(store, stem, cell_of, spec)
                                           if _attr(cell, "source") == "mirror" else None)
                            if source_cell is not None:
                                for k, v in cell.attrs.items():
                                    g.attrs[k] = v
                                g.attrs["mirror_of_cell"] = source_cell
                            else:
                                _copy_compressed(cell, g, exclude)
                            r = src["reference"]
                            if ref is None:
                                phase = r["phase"][()]
                                ref = {k: np.full((nx, ny, len(phase)) + r[k].shape[3:], np.nan, np.float32)
                                       for k in REFERENCE_FIELDS}
                            if r["phase"].shape != phase.shape:
                                raise ValueError(f"{cf}: {r['phase'].shape[0]} phase samples, expected {phase.shape[0]}")
                            for k in REFERENCE_FIELDS:
                                ref[k][ix, iy] = r[k][0, 0]
                            freq[ix, iy] = float(r["frequency"][0, 0])
                            valid[ix, iy] = bool(r["valid"][0, 0])
                        counts["mirror" if _attr(g, "source") == "mirror" else "ok"] += 1
                        continue
                    g = cells_g.create_group(gname)
                    info = {"reason": "not solved", "iterations": 0, "solve_time": 0.0}
                    ff = store / f"{stem}.failed.json"
                    if ff.exists():
                        with contextlib.suppress(OSError, ValueError):
                            info.update(json.loads(ff.read_text()))
                    g.attrs["vx"], g.attrs["vy"] = float(gx[ix]), float(gy[iy])
                    g.attrs["status"] = "failed"
                    g.attrs["valid"] = False
                    g.attrs["reason"] = str(info.get("reason", ""))
                    g.attrs["iterations"] = int(info.get("iterations") or 0)
                    g.attrs["solve_time"] = float(info.get("solve_time") or 0.0)
                    g.attrs["start"] = str(info.get("start", ""))
                    if info.get("attempts"):
                        g.attrs["attempts_json"] = json.dumps(info["attempts"])
                    counts["failed"] += 1
            if ref is None:
                phase = np.arange(100) / 100
                ref = {k: np.full((nx, ny, 100) + tuple(n if t is None else t for t in tr), np.nan, np.float32)
                       for k, tr in REFERENCE_FIELDS.items()}
            r = f.create_group("reference")
            r.create_dataset("phase", data=np.asarray(phase, np.float32))
            for k in REFERENCE_FIELDS:
                r.create_dataset(k, data=ref[k], chunks=(1, 1) + ref[k].shape[2:], compression="gzip",
                                 compression_opts=4, shuffle=True)
            r.create_dataset("frequency", data=freq.astype(np.float32))
            r.create_dataset("valid", data=valid)
            f.attrs["coverage"] = f"{int(valid.sum())}/{nx * ny}"
    return counts


def _attr(g, key: str, default: Any = "") -> Any:
    v = g.attrs.get(key, default)
    return v.decode() if isinstance(v, bytes) else v


# ------------------------------------------------------------------ reports
def coverage_table(gx: Sequence[float], gy: Sequence[float], status: Mapping) -> str:
    """Text grid: rows vy (descending), columns vx; ``#`` solved, ``m`` mirrored, ``x`` failed."""
    sym = {"ok": "#", "mirror": "m", "failed": "x"}
    head = "vy \\ vx " + "".join(f"{v:>6.2f}" for v in gx)
    lines = [head]
    for iy in reversed(range(len(gy))):
        lines.append(f"{gy[iy]:>+7.2f} " + "".join(f"{sym.get(status.get((ix, iy)), '.'):>6}"
                                                  for ix in range(len(gx))))
    n = len(gx) * len(gy)
    ok = sum(1 for s in status.values() if s == "ok")
    mi = sum(1 for s in status.values() if s == "mirror")
    fa = sum(1 for s in status.values() if s == "failed")
    lines.append(f"coverage {ok + mi}/{n} ({100.0 * (ok + mi) / n:.0f}%): {ok} solved, {mi} mirrored, "
                 f"{fa} failed, {n - ok - mi - fa} not attempted   (# solved, m mirrored, x failed)")
    return "\n".join(lines)
