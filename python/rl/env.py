"""Batched humanoid walking environment on MuJoCo or MuJoCo Warp.

N humanoids are stepped together by a physics backend (``rl.backend``): on
"mujoco" (the default) ``mujoco.batch.Batch`` advances every simulation by
``decimation`` physics substeps in one C call on a thread pool, and the arrays are
numpy (float64); on "warp" MuJoCo Warp steps N worlds on a Warp device (a GPU, or
the CPU) and the arrays are torch tensors on that device (float32).  Every other
per-step computation (observations, references, rewards, terminations, resets) is
this module's code, vectorised over the N environments in the backend's array
namespace (``self.xp``, :mod:`gaitopt.arrays`) — the same code on both backends, no
Python loop over environments.

Control: the policy acts at ``policy_hz`` (50 Hz); an action a (N, n) sets the
position targets ``standing_q + action_scale * clip(a)`` of the MJCF's position
actuators, which run the PD law at the physics rate (1 kHz; 500 Hz option)
with force limits equal to the torque limits.

See ``docs/rl.md`` for the observation layout, rewards and randomisation.
"""

from __future__ import annotations

import contextlib
import functools
import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from gaitopt.gaits.library import GaitLibrary, bundled_library
from gaitopt.robot.rotations import heading_velocity, quat_mul
from rl.backend import make_backend
from rl.config import EnvConfig
from rl.managers import CommandManager, EventManager, RewardManager, TermError, TerminationManager
from rl.model import as_slice, build_model
from rl.observation import (
    build_observation,
    observation_layout,
    observation_size,
    projected_gravity,
    quat_rotate_inverse,
)
from rl.presets import needs_library
from rl.quantities import StepQuantities


class EnvConfigError(ValueError):
    """The environment configuration cannot be used (e.g. an imitation preset without a library)."""


@dataclass
class StepResult:
    """What :meth:`HumanoidEnv.step` returns (arrays over N envs, in the backend's namespace:
    numpy on "mujoco", torch tensors on the device on "warp").

    obs: (N, D) float32 observation after the step (after resets of done envs).
    reward: (N,) float32.
    done: (N,) bool, episode ended (terminated or timed out) and was reset.
    time_out: (N,) bool, ended by the time limit (for value bootstrapping).
    log: scalar diagnostics (Python floats), incl. per-term per-episode means of the episodes
        that ended in this step (keys ``episode/<term>``, ``episode/rmse_lin_vel_xy`` [m/s] and
        ``episode/rmse_yaw_rate`` [rad/s]: per-episode RMS tracking errors of the instantaneous
        heading-frame planar velocity and world yaw rate, oscillations and falls included; and
        ``episode/mean_err_lin_vel_xy`` / ``episode/mean_err_yaw_rate``: the norm of the per-episode
        mean error, what the walking test judges).
    """

    obs: Any
    reward: Any
    done: Any
    time_out: Any
    log: dict


def _in_backend_mode(method):
    """Run an env method in its backend's mode (torch: inference mode, so that buffers replaced
    inside it stay updatable by later calls)."""

    @functools.wraps(method)
    def wrapper(self, *args, **kwargs):
        with self._mode():
            return method(self, *args, **kwargs)

    return wrapper


