"""gaitopt.robot.pinmodel: the Translation + SphericalZYX floating-base Pinocchio model."""

import numpy as np
import pinocchio
import pytest

from gaitopt.robot import RobotError, load_robot
from gaitopt.robot.pinmodel import NB, actuation_matrix, build_model, frame_id
from gaitopt.robot.rotations import euler_zyx_to_matrix, euler_zyx_to_quat_wxyz, matrix_to_euler_zyx


@pytest.fixture(scope="module")
def spec():
    return load_robot()


@pytest.fixture(scope="module")
def md(spec):
    return build_model(spec)


def test_dimensions_order_and_armature(spec, md):
    model, _ = md
    assert model.nq == model.nv == NB + spec.nu
    assert tuple(model.names[2:]) == spec.joint_names
    assert model.names[1] == "root"
    np.testing.assert_array_equal(model.armature[NB:], spec.armature)
    np.testing.assert_array_equal(model.armature[:NB], 0.0)
    total = sum(model.inertias[i].mass for i in range(model.njoints))
    assert total == pytest.approx(spec.total_mass)
    assert actuation_matrix(model).shape == (model.nv, spec.nu)


def test_base_convention(spec, md):
    """q[:3] world position, q[3:6] = (yaw, pitch, roll) with R = Rz Ry Rx, v = dq/dt."""
    model, data = md
    rng = np.random.default_rng(0)
    q = pinocchio.neutral(model)
    q[:6] = [0.3, -0.2, 0.9, 0.4, -0.3, 0.2]
    q[NB:] = spec.standing_q
    pinocchio.framesForwardKinematics(model, data, q)
    M = data.oMf[frame_id(model, spec.base_link)]
    np.testing.assert_allclose(M.translation, q[:3], atol=1e-14)
    np.testing.assert_allclose(M.rotation, euler_zyx_to_matrix(q[3:6]), atol=1e-14)
    Rz = pinocchio.utils.rotate("z", q[3]) @ pinocchio.utils.rotate("y", q[4]) @ pinocchio.utils.rotate("x", q[5])
    np.testing.assert_allclose(M.rotation, Rz, atol=1e-14)
    # the chart is flat: integrate / difference are + / -
    v = rng.normal(size=model.nv) * 0.1
    np.testing.assert_allclose(pinocchio.integrate(model, q, v), q + v, atol=1e-12)
    np.testing.assert_allclose(pinocchio.difference(model, q, q + v), v, atol=1e-12)
    # v = dq/dt: a frame's world velocity from J v equals its finite-difference velocity
    f = frame_id(model, spec.sole_frames[0])
    J = pinocchio.computeFrameJacobian(model, data, q, f, pinocchio.ReferenceFrame.LOCAL_WORLD_ALIGNED)
    h = 1e-6
    pinocchio.framesForwardKinematics(model, data, q + h * v)
    p1 = data.oMf[f].translation.copy()
    pinocchio.framesForwardKinematics(model, data, q - h * v)
    p0 = data.oMf[f].translation.copy()
    np.testing.assert_allclose((p1 - p0) / (2 * h), (J @ v)[:3], atol=1e-7)


def test_rnea_includes_armature(spec, md):
    model, data = md
    q = np.concatenate([[0, 0, 1, 0, 0, 0], spec.standing_q])
    a = np.zeros(model.nv)
    a[NB + 3] = 1.0
    tau_a = pinocchio.rnea(model, data, q, np.zeros(model.nv), a)
    tau_0 = pinocchio.rnea(model, data, q, np.zeros(model.nv), np.zeros(model.nv))
    M = pinocchio.crba(model, data, q)
    assert (tau_a - tau_0)[NB + 3] == pytest.approx(M[NB + 3, NB + 3])
    model2 = model.copy()
    model2.armature[:] = 0.0
    M2 = pinocchio.crba(model2, model2.createData(), q)
    assert M[NB + 3, NB + 3] - M2[NB + 3, NB + 3] == pytest.approx(spec.armature[3])


def test_euler_helpers_roundtrip():
    rng = np.random.default_rng(1)
    e = rng.uniform([-3, -1.5, -3], [3, 1.5, 3], size=(50, 3))
    R = euler_zyx_to_matrix(e)
    np.testing.assert_allclose(matrix_to_euler_zyx(R), e, atol=1e-12)
    quat = euler_zyx_to_quat_wxyz(e)
    np.testing.assert_allclose(np.linalg.norm(quat, axis=1), 1.0, atol=1e-14)
    for qk, Rk in zip(quat, R):
        Rq = pinocchio.Quaternion(qk[0], qk[1], qk[2], qk[3]).toRotationMatrix()
        np.testing.assert_allclose(Rq, Rk, atol=1e-12)


def test_missing_frame_is_one_line_error(md):
    with pytest.raises(RobotError, match="not in the Pinocchio model"):
        frame_id(md[0], "no_such_frame")
