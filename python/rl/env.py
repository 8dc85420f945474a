"""Batched humanoid walking environment on MuJoCo (numpy in, numpy out).

N humanoids are stepped together by ``mujoco.batch.Batch`` (MuJoCo 4): one C
call per policy step advances every simulation by ``decimation`` physics
substeps on a persistent thread pool; every other per-step computation
(observations, references, rewards, terminations, resets) is vectorised numpy
over the N environments — there is no Python loop over environments.

Control: the policy acts at ``policy_hz`` (50 Hz); an action a (N, n) sets the
position targets ``standing_q + action_scale * clip(a)`` of the MJCF's position
actuators, which run the PD law at the physics rate (1 kHz; 500 Hz option)
with force limits equal to the torque limits.

See ``docs/rl.md`` for the observation layout, rewards and randomisation.
"""

from __future__ import annotations

import functools
import inspect
from dataclasses import dataclass

import mujoco
import mujoco.batch
import numpy as np

from gaitopt.gaits.library import GaitLibrary, bundled_library
from gaitopt.robot.rotations import quat_mul, quat_rotate, yaw_of_quat, yaw_rotate_inverse
from rl import rewards as R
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



def heading_velocity(quat_wxyz: np.ndarray, lin_vel_world: np.ndarray, ang_vel_body: np.ndarray) -> np.ndarray:
    """(N, 3): planar base velocity in the heading (yaw-only) frame and the world yaw rate.

    What the walking test judges and the tracking errors are logged in.

    Args:
        quat_wxyz: (N, 4) base orientation, world <- body.
        lin_vel_world: (N, 3) base linear velocity, world frame [m/s].
        ang_vel_body: (N, 3) base angular velocity, body frame [rad/s].
    """
    q = np.asarray(quat_wxyz, dtype=np.float64)
    yaw = yaw_of_quat(q)
    c, s = np.cos(yaw), np.sin(yaw)
    v = np.asarray(lin_vel_world, dtype=np.float64)
    wz = quat_rotate(q, ang_vel_body)[:, 2]
    return np.stack([c * v[:, 0] + s * v[:, 1], -s * v[:, 0] + c * v[:, 1], wz], axis=1)


class EnvConfigError(ValueError):
    """The environment configuration cannot be used (e.g. an imitation preset without a library)."""


@dataclass
class StepResult:
    """What :meth:`HumanoidEnv.step` returns (numpy arrays over N envs).

    obs: (N, D) float32 observation after the step (after resets of done envs).
    reward: (N,) float32.
    done: (N,) bool, episode ended (terminated or timed out) and was reset.
    time_out: (N,) bool, ended by the time limit (for value bootstrapping).
    log: scalar diagnostics, incl. per-term per-episode means of the episodes
        that ended in this step (keys ``episode/<term>``, ``episode/rmse_lin_vel_xy`` [m/s] and
        ``episode/rmse_yaw_rate`` [rad/s]: per-episode RMS tracking errors of the instantaneous
        heading-frame planar velocity and world yaw rate, oscillations and falls included; and
        ``episode/mean_err_lin_vel_xy`` / ``episode/mean_err_yaw_rate``: the norm of the per-episode
        mean error, what the walking test judges).
    """

    obs: np.ndarray
    reward: np.ndarray
    done: np.ndarray
    time_out: np.ndarray
    log: dict


