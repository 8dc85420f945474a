"""Typed, dotted overrides of a training config: ``reward.tracking_lin_vel.weight=3``.

A path names a field of :class:`rl.config.TrainConfig` (``iterations``, ``env.num_envs``,
``env.commands.vx``, ``ppo.learning_rate``, ...) or a term's weight or parameter by the term's
name: ``reward.<term>.weight``, ``reward.<term>.<param>``, ``termination.<term>.<param>``,
``event.<term>.<param>`` (also ``event.<term>.interval_s``).  A value given as text is parsed to
the type of the field (its annotation, else its current value): numbers, booleans
(true/false/1/0/yes/no), ``none``, comma-separated tuples.  Setting a reward term's weight
adds the term (with its function's default parameters) when the config does not have it.

:data:`ALIASES` is the one list of short names (``rl.train``'s own flags and
:func:`rl.config.with_overrides`' keywords): each is a dotted path, nothing else.
Configs are frozen: :func:`apply_overrides` returns a new one.
"""

from __future__ import annotations

import dataclasses
import typing
from typing import Any

from rl import rewards as R

__all__ = ["ALIASES", "OverrideError", "apply_overrides", "set_path", "get_path", "parse_assignment", "paths"]

#: short name -> dotted path
ALIASES: dict[str, str] = {
    "num_envs": "env.num_envs",
    "library": "env.library",
    "robot_dir": "env.robot_dir",
    "reference_state_init": "env.reference_state_init",
    "sim_threads": "env.sim_threads",
    "pd_hz": "env.control.pd_hz",
    "randomization": "env.randomization.enabled",
    "auto_balance": "env.balance.enabled",
    "balance_tracking": "env.balance.tracking",
    "learning_rate": "ppo.learning_rate",
    "symmetry": "ppo.symmetry",
    "iterations": "iterations",
    "seed": "seed",
    "out": "out",
    "save_interval": "save_interval",
    "torch_threads": "torch_threads",
    "walk_test_interval": "walk_test_interval",
    "backend": "backend",
    "device": "device",
}

#: term kinds of a dotted path -> where their entries live
_TERM_KINDS = {
    "reward": ("env", "rewards", "terms"),
    "termination": ("env", "termination", "terms"),
    "event": ("env", "randomization", "events"),
}


class OverrideError(ValueError):
    """A path that names nothing, or a value that does not parse (one-line message)."""


def parse_assignment(text: str) -> tuple[str, str]:
    """``"a.b=3"`` -> ("a.b", "3")."""
    path, sep, value = text.partition("=")
    if not sep or not path.strip():
        raise OverrideError(f"{text!r}: expected PATH=VALUE")
    return path.strip(), value.strip()


def _parse(text: str, typ: Any, current: Any, where: str) -> Any:
    """``text`` as a value of type ``typ`` (an annotation; None: the type of ``current``)."""
    origin, args = typing.get_origin(typ), typing.get_args(typ)
    if origin in (typing.Union, getattr(__import__("types"), "UnionType", None)):
        if text.lower() in ("none", "null") and type(None) in args:
            return None
        inner = [a for a in args if a is not type(None)]
        return _parse(text, inner[0] if len(inner) == 1 else None, current, where)
    if typ is None or typ is Any:
        typ = type(current) if current is not None else str
        origin, args = typing.get_origin(typ), typing.get_args(typ)
    try:
        if typ is bool:
            low = text.lower()
            if low in ("true", "1", "yes", "on"):
                return True
            if low in ("false", "0", "no", "off"):
                return False
            raise ValueError
        if typ is int:
            return int(text)
        if typ is float:
            v = float(text)
            if v != v or abs(v) == float("inf"):
                raise ValueError
            return v
        if typ is str:
            return text
        if origin is tuple or typ is tuple:
            items = [t.strip() for t in text.split(",") if t.strip()]
            if args and args[-1] is not Ellipsis:
                if len(items) != len(args):
                    raise ValueError
                return tuple(_parse(t, a, None, where) for t, a in zip(items, args))
            elem = args[0] if args else (type(current[0]) if current else str)
            return tuple(_parse(t, elem, None, where) for t in items)
    except ValueError:
        pass
    else:
        raise OverrideError(f"{where}: cannot be set from text (type {typ})")
    raise OverrideError(f"{where}: {text!r} is not of type {getattr(typ, '__name__', typ)}")


def _hints(obj) -> dict:
    return typing.get_type_hints(type(obj))


