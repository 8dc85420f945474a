"""The training loop: rsl-rl's ``OnPolicyRunner`` with our run folder, checkpoints and hooks.

:class:`TrainingRunner` subclasses ``rsl_rl.runners.OnPolicyRunner`` (rsl-rl-lib 5.5.1) and
keeps its :meth:`~rsl_rl.runners.OnPolicyRunner.learn` loop: rollouts, returns, PPO updates
and their timing are rsl-rl's.  ``learn`` talks to the outside only through its logger, which
it calls when it starts, after every environment step and after every update; the runner puts
a logger there (:class:`_Hooks`) that hands these three calls to its own hooks:

* :meth:`TrainingRunner.on_start`: the TensorBoard writer (``RunDir.tb``; a text
  ``run/sitting`` per sitting: date, commit, host, first iteration) and the tqdm bar.
* :meth:`TrainingRunner.on_step`: the step reward's sum, and the per-episode means of the
  episodes that ended (``extras["log"]``), which the reward balancer observes.
* :meth:`TrainingRunner.on_iteration`: the balancer's update (its weights go into the env),
  the scalars (``train/mean_step_reward``, ``train/learning_rate``, ``train/action_std``,
  ``perf/collect_steps_per_s``, ``perf/learn_time_s``, ``perf/wall_s``, ``loss/*``,
  ``episode/*``, ``weights/*``, ``curriculum/command_level``), the walking test every
  ``walk_test_interval`` iterations (``walktest/*``, ``walktest.csv``, ``confirm_walk``), the
  bar, a checkpoint every ``save_interval`` iterations, and the stop rules (a signal,
  ``stop_when_walks``, ``max_wall_s``), which end ``learn`` after the iteration.

Nothing goes to stdout (rsl-rl's own logger prints every iteration and writes git diffs: it
is not used).  :meth:`TrainingRunner.save` and :meth:`TrainingRunner.load` use our sealed
checkpoint (``rl.checkpoint``) instead of rsl-rl's bare ``torch.save``, and each save rewrites
the run's ``status.json`` (``RunDir.write_status``).  :meth:`TrainingRunner.learn` adds
SIGTERM / first Ctrl-C handling (finish the iteration, then stop), the final save and the
policy export (``rl.policy``).
"""

from __future__ import annotations

import contextlib
import io
import json
import signal
import threading
import time

import torch
from rsl_rl.runners import OnPolicyRunner
from rsl_rl.utils.logger import Logger
from torch.utils.tensorboard import SummaryWriter
from tqdm import tqdm

from gaitopt.integrity import IntegrityError
from gaitopt.provenance import git_commit, machine
from rl.balance import RewardBalancer
from rl.checkpoint import load_checkpoint, save_checkpoint
from rl.config import TrainConfig, to_dict
from rl.policy import export_policy
from rl.rundir import RunDir
from rl.walktest import MujocoWalkTest, policy_actor

__all__ = ["TrainingRunner", "CheckpointMismatch", "policy_metadata"]


class CheckpointMismatch(ValueError):
    """The networks of a checkpoint do not fit this run (e.g. another robot's joints)."""


class _Stop(Exception):
    """Raised by :meth:`TrainingRunner.on_iteration` to end ``learn`` after the iteration."""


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


class _Hooks(Logger):
    """The logger ``OnPolicyRunner.learn`` calls, forwarding its three calls to the runner's hooks.

    ``writer`` stays None: with a writer, ``learn`` would also save rsl-rl's own ``model_<it>.pt``
    files into the log folder on rsl-rl's schedule; the runner saves its sealed checkpoint on ours.
    """

    def __init__(self, runner: TrainingRunner) -> None:
        super().__init__(
            log_dir=runner.run.tb,
            cfg=runner.cfg,
            env_cfg=runner.env.cfg,
            num_envs=runner.env.num_envs,
            is_distributed=False,
            gpu_world_size=1,
            gpu_global_rank=0,
            device=runner.device,
        )
        self.runner = runner

    def init_logging_writer(self) -> None:
        self.runner.on_start()

    def process_env_step(self, rewards, dones, extras, intrinsic_rewards=None) -> None:
        self.runner.on_step(rewards, extras)

    def log(self, it, collect_time, learn_time, loss_dict, learning_rate, action_std, **_) -> None:
        self.runner.on_iteration(it, collect_time, learn_time, loss_dict, learning_rate, action_std)


