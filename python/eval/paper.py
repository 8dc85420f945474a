"""The paper's numbers (its tables and section IV), for side-by-side tables.

The one copy of them in this repository is ``eval/data/paper_tables.yaml``, package data of
``eval`` (a copy of ``shared/paper/tables.yaml``, the paper's source folder): it installs
with the package, so :func:`paper_tables` works from a wheel as from the checkout.
"""

from __future__ import annotations

import copy
from functools import lru_cache
from importlib import resources

#: the file in the repository (installed as ``eval/data/paper_tables.yaml``); results.json's ``paper_source``
SOURCE = "python/eval/data/paper_tables.yaml"

GAITS = ("gait1", "gait2", "gait3")


@lru_cache(maxsize=1)
def _tables() -> dict:
    import yaml

    text = resources.files("eval").joinpath("data", "paper_tables.yaml").read_text(encoding="utf-8")
    data = yaml.safe_load(text)
    if not isinstance(data, dict) or not isinstance(data.get("results"), dict):
        raise ValueError(f"{SOURCE}: no 'results' mapping")
    return data


def paper_tables() -> dict:
    """The whole file (robot, control, rewards, ppo, results, ...); a copy, free to modify."""
    return copy.deepcopy(_tables())


def paper_results() -> tuple[dict, str]:
    """(the paper's ``results`` mapping, where it came from)."""
    return copy.deepcopy(_tables()["results"]), SOURCE


def paper_key(label: str) -> str | None:
    """'gait1'..'gait3' if a controller label names one of the paper's gaits, else None."""
    low = label.lower().replace("_", "").replace("-", "")
    for g in GAITS:
        if low.endswith(g) or low == g:
            return g
    return None
