"""The paper's numbers (shared/paper/tables.yaml, section IV), for side-by-side tables.

:func:`paper_results` reads ``tables.yaml`` when it can be found (``$PAPER_TABLES``,
``<repo>/shared/paper/tables.yaml``, ``/work/shared/paper/tables.yaml``) and
otherwise returns the transcription below (identical numbers).
"""

from __future__ import annotations

import os
from pathlib import Path

FALLBACK = {
    "push_recovery_percent": {"gait1": [25, 7, 9], "gait2": [29, 19, 30], "gait3": [58, 22, 52]},
    "cost_of_transport_J_per_kg_m": {
        "C_et": {"human": 0.2, "gait1": 0.59, "gait2": 0.54, "gait3": 0.91},
        "C_mt": {"human": 0.05, "gait1": 0.33, "gait2": 0.35, "gait3": 0.62},
    },
    "max_yaw_rate_rad_s": {"gait2": 2.1, "gait3": 3.0},
    "velocity_step_0_to_1_mps": "gait1 cannot reach 1 m/s; gait2 oscillates more around the target than gait3",
    "user_study_median_likert_1to5": {
        "naturalness": {"gait1": 4.0, "gait2": 3.6, "gait3": 2.3},
        "coordination": {"gait1": 3.6, "gait2": 3.4, "gait3": 2.2},
    },
}

GAITS = ("gait1", "gait2", "gait3")


def _candidates():
    env = os.environ.get("PAPER_TABLES")
    if env:
        yield Path(env)
    root = Path(__file__).resolve().parents[2]
    yield root / "docs" / "paper" / "tables.yaml"  # the repo's verbatim copy
    yield root / "shared" / "paper" / "tables.yaml"
    yield Path("/work/shared/paper/tables.yaml")


def paper_results() -> tuple[dict, str]:
    """(the paper's ``results`` mapping, where it came from)."""
    import yaml

    for path in _candidates():
        try:
            if path.is_file():
                with open(path, encoding="utf-8") as f:
                    data = yaml.safe_load(f)
                if isinstance(data, dict) and isinstance(data.get("results"), dict):
                    return data["results"], str(path)
        except (OSError, yaml.YAMLError):
            continue
    return FALLBACK, "eval.paper.FALLBACK (transcribed from tables.yaml)"


def paper_key(label: str) -> str | None:
    """'gait1'..'gait3' if a controller label names one of the paper's gaits, else None."""
    low = label.lower().replace("_", "").replace("-", "")
    for g in GAITS:
        if low.endswith(g) or low == g:
            return g
    return None
