"""PPO training of a walking policy (rsl-rl-lib) on the batched MuJoCo env.

    python -m rl.train --preset gait2 --library gaits.h5 [--envs N] [--iterations K]
                       [--out runs/NAME] [--resume] [--seed S] [--pd-hz 1000|500|250] [--recipe fast|paper]
                       [--rsi P] [--auto-balance [--balance-tracking TERMS]] [--no-randomization]
                       [--backend mujoco|warp] [--device cpu|cuda|cuda:K]

Writes under ``--out``: ``config.json`` (sealed), ``checkpoints/last.pt`` (atomic, every
``--save-interval`` iterations and at the end; self-checking, holding the run config, see
``rl.checkpoint``), TensorBoard logs in ``tb/``, and the exported
policy in ``policy/`` (see ``rl.policy``); ``status.json`` is rewritten at each save
(``rl.rundir.RunDir.write_status``).  The loop is rsl-rl's ``OnPolicyRunner`` with our hooks
(``rl.runner.TrainingRunner``).  ``--resume`` continues from
``checkpoints/last.pt`` after a kill; SIGTERM makes it finish the iteration, save, export
and exit 143 (the environments restart from fresh
episodes; networks, optimiser, iteration, balancer and RNG streams are restored).
A training holds the lock of ``--out`` (``gaitopt.locks``) for its whole life: a second one
into the same folder is refused, naming the first.
"""

from __future__ import annotations

import argparse
import os
import signal
import sys

from gaitopt.cliargs import Parser, add_jobs, add_out
from rl.checkpoint import load_checkpoint
from rl.config import (
    TrainConfig,
    apply_preset,
    check_config,
    check_terms,
    check_tracking_terms,
    default_config,
    to_dict,
    with_overrides,
)
from rl.presets import RECIPES, PresetError, preset_names
from rl.rundir import RunDir, RunFolderError


class TrainError(RuntimeError):
    """A training run cannot start or resume (one-line message for the CLI)."""


def rsl_rl_config(cfg: TrainConfig) -> dict:
    """The rsl-rl 5 train_cfg dict: ``OnPolicyRunner``'s (rl.runner), whose algorithm, networks and
    groups are what ``PPO.construct_algorithm`` reads."""
    from rl.symmetry import augment

    p = cfg.ppo
    if p.symmetry not in ("none", "augment", "loss"):
        raise TrainError(f"unknown symmetry mode {p.symmetry!r}; choose none, augment or loss")
    return {
        "algorithm": {
            "class_name": "PPO",
            "num_learning_epochs": p.num_learning_epochs,
            "num_mini_batches": p.num_mini_batches,
            "clip_param": p.clip_param,
            "gamma": p.gamma,
            "lam": p.lam,
            "value_loss_coef": p.value_loss_coef,
            "entropy_coef": p.entropy_coef,
            "learning_rate": p.learning_rate,
            "max_grad_norm": p.max_grad_norm,
            "schedule": p.schedule,
            "desired_kl": p.desired_kl,
            "symmetry_cfg": None
            if p.symmetry == "none"
            else {
                "data_augmentation_func": augment,
                "use_data_augmentation": p.symmetry == "augment",
                "use_mirror_loss": p.symmetry == "loss",
                "mirror_loss_coeff": p.mirror_loss_coeff if p.symmetry == "loss" else 0.0,
            },
        },
        "actor": {
            "class_name": "MLPModel",
            "hidden_dims": list(p.actor_hidden_dims),
            "activation": p.activation,
            "obs_normalization": p.obs_normalization,
            "distribution_cfg": {"class_name": "GaussianDistribution", "init_std": p.init_noise_std},
        },
        "critic": {
            "class_name": "MLPModel",
            "hidden_dims": list(p.critic_hidden_dims),
            "activation": p.activation,
            "obs_normalization": p.obs_normalization,
        },
        "obs_groups": {"actor": ["policy"], "critic": ["policy"]},
        "num_steps_per_env": p.num_steps_per_env,
        # no NaN check per step: on the warp backend each one would wait for the device
        "check_for_nan": False,
        "multi_gpu": None,
    }


def train(
    cfg: TrainConfig,
    resume: bool = False,
    progress: bool = True,
    stop_when_walks: bool = False,
    max_wall_s: float | None = None,
    confirm_walk=None,
) -> dict:
    """:func:`_train` holding the lock of ``cfg.out`` (TrainError: bad folder, held, corrupt files)."""
    from gaitopt.integrity import IntegrityError
    from gaitopt.locks import LockError, output_lock

    try:
        RunDir(cfg.out).check_writable()  # every path the run writes, before any work
        os.makedirs(cfg.out, exist_ok=True)
        with output_lock(cfg.out, "training run"):
            return _train(cfg, resume, progress, stop_when_walks, max_wall_s, confirm_walk)
    except (LockError, IntegrityError, RunFolderError) as exc:
        raise TrainError(str(exc)) from None


