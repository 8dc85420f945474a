"""Learning curves of training runs from their TensorBoard logs.

    python -m rl.curves runs/gait3 runs/gait2 --out docs/img/learning [--csv]

Reads ``<run>/tb`` (the scalars that ``rl.train`` writes; the run folder is read through
:class:`rl.rundir.RunDir`) and writes one PNG per run (``<out>/<run name>.png``): mean step
reward, episode length, fall fraction, RMS velocity-tracking errors, and every reward term's
per-episode mean (weighted, per policy step), against iterations and against environment
steps.  With ``--csv`` it also writes ``<out>/<run name>.csv`` (one row per logged
iteration).  A summary line per run compares the first and last 5 % of the iterations.
"""

from __future__ import annotations

import csv
import os
import sys
from pathlib import Path

import numpy as np

from gaitopt.atomic import atomic_path
from gaitopt.cliargs import Parser, add_out
from rl.rundir import as_run_dir

#: (tag, title) of the panels in the order drawn; reward terms follow.
MAIN_PANELS = [
    ("train/mean_step_reward", "mean reward per policy step"),
    ("episode/length_s", "episode length [s]"),
    ("episode/fall_fraction", "fraction of episodes ended by a fall"),
    ("episode/rmse_lin_vel_xy", "RMS error of (vx, vy) [m/s]"),
    ("episode/rmse_yaw_rate", "RMS error of yaw rate [rad/s]"),
    ("episode/mean_err_lin_vel_xy", "per-episode mean (vx, vy) error [m/s]"),
    ("episode/mean_err_yaw_rate", "per-episode mean yaw-rate error [rad/s]"),
    ("curriculum/command_level", "command curriculum level"),
    ("walktest/pass_fraction", "walking test: pass fraction"),
    ("train/action_std", "policy action std"),
]


class CurvesError(RuntimeError):
    """A run directory cannot be read (one-line message for the CLI)."""


def read_scalars(run: str | os.PathLike) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """All scalar series of a run: tag -> (iterations, values), sorted by iteration.

    Later events for the same step (a resumed run rewrites steps after its
    checkpoint) replace earlier ones.
    """
    from tensorboard.backend.event_processing.event_accumulator import EventAccumulator

    rd = as_run_dir(run)
    if not os.path.isdir(rd.tb):
        raise CurvesError(f"{rd.path}: no TensorBoard logs (expected {rd.tb})")
    out: dict[str, dict[int, float]] = {}
    files = rd.event_files()
    if not files:
        raise CurvesError(f"{rd.path}: {rd.tb} holds no event files")
    for f in files:  # in write order, so that a resumed run's values win
        acc = EventAccumulator(f, size_guidance={"scalars": 0})
        acc.Reload()
        for tag in acc.Tags().get("scalars", []):
            d = out.setdefault(tag, {})
            for ev in acc.Scalars(tag):
                d[int(ev.step)] = float(ev.value)
    return {t: (np.array(sorted(d)), np.array([d[k] for k in sorted(d)])) for t, d in out.items()}


def steps_per_iteration(run: str | os.PathLike) -> int | None:
    """Environment steps per PPO iteration (envs x steps per env) from config.json (None
    without one; CurvesError if it does not match its hash; an unsealed older one is read)."""
    from gaitopt.integrity import IntegrityError

    try:
        cfg = as_run_dir(run).read_config(require=False)
    except IntegrityError as exc:
        raise CurvesError(str(exc)) from None
    if cfg is None:
        return None
    try:
        return int(cfg["env"]["num_envs"]) * int(cfg["ppo"]["num_steps_per_env"])
    except (KeyError, ValueError, TypeError):
        return None


def smooth(y: np.ndarray, window: int) -> np.ndarray:
    """Trailing moving average over `window` points (same length as y)."""
    if window <= 1 or y.size == 0:
        return y
    c = np.cumsum(np.insert(y, 0, 0.0))
    out = np.empty_like(y, dtype=float)
    for i in range(y.size):
        lo = max(0, i + 1 - window)
        out[i] = (c[i + 1] - c[lo]) / (i + 1 - lo)
    return out


def summary(series: dict, tag: str, frac: float = 0.05) -> tuple[float, float] | None:
    """Mean of `tag` over the first and the last `frac` of its logged iterations."""
    if tag not in series:
        return None
    _, y = series[tag]
    k = max(1, int(round(frac * y.size)))
    return float(np.mean(y[:k])), float(np.mean(y[-k:]))


