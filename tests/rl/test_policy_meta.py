"""The gait clock stored in policy.json (rl.policy_meta): the table, add-clock, the export."""

import json
import os
import shutil
import subprocess
import sys

import numpy as np
import pytest
import torch
from scipy.interpolate import RegularGridInterpolator

from gaitopt.gaits.library import GaitLibrary, file_sha256
from rl.policy import PolicyError, PolicyNet, export_policy, load_policy, read_policy_json
from rl.policy_meta import clock_frequency, clock_table, main

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
BUNDLED = os.path.join(ROOT, "robots", "humanoid23", "library.h5")
SHIPPED = os.path.join(ROOT, "robots", "humanoid23", "policies")


def _commands(lib, n=3000, seed=0):
    """Random commands, a quarter of them outside the grid (clamped), plus the grid nodes."""
    rng = np.random.default_rng(seed)
    lo = np.array([lib.grid_vx[0], lib.grid_vy[0]]) - 0.3
    hi = np.array([lib.grid_vx[-1], lib.grid_vy[-1]]) + 0.3
    c = rng.uniform(lo, hi, size=(n, 2))
    gx, gy = np.meshgrid(lib.grid_vx, lib.grid_vy, indexing="ij")
    return np.concatenate([c, np.stack([gx.ravel(), gy.ravel()], axis=1)])


def _check_table(lib):
    clock = json.loads(json.dumps(clock_table(lib)))  # as stored in policy.json
    c = _commands(lib)
    got = clock_frequency(clock, c[:, 0], c[:, 1])
    np.testing.assert_allclose(got, lib.frequency(c[:, 0], c[:, 1]), rtol=0, atol=1e-9)
    return clock, c


def test_table_reproduces_the_bundled_library():
    lib = GaitLibrary.open(BUNDLED)
    assert lib.valid_grid.all()
    clock, c = _check_table(lib)
    assert clock["kind"] == "bilinear" and clock["library_sha256"] == lib.sha256
    # the exact (unrounded) value is the bilinear interpolation of the library's grid, command clamped
    ref = RegularGridInterpolator((lib.grid_vx, lib.grid_vy), lib.frequency_grid, method="linear")
    cc = np.clip(c, [lib.grid_vx[0], lib.grid_vy[0]], [lib.grid_vx[-1], lib.grid_vy[-1]])
    np.testing.assert_allclose(clock_frequency(clock, c[:, 0], c[:, 1], rounded=False), ref(cc), rtol=0, atol=1e-9)


def test_table_reproduces_a_nonuniform_library_with_failed_cells(robot, tmp_path):
    from gaitopt.gaits.synthetic import write_synthetic_library

    path = str(tmp_path / "lib.h5")
    write_synthetic_library(
        path,
        robot.joint_names,
        robot.standing_q,
        grid_vx=(-1.0, -0.2, 0.0, 0.7, 1.0),
        grid_vy=(-0.4, 0.1, 0.4),
        num_samples=16,
        failed_cells=((1, 1), (4, 0)),
    )
    lib = GaitLibrary.open(path)
    assert not lib.valid_grid.all()
    _check_table(lib)
    one = str(tmp_path / "one.h5")  # a single gait: a 1x1 grid
    write_synthetic_library(one, robot.joint_names, robot.standing_q, grid_vx=(0.5,), grid_vy=(0.0,), num_samples=16)
    _check_table(GaitLibrary.open(one))


def test_constant_clock():
    clock = {"kind": "constant", "frequency": 1.25}
    np.testing.assert_array_equal(clock_frequency(clock, [0.0, 3.0], [1.0, -2.0]), [1.25, 1.25])
    with pytest.raises(ValueError, match="unknown clock kind"):
        clock_frequency({"kind": "spline"}, 0.0, 0.0)


def _unsealed_copy(name, tmp_path):
    d = tmp_path / name
    shutil.copytree(os.path.join(SHIPPED, name), d)
    meta = read_policy_json(str(d))
    meta.pop("clock", None)
    meta.pop("supersedes", None)
    (d / "policy.json").write_text(json.dumps(meta, indent=2))  # as exported before sealing and the clock
    return d, meta


