"""Robots imported from their own URDF (robots/g1, robots/talos: robot.yaml + example-robot-data).

The importer writes one reduced URDF (Pinocchio, the C++ core, PyBullet) and an MJCF made from
it with mujoco.MjSpec; these tests check that the three engines agree on the imported robot
as tests/robot/test_robot_engines.py does for humanoid23 -- total mass, per-body masses and
inertias, forward kinematics of the soles / hands / head at random configurations, joint
limits -- and that the reduced model is the source URDF's (masses, limits kept).
"""

from __future__ import annotations

import re
import xml.etree.ElementTree as ET
from importlib import metadata

import numpy as np
import pytest

try:  # example-robot-data 6 is data only (no Python module): ask for the distribution
    metadata.distribution("example-robot-data")
except metadata.PackageNotFoundError:
    pytest.skip(
        "example-robot-data is not installed (pip install 'gaitopt[example-robot-data]')", allow_module_level=True
    )

import engines  # tests/robot/conftest.py puts this folder on sys.path

from gaitopt.robot import RobotError, describe, load_robot
from gaitopt.robot.describe import read_description
from gaitopt.robot.mirror import partner

#: robot -> (actuated joints, total mass kg (the source URDF's), height m)
ROBOTS = {"g1": (23, 33.34, 1.32), "talos": (22, 90.27, 1.71)}
N_RANDOM = 6


@pytest.fixture(scope="module", params=sorted(ROBOTS))
def robot(request):
    pytest.importorskip("pinocchio")
    pytest.importorskip("mujoco")
    pytest.importorskip("pybullet")
    spec = load_robot(request.param)
    pb = engines.PbEngine(spec)
    yield spec, engines.PinEngine(spec), engines.MjEngine(spec), pb
    pb.close()


def _source(spec):
    """(source URDF root, description) of an imported robot."""
    desc = read_description(spec.robot_dir)
    return ET.parse(desc.source).getroot(), desc


def _frame_names(spec):
    return list(spec.sole_frames) + list(spec.hand_frames) + [spec.head_top_frame]


def test_the_names_and_joint_order_agree(robot):
    spec, pin, mj, pb = robot
    n, _, _ = ROBOTS[spec.name]
    names = list(spec.joint_names)
    assert len(names) == n and len(set(names)) == n
    assert pin.joint_names == names and mj.joint_names == names and pb.joint_names == names
    assert mj.actuator_joint_names == names
    assert mj.model.jnt_type[0] == mj.mj.mjtJoint.mjJNT_FREE and mj.model.nq == 7 + n
    assert mj.model.body(1).name == spec.base_link
    # canonical names the optimizer's terms and the naturalness metrics look for
    for k in ("hip_pitch", "hip_roll", "hip_yaw", "knee_pitch", "ankle_pitch", "ankle_roll"):
        assert f"left_{k}" in names and f"right_{k}" in names
    # every actuated joint is a renamed source joint, every locked one is gone
    root, desc = _source(spec)
    src = {desc.canonical(j.get("name")): j for j in root.findall("joint") if j.get("type") == "revolute"}
    assert set(names) <= set(src)
    assert all(desc.locked(k) is not None for k in set(src) - set(names))


def test_total_mass_is_the_source_urdf_mass_in_every_engine(robot):
    spec, pin, mj, pb = robot
    root, _ = _source(spec)
    source = sum(float(m.get("value")) for m in root.iter("mass"))
    assert source == pytest.approx(ROBOTS[spec.name][1], abs=0.05)
    for eng in (pin, mj, pb):
        assert eng.total_mass() == pytest.approx(source, rel=1e-9), type(eng).__name__
    assert spec.total_mass == pytest.approx(source, rel=1e-9)


def _mj_inertia(m, b):
    """(mass, com (3,), inertia about the com (3, 3)) of MuJoCo body ``b`` in its body frame."""
    w, x, y, z = m.body_iquat[b]
    R = engines.quat_to_mat(np.array([x, y, z, w]))
    return m.body_mass[b], m.body_ipos[b].copy(), R @ np.diag(m.body_inertia[b]) @ R.T