def plot_run(run: str | os.PathLike, out_png: str | os.PathLike, series: dict | None = None) -> Path:
    """Write the learning-curve figure of one run; returns its path."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    series = read_scalars(run) if series is None else series
    name = Path(run).resolve().name
    spi = steps_per_iteration(run)
    terms = sorted(
        t for t in series if t.startswith("episode/") and t not in dict(MAIN_PANELS) and t not in ("episode/num_done",)
    )
    panels = [(t, ttl) for t, ttl in MAIN_PANELS if t in series] + [(t, t.split("/", 1)[1]) for t in terms]
    ncol = 4
    nrow = max(1, -(-len(panels) // ncol))
    fig, axes = plt.subplots(nrow, ncol, figsize=(4.0 * ncol, 2.6 * nrow), squeeze=False)
    for ax, (tag, title) in zip(axes.flat, panels):
        x, y = series[tag]
        w = max(1, x.size // 50)
        ax.plot(x, y, color="0.8", lw=0.8)
        ax.plot(x, smooth(y, w), color="C0", lw=1.5)
        ax.set_title(title, fontsize=9)
        ax.tick_params(labelsize=7)
        ax.grid(alpha=0.3)
    for ax in axes.flat[len(panels) :]:
        ax.axis("off")
    for ax in axes[-1]:
        ax.set_xlabel("PPO iteration", fontsize=8)
    last = max((int(series[t][0][-1]) for t, _ in panels), default=0) + 1
    sub = f"{name}: {last} iterations"
    if spi:
        sub += f" x {spi} env steps = {last * spi / 1e6:.1f} M steps"
    fig.suptitle(sub, fontsize=11)
    fig.tight_layout()
    out_png = Path(out_png)
    out_png.parent.mkdir(parents=True, exist_ok=True)
    try:
        with atomic_path(out_png) as tmp:
            fig.savefig(tmp, dpi=90, format="png")
    finally:
        plt.close(fig)
    return out_png


def write_csv(series: dict, out_csv: str | os.PathLike) -> Path:
    """One row per iteration, one column per tag (empty where a tag was not logged)."""
    tags = sorted(series)
    its = sorted({int(i) for t in tags for i in series[t][0]})
    lookup = {t: dict(zip(series[t][0].tolist(), series[t][1].tolist())) for t in tags}
    out_csv = Path(out_csv)
    out_csv.parent.mkdir(parents=True, exist_ok=True)
    with atomic_path(out_csv) as tmp, open(tmp, "w", newline="", encoding="utf-8") as f:
        w = csv.writer(f)
        w.writerow(["iteration", *tags])
        for i in its:
            w.writerow([i, *[("" if i not in lookup[t] else f"{lookup[t][i]:.6g}") for t in tags]])
    return out_csv


def check_outputs(runs, out: str | os.PathLike, with_csv: bool) -> None:
    """Refuse, before any work, outputs that cannot be written or that two runs would share
    (CurvesError): ``-o`` not a folder, ``<run>.png`` / ``.csv`` a folder, two runs of one name."""
    out = Path(out)
    if os.path.lexists(out) and not out.is_dir():
        raise CurvesError(f"-o {out}: exists and is not a folder")
    seen: dict[str, str] = {}
    for run in runs:
        name = Path(run).resolve().name
        if name in seen:
            raise CurvesError(
                f"runs {seen[name]} and {run} are both named {name}: both would write "
                f"{out / (name + '.png')}; plot them into separate -o folders"
            )
        seen[name] = str(run)
        for ext in ("png", "csv") if with_csv else ("png",):
            if (out / f"{name}.{ext}").is_dir():
                raise CurvesError(f"{out / f'{name}.{ext}'} is a folder, where the output of {run} goes")


def main(argv=None) -> int:
    p = Parser(prog="python -m rl.curves", description=__doc__.split("\n\n")[0])
    p.add_argument("runs", nargs="+", help="run directories (written by rl.train)")
    add_out(p, "folder for <run>.png (and <run>.csv)", required=True)
    p.add_argument("--csv", action="store_true", help="also write the scalars as CSV")
    a = p.parse_args(argv)
    try:
        check_outputs(a.runs, a.out, a.csv)
        for run in a.runs:
            series = read_scalars(run)
            name = Path(run).resolve().name
            png = plot_run(run, Path(a.out) / f"{name}.png", series)
            msg = [f"{name}: {png}"]
            if a.csv:
                msg.append(str(write_csv(series, Path(a.out) / f"{name}.csv")))
            for tag in ("train/mean_step_reward", "episode/length_s", "episode/rmse_lin_vel_xy"):
                s = summary(series, tag)
                if s:
                    msg.append(f"{tag.split('/')[1]} {s[0]:.4g} -> {s[1]:.4g}")
            print("; ".join(msg))
    except (CurvesError, OSError) as e:  # OSError: e.g. -o not writable
        print(f"python -m rl.curves: error: {str(e).splitlines()[0] if str(e) else type(e).__name__}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