class TrainingRunner(OnPolicyRunner):
    """PPO on a :class:`rl.vecenv.RslRlVecEnv` into the run folder ``cfg.out``.

    Args:
        env: the rsl-rl env (its ``env`` the :class:`rl.env.HumanoidEnv`); PPO runs on its device.
        train_cfg: the rsl-rl config dict (``rl.train.rsl_rl_config``).
        cfg: the run's config.
        progress: show the tqdm bar.
        stop_when_walks: stop after the first (confirmed) walking-test pass.
        max_wall_s: stop once the training wall-clock of all sittings reaches it.
        confirm_walk: ``(policy_dir, row) -> bool``, asked at a pass (see ``rl.train.train``).

    ``iterations_done`` counts the iterations done (the checkpoint's after :meth:`load` or
    :meth:`load_state`, where rsl-rl's ``current_learning_iteration``, the first iteration
    ``learn`` runs, is set to it too).  ``walk_tests`` and ``walked_at`` are this sitting's;
    status.json also lists the earlier sittings' tests and pass.
    """

    def __init__(
        self,
        env,
        train_cfg: dict,
        cfg: TrainConfig,
        *,
        progress: bool = True,
        stop_when_walks: bool = False,
        max_wall_s: float | None = None,
        confirm_walk=None,
    ) -> None:
        self.run_cfg = cfg
        self.run = RunDir(cfg.out)
        with contextlib.redirect_stdout(io.StringIO()):  # construct_algorithm prints the networks
            super().__init__(env, train_cfg, log_dir=self.run.tb, device=env.device)
        self.logger = _Hooks(self)
        self.humanoid = env.env
        self.progress, self.stop_when_walks, self.max_wall_s = progress, stop_when_walks, max_wall_s
        self.confirm_walk = confirm_walk
        self.balancer = RewardBalancer(cfg.env.balance, dict(cfg.env.rewards.weights))
        self.walk_test = (
            MujocoWalkTest(cfg.env, cfg.walk_test, robot=self.humanoid.robot, library=self.humanoid.library)
            if cfg.walk_test_interval > 0
            else None
        )
        self.samples_per_iteration = cfg.env.num_envs * cfg.ppo.num_steps_per_env
        self.iterations_done = 0
        self.mean_reward = float("nan")  # of the last iteration's steps
        self.walk_tests: list[dict] = []  # this sitting's walktest.csv rows
        self.walked_at: dict | None = None  # this sitting's first confirmed pass (its row)
        self.earlier_walk_tests: list[dict] = []  # earlier sittings' tests (walktest.csv), for status.json
        self.earlier_walked_at: int | None = None
        self.stop_signal: int | None = None
        self.writer = self.bar = None
        self._rew_sum, self._ep_logs = 0.0, []
        self._wall_before, self._t0 = 0.0, time.perf_counter()

    def wall(self) -> float:
        """Training wall-clock of all sittings [s]."""
        return self._wall_before + time.perf_counter() - self._t0

    # ------------------------------------------------------------------ checkpoints
    def save(self, path: str | None = None, *, finished: bool = False) -> None:
        """Write the sealed checkpoint of the iterations done (default: the run's), and ``status.json``."""
        it, w, env = self.iterations_done - 1, self.wall(), self.humanoid
        state = {
            "alg": self.alg.save(),
            "iteration": it,
            "balancer": self.balancer.state_dict(),
            "weights": dict(env.weights),
            "env_rng": _rng_state(env),
            "torch_rng": torch.get_rng_state(),
            "command_level": env.command_level,
            "wall_s": w,
        }
        save_checkpoint(
            self.run.checkpoint if path is None else path, state, to_dict(self.run_cfg), iteration=it, wall_s=w
        )
        self.run.write_status(
            preset=self.run_cfg.env.rewards.preset,
            iterations=self.iterations_done,
            samples=self.iterations_done * self.samples_per_iteration,
            wall_s=w,
            walk_tests=self.earlier_walk_tests + self.walk_tests,
            walked_at=self.earlier_walked_at if self.earlier_walked_at is not None else self._walked_iteration(),
            finished=finished,
        )

    def _walked_iteration(self) -> int | None:
        return None if self.walked_at is None else int(self.walked_at["iteration"])

    def load(self, path: str, load_cfg: dict | None = None, strict: bool = True, map_location=None) -> dict:
        """Continue from the sealed checkpoint ``path`` (verified before unpickling); its header."""
        ck, header = load_checkpoint(path, map_location=map_location)
        self.load_state(ck, load_cfg, strict)
        return header

    def load_state(self, ck: dict, load_cfg: dict | None = None, strict: bool = True) -> None:
        """Continue the run from a checkpoint's payload ``ck``: networks and optimiser, iteration,
        balancer, RNG streams, curriculum level, wall-clock; the walking-test rows past it are
        trimmed (``RunDir.trim_after``).  CheckpointMismatch if the networks do not fit."""
        cfg, env, alg = self.run_cfg, self.humanoid, self.alg
        try:
            alg.load(ck["alg"], load_cfg, strict)
        except (RuntimeError, KeyError, ValueError) as exc:  # e.g. another robot's joints
            raise CheckpointMismatch(str(exc)) from None
        if cfg.ppo.schedule == "fixed":  # the configured rate (--learning-rate), not the saved one
            for group in alg.optimizer.param_groups:
                group["lr"] = cfg.ppo.learning_rate
            alg.learning_rate = cfg.ppo.learning_rate
        self.iterations_done = self.current_learning_iteration = int(ck["iteration"]) + 1
        self.balancer.load_state_dict(ck["balancer"])
        state = ck["env_rng"]
        if isinstance(state, str) == (env.backend.name == "mujoco"):
            env.rng.set_state(json.loads(state) if isinstance(state, str) else state.cpu())
        # else the run moved to the other backend: its env stream starts afresh from the seed
        torch.set_rng_state(ck["torch_rng"].cpu())
        env.weights.update(self.balancer.weights())
        # the curriculum never restarts below its configured start
        env.command_level = max(float(ck.get("command_level", 0.0)), env.command_level)
        self._wall_before, self._t0 = float(ck.get("wall_s", 0.0)), time.perf_counter()
        self.env.reset()
        self._load_earlier_walk_tests()

    def _load_earlier_walk_tests(self) -> None:
        """The walking tests of earlier sittings, for status.json: walktest.csv's rows up to the
        checkpoint, and the confirmed pass of the previous status.json (if any and not past it)."""
        done = self.iterations_done
        self.run.trim_after(done)  # rows of iterations past the checkpoint, left by a killed sitting, are redone
        self.earlier_walk_tests = []
        for r in self.run.walk_rows(up_to=done):
            try:
                self.earlier_walk_tests.append(
                    {
                        "iteration": int(r["iteration"]),
                        "wall_s": float(r["wall_s"]),
                        "pass_fraction": float(r["pass_fraction"]),
                        "walks": r["walks"] == "True",
                    }
                )
            except (KeyError, TypeError, ValueError):
                continue
        try:
            walked = (self.run.status() or {}).get("walked_at")
        except IntegrityError:
            walked = None
        self.earlier_walked_at = walked if isinstance(walked, int) and walked <= done else None

    # ------------------------------------------------------------------ the loop
    def learn(self, num_learning_iterations: int, init_at_random_ep_len: bool = False) -> None:
        """rsl-rl's loop for up to ``num_learning_iterations`` iterations, then the final save (if
        any iteration ran) and the policy export.  SIGTERM or a first Ctrl-C (SIGINT) finish the
        iteration and stop (``stop_signal``); a second Ctrl-C raises KeyboardInterrupt at once."""
        start = self.iterations_done
        old_handlers = {}
        if threading.current_thread() is threading.main_thread():
            for sig in (signal.SIGTERM, signal.SIGINT):
                old_handlers[sig] = signal.signal(sig, self._on_signal)
        try:
            super().learn(num_learning_iterations, init_at_random_ep_len)
        except _Stop:
            pass
        finally:
            if self.bar is not None:
                self.bar.close()
            for sig, handler in old_handlers.items():
                signal.signal(sig, handler)
            if self.writer is not None:
                self.writer.close()
        if self.iterations_done > start:
            self.save(finished=self.stop_signal is None)
        self.export(self.run.policy)

    def _on_signal(self, signum, frame) -> None:
        self.stop_signal = signum
        if signum == signal.SIGINT:
            signal.signal(signal.SIGINT, signal.default_int_handler)

    def export(self, policy_dir: str) -> None:
        """Export the current policy with its metadata (``rl.policy.export_policy``)."""
        b = self.balancer
        meta = policy_metadata(
            self.humanoid,
            self.run_cfg,
            dict(self.humanoid.weights),
            self.iterations_done,
            b.state_dict() if b.active else None,
        )
        export_policy(self.alg.get_policy(), policy_dir, meta)

    # ------------------------------------------------------------------ hooks (called by learn through _Hooks)
    def on_start(self) -> None:
        start, total = self.current_learning_iteration, self.run_cfg.iterations
        self.writer = SummaryWriter(self.run.tb, purge_step=start or None)
        # one line per sitting: throughput differs between hosts, so say which one ran these iterations
        self.writer.add_text(
            "run/sitting",
            f"{time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())}, commit "
            f"{git_commit() or 'unknown'}, {machine()}, from iteration {start}",
            start,
        )
        self.bar = tqdm(
            total=total,
            initial=start,
            desc=f"train {self.run_cfg.env.rewards.preset}",
            disable=not self.progress,
            dynamic_ncols=True,
            unit="it",
        )
        self._rew_sum, self._ep_logs = 0.0, []

    def on_step(self, rewards: torch.Tensor, extras: dict) -> None:
        self._rew_sum += rewards.mean()  # a tensor: no device sync per step
        if extras["log"]:
            self._ep_logs.append(extras["log"])
            self.balancer.observe(extras["log"])

    def on_iteration(self, it, collect_time, learn_time, loss_dict, learning_rate, action_std) -> None:
        cfg, env = self.run_cfg, self.humanoid
        self.iterations_done = it + 1
        self.mean_reward = float(self._rew_sum) / cfg.ppo.num_steps_per_env
        if self.balancer.update(it, env.command_level):
            env.weights.update(self.balancer.weights())
        ep_len = self._log_scalars(it, collect_time, learn_time, loss_dict, learning_rate, action_std)
        self._rew_sum, self._ep_logs = 0.0, []
        if self.walk_test is not None and (it + 1) % cfg.walk_test_interval == 0:
            self._walk_test(it)
        steps = self.samples_per_iteration
        last = self.walk_tests[-1]["pass_fraction"] if self.walk_tests else None
        self.bar.set_postfix(
            rew=f"{self.mean_reward:.4f}",
            ep_s=f"{ep_len:.2f}",
            sps=f"{steps / max(collect_time + learn_time, 1e-9):.0f}",
            lvl=f"{env.command_level:.2f}",
            **({"walk": f"{last:.2f}"} if last is not None else {}),
        )
        self.bar.update(1)
        if (it + 1) % cfg.save_interval == 0:
            self.save()
        if (
            self.stop_signal is not None
            or (self.stop_when_walks and self.walked_at is not None)
            or (self.max_wall_s is not None and self.wall() >= self.max_wall_s)
        ):
            raise _Stop

    def _log_scalars(self, it, collect_time, learn_time, loss_dict, learning_rate, action_std) -> float:
        """The iteration's TensorBoard scalars; the mean episode length [s] of the episodes that ended (nan)."""
        w, env = self.writer, self.humanoid
        w.add_scalar("train/mean_step_reward", self.mean_reward, it)
        w.add_scalar("perf/collect_steps_per_s", self.samples_per_iteration / max(collect_time, 1e-9), it)
        w.add_scalar("perf/learn_time_s", learn_time, it)
        w.add_scalar("train/learning_rate", learning_rate, it)
        w.add_scalar("train/action_std", float(action_std.detach().mean()), it)
        for k, v in loss_dict.items():
            if v is not None:
                w.add_scalar(f"loss/{k}", float(v), it)
        ep_len = float("nan")
        logs = self._ep_logs
        for k in sorted({k for d in logs for k in d if k != "episode/num_done"}):
            vals = [(d[k], d["episode/num_done"]) for d in logs if k in d]
            mean = sum(v * n for v, n in vals) / max(sum(n for _, n in vals), 1)
            w.add_scalar(k, mean, it)
            if k == "episode/length_s":
                ep_len = mean
        for k, weight in env.weights.items():
            if weight != 0.0:
                w.add_scalar(f"weights/{k}", weight, it)
        w.add_scalar("curriculum/command_level", env.command_level, it)
        w.add_scalar("perf/wall_s", self.wall(), it)
        return ep_len

    def _walk_test(self, it: int) -> None:
        """The walking test of the deterministic policy after iteration ``it``: its row in
        walktest.csv and TensorBoard; a pass, once confirmed, is ``walked_at``."""
        alg = self.alg
        alg.eval_mode()
        res = self.walk_test.run(policy_actor(alg.get_policy()))
        alg.train_mode()
        row = {
            "iteration": it + 1,
            "samples": (it + 1) * self.samples_per_iteration,
            "wall_s": round(self.wall(), 1),
            "pass_fraction": res.pass_fraction,
            "walks": res.walks,
            **{f"pass_{i}": int(r.passed) for i, r in enumerate(res.results)},
            **{f"lin_err_{i}": round(r.lin_error, 3) for i, r in enumerate(res.results)},
            **{f"yaw_err_{i}": round(r.yaw_error, 3) for i, r in enumerate(res.results)},
            **{f"falls_{i}": r.falls for i, r in enumerate(res.results)},
        }
        self.walk_tests.append(row)
        self.run.append_walk_row(row)
        self.writer.add_scalar("walktest/pass_fraction", res.pass_fraction, it)
        self.writer.add_scalar("walktest/walks", float(res.walks), it)
        self.bar.write(
            f"walking test at iteration {it + 1} ({self.wall() / 60:.1f} min): "
            f"pass {res.pass_fraction:.2f}{' - WALKS' if res.walks else ''}"
        )
        if res.walks and self.walked_at is None:
            confirmed = True
            if self.confirm_walk is not None:
                self.export(self.run.policy_check)
                confirmed = bool(self.confirm_walk(self.run.policy_check, row))
                self.bar.write(f"  confirmation at iteration {it + 1}: {'walks' if confirmed else 'does not walk'}")
            if confirmed:
                self.walked_at = row
