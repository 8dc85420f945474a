"""Time to walk: how long `python -m rl.train` takes, on this machine, until its policy walks.

Trains a preset from a fixed seed with the walking test of ``rl.walktest`` every
``--walk-test-every`` iterations (MuJoCo, randomisation and pushes off, the
commands (0.5, 0, 0), (1, 0, 0), (-0.5, 0, 0), (0, 0.3, 0), (0.5, 0, 1), (0, 0, 0),
20 s each) and reports the samples and training wall-clock at the first pass,
the pass fraction over time, and end-to-end samples/s next to the env-only and
physics-only rates measured in the same run (before training, same config).
At every MuJoCo pass the policy of that iteration runs the same walking test in
PyBullet (``eval.walktest``; ``<out>/pybullet.csv``): the run stops when it passes in
both simulators (``--keep-going``: trains on to ``--minutes``).

    python benchmarks/time_to_walk.py --preset gait3 [--minutes 120] [--out runs/ttw_gait3]
           [--resume] [--recipe fast|paper] [--seed 1] [--walk-test-every 25] [--envs N]
           [--report-only] [--weight TERM=W ...] [--learning-rate LR] [--auto-balance]
           [--balance-tracking TERMS] [--name NAME]

Writes the run under ``--out`` (resumable with ``--resume``), and
``benchmarks/results/time_to_walk_<preset>_<date>.{log,csv,png}`` (``--name`` replaces
``<preset>`` there).
"""

from __future__ import annotations

import datetime
import json
import os
import sys
import time
from dataclasses import replace

import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, os.path.join(ROOT, "python"))

from gaitopt.atomic import atomic_copy, atomic_path, atomic_write_text
from gaitopt.cliargs import Parser
from gaitopt.provenance import describe_commit, git_commit
from rl.config import apply_preset, default_config, with_overrides
from rl.env import HumanoidEnv
from rl.rundir import RunDir, RunFolderError, append_csv_row, read_csv_rows, trim_csv_after
from rl.train import TrainError, parse_tracking_terms, parse_weights, train

RESULTS = os.path.join(ROOT, "benchmarks", "results")


def rates_fn(env_cfg, steps: int = 30, repeats: int = 3) -> dict:
    """Median env-only and physics-only policy steps/s of the training env config (random actions)."""
    env = HumanoidEnv(env_cfg, seed=0)
    rng = np.random.default_rng(0)
    acts = [rng.normal(scale=0.3, size=(env.num_envs, env.num_actions)) for _ in range(steps)]
    for a in acts[:3]:
        env.step(a)
    t_env, t_phys = [], []
    for _ in range(repeats):
        t0 = time.perf_counter()
        for a in acts:
            env.step(a)
        t_env.append(time.perf_counter() - t0)
        t0 = time.perf_counter()
        for _ in range(steps):
            env.batch.step(nstep=env.decimation)
        t_phys.append(time.perf_counter() - t0)
    work = env.num_envs * steps
    env.close()
    return {"env_steps_per_s": work / float(np.median(t_env)), "physics_steps_per_s": work / float(np.median(t_phys))}


def plot(rows: list[dict], path: str, title: str, pb_rows: list[dict] | None = None) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import matplotlib.ticker

    t = np.array([float(r["wall_s"]) for r in rows]) / 60.0
    s = np.array([float(r["samples"]) for r in rows]) / 1e6
    f = np.array([float(r["pass_fraction"]) for r in rows])
    fig, ax = plt.subplots(figsize=(7, 3.6))
    ax.step(t, f, where="post", color="tab:blue")
    ax.plot(t, f, "o", color="tab:blue", ms=3)
    ax.set_xlabel("training wall-clock [min]")
    ax.set_ylabel("walking-test pass fraction")
    ax.set_ylim(-0.05, 1.05)
    ax.grid(alpha=0.3)
    ax.plot([], [], "o-", color="tab:blue", ms=3, label="MuJoCo")
    walks = [i for i, r in enumerate(rows) if str(r["walks"]) == "True"]
    if walks:
        ax.axvline(t[walks[0]], color="tab:blue", ls=":", label=f"walks in MuJoCo: {t[walks[0]]:.0f} min")
    if pb_rows:
        tp = np.array([float(r["wall_s"]) for r in pb_rows]) / 60.0
        fp = np.array([float(r["pass_fraction"]) for r in pb_rows])
        ax.plot(tp, fp, "s", color="tab:orange", ms=6, label="PyBullet (at MuJoCo passes)")
        both = [i for i, r in enumerate(pb_rows) if str(r["walks"]) == "True"]
        if both:
            i = both[0]
            ax.axvline(
                tp[i],
                color="tab:green",
                ls="--",
                label=f"walks in both: {tp[i]:.0f} min, {float(pb_rows[i]['samples']) / 1e6:.1f} M",
            )
    ax.legend(loc="lower right", fontsize=8)
    top = ax.secondary_xaxis("top", functions=(lambda m: np.interp(m, t, s), lambda x: np.interp(x, s, t)))
    top.set_xlabel("samples [M]")
    # only ticks within the run: np.interp clamps beyond it, which stacked the labels at the end
    locs = [x for x in matplotlib.ticker.MaxNLocator(8).tick_values(s[0], s[-1]) if s[0] <= x <= s[-1]]
    top.set_xticks(locs)
    ax.set_title(title, fontsize=9)
    fig.tight_layout()
    with atomic_path(path) as tmp:
        fig.savefig(tmp, dpi=120, format="png")
    plt.close(fig)


