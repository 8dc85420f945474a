"""Configuration of the RL environment and of PPO training: frozen dataclasses.

* :func:`default_config` returns a fresh :class:`TrainConfig` (frozen: it can
  not be mutated; derive variants with :func:`dataclasses.replace` or the
  helpers below).
* :func:`apply_preset` returns a copy with a reward preset's weights
  (``presets.yaml``); :func:`with_overrides` returns a copy with a few common
  fields changed.  Nothing is ever changed in place.
* No dimension is stored here: observation and action sizes are derived by the
  environment from the robot model (``rl.observation.observation_layout``).
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field, replace
from typing import Any

from rl.observation import ObservationScales
from rl.presets import needs_library, preset_weights
from rl.rewards import TERMS, TRACKING_TERMS

#: reference state initialisation of the fast recipe's imitation presets (gait1, gait2)
FAST_RSI = 0.5
#: command level at which the fast recipe's curriculum starts (presets that reward velocity tracking)
FAST_CURRICULUM_START = 0.5
#: yaw rate [rad/s] at which the fast recipe's imitation terms keep half their weight (``rl.rewards.turn_fade``)
FAST_IMITATION_TURN_RATE = 1.0


@dataclass(frozen=True)
class ControlConfig:
    """Policy and PD rates; actions are offsets from the standing pose."""

    policy_hz: float = 50.0
    #: physics = PD rate [Hz]; the MJCF's position actuators are the PD
    #: controllers (their forcerange = the torque limits).  1000 or 500.
    pd_hz: float = 1000.0
    #: target_q = standing_q + action_scale * action [rad per unit action]
    action_scale: float = 0.25
    #: raw actions are clipped to +-action_clip before scaling
    action_clip: float = 10.0

    @property
    def decimation(self) -> int:
        """Physics substeps per policy step."""
        ratio = self.pd_hz / self.policy_hz
        if abs(ratio - round(ratio)) > 1e-9 or round(ratio) < 1:
            raise ValueError(f"pd_hz ({self.pd_hz}) must be an integer multiple of policy_hz ({self.policy_hz})")
        return int(round(ratio))

    @property
    def policy_dt(self) -> float:
        return 1.0 / self.policy_hz

    @property
    def sim_dt(self) -> float:
        return 1.0 / self.pd_hz


@dataclass(frozen=True)
class CommandConfig:
    """Commanded base velocity, sampled uniformly and resampled during episodes."""

    vx: tuple[float, float] = (-1.0, 1.0)  # m/s
    vy: tuple[float, float] = (-0.4, 0.4)  # m/s
    yaw_rate: tuple[float, float] = (-3.0, 3.0)  # rad/s
    #: interval between resamples, uniform in this range [s]
    resample_interval_s: tuple[float, float] = (4.0, 8.0)
    #: probability that a sample is the zero command (standing still)
    zero_probability: float = 0.1
    #: clock frequency [Hz] when no gait library is used (gait3 without --library)
    default_gait_frequency: float = 1.0
    #: command curriculum: the sampling ranges start at ``curriculum_start`` x the ranges above
    #: (pushes too, with ``RandomizationConfig.push_curriculum``) and widen by
    #: ``curriculum_step`` (up to 1) when, over ``curriculum_interval`` policy steps, the episodes
    #: that ended after at least half the episode length (``curriculum_min_episodes`` of them)
    #: had a mean relative tracking error below ``curriculum_threshold`` (RMS error of the
    #: 0.5 s low-pass velocity over the RMS command: 1 = standing still); ``curriculum_start = 1``
    #: disables it
    curriculum_start: float = 1.0
    curriculum_step: float = 0.1
    curriculum_interval: int = 24
    curriculum_min_episodes: int = 16
    curriculum_threshold: float = 0.5


@dataclass(frozen=True)
class RandomizationConfig:
    """Domain randomisation during training (on by default)."""

    enabled: bool = True
    #: sliding friction coefficient of all contacts, per env, uniform
    friction: tuple[float, float] = (0.5, 1.25)
    #: mass added to the pelvis [kg], per env, uniform
    added_base_mass: tuple[float, float] = (-3.0, 3.0)
    #: scale of every link mass, per env, uniform
    link_mass_scale: tuple[float, float] = (0.95, 1.05)
    #: scale of every joint's armature (reflected rotor inertia), per env and joint, uniform;
    #: (0, 1) spans the robot's value down to none, as PyBullet simulates it (docs/rl.md)
    armature_scale: tuple[float, float] = (1.0, 1.0)
    #: mean interval between pushes [s] (each env is pushed at random times, Poisson)
    push_interval_s: float = 8.0
    #: push = instantaneous base velocity change, uniform in +-this [m/s] in x and y
    push_lin_vel: float = 0.5
    #: and in +-this [rad/s] about each axis
    push_ang_vel: float = 0.4
    #: scale the pushes by the command curriculum's level (gentle pushes while the ranges are narrow)
    push_curriculum: bool = False
    #: uniform noise on the initial joint positions [rad]
    init_joint_noise: float = 0.05


@dataclass(frozen=True)
class TerminationConfig:
    """Episode end: falls (terminations) and the time-out."""

    episode_length_s: float = 20.0
    #: fall if the base (pelvis) height drops below this fraction of the standing height
    min_base_height_fraction: float = 0.6
    #: fall if the base tilt (angle between body z and world z) exceeds this [rad]
    max_tilt: float = 1.0
    #: fall if any of these bodies touches the floor (the base)
    contact_bodies: tuple[str, ...] = ("pelvis",)
    #: fall if any body of these subtrees touches the floor (torso with head and arms)
    contact_subtrees: tuple[str, ...] = ("chest",)


@dataclass(frozen=True)
class RewardConfig:
    """Reward weights (from a preset) and the constants of the terms."""

    preset: str = "gait2"
    weights: tuple[tuple[str, float], ...] = field(default_factory=lambda: preset_weights("gait2"))
    joint_imitation_sigma: float = 0.2  # Eq. 1
    feet_imitation_sigma: float = 0.1  # Eq. 2
    tracking_sigma: float = 0.25
    contact_force_threshold: float = 0.1  # N, Table II "F_i > 0.1"
    feet_air_time_target: float = 0.5  # s
    soft_joint_pos_limit: float = 0.9
    soft_joint_vel_limit: float = 0.9
    #: clip the per-step sum (without termination) at 0, as legged_gym
    only_positive: bool = True
    #: shape of the tracking kernels: "abs" exp(-|e|/sigma) (paper), "square" exp(-e^2/sigma)
    tracking_kernel: str = "abs"
    #: reward the 0.5 s low-pass of the world yaw rate instead of the instantaneous body rate:
    #: exploration noise on the yaw joints makes the instantaneous rate jitter by ~1.7 rad/s RMS,
    #: which drowns the signal of turning (docs/rl.md, "The yaw-rate error")
    yaw_rate_filter: bool = False
    #: base height target of ``base_height`` as a fraction of the standing base height
    base_height_fraction: float = 0.97
    #: swing-foot sole height target of ``feet_swing_height`` [m]
    swing_height: float = 0.08
    #: double-support band of the clock's stance schedule (phase units), ``feet_contact_phase``
    double_support: float = 0.05
    #: allowed lateral distance of the soles (heading frame), ``feet_distance`` [m]
    feet_lateral_range: tuple[float, float] = (0.14, 0.35)
    #: joints (name substrings) kept near the standing pose by ``joint_deviation``
    posture_joints: tuple[str, ...] = ("hip_roll", "torso", "shoulder_roll", "shoulder_yaw", "elbow")
    #: joints (name substrings) left out of the joint imitation (Eq. 1): the library has no
    #: turning gaits, so imitating its hip yaw penalises every turn (docs/rl.md "Recipes")
    imitation_exclude: tuple[str, ...] = ()
    #: the imitation terms are scaled by 1 / (1 + (w*_z / this)^2) of the commanded yaw rate
    #: [rad/s] (``rl.rewards.turn_fade``); None: not scaled (the paper)
    imitation_turn_rate: float | None = None

    def weight_dict(self) -> dict[str, float]:
        return dict(self.weights)

    def constants(self, term: str) -> dict[str, Any]:
        """The constant keyword arguments of reward term ``term`` (``rl.rewards.TERMS``)."""
        return {
            "imitation_joints": {"sigma": self.joint_imitation_sigma, "turn_rate": self.imitation_turn_rate},
            "imitation_feet": {"sigma": self.feet_imitation_sigma, "turn_rate": self.imitation_turn_rate},
            "imitation_com_vel": {"sigma": self.tracking_sigma, "kernel": self.tracking_kernel},
            "tracking_lin_vel": {"sigma": self.tracking_sigma, "kernel": self.tracking_kernel},
            "tracking_ang_vel": {"sigma": self.tracking_sigma, "kernel": self.tracking_kernel},
            "no_fly": {"threshold": self.contact_force_threshold},
            "feet_air_time": {"target": self.feet_air_time_target},
            "motor_velocity_limit": {"soft": self.soft_joint_vel_limit},
            "motor_position_limit": {"soft": self.soft_joint_pos_limit},
            "feet_swing_height": {"target": self.swing_height},
            "feet_distance": {"min_dist": self.feet_lateral_range[0], "max_dist": self.feet_lateral_range[1]},
        }.get(term, {})


@dataclass(frozen=True)
class BalanceConfig:
    """Automatic balancing of imitation vs. velocity tracking (paper Sec. gait 2).

    Every ``interval`` iterations the positive weights of the imitation terms
    and of the tracking terms are scaled in opposite directions so that the
    per-episode means of the two groups' weighted rewards approach each other:
    ratio = mean_imitation / mean_tracking; imitation weights *= ratio^(-rate/2),
    tracking weights *= ratio^(rate/2); each weight stays within
    [min_scale, max_scale] x its preset value.

    With ``after_curriculum`` it balances only the task the policy is finally asked to do:
    while the command curriculum has not widened the ranges to the full (level < 1) the
    preset's weights hold.  Balanced from the start, a gait2 run lowered its tracking weights
    to 0.72 x while the robots learned to imitate; its relative tracking error stayed above the
    curriculum's threshold (0.56-0.70 against 0.5) and its level at 0.5 for 1500 iterations,
    so it never trained the 1 m/s command (docs/rl.md "Automatic balancing").
    """

    enabled: bool = False
    after_curriculum: bool = True
    interval: int = 5
    #: 0.5 (with smoothing 0.5) swung gait2's imitation weight 5.5-11.5 within tens of
    #: iterations at the full ranges; 0.1 needs about 35 updates (175 iterations) to double a weight
    rate: float = 0.1
    min_scale: float = 0.2
    max_scale: float = 5.0
    #: exponential smoothing of the group means between updates (0.9: about 10 updates)
    smoothing: float = 0.9
    #: the tracking terms balanced against imitation; the others keep their preset weights.
    #: Both (the default) is the paper's rule; ("tracking_lin_vel",) leaves the yaw-rate term,
    #: which the fast recipe weighs up on purpose for turning, out of the balance
    tracking: tuple[str, ...] = TRACKING_TERMS


@dataclass(frozen=True)
class EnvConfig:
    num_envs: int = 512
    robot_dir: str = "robots/humanoid23"
    library: str | None = None
    #: probability that an episode starts at a random phase of the reference
    #: (reference state initialisation, RSI); needs a library
    reference_state_init: float = 0.0
    #: threads of the MuJoCo batch (0: all CPUs)
    sim_threads: int = 0
    control: ControlConfig = field(default_factory=ControlConfig)
    commands: CommandConfig = field(default_factory=CommandConfig)
    randomization: RandomizationConfig = field(default_factory=RandomizationConfig)
    termination: TerminationConfig = field(default_factory=TerminationConfig)
    rewards: RewardConfig = field(default_factory=RewardConfig)
    balance: BalanceConfig = field(default_factory=BalanceConfig)
    observation: ObservationScales = field(default_factory=ObservationScales)


@dataclass(frozen=True)
class PPOConfig:
    """PPO hyperparameters; paper Table III where given, rsl-rl defaults otherwise."""

    num_steps_per_env: int = 24
    entropy_coef: float = 0.007
    value_loss_coef: float = 1.0
    clip_param: float = 0.2
    gamma: float = 0.99
    lam: float = 0.95
    desired_kl: float = 0.01
    learning_rate: float = 1.0e-3
    num_learning_epochs: int = 5
    num_mini_batches: int = 4
    max_grad_norm: float = 1.0
    schedule: str = "adaptive"
    actor_hidden_dims: tuple[int, ...] = (512, 256, 128)
    critic_hidden_dims: tuple[int, ...] = (512, 256, 128)
    activation: str = "elu"
    init_noise_std: float = 1.0
    obs_normalization: bool = True
    #: sagittal symmetry (rsl-rl's symmetry extension, rl.symmetry): "none", "augment"
    #: (mirrored samples in every mini-batch) or "loss" (mirror loss only)
    symmetry: str = "none"
    mirror_loss_coeff: float = 1.0


#: (vx, vy, yaw rate) of the walking test (rl.walktest)
WALK_COMMANDS: tuple[tuple[float, float, float], ...] = (
    (0.5, 0.0, 0.0),
    (1.0, 0.0, 0.0),
    (-0.5, 0.0, 0.0),
    (0.0, 0.3, 0.0),
    (0.5, 0.0, 1.0),
    (0.0, 0.0, 0.0),
)


@dataclass(frozen=True)
class WalkTestConfig:
    """The walking test (rl.walktest): commands held for duration_s each; tolerances of the pass."""

    commands: tuple[tuple[float, float, float], ...] = WALK_COMMANDS
    duration_s: float = 20.0
    #: the mean velocities are taken over the last window_s of each run
    window_s: float = 15.0
    envs_per_command: int = 2
    lin_tol: float = 0.1  # m/s
    yaw_tol: float = 0.2  # rad/s


@dataclass(frozen=True)
class TrainConfig:
    env: EnvConfig = field(default_factory=EnvConfig)
    ppo: PPOConfig = field(default_factory=PPOConfig)
    iterations: int = 1500
    seed: int = 1
    save_interval: int = 50
    out: str = "runs/default"
    torch_threads: int = 1
    #: "paper" (Table II weights, Table III PPO, the paper's kernels and command ranges) or
    #: "fast" (the default: see :func:`default_config`)
    recipe: str = "paper"
    #: physics backend (rl.backend): "mujoco" (CPU, numpy) or "warp" (MuJoCo Warp, torch)
    backend: str = "mujoco"
    #: the warp backend's device, also PPO's ("cpu", "cuda", "cuda:K"; None: a GPU if any)
    device: str | None = None
    #: run the walking test (rl.walktest) every this many iterations (0: never)
    walk_test_interval: int = 0
    walk_test: WalkTestConfig = field(default_factory=WalkTestConfig)


def paper_config() -> TrainConfig:
    """The paper's configuration: Table II weights (gait2), Table III PPO, 512 envs, 1 kHz PD."""
    return TrainConfig()