def test_per_body_masses_and_inertias_agree(robot):
    """Pinocchio (fixed links merged into their joint's body) against MuJoCo (static bodies
    fused): the same rigid bodies, mass, CoM and rotational inertia each; PyBullet keeps the
    URDF's links: each one's mass and principal moments are the reduced URDF's."""
    spec, pin, mj, pb = robot
    m = mj.model
    body_of_joint = {m.joint(j).name: m.jnt_bodyid[j] for j in range(1, m.njnt)}
    body_of_joint["root_joint"] = m.jnt_bodyid[0]
    moving = [i for i in range(1, m.nbody) if m.body_jntnum[i] > 0]
    assert len(moving) == len(spec.joint_names) + 1 == pin.model.njoints - 1
    for jid in range(1, pin.model.njoints):
        I = pin.model.inertias[jid]
        mass, com, inertia = _mj_inertia(m, body_of_joint[pin.model.names[jid]])
        assert I.mass == pytest.approx(mass, rel=1e-9, abs=1e-12), pin.model.names[jid]
        np.testing.assert_allclose(I.lever, com, atol=1e-9, err_msg=pin.model.names[jid])
        np.testing.assert_allclose(
            I.inertia, inertia, atol=1e-9 + 1e-7 * np.abs(inertia).max(), err_msg=pin.model.names[jid]
        )
    urdf = {el.get("name"): el for el in ET.parse(spec.urdf_path).getroot().findall("link")}
    for link, idx in pb.link_index.items():
        el = urdf[link].find("inertial")
        dyn = pb.p.getDynamicsInfo(pb.body, idx, physicsClientId=pb.cid)
        mass = float(el.find("mass").get("value"))
        assert dyn[0] == pytest.approx(mass, rel=1e-9, abs=1e-12), link
        g = {k: float(el.find("inertia").get(k)) for k in ("ixx", "ixy", "ixz", "iyy", "iyz", "izz")}
        J = np.array([[g["ixx"], g["ixy"], g["ixz"]], [g["ixy"], g["iyy"], g["iyz"]], [g["ixz"], g["iyz"], g["izz"]]])
        np.testing.assert_allclose(
            sorted(dyn[2]), np.linalg.eigvalsh(J), atol=1e-9 + 1e-6 * np.abs(J).max(), err_msg=link
        )


def test_forward_kinematics_agree_at_random_configs(robot):
    """Soles, hands and head top: MuJoCo and PyBullet within 1e-6 m of Pinocchio; sole
    orientations within 1e-6 (MuJoCo) and 1e-5 (PyBullet's single-precision link states)."""
    spec, pin, mj, pb = robot
    rng = np.random.default_rng(39)
    names = _frame_names(spec)
    worst = {"mujoco": (0.0, 0.0), "pybullet": (0.0, 0.0)}
    for _ in range(N_RANDOM):
        cfg = engines.random_config(spec, rng)
        ref = pin.frames(*cfg, names)
        for key, eng in (("mujoco", mj), ("pybullet", pb)):
            got = eng.frames(*cfg, names)
            dp = max(np.abs(got[n][0] - ref[n][0]).max() for n in names)
            dr = max(np.abs(got[n][1] - ref[n][1]).max() for n in spec.sole_frames)
            worst[key] = (max(worst[key][0], dp), max(worst[key][1], dr))
    assert max(worst["mujoco"][0], worst["pybullet"][0]) < 1e-6, worst
    assert worst["mujoco"][1] < 1e-6 and worst["pybullet"][1] < 1e-5, worst


def test_the_feet_stand_on_the_floor(robot):
    """Zero base pose = the standing keyframe's: both soles flat at z = 0, head top at the
    robot's height."""
    spec, pin, mj, _ = robot
    key = mj.model.key("stand")
    pos, quat = key.qpos[:3], np.roll(key.qpos[3:7], -1)
    np.testing.assert_allclose(key.qpos[7:], spec.standing_q)
    fr = pin.frames(pos, quat, spec.standing_q, _frame_names(spec))
    for s in spec.sole_frames:
        assert fr[s][0][2] == pytest.approx(0.0, abs=1e-9)
        np.testing.assert_allclose(fr[s][1], np.eye(3), atol=1e-6)
    zero = pin.frames(np.zeros(3), np.array([0, 0, 0, 1.0]), np.zeros(spec.nu), _frame_names(spec))
    height = zero[spec.head_top_frame][0][2] - zero[spec.sole_frames[0]][0][2]
    assert height == pytest.approx(ROBOTS[spec.name][2], abs=0.03)
    assert spec.height == pytest.approx(height, abs=1e-9)
    assert 0.4 < spec.leg_length < 1.0 and spec.gait_scale == pytest.approx(spec.leg_length / 0.87, abs=1e-3)


