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
import inspect
import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from gaitopt.gaits.library import GaitLibrary, bundled_library
from gaitopt.robot.rotations import heading_velocity, quat_mul
from rl import rewards as R
from rl.backend import make_backend
from rl.config import EnvConfig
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

#: resample_at of held commands: never
_NEVER = int(np.iinfo(np.int64).max)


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
            balancer may adapt the positive ones).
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
        self.weights = dict(cfg.rewards.weights)
        gen = np.random.default_rng(seed)

        # ---- gait library: --library FILE, else (presets that need one) the robot's bundled
        # library.h5 if it ships one
        if library is None and cfg.library:
            library = GaitLibrary.open(cfg.library, robot_hash=rb.model_hash)
        bundled = bundled_library(rb.robot_dir)
        if library is None and (needs_library(self.weights) or cfg.reference_state_init > 0) and bundled:
            library = GaitLibrary.open(bundled, robot_hash=rb.model_hash)
        self.library = library
        if library is not None:
            if set(library.joint_names) != set(rb.joint_names):
                raise EnvConfigError("the gait library's joints differ from the robot's")
            lib_cols = np.array([library.joint_names.index(n) for n in rb.joint_names])
        if needs_library(self.weights) and library is None:
            raise EnvConfigError(
                f"preset {cfg.rewards.preset!r} has imitation rewards and needs a gait library (--library FILE; "
                f"{bundled} does not exist)"
            )
        if cfg.reference_state_init > 0 and library is None:
            raise EnvConfigError("reference state initialisation needs a gait library (--library FILE)")

        # ---- physics
        try:
            self.model, self.index = build_model(
                rb, cfg.control.pd_hz, cfg.termination.contact_bodies, cfg.termination.contact_subtrees
            )
        except ValueError as exc:  # e.g. a robot whose bodies the config's terminations do not name
            raise EnvConfigError(
                f"robot {rb.name}: {exc} (TerminationConfig.contact_bodies / contact_subtrees name "
                "the bodies whose ground contact ends an episode; the defaults are humanoid23's)"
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
        self.min_base_height = cfg.termination.min_base_height_fraction * rb.standing_base_height
        self.cos_max_tilt = float(np.cos(cfg.termination.max_tilt))
        default_qpos = np.zeros(self.model.nq)
        default_qpos[ix.base_qpos : ix.base_qpos + 7] = [0, 0, rb.standing_base_height, 1, 0, 0, 0]
        default_qpos[ix.qpos_joint] = rb.standing_q
        self._default_qpos = be.asarray(default_qpos)

        # ---- buffers
        N, n = self.num_envs, rb.nu
        self.actions = self._zeros((N, n))
        self.prev_actions = self._zeros((N, n))
        self.prev_prev_actions = self._zeros((N, n))
        self.commands = self._zeros((N, 3))
        self.phase = self._zeros(N)
        self.gait_frequency = be.asarray(np.full(N, cfg.commands.default_gait_frequency))
        self.episode_length = self._zeros(N, np.int64)
        self.resample_at = self._zeros(N, np.int64)
        self.feet_air_time = self._zeros((N, 2))
        self.last_contact = self._zeros((N, 2), np.bool_)
        self.active_terms = [k for k, w in self.weights.items() if w != 0.0]
        rc = cfg.rewards
        posture = [i for i, name in enumerate(rb.joint_names) if any(p in name for p in rc.posture_joints)]
        imitated = [i for i, name in enumerate(rb.joint_names) if not any(p in name for p in rc.imitation_exclude)]
        self.posture_joints = be.asarray(np.array(posture, dtype=np.int64), np.int64)
        self.imitated_joints = be.asarray(np.array(imitated, dtype=np.int64), np.int64)
        self.base_height_target = rc.base_height_fraction * rb.standing_base_height
        #: name -> (function, parameter names read from the step's quantities, constant kwargs)
        self._terms = {k: _bind_term(k, rc, self) for k in self.active_terms}
        self._prev_sole = self._zeros((N, 2, 3))
        #: command curriculum level: the sampling ranges are this fraction of the configured ones
        self.command_level = float(min(max(cfg.commands.curriculum_start, 0.0), 1.0))
        self._curr_sum, self._curr_count, self._curr_steps = 0.0, 0, 0
        #: fixed commands (N, 3) set by :meth:`hold_commands` (no resampling), else None
        self._held = None
        self.episode_sums = {k: self._zeros(N) for k in self.active_terms}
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

        self._randomize_model(gen)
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

    # ------------------------------------------------------------ randomisation
    def _randomize_model(self, gen: np.random.Generator) -> None:
        """Per-env friction, masses and armature (once, at construction, drawn on the host)."""
        rc = self.cfg.randomization
        if not rc.enabled:
            return
        N, m = self.num_envs, self.model
        mu = gen.uniform(*rc.friction, size=N)
        scale = gen.uniform(*rc.link_mass_scale, size=(N, 1))
        mass = m.body_mass[None, :] * scale
        inertia = m.body_inertia[None, :, :] * scale[:, :, None]
        root = self.index.root_body
        added = gen.uniform(*rc.added_base_mass, size=N)
        base_mass = m.body_mass[root] * scale[:, 0]
        mass[:, root] = np.maximum(base_mass + added, 0.2 * base_mass)
        inertia[:, root] *= (mass[:, root] / base_mass)[:, None]
        self.friction = mu
        self.added_base_mass = mass[:, root] - base_mass
        armature = None
        if tuple(rc.armature_scale) != (1.0, 1.0):
            armature = m.dof_armature[None, :] * gen.uniform(*rc.armature_scale, size=(N, m.nv))
        self.backend.set_params(mu, mass, inertia, armature)

    # ------------------------------------------------------------ commands & phase
    def _gait_frequency(self, cmd):
        if self.library is None:
            return self.cfg.commands.default_gait_frequency
        return self.backend.asarray(self.library.frequency(cmd[:, 0], cmd[:, 1]))

    def _resample_commands(self, ids) -> None:
        k = ids.shape[0]
        if k == 0:
            return
        xp, cc = self.xp, self.cfg.commands
        if self._held is not None:
            cmd = self._held[ids]
            self.commands[ids] = cmd
            self.resample_at[ids] = _NEVER
            self.gait_frequency[ids] = self._gait_frequency(cmd)
            return
        lv = self.command_level
        cmd = xp.stack(
            [
                self.rng.uniform(lv * cc.vx[0], lv * cc.vx[1], k),
                self.rng.uniform(lv * cc.vy[0], lv * cc.vy[1], k),
                self.rng.uniform(lv * cc.yaw_rate[0], lv * cc.yaw_rate[1], k),
            ],
            axis=1,
        )
        cmd[self.rng.random(k) < cc.zero_probability] = 0.0
        self.commands[ids] = cmd
        lo, hi = cc.resample_interval_s
        self.resample_at[ids] = self.episode_length[ids] + xp.astype(
            xp.round(self.rng.uniform(lo, hi, k) / self.dt), xp.int64
        )
        self.gait_frequency[ids] = self._gait_frequency(cmd)

    @_in_backend_mode
    def hold_commands(self, commands) -> None:
        """Fix every env's command to the rows of ``commands`` (N, 3) (no resampling); None: sample again."""
        if commands is None:
            self._held = None
            return
        cmd = self.backend.asarray(self.backend.to_numpy(commands))
        if tuple(cmd.shape) != (self.num_envs, 3):
            raise ValueError(f"commands must have shape {(self.num_envs, 3)}, got {tuple(cmd.shape)}")
        self._held = cmd
        self._resample_commands(self._arange(self.num_envs))
        self.resample_at[:] = _NEVER

    def _update_curriculum(self, relative_error) -> None:
        """Collect the relative tracking errors (k,) of episodes that ended; every
        ``curriculum_interval`` policy steps, widen the command ranges by one step if their mean
        is below ``curriculum_threshold``.

        The relative error of an episode is the RMS planar-velocity error of the low-pass
        filtered velocity (0.5 s) over the RMS planar command: 1 for a robot that stands still,
        0 for perfect tracking.
        """
        cc = self.cfg.commands
        if relative_error.shape[0]:
            self._curr_sum += float(self.xp.sum(relative_error))
            self._curr_count += int(relative_error.shape[0])
        self._curr_steps += 1
        if self._curr_steps < cc.curriculum_interval:
            return
        if (
            self._held is None
            and self.command_level < 1.0
            and self._curr_count >= cc.curriculum_min_episodes
            and self._curr_sum / self._curr_count <= cc.curriculum_threshold
        ):
            self.command_level = min(1.0, self.command_level + cc.curriculum_step)
        self._curr_sum, self._curr_count, self._curr_steps = 0.0, 0, 0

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
        self._resample_commands(ids)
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
        for v in self.episode_sums.values():
            v[ids] = 0.0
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
        self.backend.step(self.decimation)
        self.episode_length += 1
        self.phase = xp.remainder(self.phase + self.gait_frequency * self.dt, 1.0)

        # ---- state
        ix = self.index
        o, v = ix.base_qpos, ix.base_qvel
        quat = self._qpos[:, o + 3 : o + 7]
        lin_body = quat_rotate_inverse(quat, self._qvel[:, v : v + 3])
        ang_body = self._qvel[:, v + 3 : v + 6]
        grav = projected_gravity(quat)
        q, dq = self.joint_q(), self.joint_dq()
        sd = self._sensordata
        fa = ix.foot_force_adr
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

        # ---- terminations
        base_z = self._qpos[:, o + 2]
        fallen = (base_z < self.min_base_height) | (grav[:, 2] > -self.cos_max_tilt)
        if ix.fall_contact_adr.size:
            fallen = fallen | xp.any(sd[:, self._fall_adr] > 0.5, axis=1)
        time_out = self.episode_length >= self.max_episode_length
        terminated = fallen & ~time_out
        done = fallen | time_out

        # heading-frame velocity and world yaw rate, and their 0.5 s low-pass (the curriculum's
        # measure, and the yaw rate that tracking_ang_vel rewards when yaw_rate_filter is on)
        hv = heading_velocity(quat, self._qvel[:, v : v + 3], ang_body)
        self._vel_lp += (self.dt / 0.5) * (xp.astype(hv, self._vel_lp.dtype) - self._vel_lp)

        # ---- rewards: every active term is its function in rl.rewards, called with the
        # quantities its parameters name (computed at most once per step, on demand)
        qs = StepQuantities(
            self,
            q=q,
            dq=dq,
            lin_body=lin_body,
            ang_vel_body=ang_body,
            projected_gravity=grav,
            foot_force=foot_force,
            contact=contact,
            air_time=air_time_at_contact,
            first_contact=first_contact,
            terminated=terminated,
            height=base_z,
        )
        terms = {
            k: fn(**{p: getattr(qs, p) for p in params}, **consts) for k, (fn, params, consts) in self._terms.items()
        }
        reward, weighted = R.combine(terms, self.weights, self.dt, self.cfg.rewards.only_positive)
        self._prev_sole[:] = self._site_xpos[:, self._sole_sites]
        for k, val in weighted.items():
            self.episode_sums[k] += val
        err = hv - self.commands
        self.episode_sq_err["lin_vel_xy"] += xp.sum(err[:, :2] ** 2, axis=1)
        self.episode_sq_err["yaw_rate"] += err[:, 2] ** 2
        self.episode_err_sum += err
        self._lp_err_sq += xp.sum((self._vel_lp[:, :2] - self.commands[:, :2]) ** 2, axis=1)
        self._cmd_sq += xp.sum(self.commands[:, :2] ** 2, axis=1)

        # ---- episode bookkeeping and resets
        log: dict = {}
        done_ids = xp.nonzero(done)[0]
        lasted = self._zeros(0)
        if done_ids.shape[0]:
            steps = xp.clip(self.episode_length[done_ids], min=1)
            stats = {}
            for k, s in self.episode_sums.items():
                stats[f"episode/{k}"] = xp.mean(s[done_ids] / steps)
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
        self._update_curriculum(lasted)
        if done_ids.shape[0]:
            log["curriculum/command_level"] = self.command_level
        resample = xp.nonzero(self.episode_length >= self.resample_at)[0]
        self._resample_commands(resample)
        self._push()
        return StepResult(self.observe(), xp.astype(reward, xp.float32), done, time_out, log)

    def _to_floats(self, stats: dict) -> dict:
        """0-d arrays -> Python floats (torch: one device-to-host copy for all)."""
        if self.backend.name == "mujoco":
            return {k: float(v) for k, v in stats.items()}
        vals = self.xp.stack([self.xp.astype(v, self.backend.dtype) for v in stats.values()]).tolist()
        return dict(zip(stats, vals))

    def _push(self) -> None:
        rc = self.cfg.randomization
        if not rc.enabled or rc.push_interval_s <= 0:
            return
        xp = self.xp
        ids = xp.nonzero(self.rng.random(self.num_envs) < self.dt / rc.push_interval_s)[0]
        k = ids.shape[0]
        if k == 0:
            return
        v = self.index.base_qvel
        scale = self.command_level if rc.push_curriculum else 1.0
        dv = self._zeros((k, 6))
        dv[:, :2] = self.rng.uniform(-rc.push_lin_vel, rc.push_lin_vel, (k, 2)) * scale
        dv[:, 3:6] = self.rng.uniform(-rc.push_ang_vel, rc.push_ang_vel, (k, 3)) * scale
        self._qvel[ids, v : v + 6] += xp.astype(dv, self._qvel.dtype)

    def torques(self):
        """(N, n) actuator torques of the last physics substep, joint order [N m] (a copy)."""
        return self._act_force[:, self._cj_ids]

    def close(self) -> None:
        self.backend.close()


def _bind_term(name: str, rc, env: "HumanoidEnv"):
    """(function, parameter names taken from the step's quantities, constant kwargs) of one term."""
    fn = R.TERMS[name]
    consts = dict(rc.constants(name))
    if name == "base_height":
        consts["target"] = env.base_height_target
    params = [p for p in inspect.signature(fn).parameters if p not in consts]
    missing = [p for p in params if p not in StepQuantities.MEASURED and not hasattr(StepQuantities, p)]
    if missing:
        raise EnvConfigError(f"reward term {name!r} needs {missing}, which the environment does not provide")
    return fn, params, consts