def _train(
    cfg: TrainConfig,
    resume: bool = False,
    progress: bool = True,
    stop_when_walks: bool = False,
    max_wall_s: float | None = None,
    confirm_walk=None,
) -> dict:
    """Run PPO (:class:`rl.runner.TrainingRunner`); returns a summary dict (iterations, mean step
    reward of the last iteration, out dir, policy dir, wall-clock, this sitting's walking tests,
    ``walked_at``, whether and by which signal it was stopped).

    Every ``cfg.walk_test_interval`` iterations the walking test (rl.walktest) runs on the
    current deterministic policy; its results go to TensorBoard (``walktest/*``) and to
    ``walktest.csv`` in the run directory (iteration, samples, training wall-clock, pass
    fraction, per-command passes).  ``stop_when_walks`` ends the run at the first pass;
    ``max_wall_s`` when the training wall-clock (all sittings together) exceeds it.
    ``confirm_walk(policy_dir, row) -> bool``, if given, is asked at each pass (the policy of
    that iteration exported to ``<out>/policy_check``, ``row`` the walktest.csv row): the run
    counts as walking only when it returns True (e.g. the same test in PyBullet).
    """
    import torch

    from gaitopt.integrity import write_sealed_json
    from rl.env import HumanoidEnv
    from rl.runner import CheckpointMismatch, TrainingRunner
    from rl.vecenv import RslRlVecEnv

    out = cfg.out
    rd = RunDir(out)
    ckpt_path = rd.checkpoint
    if resume and not os.path.isfile(ckpt_path):
        raise TrainError(f"--resume: no checkpoint at {ckpt_path}")
    if not resume and os.path.lexists(ckpt_path):
        raise TrainError(f"{out} already holds a run (checkpoint {ckpt_path}); use --resume or another --out")
    ck = None
    if resume:  # verified (IntegrityError naming the file) and compared before any work
        ck, header = load_checkpoint(ckpt_path, map_location="cpu")
        note = rd.check_resume(header["config"], to_dict(cfg))
        if note:
            print(f"python -m rl.train: {note}", file=sys.stderr)
    os.makedirs(rd.checkpoints, exist_ok=True)
    write_sealed_json(rd.config, to_dict(cfg))

    torch.manual_seed(cfg.seed)
    torch.set_num_threads(max(1, cfg.torch_threads))
    env = HumanoidEnv(cfg.env, seed=cfg.seed, backend=cfg.backend, device=cfg.device)
    runner = TrainingRunner(
        RslRlVecEnv(env),  # on the env's device (warp: the simulation's), as PPO
        rsl_rl_config(cfg),
        cfg,
        progress=progress,
        stop_when_walks=stop_when_walks,
        max_wall_s=max_wall_s,
        confirm_walk=confirm_walk,
    )
    if ck is not None:
        try:
            runner.load_state(ck)
        except CheckpointMismatch as exc:
            msg = f"--resume: the networks in {ckpt_path} do not fit this run ({exc})"
            raise TrainError(msg.splitlines()[0]) from None
    runner.learn(max(0, cfg.iterations - runner.iterations_done))
    sig = runner.stop_signal
    return {
        "iterations": runner.iterations_done,
        "mean_step_reward": runner.mean_reward,
        "out": out,
        "policy": rd.policy,
        "wall_s": runner.wall(),
        "walk_tests": runner.walk_tests,
        "walked_at": runner.walked_at,
        "stopped": sig is not None,
        "signal": signal.Signals(sig).name if sig is not None else None,
    }


#: rl.train's own flags -> the short names of ``rl.overrides.ALIASES`` they set (argparse dest -> alias)
FLAG_ALIASES = {
    "envs": "num_envs",
    "iterations": "iterations",
    "seed": "seed",
    "library": "library",
    "robot": "robot_dir",
    "pd_hz": "pd_hz",
    "rsi": "reference_state_init",
    "auto_balance": "auto_balance",
    "balance_tracking": "balance_tracking",
    "save_interval": "save_interval",
    "jobs": "sim_threads",
    "torch_threads": "torch_threads",
    "symmetry": "symmetry",
    "walk_test_every": "walk_test_interval",
    "learning_rate": "learning_rate",
    "backend": "backend",
    "device": "device",
}

_EPILOG = """any setting of the config: --PATH VALUE (or --PATH=VALUE), e.g.
  --reward.tracking_lin_vel.weight 3   --reward.tracking_lin_vel.sigma 0.5
  --env.commands.vx=-0.5,0.5   --ppo.entropy_coef 0.005   --event.push_base.interval_s 4
(--list-paths prints every path with its value; docs/rl.md "Rewards")"""