def test_add_clock_seals_and_keeps_the_rest(tmp_path, capsys):
    d, before = _unsealed_copy("gait2", tmp_path)
    before_sha = file_sha256(d / "policy.json")
    assert main(["add-clock", str(d), "--library", BUNDLED]) == 0
    assert "clock bilinear (21x9 table); policy.json sealed" in capsys.readouterr().out
    stored = json.loads((d / "policy.json").read_text())
    assert "sha256" in stored  # sealed: read_policy_json checks its hash from now on
    after = read_policy_json(str(d))
    # nothing else changed; the file it replaced is named (eval.benchmark --reuse matches its trials)
    assert {k: v for k, v in after.items() if k not in ("clock", "supersedes")} == before
    assert after["supersedes"] == [before_sha]
    lib = GaitLibrary.open(BUNDLED)
    c = _commands(lib, n=200, seed=3)
    np.testing.assert_allclose(
        clock_frequency(after["clock"], c[:, 0], c[:, 1]), lib.frequency(c[:, 0], c[:, 1]), rtol=0, atol=1e-9
    )
    load_policy(str(d))  # the files' hashes still hold
    stored["clock"]["frequency"][0][0] += 0.1  # a hand edit of the table is refused
    (d / "policy.json").write_text(json.dumps(stored))
    with pytest.raises(PolicyError, match="content does not match its hash"):
        read_policy_json(str(d))


def test_add_clock_constant_and_refusals(tmp_path, robot, capsys):
    d, _ = _unsealed_copy("gait3", tmp_path)
    assert main(["add-clock", str(d)]) == 0
    assert read_policy_json(str(d))["clock"]["kind"] == "constant"
    assert read_policy_json(str(d))["clock"]["frequency"] == 1.0
    capsys.readouterr()
    # a library other than the recorded one
    from gaitopt.gaits.synthetic import write_synthetic_library

    other = str(tmp_path / "other.h5")
    write_synthetic_library(other, robot.joint_names, robot.standing_q, num_samples=16)
    g2, _ = _unsealed_copy("gait2", tmp_path)
    assert main(["add-clock", str(g2), "--library", other]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "not the gait library the policy was trained with" in err
    # a corrupt file listed in policy.json: refused, policy.json left as it was
    text = (g2 / "policy.json").read_text()
    (g2 / "policy.ts").write_bytes(b"x")
    assert main(["add-clock", str(g2), "--library", BUNDLED]) == 2
    assert "policy.ts: sha256 differs" in capsys.readouterr().err and (g2 / "policy.json").read_text() == text
    r = subprocess.run(
        [sys.executable, "-m", "rl.policy_meta", "add-clock", str(tmp_path / "nowhere")],
        capture_output=True,
        text=True,
        cwd=ROOT,
        env={**os.environ, "PYTHONPATH": "python"},
    )
    assert r.returncode == 2 and r.stderr.count("\n") == 1 and "Traceback" not in r.stderr


def test_export_writes_the_clock(tmp_path, library_path):
    from gaitopt.gaits.library import file_sha256

    n, d = 23, 84
    layout = [
        ["clock", 3],
        ["base_lin_vel", 3],
        ["base_ang_vel", 3],
        ["projected_gravity", 3],
        ["command", 3],
        ["joint_pos", n],
        ["joint_vel", n],
        ["prev_action", n],
    ]
    meta = {
        "num_obs": d,
        "num_actions": n,
        "network": {"hidden_dims": [8], "activation": "elu"},
        "observation_layout": layout,
        "gait_frequency": "library",
        "library": {"path": library_path, "sha256": file_sha256(library_path)},
    }
    torch.manual_seed(0)
    out = export_policy(PolicyNet(d, n, [8]), str(tmp_path / "p"), meta)
    lib = GaitLibrary.open(library_path)
    assert out["clock"] == json.loads(json.dumps(clock_table(lib)))
    assert read_policy_json(str(tmp_path / "p"))["clock"] == out["clock"]
    out = export_policy(PolicyNet(d, n, [8]), str(tmp_path / "q"), {**meta, "gait_frequency": 1.5, "library": None})
    assert out["clock"]["kind"] == "constant" and out["clock"]["frequency"] == 1.5


@pytest.mark.parametrize("name", ["gait1", "gait2", "gait2-auto", "gait3"])
def test_shipped_policies_are_self_contained(name):
    """Each shipped policy.json holds its clock (added by add-clock) and is sealed."""
    d = os.path.join(SHIPPED, name)
    with open(os.path.join(d, "policy.json"), encoding="utf-8") as f:
        assert "sha256" in json.load(f)
    meta = read_policy_json(d)
    if meta["gait_frequency"] == "library":
        assert meta["clock"]["kind"] == "bilinear" and meta["clock"]["library_sha256"] == meta["library"]["sha256"]
    else:
        assert meta["clock"] == {**meta["clock"], "kind": "constant", "frequency": meta["gait_frequency"]}