class HumanoidEnv:
    """N humanoids walking on flat ground, commanded in (vx, vy, yaw rate).

    Attributes (derived, never configured):
        num_envs: N.
        num_actions: n, number of actuated joints (23).
        observation_layout: list of (name, size) blocks; num_obs: D.
        weights: current reward weights (a copy of the preset's; the
            balancer may adapt the positive ones).
    """

    def __init__(self, cfg: EnvConfig, seed: int = 0, robot=None, library: GaitLibrary | None = None) -> None:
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
        self.rng = np.random.default_rng(seed)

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
            self._lib_cols = np.array([library.joint_names.index(n) for n in rb.joint_names])
            if np.array_equal(self._lib_cols, np.arange(rb.nu)):
                self._lib_cols = slice(None)
        if needs_library(self.weights) and library is None:
            raise EnvConfigError(
                f"preset {cfg.rewards.preset!r} has imitation rewards and needs a gait library (--library FILE; "
                f"{bundled} does not exist)"
            )
        if cfg.reference_state_init > 0 and library is None:
            raise EnvConfigError("reference state initialisation needs a gait library (--library FILE)")

        # ---- MuJoCo batch
        self.model, self.index = build_model(
            rb, cfg.control.pd_hz, cfg.termination.contact_bodies, cfg.termination.contact_subtrees
        )
        ix = self.index
        self.batch = mujoco.batch.Batch(self.model, nsim=self.num_envs, nthread=cfg.sim_threads)
        b = self.batch
        self._qpos, self._qvel, self._ctrl = b.bind("qpos"), b.bind("qvel"), b.bind("ctrl")
        self._warm = b.bind("qacc_warmstart")
        self._sensordata = b.bind("sensordata")
        self._site_xpos = b.bind("site_xpos")
        self._subtree_com = b.bind("subtree_com")
        self._act_force = b.bind("actuator_force")
        self._qj, self._dqj, self._cj = as_slice(ix.qpos_joint), as_slice(ix.qvel_joint), as_slice(ix.ctrl_joint)
        self._ctrl_is_joint_order = isinstance(self._cj, slice) and self._cj == slice(0, rb.nu)

        self.standing_q = np.asarray(rb.standing_q, dtype=np.float64)
        self.q_min, self.q_max = np.asarray(rb.q_min), np.asarray(rb.q_max)
        self.v_max = np.asarray(rb.v_max)
        self.torque_limit = np.asarray(rb.torque_limit)
        self.min_base_height = cfg.termination.min_base_height_fraction * rb.standing_base_height
        self.cos_max_tilt = float(np.cos(cfg.termination.max_tilt))
        self._default_qpos = np.zeros(self.model.nq)
        self._default_qpos[ix.base_qpos:ix.base_qpos + 7] = [0, 0, rb.standing_base_height, 1, 0, 0, 0]
        self._default_qpos[ix.qpos_joint] = self.standing_q

        # ---- buffers
        N, n = self.num_envs, rb.nu
        self.actions = np.zeros((N, n))
        self.prev_actions = np.zeros((N, n))
        self.commands = np.zeros((N, 3))
        self.phase = np.zeros(N)
        self.gait_frequency = np.full(N, cfg.commands.default_gait_frequency)
        self.episode_length = np.zeros(N, dtype=np.int64)
        self.resample_at = np.zeros(N, dtype=np.int64)
        self.feet_air_time = np.zeros((N, 2))
        self.last_contact = np.zeros((N, 2), dtype=bool)
        self.active_terms = [k for k, w in self.weights.items() if w != 0.0]
        rc = cfg.rewards
        self.posture_joints = np.array([i for i, name in enumerate(rb.joint_names)
                                        if any(p in name for p in rc.posture_joints)], dtype=np.int64)
        self.imitated_joints = np.array([i for i, name in enumerate(rb.joint_names)
                                         if not any(p in name for p in rc.imitation_exclude)], dtype=np.int64)
        self.base_height_target = rc.base_height_fraction * rb.standing_base_height
        #: name -> (function, parameter names read from the step's quantities, constant kwargs)
        self._terms = {k: _bind_term(k, rc, self) for k in self.active_terms}
        self._prev_sole = np.zeros((N, 2, 3))
        #: command curriculum level: the sampling ranges are this fraction of the configured ones
        self.command_level = float(min(max(cfg.commands.curriculum_start, 0.0), 1.0))
        self._curr_sum, self._curr_count, self._curr_steps = 0.0, 0, 0
        #: fixed commands (N, 3) set by :meth:`hold_commands` (no resampling), else None
        self._held = None
        self.episode_sums = {k: np.zeros(N) for k in self.active_terms}
        #: per-episode sums of squared tracking errors (logged as RMS, not rewards)
        self.episode_sq_err = {"lin_vel_xy": np.zeros(N), "yaw_rate": np.zeros(N)}
        #: per-episode sums of the tracking errors (heading-frame vx, vy; world yaw rate)
        self.episode_err_sum = np.zeros((N, 3))
        #: low-pass filtered heading-frame velocity and yaw rate (time constant 0.5 s) and the
        #: per-episode sums of its squared planar error and of the squared planar command: the
        #: curriculum's measure of tracking without the step-to-step jitter of exploration
        self._vel_lp = np.zeros((N, 3))
        self._lp_err_sq = np.zeros(N)
        self._cmd_sq = np.zeros(N)
        self.last_torques = np.zeros((N, n))

        self._randomize_model()
        self.reset()

    # ------------------------------------------------------------ randomisation
    def _randomize_model(self) -> None:
        """Per-env friction, masses and armature (once, at construction)."""
        rc = self.cfg.randomization
        if not rc.enabled:
            return
        N, b, m = self.num_envs, self.batch, self.model
        fr = b.expand("geom_friction")
        mu = self.rng.uniform(*rc.friction, size=N)
        fr[:, :, 0] = mu[:, None]  # contact friction = max of the pair: every geom gets mu
        mass = b.expand("body_mass")
        scale = self.rng.uniform(*rc.link_mass_scale, size=(N, 1))
        mass[:] = m.body_mass[None, :] * scale
        inertia = b.expand("body_inertia")
        inertia[:] = m.body_inertia[None, :, :] * scale[:, :, None]
        root = self.index.root_body
        added = self.rng.uniform(*rc.added_base_mass, size=N)
        base_mass = m.body_mass[root] * scale[:, 0]
        mass[:, root] = np.maximum(base_mass + added, 0.2 * base_mass)
        inertia[:, root] *= (mass[:, root] / base_mass)[:, None]
        self.friction = mu
        self.added_base_mass = mass[:, root] - base_mass
        if tuple(rc.armature_scale) != (1.0, 1.0):
            arm = b.expand("dof_armature")
            arm[:] = m.dof_armature[None, :] * self.rng.uniform(*rc.armature_scale, size=arm.shape)
        b.set_const()

    # ------------------------------------------------------------ commands & phase
    def _resample_commands(self, ids: np.ndarray) -> None:
        if ids.size == 0:
            return
        cc = self.cfg.commands
        k = ids.size
        if self._held is not None:
            cmd = self._held[ids]
        else:
            lv = self.command_level
            cmd = np.stack([self.rng.uniform(lv * cc.vx[0], lv * cc.vx[1], k),
                            self.rng.uniform(lv * cc.vy[0], lv * cc.vy[1], k),
                            self.rng.uniform(lv * cc.yaw_rate[0], lv * cc.yaw_rate[1], k)], axis=1)
            cmd[self.rng.random(k) < cc.zero_probability] = 0.0
        self.commands[ids] = cmd
        lo, hi = cc.resample_interval_s
        if self._held is not None:
            self.resample_at[ids] = np.iinfo(np.int64).max
            if self.library is not None:
                self.gait_frequency[ids] = self.library.frequency(cmd[:, 0], cmd[:, 1])
            else:
                self.gait_frequency[ids] = cc.default_gait_frequency
            return
        self.resample_at[ids] = self.episode_length[ids] + np.round(
            self.rng.uniform(lo, hi, k) / self.dt
        ).astype(np.int64)
        if self.library is not None:
            self.gait_frequency[ids] = self.library.frequency(cmd[:, 0], cmd[:, 1])
        else:
            self.gait_frequency[ids] = cc.default_gait_frequency

    def hold_commands(self, commands: np.ndarray | None) -> None:
        """Fix every env's command to the rows of ``commands`` (N, 3) (no resampling); None: sample again."""
        if commands is None:
            self._held = None
            return
        cmd = np.asarray(commands, dtype=np.float64)
        if cmd.shape != (self.num_envs, 3):
            raise ValueError(f"commands must have shape {(self.num_envs, 3)}, got {cmd.shape}")
        self._held = cmd.copy()
        self._resample_commands(np.arange(self.num_envs))
        self.resample_at[:] = np.iinfo(np.int64).max

    def _update_curriculum(self, relative_error: np.ndarray) -> None:
        """Collect the relative tracking errors (k,) of episodes that ended; every
        ``curriculum_interval`` policy steps, widen the command ranges by one step if their mean
        is below ``curriculum_threshold``.

        The relative error of an episode is the RMS planar-velocity error of the low-pass
        filtered velocity (0.5 s) over the RMS planar command: 1 for a robot that stands still,
        0 for perfect tracking.
        """
        cc = self.cfg.commands
        self._curr_sum += float(np.sum(relative_error))
        self._curr_count += int(relative_error.size)
        self._curr_steps += 1
        if self._curr_steps < cc.curriculum_interval:
            return
        if self._held is None and self.command_level < 1.0 and self._curr_count >= cc.curriculum_min_episodes \
                and self._curr_sum / self._curr_count <= cc.curriculum_threshold:
            self.command_level = min(1.0, self.command_level + cc.curriculum_step)
        self._curr_sum, self._curr_count, self._curr_steps = 0.0, 0, 0

    # ------------------------------------------------------------ reset
    def reset(self, ids: np.ndarray | None = None) -> np.ndarray:
        """Reset environments ``ids`` (all if None); returns the (N, D) observation."""
        N = self.num_envs
        ids = np.arange(N) if ids is None else np.asarray(ids, dtype=np.int64)
        if ids.size:
            self._reset_ids(ids)
        return self.observe()

    def _reset_ids(self, ids: np.ndarray) -> None:
        k, ix, rc = ids.size, self.index, self.cfg.randomization
        self.episode_length[ids] = 0
        self._resample_commands(ids)
        qpos = np.repeat(self._default_qpos[None], k, axis=0)
        qvel = np.zeros((k, self.model.nv))
        noise = rc.init_joint_noise if rc.enabled else 0.0
        qpos[:, ix.qpos_joint] += self.rng.uniform(-noise, noise, (k, self.num_actions))
        # random initial heading
        yaw = self.rng.uniform(-np.pi, np.pi, k)
        base_quat = np.stack([np.cos(yaw / 2), np.zeros(k), np.zeros(k), np.sin(yaw / 2)], axis=1)
        phase = np.zeros(k)
        rsi = self.rng.random(k) < self.cfg.reference_state_init
        if rsi.any():
            r_ids = np.flatnonzero(rsi)
            phase[r_ids] = self.rng.random(r_ids.size)
            cmd = self.commands[ids[r_ids]]
            ref = self.library.reference(phase[r_ids], cmd[:, 0], cmd[:, 1])
            qpos[np.ix_(r_ids, ix.qpos_joint)] = ref.q[:, self._lib_cols]
            qvel[np.ix_(r_ids, ix.qvel_joint)] = ref.dq[:, self._lib_cols]
            qpos[r_ids, ix.base_qpos + 2] = ref.base_height
            base_quat[r_ids] = quat_mul(base_quat[r_ids], ref.base_quat)
            c, s = np.cos(yaw[r_ids]), np.sin(yaw[r_ids])
            qvel[r_ids, ix.base_qvel] = c * cmd[:, 0] - s * cmd[:, 1]
            qvel[r_ids, ix.base_qvel + 1] = s * cmd[:, 0] + c * cmd[:, 1]
            qvel[r_ids, ix.base_qvel + 5] = cmd[:, 2]
        qpos[:, ix.base_qpos + 3:ix.base_qpos + 7] = base_quat
        self._qpos[ids] = qpos
        self._qvel[ids] = qvel
        self._warm[ids] = 0.0
        targets = qpos[:, ix.qpos_joint]
        self._ctrl[np.ix_(ids, ix.ctrl_joint)] = targets
        self.phase[ids] = phase
        self.actions[ids] = 0.0
        self.prev_actions[ids] = 0.0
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
        self._prev_sole[ids] = np.nan  # no sole velocity on the first step after a reset

    # ------------------------------------------------------------ state access
    def base_quat(self) -> np.ndarray:
        o = self.index.base_qpos
        return self._qpos[:, o + 3:o + 7]

    def joint_q(self) -> np.ndarray:
        return self._qpos[:, self._qj]

    def joint_dq(self) -> np.ndarray:
        return self._qvel[:, self._dqj]

    def observe(self) -> np.ndarray:
        """(N, D) float32 observation of the current state (see rl.observation)."""
        o, v = self.index.base_qpos, self.index.base_qvel
        return build_observation(
            base_quat=self._qpos[:, o + 3:o + 7],
            base_lin_vel_world=self._qvel[:, v:v + 3],
            base_ang_vel_body=self._qvel[:, v + 3:v + 6],
            joint_q=self.joint_q(),
            joint_dq=self.joint_dq(),
            command=self.commands,
            phase=self.phase,
            prev_action=self.actions,
            standing_q=self.standing_q,
            scales=self.cfg.observation,
        )

    # ------------------------------------------------------------ step
    def step(self, actions: np.ndarray) -> StepResult:
        """Apply (N, n) raw actions for one policy period; see :class:`StepResult`."""
        cc = self.cfg.control
        a = np.clip(np.asarray(actions, dtype=np.float64), -cc.action_clip, cc.action_clip)
        if a.shape != (self.num_envs, self.num_actions):
            raise ValueError(f"actions must have shape {(self.num_envs, self.num_actions)}, got {a.shape}")
        self.prev_actions[:] = self.actions
        self.actions[:] = a
        targets = self.standing_q + cc.action_scale * a
        if self._ctrl_is_joint_order:
            self._ctrl[:] = targets
        else:
            self._ctrl[:, self.index.ctrl_joint] = targets
        self.batch.step(nstep=self.decimation)
        self.episode_length += 1
        self.phase = np.mod(self.phase + self.gait_frequency * self.dt, 1.0)

        # ---- state
        ix = self.index
        o, v = ix.base_qpos, ix.base_qvel
        quat = self._qpos[:, o + 3:o + 7]
        lin_body = quat_rotate_inverse(quat, self._qvel[:, v:v + 3])
        ang_body = self._qvel[:, v + 3:v + 6]
        grav = projected_gravity(quat)
        q, dq = self.joint_q(), self.joint_dq()
        sd = self._sensordata
        fa = ix.foot_force_adr
        foot_force = np.stack(
            [np.linalg.norm(sd[:, fa[0]:fa[0] + 3], axis=1), np.linalg.norm(sd[:, fa[1]:fa[1] + 3], axis=1)], axis=1
        )
        contact = foot_force > self.cfg.rewards.contact_force_threshold
        contact_filt = contact | self.last_contact
        first_contact = (self.feet_air_time > 0.0) & contact_filt
        self.feet_air_time += self.dt
        air_time_at_contact = self.feet_air_time.copy()
        self.feet_air_time *= ~contact_filt
        self.last_contact = contact

        # ---- terminations
        base_z = self._qpos[:, o + 2]
        body_contact = (sd[:, ix.fall_contact_adr] > 0.5).any(axis=1) if ix.fall_contact_adr.size else False
        fallen = body_contact | (base_z < self.min_base_height) | (grav[:, 2] > -self.cos_max_tilt)
        time_out = self.episode_length >= self.max_episode_length
        terminated = fallen & ~time_out
        done = fallen | time_out

        # heading-frame velocity and world yaw rate, and their 0.5 s low-pass (the curriculum's
        # measure, and the yaw rate that tracking_ang_vel rewards when yaw_rate_filter is on)
        hv = heading_velocity(quat, self._qvel[:, v:v + 3], ang_body)
        self._vel_lp += (self.dt / 0.5) * (hv - self._vel_lp)

        # ---- rewards: every active term is its function in rl.rewards, called with the
        # quantities its parameters name (computed at most once per step, on demand)
        qs = _Quantities(self, q=q, dq=dq, lin_body=lin_body, ang_vel_body=ang_body, projected_gravity=grav,
                         foot_force=foot_force, contact=contact, air_time=air_time_at_contact,
                         first_contact=first_contact, terminated=terminated, height=base_z)
        terms = {k: fn(**{p: getattr(qs, p) for p in params}, **consts)
                 for k, (fn, params, consts) in self._terms.items()}
        reward, weighted = R.combine(terms, self.weights, self.dt, self.cfg.rewards.only_positive)
        self._prev_sole[:] = self._site_xpos[:, ix.sole_sites]
        for k, val in weighted.items():
            self.episode_sums[k] += val
        err = hv - self.commands
        self.episode_sq_err["lin_vel_xy"] += np.sum(err[:, :2] ** 2, axis=1)
        self.episode_sq_err["yaw_rate"] += err[:, 2] ** 2
        self.episode_err_sum += err
        self._lp_err_sq += np.sum((self._vel_lp[:, :2] - self.commands[:, :2]) ** 2, axis=1)
        self._cmd_sq += np.sum(self.commands[:, :2] ** 2, axis=1)

        # ---- episode bookkeeping and resets
        log: dict = {}
        done_ids = np.flatnonzero(done)
        if done_ids.size:
            steps = np.maximum(self.episode_length[done_ids], 1)
            for k, s in self.episode_sums.items():
                log[f"episode/{k}"] = float(np.mean(s[done_ids] / steps))
            for k, s in self.episode_sq_err.items():
                log[f"episode/rmse_{k}"] = float(np.mean(np.sqrt(s[done_ids] / steps)))
            mean_err = self.episode_err_sum[done_ids] / steps[:, None]
            log["episode/mean_err_lin_vel_xy"] = float(np.mean(np.linalg.norm(mean_err[:, :2], axis=1)))
            log["episode/mean_err_yaw_rate"] = float(np.mean(np.abs(mean_err[:, 2])))
            log["episode/length_s"] = float(np.mean(steps) * self.dt)
            log["episode/num_done"] = int(done_ids.size)
            log["episode/fall_fraction"] = float(np.mean(terminated[done_ids]))
            # tracking relative to standing still (1), of the episodes that lasted (a fall in the
            # first seconds says nothing of tracking) and were commanded to move
            ok = (steps * self.dt >= 0.5 * self.cfg.termination.episode_length_s) & (self._cmd_sq[done_ids] > 0)
            lasted = np.sqrt(self._lp_err_sq[done_ids][ok] / self._cmd_sq[done_ids][ok])
            if lasted.size:
                log["curriculum/relative_error"] = float(np.mean(lasted))
            self._reset_ids(done_ids)
        else:
            lasted = np.zeros(0)
        self._update_curriculum(lasted)
        if done_ids.size:
            log["curriculum/command_level"] = self.command_level
        resample = np.flatnonzero(self.episode_length >= self.resample_at)
        self._resample_commands(resample)
        self._push()
        return StepResult(self.observe(), reward.astype(np.float32), done, time_out, log)

    def _push(self) -> None:
        rc = self.cfg.randomization
        if not rc.enabled or rc.push_interval_s <= 0:
            return
        ids = np.flatnonzero(self.rng.random(self.num_envs) < self.dt / rc.push_interval_s)
        if ids.size == 0:
            return
        v = self.index.base_qvel
        scale = self.command_level if rc.push_curriculum else 1.0
        dv = np.zeros((ids.size, 6))
        dv[:, :2] = self.rng.uniform(-rc.push_lin_vel, rc.push_lin_vel, (ids.size, 2)) * scale
        dv[:, 3:6] = self.rng.uniform(-rc.push_ang_vel, rc.push_ang_vel, (ids.size, 3)) * scale
        self._qvel[ids, v:v + 6] += dv

    def torques(self) -> np.ndarray:
        """(N, n) actuator torques of the last physics substep, joint order [N m]."""
        return np.array(self._act_force[:, self.index.ctrl_joint])

    def close(self) -> None:
        self.batch = None