def _dotted(p: argparse.ArgumentParser, rest: list[str]) -> list[tuple[str, str]]:
    """``--a.b VALUE`` / ``--a.b=VALUE`` tokens -> [(path, value)] (p.error for anything else)."""
    out, i = [], 0
    while i < len(rest):
        tok = rest[i]
        if not tok.startswith("--") or "." not in tok.split("=", 1)[0]:
            p.error(f"unrecognized arguments: {' '.join(rest[i:])}")
        if "=" in tok:
            path, value = tok[2:].split("=", 1)
            i += 1
        elif i + 1 < len(rest):
            path, value = tok[2:], rest[i + 1]
            i += 2
        else:
            p.error(f"{tok}: expected a value")
        out.append((path, value))
    return out


def parse_args(argv=None) -> argparse.Namespace:
    p = Parser(
        prog="python -m rl.train",
        description="PPO training of a humanoid walking policy.",
        epilog=_EPILOG,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument("--preset", required=True, choices=preset_names(), help="reward preset (rl.presets)")
    p.add_argument(
        "--recipe",
        default="fast",
        choices=RECIPES,
        help="fast (shaping terms, curriculum, 250 Hz, docs/rl.md) or paper (Tables II and III)",
    )
    p.add_argument(
        "--walk-test-every",
        type=int,
        default=None,
        help="run the walking test every K iterations (default 50 for fast, 0 = never for paper)",
    )
    p.add_argument("--envs", type=int, default=None, help="number of parallel envs (default: fast 1024, paper 512)")
    p.add_argument(
        "--iterations", type=int, default=None, help="PPO iterations (default: the preset's, fast recipe; paper 1500)"
    )
    add_out(p, "run directory (default runs/<preset>)")
    p.add_argument("--resume", action="store_true", help="continue the run in --out from its checkpoint")
    p.add_argument("--seed", type=int, default=None, help="random seed (default 1; on --resume: the run's)")
    p.add_argument(
        "--library", default=None, help="gait library (HDF5) for gait1/gait2 (default: the robot's bundled library.h5)"
    )
    p.add_argument("--robot", default=None, help="robot directory (default robots/humanoid23)")
    p.add_argument(
        "--pd-hz",
        type=float,
        default=None,
        choices=[1000.0, 500.0, 250.0],
        help="PD/physics rate [Hz] (default: fast 250, paper 1000)",
    )
    p.add_argument("--rsi", type=float, default=None, help="probability of reference state initialisation")
    p.add_argument("--auto-balance", action="store_true", default=None, help="adapt imitation/tracking weights")
    p.add_argument(
        "--balance-tracking",
        default=None,
        type=parse_tracking_terms,
        metavar="TERM[,TERM]",
        help="the tracking terms balanced against imitation (default both: tracking_lin_vel,tracking_ang_vel)",
    )
    p.add_argument("--no-randomization", action="store_true", help="disable pushes and friction/mass randomisation")
    p.add_argument(
        "--save-interval", type=int, default=None, help="iterations between checkpoints (default: the recipe's)"
    )
    add_jobs(p, "MuJoCo threads (default: all CPUs)")
    p.add_argument("--threads", dest="jobs", type=int, default=None, help=argparse.SUPPRESS)  # old spelling
    p.add_argument(
        "--torch-threads",
        type=int,
        default=None,
        help="torch threads for the PPO update and inference (default: fast 2, paper 1)",
    )
    p.add_argument(
        "--symmetry",
        default=None,
        choices=("none", "augment", "loss"),
        help="sagittal symmetry: mirrored samples (augment) or a mirror loss (default none)",
    )
    p.add_argument(
        "--weight",
        action="append",
        default=None,
        metavar="TERM=W",
        help="set a reward term's weight (repeatable; on --resume the run continues with it)",
    )
    p.add_argument(
        "--learning-rate",
        type=float,
        default=None,
        help="PPO learning rate (fixed schedule: also on --resume; default: the recipe's)",
    )
    p.add_argument(
        "--backend",
        default=None,
        choices=("mujoco", "warp"),
        help="physics: mujoco (CPU, default) or warp (MuJoCo Warp on --device; pip install 'gaitopt[warp]')",
    )
    p.add_argument(
        "--device", default=None, help="warp backend device, also PPO's: cpu, cuda, cuda:K (default: a GPU if any)"
    )
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.add_argument("--list-paths", action="store_true", help="print every config path with its value, and exit")
    a, rest = p.parse_known_args(argv)
    a.overrides = _dotted(p, rest)
    if a.device is not None and (a.backend or "mujoco") == "mujoco" and a.device != "cpu":
        p.error(f"--device {a.device} needs --backend warp (the mujoco backend runs on the CPU)")
    for name in ("envs", "iterations", "save_interval", "torch_threads"):
        v = getattr(a, name)
        if v is not None and v < 1:
            p.error(f"--{name.replace('_', '-')} must be >= 1, got {v}")
    if a.walk_test_every is not None and a.walk_test_every < 0:
        p.error("--walk-test-every must be >= 0")
    if a.jobs is not None and a.jobs < 0:
        p.error("--jobs must be >= 0")
    if a.rsi is not None and not 0.0 <= a.rsi <= 1.0:
        p.error(f"--rsi must be in [0, 1], got {a.rsi}")
    if a.library is not None and not os.path.isfile(a.library):
        p.error(f"--library {a.library!r}: no such file")
    if a.learning_rate is not None and not 0 < a.learning_rate < float("inf"):
        p.error(f"--learning-rate must be > 0 and finite, got {a.learning_rate}")
    try:
        a.weight = parse_weights(a.weight)
        config_from_args(a)  # every value checked before any work (OverrideError: a path or value)
    except ValueError as exc:
        p.error(str(exc).splitlines()[0])
    if a.list_paths:
        print_paths(config_from_args(a))
        p.exit(0)
    return a


def print_paths(cfg: TrainConfig) -> None:
    """Every settable path of ``cfg`` with its value (``--list-paths``)."""
    from rl.overrides import get_path, paths

    d = to_dict(cfg)
    for path in paths(cfg):
        print(f"{path} = {get_path(d, path)}")


def parse_tracking_terms(text: str) -> tuple[str, ...]:
    """``--balance-tracking``: comma-separated tracking terms (argparse type; a one-line error if unknown)."""
    try:
        return check_tracking_terms(t.strip() for t in text.split(",") if t.strip())
    except ValueError as exc:
        raise argparse.ArgumentTypeError(str(exc)) from None


def parse_weights(items: list[str] | None) -> dict[str, float] | None:
    """``["tracking_ang_vel=3", ...]`` -> {"tracking_ang_vel": 3.0, ...} (None for none); ValueError if malformed."""
    if not items:
        return None
    out = {}
    for item in items:
        name, sep, value = item.partition("=")
        try:
            out[name.strip()] = float(value)
        except ValueError:
            sep = ""
        if not sep or not name.strip():
            raise ValueError(f"--weight {item!r}: expected TERM=NUMBER")
        if out[name.strip()] != out[name.strip()] or abs(out[name.strip()]) == float("inf"):
            raise ValueError(f"--weight {item!r}: not a finite number")
    check_terms(out)
    return out


def config_from_args(a: argparse.Namespace) -> TrainConfig:
    """The run's config: the preset under the recipe, then the flags (:data:`FLAG_ALIASES`), then the
    dotted overrides in command-line order (``rl.overrides``); ValueError naming a bad one."""
    from rl.overrides import apply_overrides

    cfg = apply_preset(default_config(a.recipe), a.preset)
    kw = {alias: getattr(a, dest) for dest, alias in FLAG_ALIASES.items()}
    cfg = with_overrides(
        cfg,
        **kw,
        out=a.out or os.path.join("runs", a.preset),
        randomization=False if a.no_randomization else None,
        weights=a.weight,
    )
    return check_config(apply_overrides(cfg, getattr(a, "overrides", [])))


def main(argv=None) -> int:
    from gaitopt.gaits.library import LibraryError
    from gaitopt.robot import RobotError
    from rl.backend import BackendError
    from rl.env import EnvConfigError

    a = parse_args(argv)
    try:
        cfg = config_from_args(a)
        if a.out is None:  # the default runs/<preset>: its parent is the toolkit's own
            os.makedirs(os.path.dirname(cfg.out), exist_ok=True)
        summary = train(cfg, resume=a.resume, progress=not a.no_progress)
    except KeyboardInterrupt:  # a second Ctrl-C, or one before training started
        print("interrupted; resume from the last saved checkpoint with --resume", file=sys.stderr)
        return 130
    except (TrainError, PresetError, LibraryError, EnvConfigError, RobotError, BackendError, OSError) as exc:
        msg = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
        print(f"python -m rl.train: error: {msg}", file=sys.stderr)
        return 2
    if summary.get("stopped"):
        sig = summary["signal"]
        print(
            f"python -m rl.train: stopped by {sig} after {summary['iterations']} iterations (checkpoint "
            f"saved, policy exported to {summary['policy']}); continue with --resume",
            file=sys.stderr,
        )
        return 130 if sig == "SIGINT" else 143
    r = summary["mean_step_reward"]
    last = f"mean step reward {r:.4f}" if r == r else "no new iterations (exported the checkpoint)"
    print(f"done: {summary['iterations']} iterations, {last}; policy in {summary['policy']}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
