"""Reward presets (paper Table II) and training recipes as factories of fresh term configs.

A preset is a function ``preset(recipe) -> Preset``: the reward terms (``rl.terms.RewardTerm``
entries) of paper Table II, and under the "fast" recipe the shaping terms and the term
parameters that make the policies walk within an hour on two CPU cores (each measured with
``benchmarks/time_to_walk.py``; docs/rl.md "Recipes").  :func:`get_preset` returns a fresh one;
nothing is shared or mutated.  Gait 1 imitates joints and feet ("Imitation", Eq. 1 + Eq. 2,
weight 5.0, split into its two terms), gait 2 only the joints (paper, Sec. "Search for the
suboptimal balance of rewards"), gait 3 nothing.

Adding a preset is one function here and one line in :data:`PRESETS`.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

from rl import rewards as R
from rl.terms import Joints, Quantity, RewardTerm

__all__ = [
    "Preset",
    "PresetError",
    "PRESETS",
    "RECIPES",
    "get_preset",
    "preset_names",
    "preset_weights",
    "preset_description",
    "needs_library",
    "merge_terms",
]


class PresetError(ValueError):
    """Unknown preset or recipe."""


#: Training recipes: "paper" = Table II as it stands; "fast" = with the preset's shaping (docs/rl.md).
RECIPES = ("fast", "paper")


@dataclass(frozen=True)
class Preset:
    """What a preset sets: its reward terms, and the episode starts and command curriculum that go
    with them."""

    name: str
    description: str
    terms: tuple[RewardTerm, ...]
    #: probability that an episode starts on the reference (RSI; presets that imitate the library)
    reference_state_init: float = 0.0
    #: the command curriculum's start (1: none; presets that reward velocity tracking)
    curriculum_start: float = 1.0
    #: PPO iterations of a run from scratch (None: ``TrainConfig.iterations``, the paper's 1500);
    #: the fast recipe's are enough for its shipped policy to have walked, with a margin
    iterations: int | None = None


def merge_terms(terms, overrides) -> tuple[RewardTerm, ...]:
    """``terms`` with the entries of ``overrides`` in place of those of the same name, and the
    others of ``overrides`` appended."""
    by_name = {t.name: t for t in overrides}
    out = tuple(by_name.pop(t.name, t) for t in terms)
    return out + tuple(by_name.values())


#: the fast recipe's term parameters: legged_gym's squared tracking kernels; the 0.5 s low-pass
#: yaw rate (exploration noise on the yaw joints makes the instantaneous rate jitter by ~1.7
#: rad/s RMS, docs/rl.md "The yaw-rate error"); the imitation left out of the hip yaw and faded
#: under turning commands (the library has no turning gaits, docs/rl.md "Recipes")
FAST_PARAMS: dict[Callable, dict] = {
    R.tracking_lin_vel: {"kernel": "square"},
    R.tracking_ang_vel: {"kernel": "square", "yaw_rate": Quantity("yaw_rate_lp")},
    R.imitation_com_vel: {"kernel": "square"},
    R.imitation_joints: {"joints": Joints(exclude=("hip_yaw",)), "turn_rate": 1.0},
    R.imitation_feet: {"turn_rate": 1.0},
}
#: the fast recipe's reference state initialisation of the imitation presets (gait1, gait2)
FAST_RSI = 0.5
#: the fast recipe's curriculum start of the presets that reward velocity tracking
FAST_CURRICULUM_START = 0.5


def _recipe(name: str, description: str, paper: tuple, shaping: tuple, recipe: str, iterations: int) -> Preset:
    if recipe == "paper":
        return Preset(name, description, paper)
    if recipe != "fast":
        raise PresetError(f"unknown recipe {recipe!r}; choose one of {', '.join(RECIPES)}")
    terms = tuple(t.with_params(**FAST_PARAMS.get(t.func, {})) for t in merge_terms(paper, shaping))
    w = {t.name: t.weight for t in terms}
    return Preset(
        name,
        description,
        terms,
        reference_state_init=FAST_RSI if needs_library(w) else 0.0,
        # the curriculum widens on velocity tracking, which a preset without its reward is not
        # paid for (a gait1 run stayed at level 0.5 for 668 iterations, docs/rl.md "Recipes")
        curriculum_start=FAST_CURRICULUM_START if w.get("tracking_lin_vel", 0.0) > 0 else 1.0,
        iterations=iterations,
    )


def _shaping_common() -> tuple[RewardTerm, ...]:
    """The fast recipe's terms that keep a robot up and stepping on the clock (all presets)."""
    return (
        RewardTerm(R.alive, 1.5),
        RewardTerm(R.ang_vel_xy, -0.05),
        RewardTerm(R.base_height, -10.0),
        RewardTerm(R.feet_contact_phase, 1.0),
        RewardTerm(R.feet_swing_height, -20.0),
        RewardTerm(R.feet_slip, -0.2),
        RewardTerm(R.feet_distance, -1.0),
        RewardTerm(R.action_rate, -0.005),
        # the second difference of the actions: without it every policy chattered (targets
        # alternating between 50 Hz control steps, 85 % of gait1's joint-velocity power at
        # >= 10 Hz); 200 iterations with it brought gait1 to 6 % and it still walked
        RewardTerm(R.action_smoothness, -0.02),
        RewardTerm(R.motor_position_limit, -5.0),
    )