def _bind_term(name: str, rc, env: "HumanoidEnv"):
    """(function, parameter names taken from the step's quantities, constant kwargs) of one term."""
    fn = R.TERMS[name]
    consts = dict(rc.constants(name))
    if name == "base_height":
        consts["target"] = env.base_height_target
    params = [p for p in inspect.signature(fn).parameters if p not in consts]
    missing = [p for p in params if p not in _Quantities.MEASURED and not hasattr(_Quantities, p)]
    if missing:
        raise EnvConfigError(f"reward term {name!r} needs {missing}, which the environment does not provide")
    return fn, params, consts


class _Quantities:
    """The quantities of one step, named as the reward terms' parameters.

    Those measured anyway are passed in; the others are computed on first access
    (``functools.cached_property``) and at most once per step.  Shapes: (N, ...).
    """

    #: passed in by :meth:`HumanoidEnv.step` (measured for the terminations anyway)
    MEASURED = frozenset({"q", "dq", "lin_body", "ang_vel_body", "projected_gravity", "foot_force", "contact",
                          "air_time", "first_contact", "terminated", "height"})

    def __init__(self, env: "HumanoidEnv", **known) -> None:
        if set(known) != self.MEASURED:
            raise TypeError(f"step quantities {sorted(set(known) ^ self.MEASURED)} missing or unexpected")
        self._env = env
        self.__dict__.update(known)

    @functools.cached_property
    def num_envs(self) -> int:
        return self._env.num_envs

    @functools.cached_property
    def _reference(self):
        e = self._env
        need = [f for t, f in (("imitation_joints", "q"), ("imitation_feet", "feet_rel_com")) if t in e._terms]
        return e.library.reference(e.phase, e.commands[:, 0], e.commands[:, 1], fields=need)

    @functools.cached_property
    def q_ref(self) -> np.ndarray:
        """(N, m) the library's joint reference of the imitated joints."""
        return self._reference.q[:, self._env._lib_cols][:, self._env.imitated_joints]

    @functools.cached_property
    def q_imitated(self) -> np.ndarray:
        """(N, m) the imitated joints' positions."""
        return self.q[:, self._env.imitated_joints]

    @functools.cached_property
    def feet_ref(self) -> np.ndarray:
        return self._reference.feet_rel_com

    @functools.cached_property
    def feet_rel_com(self) -> np.ndarray:
        e = self._env
        feet = e._site_xpos[:, e.index.sole_sites] - e._subtree_com[:, e.index.root_body][:, None]
        return yaw_rotate_inverse(e.base_quat(), feet)

    @functools.cached_property
    def command_xy(self) -> np.ndarray:
        return self._env.commands[:, :2]

    @functools.cached_property
    def command_yaw(self) -> np.ndarray:
        return self._env.commands[:, 2]

    @functools.cached_property
    def vel_xy(self) -> np.ndarray:
        return self.lin_body[:, :2]

    @functools.cached_property
    def vel_z(self) -> np.ndarray:
        return self.lin_body[:, 2]

    @functools.cached_property
    def yaw_rate(self) -> np.ndarray:
        if self._env.cfg.rewards.yaw_rate_filter:
            return self._env._vel_lp[:, 2]  # world yaw rate, 0.5 s low-pass
        return self.ang_vel_body[:, 2]

    @functools.cached_property
    def action(self) -> np.ndarray:
        return self._env.actions

    @functools.cached_property
    def prev_action(self) -> np.ndarray:
        return self._env.prev_actions

    @functools.cached_property
    def v_max(self) -> np.ndarray:
        return self._env.v_max

    @functools.cached_property
    def q_min(self) -> np.ndarray:
        return self._env.q_min

    @functools.cached_property
    def q_max(self) -> np.ndarray:
        return self._env.q_max

    @functools.cached_property
    def tau(self) -> np.ndarray:
        e = self._env
        return e._act_force if e._ctrl_is_joint_order else e._act_force[:, e.index.ctrl_joint]

    @functools.cached_property
    def q_posture(self) -> np.ndarray:
        return self.q[:, self._env.posture_joints]

    @functools.cached_property
    def q_posture_default(self) -> np.ndarray:
        return self._env.standing_q[self._env.posture_joints]

    @functools.cached_property
    def stance(self) -> np.ndarray:
        e = self._env
        standing = (np.linalg.norm(e.commands[:, :2], axis=1) < 0.1) & (np.abs(e.commands[:, 2]) < 0.1)
        return R.stance_mask(e.phase, standing, e.cfg.rewards.double_support)

    @functools.cached_property
    def _sole(self) -> np.ndarray:
        return np.array(self._env._site_xpos[:, self._env.index.sole_sites])

    @functools.cached_property
    def sole_z(self) -> np.ndarray:
        return self._sole[:, :, 2]

    @functools.cached_property
    def sole_vel_xy(self) -> np.ndarray:
        e = self._env
        vel = (self._sole[:, :, :2] - e._prev_sole[:, :, :2]) / e.dt
        return np.nan_to_num(vel, nan=0.0)

    @functools.cached_property
    def lateral(self) -> np.ndarray:
        d = (self._sole[:, 0] - self._sole[:, 1])[:, None]
        return yaw_rotate_inverse(self._env.base_quat(), d)[:, 0, 1]