def test_joint_limits_agree_and_are_the_source_urdfs(robot):
    spec, pin, mj, pb = robot
    m = pin.model
    np.testing.assert_allclose(m.lowerPositionLimit[7:], spec.q_min)
    np.testing.assert_allclose(m.upperPositionLimit[7:], spec.q_max)
    np.testing.assert_allclose(m.effortLimit[6:], spec.torque_limit)
    np.testing.assert_allclose(m.velocityLimit[6:], spec.v_max)
    np.testing.assert_allclose(mj.model.jnt_range[1:], np.c_[spec.q_min, spec.q_max])
    np.testing.assert_allclose(mj.model.actuator_forcerange, np.c_[-spec.torque_limit, spec.torque_limit])
    np.testing.assert_allclose(mj.model.actuator_gainprm[:, 0], spec.kp)
    np.testing.assert_allclose(mj.model.actuator_biasprm[:, 2], -spec.kd)
    np.testing.assert_allclose(mj.model.dof_armature[6:], spec.armature)
    info = [pb.p.getJointInfo(pb.body, j, physicsClientId=pb.cid) for j in pb.revolute]
    np.testing.assert_allclose([i[8] for i in info], spec.q_min)
    np.testing.assert_allclose([i[9] for i in info], spec.q_max)
    np.testing.assert_allclose([i[10] for i in info], spec.torque_limit)
    np.testing.assert_allclose([i[11] for i in info], spec.v_max)
    root, desc = _source(spec)
    src = {desc.canonical(j.get("name")): j.find("limit") for j in root.findall("joint")}
    for i, n in enumerate(spec.joint_names):
        lim = src[n]
        # symmetrize (the G1) writes the right side as the mirror of the left: CAD round-off
        assert spec.q_min[i] == pytest.approx(float(lim.get("lower")), abs=1e-3), n
        assert spec.q_max[i] == pytest.approx(float(lim.get("upper")), abs=1e-3), n
        assert spec.torque_limit[i] == float(lim.get("effort")) and spec.v_max[i] == float(lim.get("velocity"))
        assert spec.q_min[i] <= spec.standing_q[i] <= spec.q_max[i]


def test_the_mirror_map_comes_from_the_names_and_is_a_symmetry(robot):
    """perm pairs left_X with right_X; the mirrored configuration's FK and CoM are the x-z
    reflection of the configuration's, exactly: both robot.yaml files ask for symmetrize
    (the G1's CAD round-off; TALOS's unreflected right-arm inertials, 8.4 mm trunk CoM offset
    and grippers that are not mirror images)."""
    spec, pin, _, _ = robot
    names = list(spec.joint_names)
    assert [names[i] for i in spec.mirror_perm] == [partner(n) for n in names]
    for n, s in zip(names, spec.mirror_sign):
        if n.endswith(("_roll", "_yaw")):
            assert s == -1.0, n
        if n.endswith("_pitch"):
            assert s == 1.0, n
    S = np.diag([1.0, -1.0, 1.0])
    rng = np.random.default_rng(3)
    ident = (np.zeros(3), np.array([0.0, 0.0, 0.0, 1.0]))
    fr = _frame_names(spec)
    for _ in range(3):
        q = rng.uniform(spec.q_min, spec.q_max)
        q = np.clip(q, np.maximum(spec.q_min, spec.mirror(spec.q_min)), np.minimum(spec.q_max, spec.mirror(spec.q_max)))
        a, b = pin.frames(*ident, q, fr), pin.frames(*ident, spec.mirror(q), fr)
        for n in fr:
            np.testing.assert_allclose(b[partner(n)][0], S @ a[n][0], atol=1e-9, err_msg=n)
        np.testing.assert_allclose(pin.com(*ident, spec.mirror(q)), S @ pin.com(*ident, q), atol=1e-9)


def test_the_mass_matrix_agrees(robot):
    spec, pin, mj, _ = robot
    rng = np.random.default_rng(5)
    for _ in range(3):
        pos, quat, q = engines.random_config(spec, rng)
        T = engines.mj_velocity_map(quat, pin.model.nv)
        M_pin = pin.mass_matrix(pos, quat, q)
        M_mj = T.T @ mj.mass_matrix(pos, quat, q) @ T
        assert np.linalg.norm(M_pin - M_mj) / np.linalg.norm(M_pin) < 1e-8