class HumanoidEnv:
    """N humanoids walking on flat ground, commanded in (vx, vy, yaw rate).

    Args:
        cfg: the environment configuration.
        seed: seeds the model randomisation and the per-step random numbers.
        robot, library: a loaded robot / gait library (default: from ``cfg``).
        backend: physics backend, "mujoco" (CPU, numpy) or "warp" (MuJoCo Warp, torch).
        device: the warp backend's device ("cpu", "cuda", "cuda:K"; default: a GPU if any).

    Attributes (derived, never configured):
        num_envs: N.
        num_actions: n, number of actuated joints (23).
        observation_layout: list of (name, size) blocks; num_obs: D.
        weights: current reward weights (a copy of the preset's; the
            balancer may adapt the positive ones): ``reward_manager.weights``.
        reward_manager, termination_manager, event_manager, commands_manager: the managers
            of the terms (``rl.managers``).
        xp, device: the array namespace and device of every (N, ...) array.
    """

    def __init__(
        self,
        cfg: EnvConfig,
        seed: int = 0,
        robot=None,
        library: GaitLibrary | None = None,
        backend: str = "mujoco",
        device: str | None = None,
    ) -> None:
        from gaitopt.robot import load_robot

        self.cfg = cfg
        self.robot = robot if robot is not None else load_robot(cfg.robot_dir)
        rb = self.robot
        self.num_envs = int(cfg.num_envs)
        if self.num_envs < 1:
            raise EnvConfigError("num_envs must be >= 1")
        self.num_actions = rb.nu
        self.observation_layout = observation_layout(rb.nu)
        self.num_obs = observation_size(self.observation_layout)
        self.decimation = cfg.control.decimation
        self.dt = cfg.control.policy_dt
        self.max_episode_length = int(round(cfg.termination.episode_length_s / self.dt))
        weights = dict(cfg.rewards.weights)
        gen = np.random.default_rng(seed)

        # ---- gait library: --library FILE, else (presets that need one) the robot's bundled
        # library.h5 if it ships one
        if library is None and cfg.library:
            library = GaitLibrary.open(cfg.library, robot_hash=rb.model_hash)
        bundled = bundled_library(rb.robot_dir)
        if library is None and (needs_library(weights) or cfg.reference_state_init > 0) and bundled:
            library = GaitLibrary.open(bundled, robot_hash=rb.model_hash)
        self.library = library
        if library is not None:
            if set(library.joint_names) != set(rb.joint_names):
                raise EnvConfigError("the gait library's joints differ from the robot's")
            lib_cols = np.array([library.joint_names.index(n) for n in rb.joint_names])
        if needs_library(weights) and library is None:
            raise EnvConfigError(
                f"preset {cfg.rewards.preset!r} has imitation rewards and needs a gait library (--library FILE; "
                f"{bundled} does not exist)"
            )
        if cfg.reference_state_init > 0 and library is None:
            raise EnvConfigError("reference state initialisation needs a gait library (--library FILE)")

        # ---- physics
        try:
            self.model, self.index = build_model(
                rb, cfg.control.pd_hz, *TerminationManager.contact_sets(cfg.termination)
            )
        except ValueError as exc:  # e.g. a robot whose bodies the config's terminations do not name
            raise EnvConfigError(
                f"robot {rb.name}: {exc} (the bodies and subtrees of the illegal_contact termination, "
                "TerminationConfig.terms, are those whose floor contact ends an episode)"
            ) from None
        ix = self.index
        self.backend = make_backend(backend, self.model, self.num_envs, cfg.sim_threads, device)
        be = self.backend
        self.xp, self.device = be.xp, be.device
        self._qpos, self._qvel, self._ctrl = be.qpos, be.qvel, be.ctrl
        self._warm = be.qacc_warmstart
        self._sensordata = be.sensordata
        self._site_xpos = be.site_xpos
        self._subtree_com = be.subtree_com
        self._act_force = be.actuator_force

        def index(idx):  # a slice where contiguous (views), else an index array on the device
            sl = as_slice(idx)
            return sl if isinstance(sl, slice) else be.asarray(sl, np.int64)

        self._qj, self._dqj, self._cj = index(ix.qpos_joint), index(ix.qvel_joint), index(ix.ctrl_joint)
        self._qj_ids, self._cj_ids = be.asarray(ix.qpos_joint, np.int64), be.asarray(ix.ctrl_joint, np.int64)
        self._dqj_ids = be.asarray(ix.qvel_joint, np.int64)
        self._sole_sites = be.asarray(ix.sole_sites, np.int64)
        self._fall_adr = be.asarray(ix.fall_contact_adr, np.int64)
        self._ctrl_is_joint_order = isinstance(self._cj, slice) and self._cj == slice(0, rb.nu)
        if library is not None:
            self._lib_cols = (
                slice(None) if np.array_equal(lib_cols, np.arange(rb.nu)) else be.asarray(lib_cols, np.int64)
            )

        self.standing_q = be.asarray(rb.standing_q)
        self.q_min, self.q_max = be.asarray(rb.q_min), be.asarray(rb.q_max)
        self.v_max = be.asarray(rb.v_max)
        self.torque_limit = be.asarray(rb.torque_limit)
        default_qpos = np.zeros(self.model.nq)
        default_qpos[ix.base_qpos : ix.base_qpos + 7] = [0, 0, rb.standing_base_height, 1, 0, 0, 0]
        default_qpos[ix.qpos_joint] = rb.standing_q
        self._default_qpos = be.asarray(default_qpos)

        # ---- buffers
        N, n = self.num_envs, rb.nu
        self.actions = self._zeros((N, n))
        self.prev_actions = self._zeros((N, n))
        self.prev_prev_actions = self._zeros((N, n))
        self.phase = self._zeros(N)
        self.episode_length = self._zeros(N, np.int64)
        self.feet_air_time = self._zeros((N, 2))
        self.last_contact = self._zeros((N, 2), np.bool_)
        self._prev_sole = self._zeros((N, 2, 3))
        try:
            self.commands_manager = CommandManager(cfg.commands, self)
            self.reward_manager = RewardManager(cfg.rewards, self)
            self.termination_manager = TerminationManager(cfg.termination, self)
            self.event_manager = EventManager(cfg.randomization, self)
        except TermError as exc:
            raise EnvConfigError(str(exc)) from None
        self.weights = self.reward_manager.weights
        cm = self.commands_manager
        self.commands, self.gait_frequency, self.resample_at = cm.commands, cm.gait_frequency, cm.resample_at
        #: per-episode sums of squared tracking errors (logged as RMS, not rewards)
        self.episode_sq_err = {"lin_vel_xy": self._zeros(N), "yaw_rate": self._zeros(N)}
        #: per-episode sums of the tracking errors (heading-frame vx, vy; world yaw rate)
        self.episode_err_sum = self._zeros((N, 3))
        #: low-pass filtered heading-frame velocity and yaw rate (time constant 0.5 s) and the
        #: per-episode sums of its squared planar error and of the squared planar command: the
        #: curriculum's measure of tracking without the step-to-step jitter of exploration
        self._vel_lp = self._zeros((N, 3))
        self._lp_err_sq = self._zeros(N)
        self._cmd_sq = self._zeros(N)
        self.last_torques = self._zeros((N, n))

        self.event_manager.startup(gen)
        #: the per-step random numbers (numpy: the construction's stream continues; warp: a
        #: torch generator on the device seeded from it)
        self.rng = be.rng(gen)
        self.reset()

    # ------------------------------------------------------------ backend helpers
    def _zeros(self, shape, dtype=None):
        """Zeros of the backend's kind: float (dtype None), np.int64 or np.bool_."""
        return self.backend.asarray(np.zeros(shape, dtype=np.float64 if dtype is None else dtype), dtype)

    def _arange(self, n: int):
        return self.backend.asarray(np.arange(n), np.int64)

    def _mode(self):
        if self.backend.name == "mujoco":
            return contextlib.nullcontext()
        return self.backend.torch.inference_mode()

    @property
    def batch(self):
        """The ``mujoco.batch.Batch`` of the mujoco backend (tests and benchmarks step it directly)."""
        return self.backend.batch

    def reseed(self, seed: int) -> None:
        """Restart the per-step random numbers from ``seed`` (the walking test's fixed episodes)."""
        self.rng = self.backend.rng(np.random.default_rng(seed))

    # ------------------------------------------------------------ commands
    @property
    def command_level(self) -> float:
        """The command curriculum's level (``CommandManager.level``)."""
        return self.commands_manager.level

    @command_level.setter
    def command_level(self, value: float) -> None:
        self.commands_manager.level = float(value)

    @_in_backend_mode
    def hold_commands(self, commands) -> None:
        """Fix every env's command to the rows of ``commands`` (N, 3) (no resampling); None: sample again."""
        if commands is None:
            self.commands_manager.hold(None)
            return
        cmd = self.backend.asarray(self.backend.to_numpy(commands))
        if tuple(cmd.shape) != (self.num_envs, 3):
            raise ValueError(f"commands must have shape {(self.num_envs, 3)}, got {tuple(cmd.shape)}")
        self.commands_manager.hold(cmd)

    # ------------------------------------------------------------ reset
    @_in_backend_mode
    def reset(self, ids=None):
        """Reset environments ``ids`` (all if None); returns the (N, D) observation."""
        ids = self._arange(self.num_envs) if ids is None else self.backend.asarray(ids, np.int64)
        if ids.shape[0]:
            self._reset_ids(ids)
        return self.observe()

    def _reset_ids(self, ids) -> None:
        """Start new episodes in environments ``ids``: (k,) int64 indices in the backend's array type."""
        xp, ix, rc = self.xp, self.index, self.cfg.randomization
        k = ids.shape[0]
        self.episode_length[ids] = 0
        self.commands_manager.resample(ids)
        qpos = xp.tile(self._default_qpos[None], (k, 1))
        qvel = self._zeros((k, self.model.nv))
        noise = rc.init_joint_noise if rc.enabled else 0.0
        qpos[:, self._qj] += self.rng.uniform(-noise, noise, (k, self.num_actions))
        # random initial heading
        yaw = self.rng.uniform(-math.pi, math.pi, k)
        zero = xp.zeros_like(yaw)
        base_quat = xp.stack([xp.cos(yaw / 2), zero, zero, xp.sin(yaw / 2)], axis=1)
        phase = xp.zeros_like(yaw)
        rsi = self.rng.random(k) < self.cfg.reference_state_init
        if bool(xp.any(rsi)):
            r_ids = xp.nonzero(rsi)[0]
            phase[r_ids] = self.rng.random(r_ids.shape[0])
            cmd = self.commands[ids[r_ids]]
            ref = self.library.reference(phase[r_ids], cmd[:, 0], cmd[:, 1])
            be = self.backend
            qpos[r_ids[:, None], self._qj_ids[None, :]] = be.asarray(ref.q[:, self._lib_cols])
            qvel[r_ids[:, None], self._dqj_ids[None, :]] = be.asarray(ref.dq[:, self._lib_cols])
            qpos[r_ids, ix.base_qpos + 2] = be.asarray(ref.base_height)
            base_quat[r_ids] = quat_mul(base_quat[r_ids], be.asarray(ref.base_quat))
            c, s = xp.cos(yaw[r_ids]), xp.sin(yaw[r_ids])
            qvel[r_ids, ix.base_qvel] = c * cmd[:, 0] - s * cmd[:, 1]
            qvel[r_ids, ix.base_qvel + 1] = s * cmd[:, 0] + c * cmd[:, 1]
            qvel[r_ids, ix.base_qvel + 5] = cmd[:, 2]
        qpos[:, ix.base_qpos + 3 : ix.base_qpos + 7] = base_quat
        self._qpos[ids] = xp.astype(qpos, self._qpos.dtype)
        self._qvel[ids] = xp.astype(qvel, self._qvel.dtype)
        self._warm[ids] = 0.0
        targets = qpos[:, self._qj]
        self._ctrl[ids[:, None], self._cj_ids[None, :]] = xp.astype(targets, self._ctrl.dtype)
        self.phase[ids] = phase
        self.actions[ids] = 0.0
        self.prev_actions[ids] = 0.0
        self.prev_prev_actions[ids] = 0.0
        self.feet_air_time[ids] = 0.0
        self.last_contact[ids] = False
        self.reward_manager.reset(ids)
        for v in self.episode_sq_err.values():
            v[ids] = 0.0
        self.episode_err_sum[ids] = 0.0
        self._vel_lp[ids] = 0.0
        self._lp_err_sq[ids] = 0.0
        self._cmd_sq[ids] = 0.0
        self._prev_sole[ids] = math.nan  # no sole velocity on the first step after a reset

    # ------------------------------------------------------------ state access
    def base_quat(self):
        o = self.index.base_qpos
        return self._qpos[:, o + 3 : o + 7]

    def joint_q(self):
        return self._qpos[:, self._qj]

    def joint_dq(self):
        return self._qvel[:, self._dqj]

    @_in_backend_mode
    def observe(self):
        """(N, D) float32 observation of the current state (see rl.observation)."""
        o, v = self.index.base_qpos, self.index.base_qvel
        return build_observation(
            base_quat=self._qpos[:, o + 3 : o + 7],
            base_lin_vel_world=self._qvel[:, v : v + 3],
            base_ang_vel_body=self._qvel[:, v + 3 : v + 6],
            joint_q=self.joint_q(),
            joint_dq=self.joint_dq(),
            command=self.commands,
            phase=self.phase,
            prev_action=self.actions,
            standing_q=self.standing_q,
            scales=self.cfg.observation,
        )

    # ------------------------------------------------------------ step
    @_in_backend_mode
    def step(self, actions) -> StepResult:
        """Apply (N, n) raw actions for one policy period; see :class:`StepResult`."""
        self._apply_action(actions)
        self.backend.step(self.decimation)
        self.episode_length += 1
        self.phase = self.xp.remainder(self.phase + self.gait_frequency * self.dt, 1.0)
        qs = self._measure()
        terminated, time_out, done = self.termination_manager.compute(qs)
        qs.terminated = terminated
        reward, _ = self.reward_manager.compute(qs)
        self._prev_sole[:] = self._site_xpos[:, self._sole_sites]
        self._track_errors(qs.heading_vel)
        log, lasted = self._end_episodes(done, terminated)
        self.commands_manager.update_curriculum(lasted)
        if "episode/num_done" in log:
            log["curriculum/command_level"] = self.command_level
        self.commands_manager.resample_due()
        self.event_manager.interval()
        return StepResult(self.observe(), self.xp.astype(reward, self.xp.float32), done, time_out, log)

    def _apply_action(self, actions) -> None:
        """Clip the raw actions and set the PD targets standing_q + action_scale * a."""
        xp, cc = self.xp, self.cfg.control
        a = xp.clip(self.backend.asarray(actions), -cc.action_clip, cc.action_clip)
        if tuple(a.shape) != (self.num_envs, self.num_actions):
            raise ValueError(f"actions must have shape {(self.num_envs, self.num_actions)}, got {tuple(a.shape)}")
        self.prev_prev_actions[:] = self.prev_actions
        self.prev_actions[:] = self.actions
        self.actions[:] = a
        targets = xp.astype(self.standing_q + cc.action_scale * a, self._ctrl.dtype)
        if self._ctrl_is_joint_order:
            self._ctrl[:] = targets
        else:
            self._ctrl[:, self._cj] = targets

    def _measure(self) -> StepQuantities:
        """The state after the physics: base motion, joints, foot forces and contacts (with the
        air-time bookkeeping), the 0.5 s low-pass of the heading-frame velocity; every other
        quantity a term reads is computed on demand (``rl.quantities``)."""
        xp, ix = self.xp, self.index
        o, v = ix.base_qpos, ix.base_qvel
        quat = self._qpos[:, o + 3 : o + 7]
        lin_body = quat_rotate_inverse(quat, self._qvel[:, v : v + 3])
        ang_body = self._qvel[:, v + 3 : v + 6]
        sd, fa = self._sensordata, ix.foot_force_adr
        foot_force = xp.stack(
            [
                xp.linalg.vector_norm(sd[:, fa[0] : fa[0] + 3], axis=1),
                xp.linalg.vector_norm(sd[:, fa[1] : fa[1] + 3], axis=1),
            ],
            axis=1,
        )
        contact = foot_force > self.cfg.rewards.contact_force_threshold
        contact_filt = contact | self.last_contact
        first_contact = (self.feet_air_time > 0.0) & contact_filt
        air_time_at_contact = self.feet_air_time + self.dt
        self.feet_air_time = air_time_at_contact * xp.astype(~contact_filt, air_time_at_contact.dtype)
        self.last_contact = contact
        # heading-frame velocity and world yaw rate, and their 0.5 s low-pass (the curriculum's
        # measure, and the yaw rate that the fast recipe's tracking_ang_vel rewards)
        hv = heading_velocity(quat, self._qvel[:, v : v + 3], ang_body)
        self._vel_lp += (self.dt / 0.5) * (xp.astype(hv, self._vel_lp.dtype) - self._vel_lp)
        qs = StepQuantities(
            self,
            q=self.joint_q(),
            dq=self.joint_dq(),
            lin_body=lin_body,
            ang_vel_body=ang_body,
            projected_gravity=projected_gravity(quat),
            foot_force=foot_force,
            contact=contact,
            air_time=air_time_at_contact,
            first_contact=first_contact,
            height=self._qpos[:, o + 2],
        )
        qs.heading_vel = hv
        return qs

    def _track_errors(self, hv) -> None:
        """Add this step's tracking errors to the per-episode sums (logged, and the curriculum's)."""
        xp = self.xp
        err = hv - self.commands
        self.episode_sq_err["lin_vel_xy"] += xp.sum(err[:, :2] ** 2, axis=1)
        self.episode_sq_err["yaw_rate"] += err[:, 2] ** 2
        self.episode_err_sum += err
        self._lp_err_sq += xp.sum((self._vel_lp[:, :2] - self.commands[:, :2]) ** 2, axis=1)
        self._cmd_sq += xp.sum(self.commands[:, :2] ** 2, axis=1)

    def _end_episodes(self, done, terminated) -> tuple[dict, Any]:
        """Log the episodes that ended (``done``) and reset them; returns (log, the relative
        tracking errors of those that lasted, for the curriculum)."""
        xp = self.xp
        log: dict = {}
        done_ids = xp.nonzero(done)[0]
        lasted = self._zeros(0)
        if not done_ids.shape[0]:
            return log, lasted
        steps = xp.clip(self.episode_length[done_ids], min=1)
        stats = self.reward_manager.episode_stats(xp, done_ids, steps)
        for k, s in self.episode_sq_err.items():
            stats[f"episode/rmse_{k}"] = xp.mean(xp.sqrt(s[done_ids] / steps))
        mean_err = self.episode_err_sum[done_ids] / steps[:, None]
        stats["episode/mean_err_lin_vel_xy"] = xp.mean(xp.linalg.vector_norm(mean_err[:, :2], axis=1))
        stats["episode/mean_err_yaw_rate"] = xp.mean(xp.abs(mean_err[:, 2]))
        stats["episode/length_s"] = xp.mean(xp.astype(steps, mean_err.dtype)) * self.dt
        stats["episode/fall_fraction"] = xp.mean(xp.astype(terminated[done_ids], mean_err.dtype))
        log = self._to_floats(stats)
        log["episode/num_done"] = int(done_ids.shape[0])
        # tracking relative to standing still (1), of the episodes that lasted (a fall in the
        # first seconds says nothing of tracking) and were commanded to move
        ok = (steps * self.dt >= 0.5 * self.cfg.termination.episode_length_s) & (self._cmd_sq[done_ids] > 0)
        lasted = xp.sqrt(self._lp_err_sq[done_ids][ok] / self._cmd_sq[done_ids][ok])
        if lasted.shape[0]:
            log["curriculum/relative_error"] = float(xp.mean(lasted))
        self._reset_ids(done_ids)
        return log, lasted

    def _to_floats(self, stats: dict) -> dict:
        """0-d arrays -> Python floats (torch: one device-to-host copy for all)."""
        if self.backend.name == "mujoco":
            return {k: float(v) for k, v in stats.items()}
        vals = self.xp.stack([self.xp.astype(v, self.backend.dtype) for v in stats.values()]).tolist()
        return dict(zip(stats, vals))

    def torques(self):
        """(N, n) actuator torques of the last physics substep, joint order [N m] (a copy)."""
        return self._act_force[:, self._cj_ids]

    def close(self) -> None:
        self.backend.close()
