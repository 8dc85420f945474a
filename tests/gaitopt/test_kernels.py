"""Kernels compiled ahead of the first solve (gaitopt.kernels): the package ships the bundled
robot's, compiled by the build for the default options, so that a fresh install's solves use
compiled derivatives; the kernel search path; pruning; ``gaitopt kernels``."""

from __future__ import annotations

import os
import shutil
from pathlib import Path

import pytest

from gaitopt import _core as C
from gaitopt import kernels as K
from gaitopt import solve as S
from gaitopt.robot import load_robot

RABBIT = Path(__file__).resolve().parents[2] / "robots" / "rabbit"
HAVE_CC = shutil.which(os.environ.get("CC") or "cc") is not None


@pytest.fixture
def empty_cache(tmp_path, monkeypatch):
    d = tmp_path / "cache"
    d.mkdir()
    monkeypatch.setenv("GAITOPT_KERNEL_CACHE", str(d))
    monkeypatch.delenv("GAITOPT_KERNEL_PATH", raising=False)
    return d


def test_the_package_ships_the_bundled_robots_kernels(empty_cache):
    """With an empty cache, every kernel that default-option solves of the bundled robot use
    (one-step and two-domain, both state-phase directions, time phase) is found in the
    package's kernel directory, and nothing else is there."""
    assert C.package_kernel_dir() in C.kernel_search_path()
    assert Path(C.package_kernel_dir()).parent == Path(C.__file__).parent
    spec = load_robot()
    opts = S.make_options(C, spec, {})
    assert opts.derivatives == "auto"
    keys = K.kernel_keys(S.make_problem(C, K.robot_model(C, spec), spec, opts))
    assert len(keys) >= 4 and all(keys.values()), keys
    shipped = {p.name.split("_")[1] for p in Path(C.package_kernel_dir()).glob("node_*.so")}
    assert shipped == set(keys)
    assert not list(empty_cache.iterdir())  # found, not compiled


def test_search_path_from_the_environment(monkeypatch, tmp_path):
    monkeypatch.setenv("GAITOPT_KERNEL_PATH", f"{tmp_path}/a::{tmp_path}/b")
    path = C.kernel_search_path()
    assert path[-2:] == [f"{tmp_path}/a", f"{tmp_path}/b"] and C.package_kernel_dir() in path
    monkeypatch.setenv("GAITOPT_KERNEL_PATH", "none")
    assert C.kernel_search_path() == []


def test_prune_keeps_only_the_named_keys(tmp_path):
    names = [
        "node_0123456789abcdef_jac.so",
        "node_0123456789abcdef_hess.so",
        "node_fedcba9876543210_jac.so",
        "node_fedcba9876543210_hess.so",
        "stamp",
    ]
    for n in names:
        (tmp_path / n).write_bytes(b"")
    removed = K.prune(str(tmp_path), ["0123456789abcdef"])
    assert sorted(Path(r).name for r in removed) == sorted(names[2:4])
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted(names[:2] + ["stamp"])


@pytest.mark.skipif(not HAVE_CC, reason="no C compiler")
def test_cli_kernels_compiles_every_variant_once(empty_cache, capsys):
    from gaitopt.cli import main

    argv = ["kernels", "--robot", str(RABBIT), "--phase", "time", "--nodes", "6", "--foot-separation", "0.02"]
    assert main(argv) == 0
    out = capsys.readouterr().out
    # 1d-time and 2d-time, each with its per-node constraints and its stance hold
    assert "rabbit: 4 node function(s), 4 to compile" in out
    assert sorted(p.name.rsplit("_", 1)[1] for p in empty_cache.glob("node_*.so")) == ["hess.so"] * 4 + ["jac.so"] * 4
    assert main(argv) == 0
    assert "0 compiled, 4 found" in capsys.readouterr().out
