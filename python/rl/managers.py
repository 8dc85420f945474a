"""The managers of :class:`rl.env.HumanoidEnv`: each owns one kind of term and its state.

* :class:`RewardManager` binds the reward terms (``RewardConfig.terms``), computes the weighted
  reward of a step and keeps the per-episode sums;
* :class:`TerminationManager` the terminations (``TerminationConfig.terms``): falls and time-outs;
* :class:`EventManager` the events (``RandomizationConfig.events``): startup randomisation and
  interval pushes;
* :class:`CommandManager` the commanded velocities: sampling, resampling, held commands and the
  command curriculum.

A term is bound once (:func:`bind`): its constant parameters resolved (a ``rl.terms.Joints``
to the robot's joint indices), the others read by name from the step's quantities
(``rl.quantities.StepQuantities``).  Every array is the env's (numpy or torch, ``env.xp``).
"""

from __future__ import annotations

import inspect
from typing import Any, Callable

import numpy as np

from rl import rewards as R
from rl.quantities import StepQuantities
from rl.terms import Joints, Quantity

#: resample_at of held commands: never
NEVER = int(np.iinfo(np.int64).max)


class TermError(ValueError):
    """A term the environment cannot bind (an input it does not provide, a duplicate name)."""


def bind(term, env, skip: tuple[str, ...] = ()) -> tuple[Callable, dict[str, str], dict[str, Any]]:
    """(function, {parameter: quantity name}, constant kwargs) of ``term`` in ``env``; the
    parameters ``skip`` are left to the caller (an event's env, ids, rng)."""
    kwargs = term.kwargs
    inputs, consts = {}, {}
    for p in inspect.signature(term.func).parameters:
        if p in skip:
            continue
        v = kwargs.get(p, Quantity(p))
        if isinstance(v, Quantity):
            inputs[p] = v.name
        elif isinstance(v, Joints):
            consts[p] = env.backend.asarray(v.resolve(env.robot.joint_names), np.int64)
        else:
            consts[p] = v
    missing = [q for q in inputs.values() if q not in StepQuantities.MEASURED and not hasattr(StepQuantities, q)]
    if missing:
        raise TermError(f"term {term.name!r} needs {missing}, which the environment does not provide")
    return term.func, inputs, consts


def _call(bound, qs):
    fn, inputs, consts = bound
    return fn(**{p: getattr(qs, q) for p, q in inputs.items()}, **consts)


def _unique(terms, kind: str) -> None:
    names = [t.name for t in terms]
    dup = sorted({n for n in names if names.count(n) > 1})
    if dup:
        raise TermError(f"{kind} terms {dup} appear more than once")


class RewardManager:
    """The reward terms of ``cfg`` (a ``RewardConfig``) in ``env``.

    Attributes:
        weights: term name -> current weight (the config's; the balancer may change the positive ones).
        active_terms: names of the terms with a non-zero weight, in ``rl.rewards.TERMS`` order
            (terms of other modules after them, in config order): the order they are summed in.
        episode_sums: name -> (N,) per-episode sums of the weighted values.
    """

    def __init__(self, cfg, env) -> None:
        _unique(cfg.terms, "reward")
        self.cfg, self.dt = cfg, env.dt
        self.weights = {t.name: t.weight for t in cfg.terms}
        order = {k: i for i, k in enumerate(R.TERMS)}
        active = [t for t in cfg.terms if t.weight != 0.0]
        active.sort(key=lambda t: order.get(t.name, len(order)))  # stable: other modules' terms keep config order
        self.active_terms = [t.name for t in active]
        self._bound = {t.name: bind(t, env) for t in active}
        self.episode_sums = {k: env._zeros(env.num_envs) for k in self.active_terms}

    def params(self, name: str) -> dict[str, Any]:
        """The constant parameters of active term ``name`` as bound (a ``Joints`` as indices)."""
        return dict(self._bound[name][2])

    def compute(self, qs):
        """(N,) reward of the step and name -> (N,) weighted values (``rl.rewards.combine``)."""
        terms = {k: _call(b, qs) for k, b in self._bound.items()}
        reward, weighted = R.combine(terms, self.weights, self.dt, self.cfg.only_positive)
        for k, val in weighted.items():
            self.episode_sums[k] += val
        return reward, weighted

    def reset(self, ids) -> None:
        for v in self.episode_sums.values():
            v[ids] = 0.0

    def episode_stats(self, xp, done_ids, steps) -> dict:
        """``episode/<term>``: the mean over the episodes ``done_ids`` of their per-step mean."""
        return {f"episode/{k}": xp.mean(s[done_ids] / steps) for k, s in self.episode_sums.items()}


class TerminationManager:
    """The terminations of ``cfg`` (a ``TerminationConfig``) in ``env``."""

    def __init__(self, cfg, env) -> None:
        _unique(cfg.terms, "termination")
        self._bound = [(t.time_out, bind(t, env)) for t in cfg.terms]

    def compute(self, qs):
        """(terminated, time_out, done), each (N,) bool: terminated = a fall before the time-out."""
        fallen = time_out = None
        for is_time_out, b in self._bound:
            hit = _call(b, qs)
            if is_time_out:
                time_out = hit if time_out is None else time_out | hit
            else:
                fallen = hit if fallen is None else fallen | hit
        zeros = qs.episode_length < 0
        fallen = zeros if fallen is None else fallen
        time_out = zeros if time_out is None else time_out
        return fallen & ~time_out, time_out, fallen | time_out

    @staticmethod
    def contact_sets(cfg) -> tuple[tuple[str, ...] | None, tuple[str, ...] | None]:
        """(bodies, subtrees) whose floor contact the terminations of ``cfg`` read: the contact
        sensors the model must have (``rl.model.build_model``; None: the robot's defaults)."""
        bodies: list | None = []
        subtrees: list | None = []
        for t in cfg.terms:
            if "fall_contact" not in inspect.signature(t.func).parameters:
                continue
            kw = t.kwargs
            bodies = None if bodies is None or kw.get("bodies") is None else bodies + list(kw["bodies"])
            subtrees = None if subtrees is None or kw.get("subtrees") is None else subtrees + list(kw["subtrees"])
        dedup = lambda v: None if v is None else tuple(dict.fromkeys(v))  # noqa: E731
        return dedup(bodies), dedup(subtrees)


