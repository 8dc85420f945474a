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

from dataclasses import dataclass
from pathlib import Path

import mujoco
import mujoco.batch
import numpy as np

from gaitopt.gaits.library import GaitLibrary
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

#: file name of a robot's bundled gait library (``robots/<name>/library.h5``), the default
#: of the presets that need one
BUNDLED_LIBRARY = "library.h5"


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
        ``episode/rmse_yaw_rate`` [rad/s]: per-episode RMS tracking errors in the body frame).
    """

    obs: np.ndarray
    reward: np.ndarray
    done: np.ndarray
    time_out: np.ndarray
    log: dict


def _yaw_rotate_inverse(quat: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Rotate (N, k, 3) world vectors by minus the base heading (yaw) only."""
    w, x, y, z = quat[:, 0], quat[:, 1], quat[:, 2], quat[:, 3]
    yaw = np.arctan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))
    c, s = np.cos(yaw)[:, None], np.sin(yaw)[:, None]
    out = np.empty_like(v)
    out[..., 0] = c * v[..., 0] + s * v[..., 1]
    out[..., 1] = -s * v[..., 0] + c * v[..., 1]
    out[..., 2] = v[..., 2]
    return out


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
        bundled = Path(rb.robot_dir) / BUNDLED_LIBRARY
        if library is None and (needs_library(self.weights) or cfg.reference_state_init > 0) and bundled.is_file():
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
        self.episode_sums = {k: np.zeros(N) for k in self.active_terms}
        #: per-episode sums of squared tracking errors (logged as RMS, not rewards)
        self.episode_sq_err = {"lin_vel_xy": np.zeros(N), "yaw_rate": np.zeros(N)}
        self.last_torques = np.zeros((N, n))

        self._randomize_model()
        self.reset()

    # ------------------------------------------------------------ randomisation
    def _randomize_model(self) -> None:
        """Per-env friction and masses (once, at construction)."""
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
        b.set_const()

    # ------------------------------------------------------------ commands & phase
    def _resample_commands(self, ids: np.ndarray) -> None:
        if ids.size == 0:
            return
        cc = self.cfg.commands
        k = ids.size
        cmd = np.stack(
            [self.rng.uniform(*cc.vx, k), self.rng.uniform(*cc.vy, k), self.rng.uniform(*cc.yaw_rate, k)], axis=1
        )
        cmd[self.rng.random(k) < cc.zero_probability] = 0.0
        self.commands[ids] = cmd
        lo, hi = cc.resample_interval_s
        self.resample_at[ids] = self.episode_length[ids] + np.round(
            self.rng.uniform(lo, hi, k) / self.dt
        ).astype(np.int64)
        if self.library is not None:
            self.gait_frequency[ids] = self.library.frequency(cmd[:, 0], cmd[:, 1])
        else:
            self.gait_frequency[ids] = cc.default_gait_frequency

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
            base_quat[r_ids] = _quat_mul(base_quat[r_ids], ref.base_quat)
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

        # ---- rewards
        terms = self._reward_terms(
            q, dq, lin_body, ang_body, grav, foot_force, air_time_at_contact, first_contact, terminated
        )
        reward, weighted = R.combine(terms, self.weights, self.dt, self.cfg.rewards.only_positive)
        for k, val in weighted.items():
            self.episode_sums[k] += val
        self.episode_sq_err["lin_vel_xy"] += np.sum((lin_body[:, :2] - self.commands[:, :2]) ** 2, axis=1)
        self.episode_sq_err["yaw_rate"] += (ang_body[:, 2] - self.commands[:, 2]) ** 2

        # ---- episode bookkeeping and resets
        log: dict = {}
        done_ids = np.flatnonzero(done)
        if done_ids.size:
            steps = np.maximum(self.episode_length[done_ids], 1)
            for k, s in self.episode_sums.items():
                log[f"episode/{k}"] = float(np.mean(s[done_ids] / steps))
            for k, s in self.episode_sq_err.items():
                log[f"episode/rmse_{k}"] = float(np.mean(np.sqrt(s[done_ids] / steps)))
            log["episode/length_s"] = float(np.mean(steps) * self.dt)
            log["episode/num_done"] = int(done_ids.size)
            log["episode/fall_fraction"] = float(np.mean(terminated[done_ids]))
            self._reset_ids(done_ids)
        resample = np.flatnonzero(self.episode_length >= self.resample_at)
        self._resample_commands(resample)
        self._push()
        return StepResult(self.observe(), reward.astype(np.float32), done, time_out, log)

    def _reward_terms(self, q, dq, lin_body, ang_body, grav, foot_force, air_time, first_contact, terminated):
        """Unweighted (N,) values of every term with a non-zero weight."""
        rc = self.cfg.rewards
        act = set(self.active_terms)
        out = {}
        if act & set(R.IMITATION_TERMS):
            need = [f for t, f in (("imitation_joints", "q"), ("imitation_feet", "feet_rel_com")) if t in act]
            ref = self.library.reference(self.phase, self.commands[:, 0], self.commands[:, 1], fields=need)
            if "imitation_joints" in act:
                out["imitation_joints"] = R.imitation_joints(q, ref.q[:, self._lib_cols], rc.joint_imitation_sigma)
            if "imitation_feet" in act:
                feet = self._site_xpos[:, self.index.sole_sites] - self._subtree_com[:, self.index.root_body][:, None]
                feet = _yaw_rotate_inverse(self.base_quat(), feet)
                out["imitation_feet"] = R.imitation_feet(feet, ref.feet_rel_com, rc.feet_imitation_sigma)
        if "tracking_lin_vel" in act:
            out["tracking_lin_vel"] = R.tracking_lin_vel(self.commands[:, :2], lin_body[:, :2], rc.tracking_sigma)
        if "tracking_ang_vel" in act:
            out["tracking_ang_vel"] = R.tracking_ang_vel(self.commands[:, 2], ang_body[:, 2], rc.tracking_sigma)
        if "no_fly" in act:
            out["no_fly"] = R.no_fly(foot_force, rc.contact_force_threshold)
        if "feet_air_time" in act:
            out["feet_air_time"] = R.feet_air_time(air_time, first_contact, self.commands[:, :2],
                                                   rc.feet_air_time_target)
        if "action_rate" in act:
            out["action_rate"] = R.action_rate(self.actions, self.prev_actions)
        if "motor_velocity_limit" in act:
            out["motor_velocity_limit"] = R.motor_velocity_limit(dq, self.v_max, rc.soft_joint_vel_limit)
        if "termination" in act:
            out["termination"] = R.termination(terminated)
        if "motor_position_limit" in act:
            out["motor_position_limit"] = R.motor_position_limit(q, self.q_min, self.q_max, rc.soft_joint_pos_limit)
        if "orientation" in act:
            out["orientation"] = R.orientation(grav)
        if "lin_vel_z" in act:
            out["lin_vel_z"] = R.lin_vel_z(lin_body[:, 2])
        if "torques" in act:
            tau = self._act_force if self._ctrl_is_joint_order else self._act_force[:, self.index.ctrl_joint]
            out["torques"] = R.torques(tau)
        return out

    def _push(self) -> None:
        rc = self.cfg.randomization
        if not rc.enabled or rc.push_interval_s <= 0:
            return
        ids = np.flatnonzero(self.rng.random(self.num_envs) < self.dt / rc.push_interval_s)
        if ids.size == 0:
            return
        v = self.index.base_qvel
        dv = np.zeros((ids.size, 6))
        dv[:, :2] = self.rng.uniform(-rc.push_lin_vel, rc.push_lin_vel, (ids.size, 2))
        dv[:, 3:6] = self.rng.uniform(-rc.push_ang_vel, rc.push_ang_vel, (ids.size, 3))
        self._qvel[ids, v:v + 6] += dv

    def torques(self) -> np.ndarray:
        """(N, n) actuator torques of the last physics substep, joint order [N m]."""
        return np.array(self._act_force[:, self.index.ctrl_joint])

    def close(self) -> None:
        self.batch = None


def _quat_mul(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Hamilton product of (N, 4) wxyz quaternions."""
    aw, ax, ay, az = a.T
    bw, bx, by, bz = b.T
    return np.stack(
        [
            aw * bw - ax * bx - ay * by - az * bz,
            aw * bx + ax * bw + ay * bz - az * by,
            aw * by - ax * bz + ay * bw + az * bx,
            aw * bz + ax * by - ay * bx + az * bw,
        ],
        axis=1,
    )