def default_config(recipe: str = "fast") -> TrainConfig:
    """A fresh default configuration of ``recipe`` (preset gait2).

    "fast" departs from the paper where benchmarks/time_to_walk.py measured that it
    pays (docs/rl.md, "The fast recipe"): legged_gym's squared tracking kernels, the
    presets' shaping terms, a command curriculum, 250 Hz PD, 1024 envs, smaller
    networks, torch on both cores during the update.  "paper" is :func:`paper_config`.
    """
    if recipe == "paper":
        return paper_config()
    if recipe != "fast":
        raise ValueError(f"unknown recipe {recipe!r}; choose fast or paper")
    base = paper_config()
    env = replace(
        base.env,
        num_envs=1024,
        control=replace(base.env.control, pd_hz=250.0),
        commands=replace(base.env.commands, yaw_rate=(-1.5, 1.5), curriculum_start=FAST_CURRICULUM_START),
        rewards=replace(
            base.env.rewards,
            tracking_kernel="square",
            only_positive=False,
            yaw_rate_filter=True,
            imitation_exclude=("hip_yaw",),
            imitation_turn_rate=FAST_IMITATION_TURN_RATE,
        ),
        randomization=replace(base.env.randomization, push_curriculum=True, armature_scale=(0.0, 1.0)),
    )
    ppo = replace(
        base.ppo,
        actor_hidden_dims=(256, 128, 64),
        critic_hidden_dims=(256, 128, 64),
        init_noise_std=0.8,
        schedule="fixed",
        learning_rate=3.0e-4,
    )
    cfg = replace(base, env=env, ppo=ppo, recipe="fast", torch_threads=2, walk_test_interval=50)
    return apply_preset(cfg, cfg.env.rewards.preset)