class EventManager:
    """The events of ``cfg`` (a ``RandomizationConfig``) in ``env``; none when it is disabled."""

    def __init__(self, cfg, env) -> None:
        events = cfg.events if cfg.enabled else ()
        _unique(events, "event")
        self.env = env
        self._by_mode = {
            mode: [(t, bind(t, env, skip=("env", "ids", "rng"))) for t in events if t.mode == mode]
            for mode in ("startup", "interval")
        }

    def startup(self, gen: np.random.Generator) -> None:
        """The startup events, drawn from the host generator ``gen``."""
        ids = np.arange(self.env.num_envs)
        for _, (fn, _, consts) in self._by_mode["startup"]:
            fn(self.env, ids, gen, **consts)

    def interval(self) -> None:
        """Each interval event, in the envs whose Poisson clock fires in this policy step."""
        e = self.env
        for t, (fn, _, consts) in self._by_mode["interval"]:
            if t.interval_s <= 0:
                continue
            ids = e.xp.nonzero(e.rng.random(e.num_envs) < e.dt / t.interval_s)[0]
            if ids.shape[0]:
                fn(e, ids, e.rng, **consts)


class CommandManager:
    """The commanded (vx, vy, yaw rate) of every env (``cfg``: a ``CommandConfig``).

    Attributes:
        commands: (N, 3) the current commands; gait_frequency: (N,) the clock's [Hz].
        resample_at: (N,) int64 episode step of the next resample.
        level: the curriculum level (the sampling ranges are this fraction of the configured ones).
    """

    def __init__(self, cfg, env) -> None:
        self.cfg, self.env = cfg, env
        N = env.num_envs
        self.commands = env._zeros((N, 3))
        self.gait_frequency = env.backend.asarray(np.full(N, cfg.default_gait_frequency))
        self.resample_at = env._zeros(N, np.int64)
        self.level = float(min(max(cfg.curriculum_start, 0.0), 1.0))
        self._sum, self._count, self._steps = 0.0, 0, 0
        #: fixed commands (N, 3) set by :meth:`hold`, else None
        self.held = None

    def _frequency(self, cmd):
        lib = self.env.library
        if lib is None:
            return self.cfg.default_gait_frequency
        return self.env.backend.asarray(lib.frequency(cmd[:, 0], cmd[:, 1]))

    def resample(self, ids) -> None:
        """New commands for envs ``ids`` (k,): uniform in the curriculum's ranges, zero with
        ``zero_probability``, held again for a uniform interval."""
        k = ids.shape[0]
        if k == 0:
            return
        e, cc = self.env, self.cfg
        xp, rng = e.xp, e.rng
        if self.held is not None:
            cmd = self.held[ids]
            self.commands[ids] = cmd
            self.resample_at[ids] = NEVER
            self.gait_frequency[ids] = self._frequency(cmd)
            return
        lv = self.level
        cmd = xp.stack(
            [
                rng.uniform(lv * cc.vx[0], lv * cc.vx[1], k),
                rng.uniform(lv * cc.vy[0], lv * cc.vy[1], k),
                rng.uniform(lv * cc.yaw_rate[0], lv * cc.yaw_rate[1], k),
            ],
            axis=1,
        )
        cmd[rng.random(k) < cc.zero_probability] = 0.0
        self.commands[ids] = cmd
        lo, hi = cc.resample_interval_s
        self.resample_at[ids] = e.episode_length[ids] + xp.astype(xp.round(rng.uniform(lo, hi, k) / e.dt), xp.int64)
        self.gait_frequency[ids] = self._frequency(cmd)

    def resample_due(self) -> None:
        """Resample the envs whose hold interval has run out."""
        e = self.env
        self.resample(e.xp.nonzero(e.episode_length >= self.resample_at)[0])

    def hold(self, commands) -> None:
        """Fix every env's command to the rows of ``commands`` (N, 3); None: sample again."""
        if commands is None:
            self.held = None
            return
        self.held = commands
        self.resample(self.env._arange(self.env.num_envs))
        self.resample_at[:] = NEVER

    def update_curriculum(self, relative_error) -> None:
        """Collect the relative tracking errors (k,) of episodes that ended; every
        ``curriculum_interval`` policy steps, widen the command ranges by one step if their mean
        is below ``curriculum_threshold``.

        The relative error of an episode is the RMS planar-velocity error of the low-pass
        filtered velocity (0.5 s) over the RMS planar command: 1 for a robot that stands still,
        0 for perfect tracking.
        """
        cc = self.cfg
        if relative_error.shape[0]:
            self._sum += float(self.env.xp.sum(relative_error))
            self._count += int(relative_error.shape[0])
        self._steps += 1
        if self._steps < cc.curriculum_interval:
            return
        if (
            self.held is None
            and self.level < 1.0
            and self._count >= cc.curriculum_min_episodes
            and self._sum / self._count <= cc.curriculum_threshold
        ):
            self.level = min(1.0, self.level + cc.curriculum_step)
        self._sum, self._count, self._steps = 0.0, 0, 0