#: the benchmark's own files in the run folder (beside rl.train's, rl.rundir.RunDir):
PB_CSV = "pybullet.csv"  #: the PyBullet confirmations of a run (one row per MuJoCo pass)
RATES = "rates.json"  #: env-only / physics-only rates measured at the run's start


def pybullet_csv(out: str) -> str:
    """The run's PyBullet confirmations (``<out>/pybullet.csv``)."""
    return os.path.join(os.fspath(out), PB_CSV)


def pybullet_confirm(out: str, robot_dir, library):
    """A ``confirm_walk`` for rl.train.train: the walking test in PyBullet on the exported policy;
    appends its result to ``<out>/pybullet.csv``."""
    from eval.walktest import pybullet_walk_test

    def confirm(policy_dir: str, row: dict) -> bool:
        pb = pybullet_walk_test(policy_dir, robot_dir, library)
        print(pb.table(), flush=True)
        append_csv_row(
            pybullet_csv(out),
            {
                "iteration": row["iteration"],
                "samples": row["samples"],
                "wall_s": row["wall_s"],
                "pass_fraction": pb.pass_fraction,
                "walks": pb.walks,
                **{f"pass_{i}": int(c.passed) for i, c in enumerate(pb.results)},
                **{f"lin_err_{i}": round(c.lin_error, 3) for i, c in enumerate(pb.results)},
                **{f"yaw_err_{i}": round(c.yaw_error, 3) for i, c in enumerate(pb.results)},
            },
        )
        return pb.walks

    return confirm