def gait1(recipe: str = "fast") -> Preset:
    """Imitation only (joints + feet), no command tracking."""
    paper = (RewardTerm(R.imitation_joints, 5.0), RewardTerm(R.imitation_feet, 5.0))
    shaping = (
        # vx and vy come from imitating the library's gait for the command (its joints, its feet
        # and its CoM velocity). The library has no turning gaits, so the yaw rate is the one
        # command the imitation cannot carry: the yaw-rate term alone is kept, at 5.0 (with 1.0
        # a run did not turn at all under 1 rad/s in 650 iterations; 3.0 turned until the
        # CoM-velocity term came in, then turned at 0.7 rad/s)
        RewardTerm(R.tracking_ang_vel, 5.0),
        # DeepMimic's centre-of-mass term: the library's CoM velocity at the phase. Without it a
        # run walked at 0.58 of the command after 1500 iterations (0.29 m/s under 0.5)
        RewardTerm(R.imitation_com_vel, 2.0),
        RewardTerm(R.termination, -30.0),
        RewardTerm(R.orientation, -1.0),
        RewardTerm(R.lin_vel_z, -1.5),
        *_shaping_common(),
    )
    # the shipped gait1 walked in both simulators at iteration 3375
    return _recipe("gait1", "imitation only (joints + feet), no command tracking", paper, shaping, recipe, 3500)


def _paper_regularisation(action_rate: float) -> tuple[RewardTerm, ...]:
    return (
        RewardTerm(R.action_rate, action_rate),
        RewardTerm(R.motor_velocity_limit, -0.01),
        RewardTerm(R.termination, -30.0),
        RewardTerm(R.motor_position_limit, -0.95),
        RewardTerm(R.orientation, -1.0),
        RewardTerm(R.lin_vel_z, -1.5),
        RewardTerm(R.torques, -8.0e-6),
    )


