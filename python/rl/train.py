"""PPO training of a walking policy (rsl-rl-lib) on the batched MuJoCo env.

    python -m rl.train --preset gait2 --library gaits.h5 [--envs N] [--iterations K]
                       [--out runs/NAME] [--resume] [--seed S] [--pd-hz 1000|500|250] [--recipe fast|paper]
                       [--rsi P] [--auto-balance [--balance-tracking TERMS]] [--no-randomization]
                       [--backend mujoco|warp] [--device cpu|cuda|cuda:K]

Writes under ``--out``: ``config.json`` (sealed), ``checkpoints/last.pt`` (atomic, every
``--save-interval`` iterations and at the end; self-checking, holding the run config, see
``rl.checkpoint``), TensorBoard logs in ``tb/``, and the exported
policy in ``policy/`` (see ``rl.policy``).  ``--resume`` continues from
``checkpoints/last.pt`` after a kill; SIGTERM makes it finish the iteration, save, export
and exit 143 (the environments restart from fresh
episodes; networks, optimiser, iteration, balancer and RNG streams are restored).
A training holds the lock of ``--out`` (``gaitopt.locks``) for its whole life: a second one
into the same folder is refused, naming the first.
"""

from __future__ import annotations

import argparse
import contextlib
import io
import json
import os
import signal
import sys
import threading
import time
from dataclasses import replace

from gaitopt.cliargs import Parser, add_jobs, add_out
from gaitopt.provenance import git_commit, machine
from rl.checkpoint import load_checkpoint, save_checkpoint
from rl.config import (
    TrainConfig,
    apply_preset,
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
    """The rsl-rl 5 train_cfg dict for ``PPO.construct_algorithm``."""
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
        "multi_gpu": None,
    }


def policy_metadata(env, cfg: TrainConfig, weights: dict, iteration: int, balancer_state: dict | None) -> dict:
    """Everything a deployment needs to run the policy (written to policy.json)."""
    rb, c = env.robot, cfg.env.control
    lib = env.library
    return {
        "preset": cfg.env.rewards.preset,
        "iterations": iteration,
        "num_obs": env.num_obs,
        "num_actions": env.num_actions,
        "observation_layout": [[n, s] for n, s in env.observation_layout],
        "observation_scales": cfg.env.observation.as_dict(),
        "observation_conventions": "rl.observation.build_observation (quat wxyz; lin vel world->body; "
        "ang vel body; joint pos relative to standing_q)",
        "joint_names": list(rb.joint_names),
        "standing_q": [float(x) for x in rb.standing_q],
        "standing_base_height": float(rb.standing_base_height),
        "pd_gains": {"kp": [float(x) for x in rb.kp], "kd": [float(x) for x in rb.kd]},
        "torque_limit": [float(x) for x in rb.torque_limit],
        "control": {
            "policy_hz": c.policy_hz,
            "pd_hz": c.pd_hz,
            "decimation": c.decimation,
            "action_scale": c.action_scale,
            "action_clip": c.action_clip,
            "target": "standing_q + action_scale * clip(action, -action_clip, action_clip)",
        },
        "commands": to_dict(cfg.env.commands),
        "gait_frequency": "library" if lib is not None else cfg.env.commands.default_gait_frequency,
        "reward_weights": dict(weights),
        "preset_weights": dict(cfg.env.rewards.weights),
        "balancer": balancer_state,
        "library": None if lib is None else {"path": lib.path, "sha256": lib.sha256, "synthetic": lib.synthetic},
        "robot": {"name": rb.name, "model_hash": rb.model_hash},
        "network": {"hidden_dims": list(cfg.ppo.actor_hidden_dims), "activation": cfg.ppo.activation},
    }


