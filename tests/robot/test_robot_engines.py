"""The URDF (Pinocchio, PyBullet) and the MJCF (MuJoCo) describe the same robot."""

from __future__ import annotations

import engines
import numpy as np
import pytest

N_RANDOM = 20


def test_joint_order_everywhere(spec, pin_engine, mj_engine, pb_engine):
    names = list(spec.joint_names)
    assert len(names) == 23
    assert pin_engine.joint_names == names
    assert pin_engine.model.nq == 7 + len(names) and pin_engine.model.nv == 6 + len(names)
    assert mj_engine.joint_names == names
    assert mj_engine.actuator_joint_names == names
    assert [mj_engine.model.actuator(i).name for i in range(mj_engine.model.nu)] == names
    assert mj_engine.model.joint(0).name == "root"
    assert mj_engine.model.jnt_type[0] == mj_engine.mj.mjtJoint.mjJNT_FREE
    assert mj_engine.model.nq == 7 + len(names)
    assert pb_engine.joint_names == names
    # the URDF root link is the pelvis in every engine
    assert pin_engine.model.frames[pin_engine.model.getFrameId("pelvis")].parentJoint == 1
    assert mj_engine.model.body(1).name == spec.base_link
    assert pb_engine.p.getBodyInfo(pb_engine.body, physicsClientId=pb_engine.cid)[0].decode() == "pelvis"


def test_actuators_and_joint_params(spec, mj_engine):
    m = mj_engine.model
    dof = m.jnt_dofadr[1:]
    np.testing.assert_allclose(m.dof_armature[dof], spec.armature)
    np.testing.assert_allclose(m.dof_damping[dof], spec.damping)
    np.testing.assert_allclose(m.jnt_range[1:, 0], spec.q_min)
    np.testing.assert_allclose(m.jnt_range[1:, 1], spec.q_max)
    np.testing.assert_allclose(m.actuator_gainprm[:, 0], spec.kp)
    np.testing.assert_allclose(m.actuator_biasprm[:, 1], -spec.kp)
    np.testing.assert_allclose(m.actuator_biasprm[:, 2], -spec.kd)
    np.testing.assert_allclose(m.actuator_forcerange[:, 1], spec.torque_limit)
    np.testing.assert_allclose(m.actuator_forcerange[:, 0], -spec.torque_limit)
    assert np.all(m.actuator_forcelimited == 1)
    assert m.opt.timestep == pytest.approx(0.001)


def _height(frames, spec):
    soles = [frames[f][0][2] for f in spec.sole_frames]
    assert soles[0] == pytest.approx(soles[1], abs=1e-12)
    return frames[spec.head_top_frame][0][2] - soles[0]


def test_mass_and_height(spec, pin_engine, mj_engine, pb_engine):
    names = list(spec.sole_frames) + [spec.head_top_frame]
    pose = (np.zeros(3), np.array([0.0, 0.0, 0.0, 1.0]), np.zeros(spec.nu))
    for eng in (pin_engine, mj_engine, pb_engine):
        assert eng.total_mass() == pytest.approx(65.0, abs=1e-9), type(eng).__name__
        assert _height(eng.frames(*pose, names), spec) == pytest.approx(1.62, abs=0.01)


def _frame_names(spec):
    return list(spec.sole_frames) + list(spec.hand_frames) + [spec.head_frame, spec.head_top_frame]