def gait2(recipe: str = "fast") -> Preset:
    """Balanced imitation (joints only) + command tracking + regularisation."""
    paper = (
        RewardTerm(R.imitation_joints, 5.0),
        RewardTerm(R.tracking_lin_vel, 1.5),
        RewardTerm(R.tracking_ang_vel, 1.5),
        RewardTerm(R.no_fly, 0.1),
        RewardTerm(R.feet_air_time, 3.0),
        *_paper_regularisation(-3.0e-3),
    )
    shaping = (
        # tracking and contact terms as gait3's fast recipe, with the yaw-rate term tripled:
        # against 5.0 of imitation, 1.0 left turning half learned after 1900 iterations, 2.0
        # turned at the edge of the tolerance once the armature was randomised, 3.0 passed
        RewardTerm(R.tracking_lin_vel, 2.0),
        RewardTerm(R.tracking_ang_vel, 3.0),
        RewardTerm(R.no_fly, 0.0),
        RewardTerm(R.feet_air_time, 0.0),
        *_shaping_common(),  # no joint_deviation: the posture is the library's (imitation)
    )
    # the shipped gait2 walked in both simulators at iterations 2000 and 2925
    description = "balanced imitation (joints only) + command tracking + regularisation"
    return _recipe("gait2", description, paper, shaping, recipe, 3000)


def gait3(recipe: str = "fast") -> Preset:
    """No imitation (no reference trajectories)."""
    paper = (
        RewardTerm(R.tracking_lin_vel, 0.4),
        RewardTerm(R.tracking_ang_vel, 0.3),
        RewardTerm(R.no_fly, 0.4),
        RewardTerm(R.feet_air_time, 3.0),
        *_paper_regularisation(-5.0e-4),
    )
    shaping = (
        RewardTerm(R.tracking_lin_vel, 2.0),
        RewardTerm(R.tracking_ang_vel, 1.0),
        RewardTerm(R.no_fly, 0.0),
        RewardTerm(R.feet_air_time, 0.0),
        *_shaping_common(),
        RewardTerm(R.joint_deviation, -0.3),
    )
    # the shipped gait3 passed the MuJoCo walking test at every test of iterations 1350-1525
    return _recipe("gait3", "no imitation (no reference trajectories)", paper, shaping, recipe, 2000)


#: preset name -> factory
PRESETS: dict[str, Callable[[str], Preset]] = {"gait1": gait1, "gait2": gait2, "gait3": gait3}


def get_preset(name: str, recipe: str = "fast") -> Preset:
    """A fresh :class:`Preset` ``name`` under ``recipe`` (PresetError: unknown preset or recipe)."""
    if name not in PRESETS:
        raise PresetError(f"unknown preset {name!r}; choose one of {', '.join(PRESETS)}")
    if recipe not in RECIPES:
        raise PresetError(f"unknown recipe {recipe!r}; choose one of {', '.join(RECIPES)}")
    return PRESETS[name](recipe)


def preset_names() -> tuple[str, ...]:
    """Names of the available presets."""
    return tuple(PRESETS)


def preset_weights(name: str, recipe: str = "paper") -> tuple[tuple[str, float], ...]:
    """The complete weight vector of preset ``name`` as ((term, weight), ...) in ``rl.rewards.TERMS``
    order, zeros for the terms it does not use (the paper's Table II layout)."""
    w = {t.name: t.weight for t in get_preset(name, recipe).terms}
    return tuple((k, float(w.get(k, 0.0))) for k in R.TERMS)


def preset_description(name: str) -> str:
    return get_preset(name, "paper").description


def needs_library(weights) -> bool:
    """True if any imitation term has a non-zero weight (the preset reads the gait library);
    ``weights``: (term, weight) pairs or a mapping."""
    w = dict(weights)
    return any(w.get(k, 0.0) != 0.0 for k in R.IMITATION_TERMS)


def with_term_overrides(terms, new: dict[str, float]) -> tuple[RewardTerm, ...]:
    """``terms`` with the weights of ``new`` (term name -> weight); a term the config does not have
    is added from ``rl.rewards.TERMS`` with its function's default parameters (ValueError for a
    name that is not a reward term)."""
    R.check_terms(new)
    have = {t.name for t in terms}
    out = tuple(t.with_weight(new[t.name]) if t.name in new else t for t in terms)
    return out + tuple(RewardTerm(R.TERMS[k], v) for k, v in new.items() if k not in have)


__all__ += ["with_term_overrides", "gait1", "gait2", "gait3", "FAST_PARAMS", "FAST_RSI", "FAST_CURRICULUM_START"]