def _rng_state(env):
    """The env's per-step random stream: numpy's bit-generator state as JSON, or a torch generator's
    state tensor (the warp backend)."""
    state = env.rng.state()
    return json.dumps(state) if isinstance(state, dict) else state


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
    """Run PPO; returns a summary dict (iterations, mean reward, out dir, policy dir, walking tests).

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
    from rsl_rl.algorithms import PPO
    from torch.utils.tensorboard import SummaryWriter
    from tqdm import tqdm

    from gaitopt.integrity import write_sealed_json
    from rl.balance import RewardBalancer
    from rl.env import HumanoidEnv
    from rl.policy import export_policy
    from rl.vecenv import RslRlVecEnv
    from rl.walktest import MujocoWalkTest, policy_actor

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
    os.makedirs(os.path.join(out, "checkpoints"), exist_ok=True)
    write_sealed_json(rd.config, to_dict(cfg))

    torch.manual_seed(cfg.seed)
    torch.set_num_threads(max(1, cfg.torch_threads))
    env = HumanoidEnv(cfg.env, seed=cfg.seed, backend=cfg.backend, device=cfg.device)
    venv = RslRlVecEnv(env)  # on the env's device (warp: the simulation's), as PPO
    with contextlib.redirect_stdout(io.StringIO()):  # construct_algorithm prints the networks
        alg = PPO.construct_algorithm(venv.get_observations(), venv, rsl_rl_config(cfg), venv.device)
    balancer = RewardBalancer(cfg.env.balance, dict(cfg.env.rewards.weights))
    start = 0
    wall_before = 0.0  # training wall-clock of earlier sittings [s]
    if ck is not None:
        try:
            alg.load(ck["alg"], None, strict=True)
        except (RuntimeError, KeyError, ValueError) as exc:  # e.g. another robot's joints
            msg = f"--resume: the networks in {ckpt_path} do not fit this run ({exc})"
            raise TrainError(msg.splitlines()[0]) from None
        if cfg.ppo.schedule == "fixed":  # the configured rate (--learning-rate), not the saved one
            for group in alg.optimizer.param_groups:
                group["lr"] = cfg.ppo.learning_rate
            alg.learning_rate = cfg.ppo.learning_rate
        start = int(ck["iteration"]) + 1
        balancer.load_state_dict(ck["balancer"])
        state = ck["env_rng"]
        if isinstance(state, str) == (env.backend.name == "mujoco"):
            env.rng.set_state(json.loads(state) if isinstance(state, str) else state.cpu())
        # else the run moved to the other backend: its env stream starts afresh from the seed
        torch.set_rng_state(ck["torch_rng"].cpu())
        env.weights.update(balancer.weights())
        # the curriculum never restarts below its configured start
        env.command_level = max(float(ck.get("command_level", 0.0)), env.command_level)
        wall_before = float(ck.get("wall_s", 0.0))
        venv.reset()
    t_start = time.perf_counter()

    def wall() -> float:
        return wall_before + time.perf_counter() - t_start

    def save(it: int) -> None:
        w = wall()
        save_checkpoint(
            ckpt_path,
            {
                "alg": alg.save(),
                "iteration": it,
                "balancer": balancer.state_dict(),
                "weights": dict(env.weights),
                "env_rng": _rng_state(env),
                "torch_rng": torch.get_rng_state(),
                "command_level": env.command_level,
                "wall_s": w,
            },
            to_dict(cfg),
            iteration=it,
            wall_s=w,
        )

    walk_test = (
        MujocoWalkTest(cfg.env, cfg.walk_test, robot=env.robot, library=env.library)
        if cfg.walk_test_interval > 0
        else None
    )
    if resume:  # rows of iterations past the checkpoint, left by a killed sitting, are redone
        rd.trim_after(start)
    walk_results: list[dict] = []
    walked_at = None

    writer = SummaryWriter(rd.tb, purge_step=start if resume else None)
    # one line per sitting: throughput differs between hosts, so say which one ran these iterations
    writer.add_text(
        "run/sitting",
        f"{time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())}, commit "
        f"{git_commit() or 'unknown'}, {machine()}, from iteration {start}",
        start,
    )
    obs = venv.get_observations()
    alg.train_mode()
    total = cfg.iterations
    bar = tqdm(
        range(start, total),
        initial=start,
        total=total,
        desc=f"train {cfg.env.rewards.preset}",
        disable=not progress,
        dynamic_ncols=True,
        unit="it",
    )
    mean_reward = float("nan")
    last_pass = 0.0
    it = start - 1
    # SIGTERM (a batch system's kill, `timeout`) or a first Ctrl-C (SIGINT): finish the
    # iteration, checkpoint, export, stop. A second Ctrl-C interrupts at once.
    stop = {"signal": None}

    def _on_term(signum, frame):
        stop["signal"] = signum
        if signum == signal.SIGINT:
            signal.signal(signal.SIGINT, signal.default_int_handler)

    old_handlers = {}
    if threading.current_thread() is threading.main_thread():
        for sig in (signal.SIGTERM, signal.SIGINT):
            old_handlers[sig] = signal.signal(sig, _on_term)
    try:
        for it in bar:
            t0 = time.perf_counter()
            ep_logs: list[dict] = []
            rew_sum = 0.0
            with torch.inference_mode():
                for _ in range(cfg.ppo.num_steps_per_env):
                    actions = alg.act(obs)
                    obs, rewards, dones, extras = venv.step(actions)
                    alg.process_env_step(obs, rewards, dones, extras)
                    rew_sum += rewards.mean()  # a tensor: no device sync per step
                    if extras["log"]:
                        ep_logs.append(extras["log"])
                        balancer.observe(extras["log"])
                t_collect = time.perf_counter() - t0
                alg.compute_returns(obs)
            losses = alg.update()
            t_learn = time.perf_counter() - t0 - t_collect
            mean_reward = float(rew_sum) / cfg.ppo.num_steps_per_env
            if balancer.update(it, env.command_level):
                env.weights.update(balancer.weights())
            # ---- logging
            steps = cfg.env.num_envs * cfg.ppo.num_steps_per_env
            writer.add_scalar("train/mean_step_reward", mean_reward, it)
            writer.add_scalar("perf/collect_steps_per_s", steps / max(t_collect, 1e-9), it)
            writer.add_scalar("perf/learn_time_s", t_learn, it)
            writer.add_scalar("train/learning_rate", alg.learning_rate, it)
            writer.add_scalar("train/action_std", float(alg.get_policy().output_std.detach().mean()), it)
            for k, v in losses.items():
                if v is not None:
                    writer.add_scalar(f"loss/{k}", float(v), it)
            ep_len = float("nan")
            if ep_logs:
                keys = {k for d in ep_logs for k in d if k != "episode/num_done"}
                for k in sorted(keys):
                    vals = [(d[k], d["episode/num_done"]) for d in ep_logs if k in d]
                    mean = sum(v * n for v, n in vals) / max(sum(n for _, n in vals), 1)
                    writer.add_scalar(k, mean, it)
                    if k == "episode/length_s":
                        ep_len = mean
            for k, w in env.weights.items():
                if w != 0.0:
                    writer.add_scalar(f"weights/{k}", w, it)
            writer.add_scalar("curriculum/command_level", env.command_level, it)
            writer.add_scalar("perf/wall_s", wall(), it)
            if walk_test is not None and (it + 1) % cfg.walk_test_interval == 0:
                alg.eval_mode()
                res = walk_test.run(policy_actor(alg.get_policy()))
                alg.train_mode()
                row = {
                    "iteration": it + 1,
                    "samples": (it + 1) * steps,
                    "wall_s": round(wall(), 1),
                    "pass_fraction": res.pass_fraction,
                    "walks": res.walks,
                    **{f"pass_{i}": int(r.passed) for i, r in enumerate(res.results)},
                    **{f"lin_err_{i}": round(r.lin_error, 3) for i, r in enumerate(res.results)},
                    **{f"yaw_err_{i}": round(r.yaw_error, 3) for i, r in enumerate(res.results)},
                    **{f"falls_{i}": r.falls for i, r in enumerate(res.results)},
                }
                walk_results.append(row)
                rd.append_walk_row(row)
                writer.add_scalar("walktest/pass_fraction", res.pass_fraction, it)
                writer.add_scalar("walktest/walks", float(res.walks), it)
                bar.write(
                    f"walking test at iteration {it + 1} ({wall() / 60:.1f} min): "
                    f"pass {res.pass_fraction:.2f}{' - WALKS' if res.walks else ''}"
                )
                last_pass = res.pass_fraction
                if res.walks and walked_at is None:
                    confirmed = True
                    if confirm_walk is not None:
                        check_dir = rd.policy_check
                        export_policy(
                            alg.get_policy(),
                            check_dir,
                            policy_metadata(
                                env, cfg, dict(env.weights), it + 1, balancer.state_dict() if balancer.active else None
                            ),
                        )
                        confirmed = bool(confirm_walk(check_dir, row))
                        bar.write(f"  confirmation at iteration {it + 1}: {'walks' if confirmed else 'does not walk'}")
                    if confirmed:
                        walked_at = row
            bar.set_postfix(
                rew=f"{mean_reward:.4f}",
                ep_s=f"{ep_len:.2f}",
                sps=f"{steps / max(t_collect + t_learn, 1e-9):.0f}",
                lvl=f"{env.command_level:.2f}",
                **({"walk": f"{last_pass:.2f}"} if walk_results else {}),
            )
            if (it + 1) % cfg.save_interval == 0:
                save(it)
            if (
                stop["signal"] is not None
                or (stop_when_walks and walked_at is not None)
                or (max_wall_s is not None and wall() >= max_wall_s)
            ):
                break
    finally:
        bar.close()
        for sig, handler in old_handlers.items():
            signal.signal(sig, handler)
    writer.close()
    if it >= start:
        save(it)
    meta = policy_metadata(env, cfg, dict(env.weights), it + 1, balancer.state_dict() if balancer.active else None)
    policy_dir = rd.policy
    export_policy(alg.get_policy(), policy_dir, meta)
    return {
        "iterations": it + 1,
        "mean_step_reward": mean_reward,
        "out": out,
        "policy": policy_dir,
        "wall_s": wall(),
        "walk_tests": walk_results,
        "walked_at": walked_at,
        "stopped": stop["signal"] is not None,
        "signal": signal.Signals(stop["signal"]).name if stop["signal"] is not None else None,
    }


def parse_args(argv=None) -> argparse.Namespace:
    p = Parser(prog="python -m rl.train", description="PPO training of a humanoid walking policy.")
    p.add_argument("--preset", required=True, choices=preset_names(), help="reward preset (presets.yaml)")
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
    p.add_argument("--iterations", type=int, default=None, help="PPO iterations (default 1500)")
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
    a = p.parse_args(argv)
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
    except ValueError as exc:
        p.error(str(exc))
    return a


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
    cfg = apply_preset(default_config(a.recipe), a.preset)
    if a.walk_test_every is not None:
        cfg = replace(cfg, walk_test_interval=a.walk_test_every)
    if a.torch_threads is not None:
        cfg = replace(cfg, torch_threads=a.torch_threads)
    if a.symmetry is not None:
        cfg = replace(cfg, ppo=replace(cfg.ppo, symmetry=a.symmetry))
    cfg = with_overrides(
        cfg,
        num_envs=a.envs,
        iterations=a.iterations,
        out=a.out or os.path.join("runs", a.preset),
        seed=a.seed,
        library=a.library,
        robot_dir=a.robot,
        pd_hz=a.pd_hz,
        reference_state_init=a.rsi,
        auto_balance=a.auto_balance,
        balance_tracking=a.balance_tracking,
        randomization=False if a.no_randomization else None,
        save_interval=a.save_interval,
        sim_threads=a.jobs,
        weights=a.weight,
        learning_rate=a.learning_rate,
        backend=a.backend,
        device=a.device,
    )
    return cfg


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
