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
"""

from __future__ import annotations

import argparse
import contextlib
import csv
import io
import itertools
import math
import os
import re
import shlex
import signal
import sys
import threading
from dataclasses import dataclass, field

from gaitopt.atomic import atomic_path
from gaitopt.cliargs import Parser, add_jobs, add_out
from rl.rundir import RunDir, RunFolderError
from rl.sweep_jobs import LOG, STOP_GRACE_S, Job, device_env, run_job, run_jobs  # noqa: F401 (re-exported)

PROG = "python -m rl.sweep"
SUMMARY = "summary.csv"
#: rl.train options the sweep sets itself (not allowed after ``--``)
OWNED = ("--preset", "--out", "-o", "--seed", "--iterations", "--resume")


class SweepError(ValueError):
    """Bad sweep input (one-line message for the CLI, exit status 2)."""


class _Stop(KeyboardInterrupt):
    """SIGTERM of the sweep process (handled like Ctrl-C)."""


# ---------------------------------------------------------------------------------------- grid


@dataclass(frozen=True)
class Point:
    """One grid point: a seed and the swept reward weights (term, value) in command-line order."""

    seed: int
    weights: tuple[tuple[str, float], ...] = ()

    @property
    def name(self) -> str:
        """Deterministic run name, e.g. ``seed1_imitation_joints=2.5``."""
        return "_".join([f"seed{self.seed}", *(f"{t}={format_value(v)}" for t, v in self.weights)])


def format_value(v: float) -> str:
    """Shortest exact spelling of a weight: 3.0 -> "3", 2.5 -> "2.5", 1e-05 -> "1e-05"."""
    s = repr(float(v))
    return s[:-2] if s.endswith(".0") else s


def parse_weight_spec(spec: str) -> tuple[str, tuple[float, ...]]:
    """``"imitation_joints=1,2.5"`` -> ("imitation_joints", (1.0, 2.5)); SweepError if malformed
    or not a reward term (rl.train.parse_weights / rl.config.check_terms)."""
    from rl.train import parse_weights

    term, sep, values = spec.partition("=")
    items = [v.strip() for v in values.split(",")]
    if not sep or not term.strip() or not all(items):
        raise SweepError(f"--weight {spec!r}: expected TERM=V1,V2,...")
    out: list[float] = []
    for v in items:
        try:
            w = parse_weights([f"{term.strip()}={v}"])
        except ValueError as exc:
            msg = str(exc)
            raise SweepError(
                f"--weight {spec!r}: expected TERM=V1,V2,... (numbers)" if "expected TERM=NUMBER" in msg else msg
            ) from None
        value = next(iter(w.values()))
        if not math.isfinite(value):
            raise SweepError(f"--weight {spec!r}: {v} is not a finite number")
        out.append(value)
    return term.strip(), tuple(dict.fromkeys(out))


def expand_grid(seeds, weight_specs) -> list[Point]:
    """All (seed, weights) combinations: seeds outermost, then the terms in the order given;
    repeated seeds or values count once; a term given twice is a SweepError."""
    terms: list[tuple[str, tuple[float, ...]]] = [parse_weight_spec(s) for s in weight_specs or ()]
    names = [t for t, _ in terms]
    dup = sorted({t for t in names if names.count(t) > 1})
    if dup:
        raise SweepError(f"--weight {dup[0]} given more than once; list its values as {dup[0]}=V1,V2,...")
    seeds = list(dict.fromkeys(int(s) for s in seeds))
    return [
        Point(seed, tuple(zip(names, combo)))
        for seed in seeds
        for combo in itertools.product(*(vals for _, vals in terms))
    ]


# ---------------------------------------------------------------------------------- run state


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
    busy = RunDir(run_dir).busy_reason()
    if busy:
        return RunState("busy", reason=busy)
    try:
        ck = RunDir(run_dir).checkpoint_state()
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

        pdir = os.path.join(run_dir, "policy")
        try:  # a missing, corrupt or older export is exported again
            meta = read_policy_json(pdir)
            verify_files(pdir, meta)
        except PolicyError:
            meta = {}
        state.action = "skip" if meta.get("iterations") == ck["done"] else "export"
    return state


# -------------------------------------------------------------------------------------- commands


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


def _train_parse(args: list[str]) -> argparse.Namespace:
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
    a = _train_parse(["--preset", preset, *extra])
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


# --------------------------------------------------------------------------------------- summary


def _last5(series: dict, tag: str) -> float | None:
    from rl.curves import summary

    s = summary(series, tag)
    return None if s is None else s[1]


def read_walktest(run_dir: str, done: int) -> tuple[float | None, int | None]:
    """(pass fraction of the last walking test, first iteration that walked) from walktest.csv
    (rows past the checkpoint, left by a killed sitting, are ignored; later rows win)."""
    path = os.path.join(run_dir, "walktest.csv")
    try:
        with open(path, encoding="utf-8", newline="") as f:
            rows = {int(r["iteration"]): r for r in csv.DictReader(f)}
    except (OSError, KeyError, ValueError, TypeError):
        return None, None
    rows = {i: r for i, r in rows.items() if i <= done}
    if not rows:
        return None, None
    last = rows[max(rows)]
    walked = [i for i, r in sorted(rows.items()) if str(r.get("walks", "")).strip() in ("True", "1", "true")]
    try:
        frac = float(last["pass_fraction"])
    except (KeyError, TypeError, ValueError):
        frac = None
    return frac, walked[0] if walked else None


def read_run(run_dir: str) -> dict:
    """What a run directory says about its training: iterations, wall-clock, reward, walking."""
    out = {
        "iterations": 0,
        "wall_s": None,
        "mean_step_reward": None,
        "episode_length_s": None,
        "walk_pass_fraction": None,
        "walked_at_iteration": None,
    }
    try:
        ck = RunDir(run_dir).checkpoint_state()
    except ValueError:
        ck = None
    if ck is not None:
        out.update(iterations=ck["done"], wall_s=ck["wall_s"])
    if os.path.isdir(os.path.join(run_dir, "tb")):
        from rl.curves import CurvesError, read_scalars

        try:
            series = read_scalars(run_dir)
        except (CurvesError, OSError, ValueError):
            series = {}
        out["mean_step_reward"] = _last5(series, "train/mean_step_reward")
        out["episode_length_s"] = _last5(series, "episode/length_s")
    out["walk_pass_fraction"], out["walked_at_iteration"] = read_walktest(run_dir, out["iterations"])
    return out


def last_log_line(run_dir: str) -> str:
    """The last line rl.train wrote to sweep.log (its one-line error, usually)."""
    try:
        with open(os.path.join(run_dir, LOG), encoding="utf-8", errors="replace") as f:
            lines = [ln.strip() for ln in f.read()[-20000:].replace("\r", "\n").splitlines()]
    except OSError:
        return ""
    lines = [ln for ln in lines if ln and not ln.startswith("=== ")]
    return lines[-1][:300] if lines else ""


def run_status(state: RunState, result: dict | None, info: dict) -> tuple[str, int | None, str]:
    """(status, return code, note): done / stopped / failed / refused / busy / not run."""
    target = state.target
    finished = target is None or info["iterations"] >= target
    if result is None:
        if state.action == "skip":
            return "done", None, ""
        if state.action in ("refuse", "busy"):
            return ("refused" if state.action == "refuse" else "busy"), None, state.reason
        return "not run", None, "the sweep stopped before this run"
    rc = result.get("returncode")
    if rc is None:
        return "failed", None, result.get("error", "")
    if rc == 0 and finished:
        return "done", 0, ""
    if rc in (130, 143):
        return "stopped", rc, "stopped by a signal; the next sweep resumes it"
    if rc == 0:
        return "incomplete", 0, f"exited 0 at {info['iterations']} of {target} iterations"
    return "failed", rc, ""  # the note: the log's last line (summary_rows)


def summary_rows(points: list[Point], run_dirs: dict, states: dict, results: dict) -> list[dict]:
    terms = [t for t, _ in points[0].weights] if points else []
    rows = []
    for p in points:
        d = run_dirs[p.name]
        info = read_run(d)
        status, rc, note = run_status(states[p.name], results.get(p.name), info)
        if status == "failed" and not note:
            note = last_log_line(d)
        wd = dict(p.weights)
        rows.append(
            {
                "run": p.name,
                "seed": p.seed,
                **{t: wd[t] for t in terms},
                "action": states[p.name].action,
                "status": status,
                "returncode": rc,
                "iterations": info["iterations"],
                "target_iterations": states[p.name].target,
                "wall_s": info["wall_s"],
                "mean_step_reward": info["mean_step_reward"],
                "episode_length_s": info["episode_length_s"],
                "walk_pass_fraction": info["walk_pass_fraction"],
                "walked_at_iteration": info["walked_at_iteration"],
                "note": note,
            }
        )
    return rows


def _cell(v, fmt: str = "{}") -> str:
    if v is None or (isinstance(v, float) and not math.isfinite(v)):
        return ""
    return fmt.format(v)


def write_summary(path: str, rows: list[dict]) -> None:
    """``summary.csv`` atomically (gaitopt.atomic)."""
    with atomic_path(path) as tmp, open(tmp, "w", encoding="utf-8", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0]) if rows else ["run"])
        w.writeheader()
        for r in rows:
            w.writerow({k: "" if v is None else (f"{v:.6g}" if isinstance(v, float) else v) for k, v in r.items()})


def format_wall(s: float | None) -> str:
    """Training wall-clock for the table: "42 s", "12.5 min", "3.2 h"."""
    if s is None or not math.isfinite(s):
        return ""
    return f"{s:.0f} s" if s < 60 else f"{s / 60:.1f} min" if s < 3600 else f"{s / 3600:.1f} h"


def markdown_table(rows: list[dict], terms: list[str]) -> str:
    head = [
        "run",
        "seed",
        *terms,
        "this sweep",
        "iterations",
        "wall-clock",
        "mean step reward",
        "walk pass",
        "walked at",
        "status",
    ]
    lines = ["| " + " | ".join(head) + " |", "|" + "|".join("---" for _ in head) + "|"]
    for r in rows:
        status = r["status"] if r["returncode"] in (None, 0) else f"{r['status']} (rc {r['returncode']})"
        if r["note"] and r["status"] not in ("done",):
            status += f": {r['note']}"
        cells = [
            r["run"],
            str(r["seed"]),
            *(format_value(r[t]) for t in terms),
            r["action"],
            _cell(r["iterations"]),
            format_wall(r["wall_s"]),
            _cell(r["mean_step_reward"], "{:.4f}"),
            _cell(r["walk_pass_fraction"], "{:.2f}"),
            _cell(r["walked_at_iteration"]),
            status.replace("|", "/"),
        ]
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines)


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
            _train_parse(train_args(a.preset, pt, os.path.join(a.out, pt.name), a.iterations, extra, False))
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
                f"{job.name}: {what} (exit status {rc}){': ' + why if why else ''}; log {job.run_dir}/{LOG}",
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
        f"python -m eval.benchmark --policy {os.path.join(out, '*', 'policy')} --controller qp "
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
