"""The repository holds the product, not its lab notebook.

* ``benchmarks/results/`` keeps logs, CSVs, figures and the small files that the docs and
  tests read (a run's walktest.csv, config.json, rates.json, pybullet.csv; its curves as
  CSV/PNG, ``rl.curves --csv``): no TensorBoard event file, no training checkpoint and no
  exported policy of a finished run (weights of any kind), and ``.gitignore`` keeps them out;
* the tracked tree, without the bundled gait libraries (``robots/*/library.h5``), stays
  under :data:`MAX_TREE_MB`;
* the licence that pyproject.toml declares is the one in LICENSE.
"""

from __future__ import annotations

import shutil
import subprocess
from fnmatch import fnmatch
from pathlib import Path, PurePosixPath

import pytest

REPO = Path(__file__).resolve().parents[1]
RESULTS = "benchmarks/results/"
#: the tracked tree's size limit, library.h5 files not counted (issue 41: 106 MB of it were run data)
MAX_TREE_MB = 40.0
#: what a training run writes that stays out of the tree (rl.train: tb/, checkpoints/, policy/)
RUN_DATA_DIRS = ("tb", "checkpoints", "policy")
CHECKPOINT_SUFFIXES = (".pt", ".pth", ".ckpt")

pytestmark = pytest.mark.skipif(
    shutil.which("git") is None or not (REPO / ".git").exists(), reason="needs a git checkout"
)


def tracked() -> list[str]:
    out = subprocess.run(["git", "ls-files", "-z"], cwd=REPO, capture_output=True, check=True).stdout.decode()
    return [p for p in out.split("\0") if p]


def run_data(path: str) -> str | None:
    """Why a path under benchmarks/results/ is run data that must not be tracked, else None."""
    p = PurePosixPath(path)
    if fnmatch(p.name, "events.out.tfevents.*"):
        return "TensorBoard event file"
    if any(part in RUN_DATA_DIRS for part in p.parts[:-1]):
        return f"inside a run's {next(x for x in p.parts[:-1] if x in RUN_DATA_DIRS)}/ folder"
    if p.suffix in CHECKPOINT_SUFFIXES:
        return "training checkpoint"
    return None


def tree_bytes(paths: list[str]) -> int:
    """Bytes of the tracked files present in the work tree, robots/*/library.h5 not counted."""
    return sum(
        (REPO / p).stat().st_size for p in paths if not fnmatch(p, "robots/*/library.h5") and (REPO / p).is_file()
    )


def test_run_data_is_recognised():
    assert run_data("benchmarks/results/x_run/tb/events.out.tfevents.1797470694.vm.29011.0")
    assert run_data("benchmarks/results/x_run/checkpoints/last.pt")
    assert run_data("benchmarks/results/x_run/model_1300.pt") == "training checkpoint"
    assert run_data("benchmarks/results/x_run/tb/notes.txt")
    for kept in (
        "benchmarks/results/x_run/walktest.csv",
        "benchmarks/results/x_run/config.json",
        "benchmarks/results/time_to_walk_gait3_2026-12-24.png",
        "benchmarks/results/sweep_curves/seed1_w=5.csv",
    ):
        assert run_data(kept) is None, kept
    assert run_data("benchmarks/results/sweep_run/seed1_w=5/policy/actor.pt")
    assert run_data("benchmarks/results/sweep_run/seed1_w=5/policy/policy.json")


def test_no_checkpoints_or_event_files_under_benchmarks_results():
    paths = [p for p in tracked() if p.startswith(RESULTS)]
    assert paths, "nothing tracked under benchmarks/results/"
    bad = [f"{p} ({why})" for p in paths if (why := run_data(p))]
    assert not bad, "run data tracked under benchmarks/results/ (git rm --cached it):\n" + "\n".join(bad)


def test_gitignore_keeps_run_data_out():
    samples = [
        "benchmarks/results/new_run/tb/events.out.tfevents.1.host.1.0",
        "benchmarks/results/new_run/checkpoints/last.pt",
        "benchmarks/results/new_run/model_100.pt",
        "benchmarks/results/imitation_sweep_2099-01-01_run/seed1_w=1/policy/actor.pt",
        "benchmarks/results/imitation_sweep_2099-01-01_run/seed1_w=1/policy/policy.ts",
        "runs/gait3/tb/events.out.tfevents.1.host.1.0",
    ]
    res = subprocess.run(["git", "check-ignore", "--no-index", *samples], cwd=REPO, capture_output=True, text=True)
    assert sorted(res.stdout.split()) == sorted(samples), res.stdout
    kept = [
        "benchmarks/results/new_run/walktest.csv",
        "benchmarks/results/solve_2099-01-01.log",
        "benchmarks/results/imitation_sweep_2099-01-01_curves/seed1_w=1.csv",
    ]
    res = subprocess.run(["git", "check-ignore", "--no-index", *kept], cwd=REPO, capture_output=True, text=True)
    assert res.stdout.split() == [], res.stdout


def test_tracked_tree_is_small():
    paths = tracked()
    assert "pyproject.toml" in paths
    mb = tree_bytes(paths) / 1e6
    largest = sorted(
        ((REPO / p).stat().st_size, p) for p in paths if (REPO / p).is_file() and not fnmatch(p, "robots/*/library.h5")
    )[-5:]
    assert mb <= MAX_TREE_MB, (
        f"tracked tree {mb:.1f} MB (library.h5 not counted) > {MAX_TREE_MB} MB; largest: "
        + ", ".join(f"{p} {s / 1e6:.1f} MB" for s, p in reversed(largest))
    )


def test_license_file_is_the_declared_one():
    import re

    pyproject = (REPO / "pyproject.toml").read_text(encoding="utf-8")
    assert re.search(r'^license\s*=\s*\{\s*text\s*=\s*"BSD-3-Clause"\s*\}', pyproject, re.M)
    text = (REPO / "LICENSE").read_text(encoding="utf-8")
    assert text.startswith("BSD 3-Clause License") and "Copyright (c) 2026, the gaitopt authors" in text
    assert "Neither the name of the copyright holder" in text
