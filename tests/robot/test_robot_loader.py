"""gaitopt.robot.load_robot: contents of the spec and errors on bad input."""

from __future__ import annotations

import hashlib
import shutil
from pathlib import Path

import numpy as np
import pytest
import yaml

from gaitopt.robot import RobotError, default_robot_dir, load_robot

CANONICAL = (
    "left_hip_yaw left_hip_roll left_hip_pitch left_knee_pitch left_ankle_pitch left_ankle_roll "
    "right_hip_yaw right_hip_roll right_hip_pitch right_knee_pitch right_ankle_pitch right_ankle_roll "
    "torso_yaw torso_pitch torso_roll "
    "left_shoulder_pitch left_shoulder_roll left_shoulder_yaw left_elbow_pitch "
    "right_shoulder_pitch right_shoulder_roll right_shoulder_yaw right_elbow_pitch"
).split()


def _paper_tables():
    # the repository's one copy, package data of eval (eval.paper)
    path = Path(__file__).resolve().parents[2] / "python/eval/data/paper_tables.yaml"
    return yaml.safe_load(path.read_text()) if path.is_file() else None


def test_spec_tables(spec):
    n = len(spec.joint_names)
    assert spec.joint_names == tuple(CANONICAL)
    for arr in (
        spec.torque_limit,
        spec.q_min,
        spec.q_max,
        spec.v_max,
        spec.armature,
        spec.damping,
        spec.kp,
        spec.kd,
        spec.standing_q,
    ):
        assert arr.shape == (n,) and not arr.flags.writeable
    assert np.all(spec.q_min < spec.q_max)
    assert np.all((spec.q_min <= spec.standing_q) & (spec.standing_q <= spec.q_max))
    assert np.all((spec.v_max >= 8) & (spec.v_max <= 15))
    assert np.all((spec.armature >= 0.01) & (spec.armature <= 0.1))
    assert np.all(spec.kp > 0) and np.all(spec.kd > 0) and np.all(spec.damping >= 0)
    assert spec.total_mass == pytest.approx(65.0, abs=1e-9)
    assert spec.sole_half_extents.shape == (3,)
    assert spec.urdf_path.is_file() and spec.mjcf_path.is_file()
    h = hashlib.sha256()
    for f in (spec.params_path, spec.urdf_path, spec.mjcf_path):
        h.update(f.read_bytes())
    assert spec.model_hash == h.hexdigest()


def test_torque_limits_are_table_one(spec):
    tables = _paper_tables()
    if tables is None:
        pytest.fail("python/eval/data/paper_tables.yaml is missing")
    table = tables["robot"]["max_torque_Nm"]
    assert len(spec.joint_names) == tables["robot"]["dof_actuated"]
    for name, tau in zip(spec.joint_names, spec.torque_limit):
        jtype = name.removeprefix("left_").removeprefix("right_")
        assert tau == table[jtype], name


def test_mirror_map(spec):
    """Mirroring swaps sides, negates roll/yaw only, and is an involution;
    limits and the standing pose are mirror-symmetric."""
    names = spec.joint_names
    for i, j in enumerate(spec.mirror_perm):
        a, b = names[i], names[j]
        assert a.replace("left_", "right_") == b or a.replace("right_", "left_") == b or a == b
        flips = a.endswith("_roll") or a.endswith("_yaw")
        assert spec.mirror_sign[i] == (-1.0 if flips else 1.0)
    q = np.random.default_rng(0).normal(size=len(names))
    np.testing.assert_array_equal(spec.mirror(spec.mirror(q)), q)
    lo, hi = spec.mirror(spec.q_min), spec.mirror(spec.q_max)
    np.testing.assert_allclose(np.minimum(lo, hi), spec.q_min)
    np.testing.assert_allclose(np.maximum(lo, hi), spec.q_max)
    np.testing.assert_allclose(spec.mirror(spec.standing_q), spec.standing_q)
    for arr in (spec.torque_limit, spec.kp, spec.kd, spec.armature, spec.damping, spec.v_max):
        np.testing.assert_array_equal(arr[spec.mirror_perm], arr)


def test_default_dir_and_env_override(tmp_path, monkeypatch):
    assert (default_robot_dir() / "params.yaml").is_file()
    shutil.copytree(default_robot_dir(), tmp_path / "humanoid23")
    monkeypatch.setenv("GAITOPT_ROBOTS", str(tmp_path))
    assert default_robot_dir() == (tmp_path / "humanoid23").resolve()
    assert load_robot().robot_dir == (tmp_path / "humanoid23").resolve()


def _one_line_error(path) -> str:
    with pytest.raises(RobotError) as info:
        load_robot(path)
    msg = str(info.value)
    assert msg and "\n" not in msg
    return msg


def test_missing_dir(tmp_path):
    assert "not found" in _one_line_error(tmp_path / "nope")


def test_missing_params(tmp_path):
    assert "params.yaml" in _one_line_error(tmp_path)


def test_malformed_yaml(tmp_path):
    (tmp_path / "params.yaml").write_text("name: [unclosed\n  bodies: {\n")
    assert "malformed" in _one_line_error(tmp_path)


def test_not_a_mapping(tmp_path):
    (tmp_path / "params.yaml").write_text("- just\n- a list\n")
    _one_line_error(tmp_path)


@pytest.mark.parametrize(
    "mutate, needle",
    [
        (lambda p: p.pop("joint_types"), "joint_types"),
        (lambda p: p["bodies"][0].update(mass="heavy"), "mass"),
        (lambda p: p["joint_order"].reverse(), "joint_order"),
        (lambda p: p["bodies"][0].update(mass=p["bodies"][0]["mass"] + 1.0), "mass"),
        (lambda p: p["joint_types"]["knee_pitch"].update(range=[1.0, 0.0]), "range"),
    ],
)
def test_inconsistent_params(tmp_path, mutate, needle):
    params = yaml.safe_load((default_robot_dir() / "params.yaml").read_text())
    mutate(params)
    d = tmp_path / "humanoid23"
    shutil.copytree(default_robot_dir(), d)
    (d / "params.yaml").write_text(yaml.safe_dump(params))
    assert needle in _one_line_error(d)


def test_missing_generated_file(tmp_path):
    d = tmp_path / "humanoid23"
    shutil.copytree(default_robot_dir(), d)
    (d / "humanoid23.xml").unlink()
    assert "modelgen" in _one_line_error(d)


def test_relative_path_from_any_cwd(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    spec = load_robot("robots/humanoid23")
    assert spec.robot_dir == default_robot_dir()
    assert spec.params_path.is_file()
