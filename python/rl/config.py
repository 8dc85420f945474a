"""Configuration of the RL environment and of PPO training: frozen dataclasses.

* :func:`default_config` returns a fresh :class:`TrainConfig` (frozen: it can
  not be mutated; derive variants with :func:`dataclasses.replace` or the
  helpers below).
* :func:`apply_preset` returns a copy with a reward preset's weights
  (``rl.presets``); :func:`with_overrides` returns a copy with a few common
  fields changed.  Nothing is ever changed in place.
* No dimension is stored here: observation and action sizes are derived by the
  environment from the robot model (``rl.observation.observation_layout``).
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field, replace
from typing import Any

from rl import events as E
from rl import terminations as T
from rl.observation import ObservationScales
from rl.presets import get_preset
from rl.rewards import TRACKING_TERMS, check_terms
from rl.terms import EventTerm, RewardTerm, TerminationTerm, term_dict

__all__ = ["check_terms"]  # (rl.train's --weight check; defined in rl.rewards)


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


def default_events() -> tuple[EventTerm, ...]:
    """The paper's domain randomisation: physics per env at startup, pushes every 8 s on average."""
    return (EventTerm(E.randomize_physics, "startup"), EventTerm(E.push_base, "interval", interval_s=8.0))


@dataclass(frozen=True)
class RandomizationConfig:
    """Domain randomisation during training (on by default): the events (``rl.events``, entries
    ``rl.terms.EventTerm``) and the noise on the initial joint positions."""

    enabled: bool = True
    events: tuple[EventTerm, ...] = field(default_factory=default_events)
    #: uniform noise on the initial joint positions [rad]
    init_joint_noise: float = 0.05


def default_terminations() -> tuple[TerminationTerm, ...]:
    """Falls (base below 0.6 of its standing height, tilt over 1 rad, the base or the torso with
    the head and arms on the floor: the robot's own bodies, ``rl.terminations.illegal_contact``)
    and the time-out."""
    return (
        TerminationTerm(T.base_too_low, fraction=0.6),
        TerminationTerm(T.base_tilted, max_tilt=1.0),
        TerminationTerm(T.illegal_contact),
        TerminationTerm(T.time_out, time_out=True),
    )


@dataclass(frozen=True)
class TerminationConfig:
    """Episode end: the termination terms (``rl.terminations``, entries ``rl.terms.TerminationTerm``)."""

    episode_length_s: float = 20.0
    terms: tuple[TerminationTerm, ...] = field(default_factory=default_terminations)


@dataclass(frozen=True)
class RewardConfig:
    """The reward: its terms (``rl.rewards``, entries ``rl.terms.RewardTerm``: function, weight,
    constant parameters), from a preset (``rl.presets``), and how they are summed."""

    preset: str = "gait2"
    terms: tuple[RewardTerm, ...] = field(default_factory=lambda: get_preset("gait2", "paper").terms)
    #: clip the per-step sum (without termination) at 0, as legged_gym
    only_positive: bool = True
    #: a foot is in contact when its force exceeds this [N] (Table II "F_i > 0.1")
    contact_force_threshold: float = 0.1
    #: double-support band of the clock's stance schedule (phase units; the ``stance`` quantity)
    double_support: float = 0.05

    @property
    def weights(self) -> tuple[tuple[str, float], ...]:
        """(term, weight) of every term, in config order."""
        return tuple((t.name, t.weight) for t in self.terms)

    def weight_dict(self) -> dict[str, float]:
        return dict(self.weights)

    def term(self, name: str) -> RewardTerm | None:
        """The entry of term ``name`` (None if the config has none)."""
        return next((t for t in self.terms if t.name == name), None)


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
    pays (docs/rl.md, "The fast recipe"): the presets' shaping terms and legged_gym's squared
    tracking kernels (``rl.presets``), a command curriculum, gentle pushes while it is narrow,
    randomised armature, 250 Hz PD, 1024 envs, smaller networks, torch on both cores during
    the update.  "paper" is :func:`paper_config`.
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
        commands=replace(base.env.commands, yaw_rate=(-1.5, 1.5)),
        rewards=replace(base.env.rewards, only_positive=False),
        randomization=replace(
            base.env.randomization,
            events=event_params(
                event_params(base.env.randomization.events, E.randomize_physics, armature_scale=(0.0, 1.0)),
                E.push_base,
                curriculum=True,
            ),
        ),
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


def event_params(events: tuple[EventTerm, ...], func, **params) -> tuple[EventTerm, ...]:
    """``events`` with the parameters ``params`` set in the entries of event function ``func``."""
    return tuple(t.with_params(**params) if t.func is func else t for t in events)


def apply_preset(cfg: TrainConfig, name: str) -> TrainConfig:
    """Copy of ``cfg`` with preset ``name`` under ``cfg.recipe`` (``rl.presets.get_preset``; PresetError
    if unknown): its reward terms, reference state initialisation, curriculum start and iterations."""
    p = get_preset(name, cfg.recipe)
    env = replace(
        cfg.env,
        rewards=replace(cfg.env.rewards, preset=name, terms=p.terms),
        reference_state_init=p.reference_state_init,
        commands=replace(cfg.env.commands, curriculum_start=p.curriculum_start),
    )
    return replace(cfg, env=env, iterations=p.iterations or TrainConfig.iterations)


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
    """Copy of ``cfg`` with the fields of the short names ``kw`` set (``rl.overrides.ALIASES``:
    num_envs, iterations, pd_hz, learning_rate, ...; ``None`` values are ignored) and
    ``weights``: a mapping reward term -> weight (a term the preset lacks is added).
    TypeError for an unknown name; ValueError for an unknown term or a value :func:`check_config`
    refuses."""
    from rl.overrides import ALIASES, set_path

    unknown = sorted(set(kw) - set(ALIASES) - {"weights"})
    if unknown:
        raise TypeError(f"unknown override(s): {unknown}")
    for k, v in kw.items():
        if v is None:
            continue
        if k == "weights":
            check_terms(v)
            for term, w in v.items():
                cfg = set_path(cfg, f"reward.{term}.weight", float(w))
        else:
            cfg = set_path(cfg, k, v)
    return check_config(cfg)


def check_config(cfg: TrainConfig) -> TrainConfig:
    """``cfg`` if its values can train (ValueError naming the first that cannot)."""
    if not cfg.ppo.learning_rate > 0.0:
        raise ValueError(f"learning rate must be > 0, got {cfg.ppo.learning_rate}")
    check_tracking_terms(cfg.env.balance.tracking)
    _ = cfg.env.control.decimation  # ValueError: pd_hz not a multiple of policy_hz
    return cfg


def to_dict(cfg: Any) -> dict:
    """Plain-dict (JSON-able) view of a config dataclass; a term entry (``rl.terms``) as its name,
    weight or mode and every parameter (``rl.terms.term_dict``).  A ``RewardConfig`` also lists
    its ``weights`` as (term, weight) pairs."""
    return _plain(cfg)


def _plain(v: Any) -> Any:
    if isinstance(v, (RewardTerm, TerminationTerm, EventTerm)):
        return term_dict(v)
    if dataclasses.is_dataclass(v) and not isinstance(v, type):
        out = {f.name: _plain(getattr(v, f.name)) for f in dataclasses.fields(v)}
        if isinstance(v, RewardConfig):
            out["weights"] = [list(w) for w in v.weights]
        return out
    if isinstance(v, (tuple, list)):
        return [_plain(x) for x in v]
    if isinstance(v, dict):
        return {k: _plain(x) for k, x in v.items()}
    return v
