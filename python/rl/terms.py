"""Terms as data: one config entry per reward, termination or event term.

A term is a small function (``rl.rewards``, ``rl.terminations``, ``rl.events``) and an entry
that names it by reference, with its weight and its constant parameters::

    RewardTerm(R.feet_slip, -0.2)
    RewardTerm(R.tracking_lin_vel, 2.0, sigma=0.25, kernel="square")
    RewardTerm(R.joint_deviation, -0.5, joints=Joints(include=("hip_roll", "elbow")))

The function's other parameters are the step's quantities of the same names
(``rl.quantities.StepQuantities``); the env's managers (``rl.managers``) bind them once and call
the function at each step.  A :class:`Joints` parameter is a selection of the robot's joints by
name, resolved to indices when the term is bound (mjlab's ``SceneEntityCfg``), so that one
config serves every robot; a :class:`Quantity` parameter takes that input from another step
quantity.

Entries are frozen: derive a variant with :meth:`RewardTerm.with_weight` /
:meth:`RewardTerm.with_params`.  The name of a term is its
function's name; nothing else names it.
"""

from __future__ import annotations

import dataclasses
import inspect
from dataclasses import dataclass
from typing import Any, Callable

import numpy as np

__all__ = ["Joints", "Quantity", "RewardTerm", "TerminationTerm", "EventTerm", "term_dict", "EVENT_MODES"]


@dataclass(frozen=True)
class Joints:
    """The robot's joints whose names contain one of ``include`` (all joints if empty) and none
    of ``exclude`` (name substrings)."""

    include: tuple[str, ...] = ()
    exclude: tuple[str, ...] = ()

    def resolve(self, joint_names) -> np.ndarray:
        """(k,) int64 indices into ``joint_names`` (the robot's joint order)."""
        return np.array(
            [
                i
                for i, name in enumerate(joint_names)
                if (not self.include or any(p in name for p in self.include))
                and not any(p in name for p in self.exclude)
            ],
            dtype=np.int64,
        )


@dataclass(frozen=True)
class Quantity:
    """A term parameter taken from another step quantity than the one of its own name:
    ``RewardTerm(R.tracking_ang_vel, 1.0, yaw_rate=Quantity("yaw_rate_lp"))``."""

    name: str


def _params(func: Callable, params: dict, kind: str) -> tuple[tuple[str, Any], ...]:
    sig = inspect.signature(func).parameters
    bad = sorted(set(params) - set(sig))
    if bad:
        raise ValueError(f"{kind} {func.__name__}: no parameter(s) {bad}; it takes {list(sig)}")
    return tuple(sorted(params.items()))


class _Term:
    """What every kind of term has: a function, its constant parameters, a name."""

    func: Callable
    params: tuple[tuple[str, Any], ...]

    @property
    def name(self) -> str:
        return self.func.__name__

    @property
    def kwargs(self) -> dict[str, Any]:
        """The constant parameters; the function's defaults for those not given."""
        defaults = {
            k: p.default for k, p in inspect.signature(self.func).parameters.items() if p.default is not p.empty
        }
        return {**defaults, **dict(self.params)}

    def with_params(self, **params):
        """A copy with ``params`` set (ValueError for a parameter the function does not take)."""
        return self._copy(params=_params(self.func, {**dict(self.params), **params}, type(self).__name__))

    def _copy(self, **fields):
        new = object.__new__(type(self))
        for f in dataclasses.fields(self):
            object.__setattr__(new, f.name, fields.get(f.name, getattr(self, f.name)))
        return new


@dataclass(frozen=True, init=False)
class RewardTerm(_Term):
    """One reward term: ``weight * dt * func(quantities..., **params)`` (``rl.rewards.combine``)."""

    func: Callable
    weight: float
    params: tuple[tuple[str, Any], ...]

    def __init__(self, func: Callable, weight: float, **params: Any) -> None:
        object.__setattr__(self, "func", func)
        object.__setattr__(self, "weight", float(weight))
        object.__setattr__(self, "params", _params(func, params, "reward term"))

    def with_weight(self, weight: float) -> RewardTerm:
        return self._copy(weight=float(weight))


@dataclass(frozen=True, init=False)
class TerminationTerm(_Term):
    """One termination: ``func(quantities..., **params)`` is (N,) bool, True where the episode ends
    (a fall; ``time_out`` marks the episode-length limit, which is not a fall)."""

    func: Callable
    params: tuple[tuple[str, Any], ...]
    time_out: bool

    def __init__(self, func: Callable, time_out: bool = False, **params: Any) -> None:
        object.__setattr__(self, "func", func)
        object.__setattr__(self, "params", _params(func, params, "termination"))
        object.__setattr__(self, "time_out", bool(time_out))


#: when an event runs: once when the env is built, at each episode start, or at random times
EVENT_MODES = ("startup", "reset", "interval")


@dataclass(frozen=True, init=False)
class EventTerm(_Term):
    """One event: ``func(env, ids, **params)`` changes the simulation of envs ``ids``; ``mode``
    "startup" (once, all envs, drawn on the host), "reset" (at each episode start) or "interval"
    (each env at random times, a Poisson process of mean ``interval_s``)."""

    func: Callable
    mode: str
    params: tuple[tuple[str, Any], ...]
    interval_s: float

    def __init__(self, func: Callable, mode: str, interval_s: float = 0.0, **params: Any) -> None:
        if mode not in EVENT_MODES:
            raise ValueError(f"event {func.__name__}: mode {mode!r}; choose one of {', '.join(EVENT_MODES)}")
        object.__setattr__(self, "func", func)
        object.__setattr__(self, "mode", mode)
        object.__setattr__(self, "params", _params(func, params, "event"))
        object.__setattr__(self, "interval_s", float(interval_s))


def _plain(v: Any) -> Any:
    if isinstance(v, Joints):
        return {"include": list(v.include), "exclude": list(v.exclude)}
    if isinstance(v, Quantity):
        return {"quantity": v.name}
    if isinstance(v, tuple):
        return [_plain(x) for x in v]
    return v


def term_dict(term: _Term) -> dict:
    """JSON-able view of a term: its name, weight / mode, and every parameter (defaults included)."""
    out: dict[str, Any] = {"name": term.name}
    for f in ("weight", "mode", "interval_s", "time_out"):
        if hasattr(term, f):
            out[f] = getattr(term, f)
    out["params"] = {k: _plain(v) for k, v in term.kwargs.items()}
    return out