def report(a, argv, out: str, cfg, rates: dict, load: float | None) -> int:
    """Writes benchmarks/results/time_to_walk_<preset>_<date>.{log,csv,png} from the run's
    walktest.csv (MuJoCo) and pybullet.csv (PyBullet confirmations)."""
    rd = RunDir(out)
    rows = rd.walk_rows()
    pb_rows = read_csv_rows(pybullet_csv(out))
    day = datetime.date.today().isoformat()
    stem = os.path.join(RESULTS, f"time_to_walk_{a.name or a.preset}_{day}")
    os.makedirs(RESULTS, exist_ok=True)
    last = rows[-1] if rows else None
    e2e = float(last["samples"]) / float(last["wall_s"]) if last else float("nan")
    first = next((row for row in rows if row["walks"] == "True"), None)
    both = next((row for row in pb_rows if row["walks"] == "True"), None)
    lines = [
        f"# benchmarks/time_to_walk.py {' '.join(argv if argv is not None else sys.argv[1:])}",
        f"# {datetime.datetime.now(datetime.timezone.utc):%Y-%m-%d %H:%M} UTC, commit {describe_commit(git_commit())}"
        + (f", load average at start {load:.2f}" if load is not None else ""),
        f"preset {a.preset}, recipe {a.recipe}, seed {a.seed}, {cfg.env.num_envs} envs, "
        f"{cfg.env.control.pd_hz:g} Hz PD",
        f"end-to-end {e2e:.0f} samples/s (training wall-clock incl. walking tests); env only "
        f"{rates.get('env_steps_per_s', float('nan')):.0f}; physics only "
        f"{rates.get('physics_steps_per_s', float('nan')):.0f} policy steps/s (measured {rates.get('measured', '?')})",
        "iteration  samples     wall[min]  pass (MuJoCo)",
    ]
    lines += [
        f"{int(row['iteration']):9d}  {int(row['samples']):10d}  {float(row['wall_s']) / 60:9.1f}  "
        f"{float(row['pass_fraction']):.2f}"
        for row in rows
    ]
    if first:
        lines.append(
            f"WALKS in MuJoCo at iteration {first['iteration']}: {int(first['samples']) / 1e6:.1f} M samples, "
            f"{float(first['wall_s']) / 60:.1f} min of training"
        )
    else:
        lines.append(f"does not walk within {float(last['wall_s']) / 60 if last else 0:.1f} min")
    if pb_rows:
        lines.append("PyBullet walking test of the exported policy at each MuJoCo pass:")
        lines += [
            f"{int(row['iteration']):9d}  {int(row['samples']):10d}  {float(row['wall_s']) / 60:9.1f}  "
            f"{float(row['pass_fraction']):.2f}"
            for row in pb_rows
        ]
    if both:
        lines.append(
            f"WALKS in MuJoCo and PyBullet at iteration {both['iteration']}: "
            f"{int(both['samples']) / 1e6:.1f} M samples, {float(both['wall_s']) / 60:.1f} min of training"
        )
        latest = [row for row in pb_rows if row["walks"] == "True"][-1]
        if latest is not both:  # the run went on after its first pass (--keep-going, or --resume of a copy)
            lines.append(
                f"latest pass in both: iteration {latest['iteration']}, {int(latest['samples']) / 1e6:.1f} M "
                f"samples, {float(latest['wall_s']) / 60:.1f} min of training"
            )
    text = "\n".join(lines)
    print(text)
    atomic_write_text(stem + ".log", text + "\n")
    for src_path, suffix in ((rd.walktest, ".csv"), (pybullet_csv(out), "_pybullet.csv")):
        if os.path.isfile(src_path):
            atomic_copy(src_path, stem + suffix)
    if rows:
        plot(
            rows,
            stem + ".png",
            f"{a.preset} ({a.recipe}{', auto-balance' if a.auto_balance else ''}), seed {a.seed}, "
            f"{cfg.env.num_envs} envs, "
            f"{cfg.env.control.pd_hz:g} Hz",
            pb_rows,
        )
    return 0 if both else 1


def prepare_run_folder(rd: RunDir, resume: bool, default_out: bool = False) -> None:
    """Before the rates are measured: refuse a run folder that cannot hold the run and this
    benchmark's files, or that holds a run without ``resume`` (RunFolderError, one line; the
    default ``runs/`` is created, as rl.train does); on ``resume``, drop the PyBullet
    confirmations past the checkpoint, as rl.train drops the walking-test rows of a killed
    sitting (the iterations after it are trained again)."""
    if default_out:
        os.makedirs(os.path.dirname(rd.path) or ".", exist_ok=True)
    rd.check_writable(also=(PB_CSV, RATES))
    if not resume and rd.has_checkpoint():
        raise RunFolderError(
            f"{rd.path} already holds a run (checkpoint {rd.checkpoint}); use --resume or another --out"
        )
    if not resume or rd.busy_reason():  # (a folder in use: rl.train refuses it, naming the holder)
        return
    try:
        ck = rd.checkpoint_state()
    except ValueError:  # a corrupt checkpoint: rl.train refuses it, naming the file
        return
    if ck is not None:
        trim_csv_after(pybullet_csv(rd.path), ck["done"])


