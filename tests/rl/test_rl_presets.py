"""Reward presets (data in presets.yaml) == paper Table II."""

import os

import pytest
import yaml

from rl.presets import PresetError, needs_library, preset_names, preset_weights

_REPO = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..")
# the paper's numbers: the repository's one copy, package data of eval (eval.paper)
TABLES = os.path.join(_REPO, "python", "eval", "data", "paper_tables.yaml")


def test_unknown_preset():
    with pytest.raises(PresetError, match="unknown preset"):
        preset_weights("gait9")


def test_presets_need_library():
    assert needs_library(preset_weights("gait1")) and needs_library(preset_weights("gait2"))
    assert not needs_library(preset_weights("gait3"))


def test_presets_match_paper_table_ii():
    with open(TABLES) as f:
        table = yaml.safe_load(f)["rewards"]
    for col, preset in enumerate(("gait1", "gait2", "gait3")):
        w = dict(preset_weights(preset))
        for row, entry in table.items():
            paper = entry["w"][col]
            if row == "imitation":
                assert w["imitation_joints"] == paper
                # gait 2 uses only the joint term (paper); gait 1 both, gait 3 none
                assert w["imitation_feet"] == (paper if preset == "gait1" else 0.0)
            else:
                assert w[row] == pytest.approx(paper), (preset, row)
    assert set(preset_names()) >= {"gait1", "gait2", "gait3"}