def apply_preset(cfg: TrainConfig, name: str) -> TrainConfig:
    """Copy of ``cfg`` with the reward weights of preset ``name`` under ``cfg.recipe`` (PresetError if unknown).

    Under the fast recipe the imitation presets also start half their episodes on the
    reference (``reference_state_init`` = :data:`FAST_RSI`), and a preset without a
    velocity-tracking reward (gait1) trains on the full command ranges from the start: the
    curriculum widens them on velocity tracking, which such a preset is not rewarded for
    (a gait1 run stayed at level 0.5 for 668 iterations, docs/rl.md "Recipes").
    """
    weights = preset_weights(name, recipe=cfg.recipe)
    rewards = replace(cfg.env.rewards, preset=name, weights=weights)
    env = replace(cfg.env, rewards=rewards)
    if cfg.recipe == "fast":
        # reference state initialisation for the presets that imitate the library, none otherwise
        env = replace(env, reference_state_init=FAST_RSI if needs_library(weights) else 0.0)
        tracks = dict(weights).get("tracking_lin_vel", 0.0) > 0.0
        env = replace(env, commands=replace(env.commands, curriculum_start=FAST_CURRICULUM_START if tracks else 1.0))
    return replace(cfg, env=env)


def check_tracking_terms(terms) -> tuple[str, ...]:
    """``terms`` as a tuple if it is a non-empty group of tracking reward terms
    (BalanceConfig.tracking); else ValueError."""
    terms = tuple(terms)
    if not terms or set(terms) - set(TRACKING_TERMS):
        raise ValueError(
            f"balance tracking terms must be among {', '.join(TRACKING_TERMS)}, got {', '.join(terms) or 'none'}"
        )
    return terms