def _set_field(obj, names: list[str], value: Any, where: str):
    """A copy of dataclass ``obj`` with the field at ``names`` set to ``value`` (text: parsed)."""
    head = names[0]
    if not dataclasses.is_dataclass(obj) or head not in {f.name for f in dataclasses.fields(obj)}:
        known = ", ".join(f.name for f in dataclasses.fields(obj)) if dataclasses.is_dataclass(obj) else ""
        raise OverrideError(f"{where}: no field {head!r}" + (f" (fields: {known})" if known else ""))
    cur = getattr(obj, head)
    if len(names) > 1:
        return dataclasses.replace(obj, **{head: _set_field(cur, names[1:], value, where)})
    if dataclasses.is_dataclass(cur):
        raise OverrideError(f"{where}: a group of settings, not one; name one of its fields")
    hint = _hints(obj).get(head)
    if isinstance(value, str) and hint is not str:
        value = _parse(value, hint, cur, where)
    elif hint is float and isinstance(value, int) and not isinstance(value, bool):
        value = float(value)
    elif hint is bool:
        value = bool(value)
    return dataclasses.replace(obj, **{head: value})


def _set_term(cfg, kind: str, name: str, attr: str, value: Any, where: str):
    holder_path = _TERM_KINDS[kind]
    terms = cfg
    for n in holder_path:
        terms = getattr(terms, n)
    entry = next((t for t in terms if t.name == name), None)
    if entry is None:
        if kind == "reward" and attr == "weight" and name in R.TERMS:
            entry = None  # added below
        else:
            have = ", ".join(t.name for t in terms) or "none"
            raise OverrideError(f"{where}: the config has no {kind} term {name!r} (it has {have})")
    if attr == "weight" and kind == "reward":
        w = _parse(value, float, None, where) if isinstance(value, str) else float(value)
        if entry is None:
            from rl.terms import RewardTerm

            new_terms = (*terms, RewardTerm(R.TERMS[name], w))
        else:
            new_terms = tuple(t.with_weight(w) if t is entry else t for t in terms)
    elif attr == "interval_s" and kind == "event":
        v = _parse(value, float, None, where) if isinstance(value, str) else float(value)
        new_terms = tuple(t._copy(interval_s=v) if t is entry else t for t in terms)
    else:
        kwargs = entry.kwargs
        if attr not in kwargs:
            consts = ", ".join(kwargs) or "none"
            raise OverrideError(f"{where}: {kind} term {name!r} has no parameter {attr!r} (it has {consts})")
        if isinstance(value, str):
            value = _parse(value, typing.get_type_hints(entry.func).get(attr), kwargs[attr], where)
        new_terms = tuple(t.with_params(**{attr: value}) if t is entry else t for t in terms)
    return _set_field(cfg, list(holder_path), new_terms, where)


def set_path(cfg, path: str, value: Any):
    """A copy of ``cfg`` (a TrainConfig) with ``path`` (dotted, or an :data:`ALIASES` name) set to
    ``value`` (text is parsed to the field's type).  OverrideError if the path names nothing."""
    where = path
    path = ALIASES.get(path, path)
    parts = path.split(".")
    if parts[0] in _TERM_KINDS:
        if len(parts) != 3:
            raise OverrideError(f"{where}: expected {parts[0]}.<term>.<weight or parameter>")
        return _set_term(cfg, parts[0], parts[1], parts[2], value, where)
    return _set_field(cfg, parts, value, where)


def apply_overrides(cfg, assignments) -> Any:
    """``cfg`` with each (path, value) of ``assignments`` set in turn (:func:`set_path`)."""
    for path, value in assignments:
        cfg = set_path(cfg, path, value)
    return cfg


def get_path(d: dict, path: str) -> Any:
    """The value at ``path`` (as :func:`set_path` names it) in ``d``, a config's JSON view
    (``rl.config.to_dict``)."""
    parts = ALIASES.get(path, path).split(".")
    if parts[0] in _TERM_KINDS:
        for k in _TERM_KINDS[parts[0]]:
            d = d[k]
        term = next(t for t in d if t["name"] == parts[1])
        return term.get(parts[2], term["params"].get(parts[2]))
    for k in parts:
        d = d[k]
    return d


def paths(cfg, prefix: str = "") -> list[str]:
    """Every settable dotted path of ``cfg`` (fields, then term weights and parameters)."""
    out: list[str] = []
    for f in dataclasses.fields(cfg):
        v = getattr(cfg, f.name)
        p = f"{prefix}{f.name}"
        if dataclasses.is_dataclass(v):
            out += paths(v, p + ".")
        elif not (isinstance(v, tuple) and v and hasattr(v[0], "func")):
            out.append(p)
    if not prefix:
        for kind, holder in _TERM_KINDS.items():
            terms = cfg
            for n in holder:
                terms = getattr(terms, n)
            for t in terms:
                if kind == "reward":
                    out.append(f"reward.{t.name}.weight")
                out += [f"{kind}.{t.name}.{k}" for k in t.kwargs]
    return out