def test_the_core_loads_the_imported_robot(robot):
    _core = pytest.importorskip("gaitopt._core")
    from gaitopt.kernels import robot_model

    spec = robot[0]
    model = robot_model(_core, spec)
    assert model is not None


def test_a_missing_model_package_is_one_clear_line(monkeypatch):
    real = describe.metadata.distribution

    def missing(name):
        if name == "example-robot-data":
            raise describe.metadata.PackageNotFoundError(name)
        return real(name)

    monkeypatch.setattr(describe.metadata, "distribution", missing)
    with pytest.raises(RobotError) as e:
        load_robot("g1")
    msg = str(e.value)
    assert msg.startswith("robot g1 needs example-robot-data: pip install example-robot-data")
    assert "\n" not in msg


def test_a_missing_model_package_exits_2_from_the_cli(monkeypatch, capsys):
    from gaitopt import cli

    real = describe.metadata.distribution
    monkeypatch.setattr(
        describe.metadata,
        "distribution",
        lambda n: (
            (_ for _ in ()).throw(describe.metadata.PackageNotFoundError(n)) if n == "example-robot-data" else real(n)
        ),
    )
    assert cli.main(["model", "--robot", "talos"]) == 2
    err = capsys.readouterr().err.strip()
    assert re.fullmatch(r"gaitopt model: error: robot talos needs example-robot-data: pip install .*", err)


def test_regenerate_check_finds_a_stale_generated_file(robot, tmp_path, monkeypatch, capsys):
    """The cached models are what a fresh generation gives (``--check`` exit 0); a changed one
    is named (exit 1), and a load puts it right again."""
    from gaitopt.robot import regenerate

    spec = robot[0]
    assert regenerate.main([str(spec.robot_dir), "--check"]) == 0
    monkeypatch.setenv("GAITOPT_ROBOT_CACHE", str(tmp_path))
    fresh = load_robot(spec.name)
    assert fresh.urdf_path.parent.parent == tmp_path and fresh.model_hash == spec.model_hash
    assert fresh.urdf_path.read_text() == spec.urdf_path.read_text()
    fresh.mjcf_path.write_text(fresh.mjcf_path.read_text().replace('mass="', 'mass="1', 1))
    assert regenerate.main([str(spec.robot_dir), "--check"]) == 1
    assert str(fresh.mjcf_path) in capsys.readouterr().err
    load_robot(spec.name)
    assert regenerate.main([str(spec.robot_dir), "--check"]) == 0
    assert regenerate.main([str(tmp_path), "--check"]) == 2


def test_verify_and_inspect_take_the_robot_a_file_names(tmp_path):
    """``gaitopt verify g1.h5`` (no --robot) checks against the G1: the file's robot_name
    when it names a bundled robot; the default robot otherwise; --robot always wins."""
    import h5py

    from gaitopt.robot.resolve import robot_for_file

    paths = {}
    for name in ("g1", "talos", "humanoid23", "synthetic", "../g1"):
        paths[name] = tmp_path / f"{len(paths)}.h5"
        with h5py.File(paths[name], "w") as f:
            f.attrs["robot_name"] = name
    assert robot_for_file(paths["g1"], None) == "g1" and robot_for_file(paths["talos"], None) == "talos"
    assert robot_for_file(paths["humanoid23"], None) is None
    assert robot_for_file(paths["synthetic"], None) is None and robot_for_file(paths["../g1"], None) is None
    assert robot_for_file(paths["g1"], "robots/humanoid23") == "robots/humanoid23"
    assert robot_for_file(tmp_path / "missing.h5", None) is None


def test_symmetrize_refuses_more_than_its_tolerance(tmp_path):
    """TALOS's URDF is off the mirror by more than round-off (right-arm inertials not
    reflected, up to 4.2 cm): the default tolerance (1 mm) refuses it with a one-line
    message naming the link; without symmetrize the mirror map is still derived, and its
    header records what symmetrize changed."""
    text = (read_description(load_robot("talos").robot_dir).path).read_text()
    assert "symmetrize: {tolerance: 0.05, inertia: 0.4}" in text
    (tmp_path / "robot.yaml").write_text(
        text.replace("symmetrize: {tolerance: 0.05, inertia: 0.4}", "symmetrize: true")
    )
    with pytest.raises(RobotError, match=r"symmetrize: link '\w+' differs from the mirror of its partner"):
        load_robot(tmp_path)
    assert "Symmetrized: largest change 0.042 m" in load_robot("talos").urdf_path.read_text()