def test_frames_agree_at_random_configs(spec, pin_engine, mj_engine, pb_engine):
    """Frame positions: all three engines within 1e-6 m.  Sole orientations:
    MuJoCo within 1e-6; PyBullet within 1e-5 (its link states carry ~1e-7
    single-precision round-off, measured ~7e-7)."""
    rng = np.random.default_rng(1234)
    names = _frame_names(spec)
    worst_pos = {"mujoco": 0.0, "pybullet": 0.0}
    worst_rot = {"mujoco": 0.0, "pybullet": 0.0}
    for _ in range(N_RANDOM):
        cfg = engines.random_config(spec, rng)
        ref = pin_engine.frames(*cfg, names)
        for key, eng in (("mujoco", mj_engine), ("pybullet", pb_engine)):
            other = eng.frames(*cfg, names)
            for n in names:
                worst_pos[key] = max(worst_pos[key], np.abs(other[n][0] - ref[n][0]).max())
            for n in spec.sole_frames:
                worst_rot[key] = max(worst_rot[key], np.abs(other[n][1] - ref[n][1]).max())
    print(
        f"\nworst frame position disagreement vs Pinocchio [m]: {worst_pos}; sole rotation-matrix entries: {worst_rot}"
    )
    assert max(worst_pos.values()) < 1e-6
    assert worst_rot["mujoco"] < 1e-6
    assert worst_rot["pybullet"] < 1e-5


def test_mass_matrix_and_gravity_agree(spec, pin_engine, mj_engine):
    """Pinocchio (v local) vs MuJoCo (base linear velocity in world):
    M_pin = T^T M_mj T and g_pin = T^T g_mj with v_mj = T v_pin."""
    rng = np.random.default_rng(99)
    nv = pin_engine.model.nv
    cfgs = [(np.array([0.1, -0.2, 1.0]), np.array([0.0, 0.0, 0.0, 1.0]), rng.uniform(spec.q_min, spec.q_max))]
    cfgs += [engines.random_config(spec, rng) for _ in range(N_RANDOM)]
    worst_m = worst_g = 0.0
    for pos, quat, q in cfgs:
        T = engines.mj_velocity_map(quat, nv)
        M_pin = pin_engine.mass_matrix(pos, quat, q)
        M_mj = T.T @ mj_engine.mass_matrix(pos, quat, q) @ T
        g_pin = pin_engine.gravity(pos, quat, q)
        g_mj = T.T @ mj_engine.gravity(pos, quat, q)
        worst_m = max(worst_m, np.linalg.norm(M_pin - M_mj) / np.linalg.norm(M_pin))
        worst_g = max(worst_g, np.linalg.norm(g_pin - g_mj) / np.linalg.norm(g_pin))
        # armature really is in both
        np.testing.assert_allclose(
            np.diag(M_pin)[6:]
            - np.diag(pin_engine.pin.crba(pin_engine.model_noarm, pin_engine.data_noarm, pin_engine.q(pos, quat, q)))[
                6:
            ],
            spec.armature,
            rtol=1e-9,
        )
    print(f"\nworst relative error: M {worst_m:.3e}, g {worst_g:.3e}")
    assert worst_m < 1e-6
    assert worst_g < 1e-6


def test_mirror_symmetry_of_kinematics(spec, pin_engine):
    """FK of the mirrored configuration is the x-z reflection of FK."""
    rng = np.random.default_rng(7)
    S = np.diag([1.0, -1.0, 1.0])
    swap = {"left_sole": "right_sole", "right_sole": "left_sole", "left_hand": "right_hand", "right_hand": "left_hand"}
    names = _frame_names(spec)
    ident = (np.zeros(3), np.array([0.0, 0.0, 0.0, 1.0]))
    for _ in range(5):
        q = rng.uniform(spec.q_min, spec.q_max)
        qm = spec.mirror(q)
        a = pin_engine.frames(*ident, q, names)
        b = pin_engine.frames(*ident, qm, names)
        for n in names:
            np.testing.assert_allclose(b[swap.get(n, n)][0], S @ a[n][0], atol=1e-12)
            np.testing.assert_allclose(b[swap.get(n, n)][1], S @ a[n][1] @ S, atol=1e-12)
        c_a = pin_engine.com(*ident, q)
        c_b = pin_engine.com(*ident, qm)
        np.testing.assert_allclose(c_b, S @ c_a, atol=1e-12)