def main(argv=None) -> int:
    p = Parser(prog="python benchmarks/time_to_walk.py", description=__doc__.splitlines()[0])
    p.add_argument("--preset", required=True, choices=("gait1", "gait2", "gait3"), help="training preset")
    p.add_argument("--recipe", default="fast", choices=("fast", "paper"), help="training recipe")
    p.add_argument("--minutes", type=float, default=120.0, help="training wall-clock budget [min]")
    p.add_argument("-o", "--out", default=None, help="run directory (default runs/ttw_<preset>)")
    p.add_argument("--resume", action="store_true", help="continue the run in --out")
    p.add_argument("--seed", type=int, default=1, help="random seed")
    p.add_argument("--envs", type=int, default=None, help="parallel environments (default: the recipe's)")
    p.add_argument("--walk-test-every", type=int, default=25, help="iterations between walking tests")
    p.add_argument("--library", default=None, help="gait library (default: the robot's bundled one)")
    p.add_argument("--robot", default=None, help="robot folder or name (default robots/humanoid23; e.g. g1)")
    p.add_argument("--torch-threads", type=int, default=None, help="torch threads (default: the recipe's)")
    p.add_argument("--keep-going", action="store_true", help="train on after the first pass (to --minutes)")
    p.add_argument("--report-only", action="store_true", help="only write the report of the run in --out")
    p.add_argument(
        "--weight",
        action="append",
        default=None,
        metavar="TERM=W",
        help="set a reward term's weight (repeatable; as python -m rl.train --weight)",
    )
    p.add_argument("--learning-rate", type=float, default=None, help="PPO learning rate (as python -m rl.train)")
    p.add_argument(
        "--auto-balance",
        action="store_true",
        help="balance imitation against velocity tracking during training (as python -m rl.train)",
    )
    p.add_argument(
        "--balance-tracking",
        default=None,
        type=parse_tracking_terms,
        metavar="TERM[,TERM]",
        help="the tracking terms balanced against imitation (as python -m rl.train)",
    )
    p.add_argument(
        "--name",
        default=None,
        help="name of the report files, benchmarks/results/time_to_walk_<name>_<date>.* (default: the preset)",
    )
    a = p.parse_args(argv)
    robot = os.path.basename(os.path.normpath(a.robot)) if a.robot else None
    tag = a.preset if robot in (None, "humanoid23") else f"{robot}_{a.preset}"
    a.name = a.name or tag
    out = a.out or os.path.join("runs", f"ttw_{tag}")
    cfg = apply_preset(default_config(a.recipe), a.preset)
    try:
        cfg = with_overrides(
            cfg,
            num_envs=a.envs,
            seed=a.seed,
            out=out,
            library=a.library,
            robot_dir=a.robot,
            iterations=100000,
            save_interval=10,
            weights=parse_weights(a.weight),
            learning_rate=a.learning_rate,
            auto_balance=a.auto_balance or None,
            balance_tracking=a.balance_tracking,
        )
    except ValueError as exc:
        p.error(str(exc))
    cfg = replace(
        cfg,
        walk_test_interval=a.walk_test_every,
        torch_threads=a.torch_threads if a.torch_threads else cfg.torch_threads,
    )
    rd = RunDir(out)
    rates_path = os.path.join(rd.path, RATES)
    if a.report_only:
        if not os.path.isfile(rd.walktest):
            print(f"python benchmarks/time_to_walk.py: error: no {rd.walktest}", file=sys.stderr)
            return 2
        rates = json.load(open(rates_path, encoding="utf-8")) if os.path.isfile(rates_path) else {}
        return report(a, argv, out, cfg, rates, None)
    try:
        prepare_run_folder(rd, a.resume, default_out=a.out is None)
    except RunFolderError as exc:
        print(f"python benchmarks/time_to_walk.py: error: {exc}", file=sys.stderr)
        return 2
    load = os.getloadavg()[0]
    print(
        f"time to walk: preset {a.preset}, recipe {a.recipe}, seed {a.seed}, {cfg.env.num_envs} envs, "
        f"{cfg.env.control.pd_hz:g} Hz PD, budget {a.minutes:g} min; load average {load:.2f}",
        flush=True,
    )
    if a.resume and os.path.isfile(rates_path):
        rates = json.load(open(rates_path, encoding="utf-8"))
    else:
        rates = {
            **rates_fn(cfg.env),
            "measured": f"{datetime.datetime.now(datetime.timezone.utc):%Y-%m-%d %H:%M} UTC, load average {load:.2f}",
        }
    print(
        f"env only {rates['env_steps_per_s']:.0f} policy steps/s; physics only {rates['physics_steps_per_s']:.0f}",
        flush=True,
    )
    try:
        train(
            cfg,
            resume=a.resume,
            progress=True,
            stop_when_walks=not a.keep_going,
            max_wall_s=a.minutes * 60.0,
            confirm_walk=pybullet_confirm(out, cfg.env.robot_dir, a.library),
        )
    except TrainError as exc:
        print(f"python benchmarks/time_to_walk.py: error: {exc}", file=sys.stderr)
        return 2
    if not os.path.isfile(rates_path):
        atomic_write_text(rates_path, json.dumps(rates))
    return report(a, argv, out, cfg, rates, load)


if __name__ == "__main__":
    sys.exit(main())
