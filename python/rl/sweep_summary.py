"""The summary of a sweep (:mod:`rl.sweep`): what each run folder says about its training, the
status of each run, ``summary.csv`` and the markdown table.

Everything is read through :class:`rl.rundir.RunDir`: iterations and wall-clock from the
verified checkpoint, the mean step reward and episode length over the last 5 % of the logged
iterations from ``tb/`` (rl.curves), the walking tests from ``walktest.csv`` (rows past the
checkpoint, left by a killed sitting, are ignored), a failed training's last line from its
``sweep.log``.
"""

from __future__ import annotations

import csv
import math
import os

from gaitopt.atomic import atomic_path
from rl.rundir import RunDir
from rl.sweep_grid import Point, format_value
from rl.sweep_state import RunState

__all__ = [
    "read_walktest",
    "read_run",
    "last_log_line",
    "run_status",
    "summary_rows",
    "write_summary",
    "format_wall",
    "markdown_table",
]


def _last5(series: dict, tag: str) -> float | None:
    from rl.curves import summary

    s = summary(series, tag)
    return None if s is None else s[1]


def read_walktest(run_dir: str, done: int) -> tuple[float | None, int | None]:
    """(pass fraction of the last walking test, first iteration that walked) from walktest.csv
    (rows past the checkpoint, left by a killed sitting, are ignored; later rows win)."""
    rows = {int(r["iteration"]): r for r in RunDir(run_dir).walk_rows(up_to=done)}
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
    rd = RunDir(run_dir)
    out = {
        "iterations": 0,
        "wall_s": None,
        "mean_step_reward": None,
        "episode_length_s": None,
        "walk_pass_fraction": None,
        "walked_at_iteration": None,
    }
    try:
        ck = rd.checkpoint_state()
    except ValueError:
        ck = None
    if ck is not None:
        out.update(iterations=ck["done"], wall_s=ck["wall_s"])
    if os.path.isdir(rd.tb):
        from rl.curves import CurvesError, read_scalars

        try:
            series = read_scalars(rd)
        except (CurvesError, OSError, ValueError):
            series = {}
        out["mean_step_reward"] = _last5(series, "train/mean_step_reward")
        out["episode_length_s"] = _last5(series, "episode/length_s")
    out["walk_pass_fraction"], out["walked_at_iteration"] = read_walktest(run_dir, out["iterations"])
    return out


def last_log_line(run_dir: str) -> str:
    """The last line rl.train wrote to sweep.log (its one-line error, usually)."""
    try:
        with open(RunDir(run_dir).log, encoding="utf-8", errors="replace") as f:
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
    """One row per point: its run, seed and swept weights, what the sweep did, the status and
    what the run folder says (:func:`read_run`)."""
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
    """The rows of :func:`summary_rows` as a markdown table (``terms``: the swept terms' columns)."""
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
