"""Reward presets (paper Table II) loaded from the data file ``presets.yaml``.

Presets are data, not code: each is a mapping of reward-term name
(``rl.rewards.TERMS``) to weight.  :func:`preset_weights` returns a fresh,
complete, validated copy, in ``TERMS`` order, with zeros for unlisted terms.
"""

from __future__ import annotations

import functools
import os

import yaml

from rl.rewards import IMITATION_TERMS, TERMS

PRESETS_FILE = os.path.join(os.path.dirname(os.path.abspath(__file__)), "presets.yaml")


class PresetError(ValueError):
    """Unknown preset or malformed preset data."""


@functools.lru_cache(maxsize=None)
def _load(path: str) -> dict:
    with open(path, encoding="utf-8") as f:
        data = yaml.safe_load(f)
    if not isinstance(data, dict) or not data:
        raise PresetError(f"{path}: expected a mapping of preset names")
    for name, preset in data.items():
        weights = preset.get("weights") if isinstance(preset, dict) else None
        if not isinstance(weights, dict):
            raise PresetError(f"{path}: preset {name!r} has no 'weights' mapping")
        shaping = preset.get("shaping", {})
        if not isinstance(shaping, dict):
            raise PresetError(f"{path}: preset {name!r} 'shaping' is not a mapping")
        for group in (weights, shaping):
            unknown = sorted(set(group) - set(TERMS))
            if unknown:
                raise PresetError(f"{path}: preset {name!r} has unknown reward terms {unknown}; known: {sorted(TERMS)}")
            for k, v in group.items():
                if not isinstance(v, (int, float)):
                    raise PresetError(f"{path}: preset {name!r} weight {k!r} is not a number")
    return data


def preset_names(path: str = PRESETS_FILE) -> tuple[str, ...]:
    """Names of the available presets."""
    return tuple(_load(path))


#: Training recipes: "paper" = Table II weights as they are; "fast" = those plus the preset's shaping.
RECIPES = ("fast", "paper")


def preset_weights(name: str, path: str = PRESETS_FILE, recipe: str = "paper") -> tuple[tuple[str, float], ...]:
    """The complete weight vector of preset ``name`` as ((term, weight), ...) in ``TERMS`` order.

    Args:
        recipe: "paper" (the paper's Table II weights) or "fast" (with the preset's
            ``shaping`` terms and overrides).

    Raises:
        PresetError: unknown preset or recipe.
    """
    data = _load(path)
    if name not in data:
        raise PresetError(f"unknown preset {name!r}; choose one of {', '.join(data)}")
    if recipe not in RECIPES:
        raise PresetError(f"unknown recipe {recipe!r}; choose one of {', '.join(RECIPES)}")
    w = dict(data[name]["weights"])
    if recipe == "fast":
        w.update(data[name].get("shaping", {}))
    return tuple((k, float(w.get(k, 0.0))) for k in TERMS)


def preset_description(name: str, path: str = PRESETS_FILE) -> str:
    data = _load(path)
    if name not in data:
        raise PresetError(f"unknown preset {name!r}; choose one of {', '.join(data)}")
    return str(data[name].get("description", ""))


def needs_library(weights) -> bool:
    """True if any imitation term has a non-zero weight (the preset reads the gait library)."""
    w = dict(weights)
    return any(w.get(k, 0.0) != 0.0 for k in IMITATION_TERMS)