def with_overrides(cfg: TrainConfig, **kw: Any) -> TrainConfig:
    """Copy of ``cfg`` with common fields replaced.

    Accepted keys: num_envs, library, robot_dir, reference_state_init,
    sim_threads (EnvConfig); iterations, seed, out, save_interval, backend, device (TrainConfig);
    pd_hz (ControlConfig); randomization (bool: enabled); auto_balance (bool);
    balance_tracking (tracking terms balanced against imitation, BalanceConfig.tracking);
    learning_rate (PPOConfig); weights (mapping reward term -> weight, replacing
    those of the preset; ValueError for a name that is not a reward term).
    ``None`` values are ignored.
    """
    kw = {k: v for k, v in kw.items() if v is not None}
    env_keys = {"num_envs", "library", "robot_dir", "reference_state_init", "sim_threads"}
    top_keys = {"iterations", "seed", "out", "save_interval", "backend", "device"}
    unknown = (
        set(kw)
        - env_keys
        - top_keys
        - {"pd_hz", "randomization", "auto_balance", "balance_tracking", "learning_rate", "weights"}
    )
    if unknown:
        raise TypeError(f"unknown override(s): {sorted(unknown)}")
    env = replace(cfg.env, **{k: kw[k] for k in env_keys & set(kw)})
    if "weights" in kw:
        env = replace(env, rewards=replace(env.rewards, weights=replace_weights(env.rewards.weights, kw["weights"])))
    if "learning_rate" in kw:
        lr = float(kw["learning_rate"])
        if not lr > 0.0:
            raise ValueError(f"learning rate must be > 0, got {lr}")
        cfg = replace(cfg, ppo=replace(cfg.ppo, learning_rate=lr))
    if "pd_hz" in kw:
        env = replace(env, control=replace(env.control, pd_hz=float(kw["pd_hz"])))
    if "randomization" in kw:
        env = replace(env, randomization=replace(env.randomization, enabled=bool(kw["randomization"])))
    if "auto_balance" in kw:
        env = replace(env, balance=replace(env.balance, enabled=bool(kw["auto_balance"])))
    if "balance_tracking" in kw:
        env = replace(env, balance=replace(env.balance, tracking=check_tracking_terms(kw["balance_tracking"])))
    return replace(cfg, env=env, **{k: kw[k] for k in top_keys & set(kw)})


def check_terms(names) -> None:
    """ValueError naming those of ``names`` that are not reward terms (``rl.rewards.TERMS``)."""
    bad = sorted(k for k in names if k not in TERMS)
    if bad:
        raise ValueError(f"unknown reward term(s) {bad}; known: {', '.join(sorted(TERMS))}")


def replace_weights(weights: tuple[tuple[str, float], ...], new: dict[str, float]) -> tuple[tuple[str, float], ...]:
    """``weights`` (the preset's (term, weight) pairs) with the terms of ``new`` set to its values.

    Raises ValueError for a name that is not a reward term (``rl.rewards.TERMS``).
    """
    check_terms(new)
    known = dict(weights)
    out = tuple((k, float(new.get(k, w))) for k, w in weights)
    return out + tuple((k, float(v)) for k, v in new.items() if k not in known)


def to_dict(cfg: Any) -> dict:
    """Plain-dict (JSON-able) view of a config dataclass."""
    return dataclasses.asdict(cfg)
