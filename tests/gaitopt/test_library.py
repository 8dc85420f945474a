"""Tests of the gait-library format v1 reader (gaitopt.gaits.library) on synthetic libraries."""

import h5py
import numpy as np
import pytest

from gaitopt.gaits.library import GaitLibrary, LibraryError
from gaitopt.gaits.synthetic import (
    synthetic_feet,
    synthetic_frequency,
    synthetic_joints,
    synthetic_mirror,
    write_synthetic_library,
)
from gaitopt.robot.errors import RobotError

LEG = ["hip_yaw", "hip_roll", "hip_pitch", "knee_pitch", "ankle_pitch", "ankle_roll"]
ARM = ["shoulder_pitch", "shoulder_roll", "shoulder_yaw", "elbow_pitch"]
JOINTS = (
    [f"left_{j}" for j in LEG]
    + [f"right_{j}" for j in LEG]
    + ["torso_yaw", "torso_pitch", "torso_roll"]
    + [f"left_{j}" for j in ARM]
    + [f"right_{j}" for j in ARM]
)
_M = synthetic_mirror(JOINTS)
PERM, SIGNS = _M.perm, _M.sign
STAND = np.linspace(-0.2, 0.3, 23)
STAND = 0.5 * (STAND + SIGNS * STAND[PERM])  # symmetric standing pose
GX = np.array([-1.0, -0.5, 0.0, 0.5, 1.0])
GY = np.array([-0.4, 0.0, 0.4])


@pytest.fixture(scope="module")
def lib_path(tmp_path_factory):
    p = tmp_path_factory.mktemp("lib") / "synthetic.h5"
    write_synthetic_library(str(p), JOINTS, STAND, robot_hash="abc123", grid_vx=GX, grid_vy=GY, num_samples=64)
    return p


@pytest.fixture(scope="module")
def lib(lib_path):
    return GaitLibrary.open(lib_path, robot_hash="abc123")


def test_file_is_labelled_synthetic(lib, lib_path):
    assert lib.synthetic
    with h5py.File(lib_path) as f:
        assert f.attrs["format"] == "gaitopt-gait-library"
        assert int(f.attrs["version"]) == 2
        assert f["cells/0_0/domain1/bezier"].shape == (23, 6)
        assert f["reference/q"].dtype == np.float32


def test_exact_at_grid_points_and_sample_phases(lib):
    ix, iy, k = np.meshgrid(np.arange(5), np.arange(3), np.array([0, 5, 33, 63]), indexing="ij")
    ix, iy, k = ix.ravel(), iy.ravel(), k.ravel()
    ref = lib.reference(k / 64.0, GX[ix], GY[iy])
    expect_q = synthetic_joints(JOINTS, STAND, k / 64.0, GX[ix], GY[iy])
    np.testing.assert_allclose(ref.q, expect_q, atol=1e-5)
    np.testing.assert_allclose(ref.feet_rel_com, synthetic_feet(k / 64.0, GX[ix], GY[iy], 0.95), atol=1e-5)
    np.testing.assert_allclose(ref.frequency, synthetic_frequency(GX[ix], GY[iy]), rtol=1e-6)
    assert not ref.clamped.any() and ref.valid.all()
    assert ref.q.shape == (60, 23) and ref.feet_rel_com.shape == (60, 2, 3) and ref.base_quat.shape == (60, 4)


def test_linear_in_phase_with_wraparound(lib):
    # halfway between the last sample (63/64) and the first (0 == 1.0)
    mid = lib.reference(np.array([63.5 / 64]), 0.5, 0.0).q
    a = lib.reference(np.array([63 / 64]), 0.5, 0.0).q
    b = lib.reference(np.array([0.0]), 0.5, 0.0).q
    np.testing.assert_allclose(mid, 0.5 * (a + b), atol=1e-6)
    # phase is wrapped: 1.25 and -0.75 are 0.25
    np.testing.assert_allclose(
        lib.reference(np.array([1.25, -0.75]), 0.2, 0.1).q, lib.reference(np.array([0.25, 0.25]), 0.2, 0.1).q, atol=1e-6
    )


def test_bilinear_in_command(lib):
    k = np.full(4, 10 / 64)
    corners = lib.reference(k, np.array([0.0, 0.0, 0.5, 0.5]), np.array([0.0, 0.4, 0.0, 0.4])).q
    mid = lib.reference(np.array([10 / 64]), 0.2, 0.1).q[0]
    wx, wy = 0.4, 0.25
    expect = (
        (1 - wx) * (1 - wy) * corners[0]
        + (1 - wx) * wy * corners[1]
        + wx * (1 - wy) * corners[2]
        + wx * wy * corners[3]
    )
    np.testing.assert_allclose(mid, expect, atol=1e-6)


def test_continuity(lib):
    # small steps in phase and command give small changes, also across grid lines and phase wrap
    ph = np.linspace(-0.02, 1.02, 2001)
    vx = np.linspace(-1.0, 1.0, 2001)
    vy = np.linspace(-0.4, 0.4, 2001)
    q = lib.reference(ph, vx, vy).q
    assert np.max(np.abs(np.diff(q, axis=0))) < 0.02
    f = lib.frequency(vx, vy)
    assert np.max(np.abs(np.diff(f))) < 0.01


def test_mirror_symmetry(lib):
    rng = np.random.default_rng(0)
    n = 256
    ph, vx, vy = rng.random(n), rng.uniform(-1, 1, n), rng.uniform(-0.4, 0.4, n)
    a = lib.reference(ph, vx, -vy)
    b = lib.reference(ph + 0.5, vx, vy)
    np.testing.assert_allclose(a.q, SIGNS * b.q[:, PERM], atol=1e-5)
    np.testing.assert_allclose(a.dq, SIGNS * b.dq[:, PERM], atol=1e-4)
    np.testing.assert_allclose(a.feet_rel_com, b.feet_rel_com[:, ::-1] * np.array([1, -1, 1]), atol=1e-5)
    np.testing.assert_allclose(a.base_height, b.base_height, atol=1e-6)
    np.testing.assert_allclose(a.base_quat, b.base_quat * np.array([1, -1, 1, -1]), atol=1e-5)
    np.testing.assert_allclose(a.frequency, b.frequency, atol=1e-6)
    # and the symmetry is not trivial: the un-mirrored references differ
    assert np.max(np.abs(a.q - b.q)) > 0.05


def test_dq_is_time_derivative_of_q(lib):
    # at a grid cell, dq equals d q / dt = d q / d phase * frequency of the analytic gait
    ph = np.arange(64) / 64.0
    h = 1e-5
    for vx, vy in ((0.5, 0.0), (-1.0, 0.4)):
        ref = lib.reference(ph, np.full(64, vx), np.full(64, vy))
        dq = synthetic_joints(JOINTS, STAND, ph + h, vx, vy) - synthetic_joints(JOINTS, STAND, ph - h, vx, vy)
        dq *= synthetic_frequency(vx, vy) / (2 * h)
        np.testing.assert_allclose(ref.dq, dq, atol=1e-3)
        assert np.abs(dq).max() > 0.5


def test_fields_subset(lib):
    ph, vx, vy = np.array([0.3, 0.7]), np.array([0.2, -0.6]), np.array([0.1, 0.0])
    full = lib.reference(ph, vx, vy)
    part = lib.reference(ph, vx, vy, fields=("feet_rel_com",))
    assert part.q is None and part.dq is None
    np.testing.assert_allclose(part.feet_rel_com, full.feet_rel_com, atol=1e-6)
    np.testing.assert_allclose(part.frequency, full.frequency, atol=1e-6)
    with pytest.raises(KeyError):
        lib.reference(ph, vx, vy, fields=("nope",))


def test_clamping_outside_grid(lib):
    ref = lib.reference(np.full(3, 0.3), np.array([1.5, 0.2, -3.0]), np.array([0.0, 0.9, -0.1]))
    assert ref.clamped.tolist() == [True, True, True]
    edge = lib.reference(np.full(3, 0.3), np.array([1.0, 0.2, -1.0]), np.array([0.0, 0.4, -0.1]))
    np.testing.assert_allclose(ref.q, edge.q, atol=1e-6)
    assert not edge.clamped.any()


def test_torch_in_torch_out(lib):
    torch = pytest.importorskip("torch")
    ph = torch.rand(16)
    vx = torch.rand(16)
    ref = lib.reference(ph, vx, torch.zeros(16))
    assert isinstance(ref.q, torch.Tensor) and ref.q.shape == (16, 23) and ref.q.dtype == torch.float32
    np.testing.assert_allclose(ref.q.numpy(), lib.reference(ph.numpy(), vx.numpy(), np.zeros(16)).q, atol=1e-6)


def test_single_gait_is_1x1_library(tmp_path):
    p = tmp_path / "one.h5"
    write_synthetic_library(str(p), JOINTS, STAND, robot_hash="h", grid_vx=[0.5], grid_vy=[0.0], num_samples=32)
    lib = GaitLibrary.open(p)
    ref = lib.reference(np.array([0.25, 0.25]), np.array([0.5, 0.7]), np.array([0.0, 0.0]))
    assert ref.clamped.tolist() == [False, True]
    np.testing.assert_allclose(ref.q[0], ref.q[1])
    np.testing.assert_allclose(ref.q[0], synthetic_joints(JOINTS, STAND, 0.25, 0.5, 0.0), atol=1e-5)


def test_failed_cells_are_filled_and_flagged(tmp_path):
    p = tmp_path / "failed.h5"
    write_synthetic_library(str(p), JOINTS, STAND, robot_hash="h", grid_vx=GX, grid_vy=GY, failed_cells=[(4, 2)])
    lib = GaitLibrary.open(p)
    ref = lib.reference(np.full(3, 0.1), np.array([0.9, 0.1, 1.0]), np.array([0.3, 0.0, 0.4]))
    assert ref.valid.tolist() == [False, True, False]
    assert np.all(np.isfinite(ref.q))


def test_refuses_wrong_robot_hash(lib_path):
    with pytest.raises(LibraryError, match="robot model hash"):
        GaitLibrary.open(lib_path, robot_hash="another-robot")


def test_refuses_wrong_version_and_format(tmp_path, lib_path):
    import shutil

    p = tmp_path / "v3.h5"
    shutil.copy(lib_path, p)
    with h5py.File(p, "a") as f:
        f.attrs["version"] = 3
    with pytest.raises(LibraryError, match="version 3; this reader supports versions 1, 2"):
        GaitLibrary.open(p)
    with h5py.File(p, "a") as f:  # version 1 files (same /reference layout, no content hash) are still read
        f.attrs["version"] = 1
        f.attrs.pop("content_sha256", None)
    assert np.array_equal(GaitLibrary.open(p).cell(1, 1)["q"], GaitLibrary.open(lib_path).cell(1, 1)["q"])
    with h5py.File(p, "a") as f:
        f.attrs["format"] = "something-else"
    with pytest.raises(LibraryError, match="not a gait library"):
        GaitLibrary.open(p)
    with pytest.raises(LibraryError, match="does not exist"):
        GaitLibrary.open(tmp_path / "missing.h5")


def test_refuses_bad_shapes(tmp_path, lib_path):
    import shutil

    p = tmp_path / "bad.h5"
    shutil.copy(lib_path, p)
    with h5py.File(p, "a") as f:
        del f["reference/q"]
        f["reference/q"] = np.zeros((5, 3, 64, 22), np.float32)
    with pytest.raises(LibraryError, match="reference/q has shape"):
        GaitLibrary.open(p)


def test_mirror_map():
    m = synthetic_mirror(JOINTS)
    perm, signs = m.perm, m.sign
    assert JOINTS[perm[JOINTS.index("left_knee_pitch")]] == "right_knee_pitch"
    assert JOINTS[perm[JOINTS.index("torso_roll")]] == "torso_roll"
    assert signs[JOINTS.index("torso_roll")] == -1 and signs[JOINTS.index("left_hip_yaw")] == -1
    assert signs[JOINTS.index("left_hip_pitch")] == 1
    with pytest.raises(RobotError):
        synthetic_mirror(["left_x"])


def test_recorded_library_found_by_path_or_by_the_bundled_hash(tmp_path):
    """A policy's library record resolves to its path when that exists, else to a robot's bundled
    library with the recorded SHA-256 (a shipped policy used from another checkout), else None."""
    from gaitopt.gaits.library import file_sha256, recorded_library

    robot = tmp_path / "robot"
    robot.mkdir()
    bundled = robot / "library.h5"
    bundled.write_bytes(b"gait library bytes")
    other = tmp_path / "other.h5"
    other.write_bytes(b"another library")
    sha = file_sha256(bundled)
    assert recorded_library({"path": str(other), "sha256": sha}, robot) == str(other)
    moved = {"path": "/nonexistent/checkout/robots/robot/library.h5", "sha256": sha}
    assert recorded_library(moved, robot) == str(bundled)
    assert recorded_library({**moved, "sha256": file_sha256(other)}, robot) is None  # another file
    assert recorded_library(None, robot) is None and recorded_library({}, robot) is None


def test_com_velocity_is_the_stance_soles_motion():
    from gaitopt.gaits.library import com_velocity

    n, f, v, a = 100, 1.25, np.array([0.5, 0.1, 0.0]), 0.02
    t = np.arange(n) / (n * f)
    w = 2 * np.pi * f
    com = v[None] * t[:, None] + np.stack([0 * t, a * np.sin(w * t), 0 * t], axis=1)  # lateral sway
    vel = v[None] + np.stack([0 * t, a * w * np.cos(w * t), 0 * t], axis=1)
    feet = np.zeros((n, 2, 3))
    half = t < 0.5 / f
    for k in range(n):
        stance, swing = (0, 1) if half[k] else (1, 0)
        feet[k, stance] = np.array([0.0, 0.1 * (1 - 2 * stance), -0.9]) - com[k] + (0 if half[k] else v * 0.5 / f)
        feet[k, swing] = np.array([0.3 * np.sin(w * t[k]), 0.1 * (1 - 2 * swing), -0.8]) - com[k]
    got = com_velocity(feet, np.float64(f))
    np.testing.assert_allclose(got, vel, atol=2e-3)  # central differences, O(h^2); switches interpolated


def test_bundled_library_com_velocity_averages_to_the_command():
    import os

    path = os.path.join(os.path.dirname(__file__), "..", "..", "robots", "humanoid23", "library.h5")
    lib = GaitLibrary.open(path)
    for ix, vx in enumerate(lib.grid_vx):
        for iy, vy in enumerate(lib.grid_vy):
            if lib.valid_grid[ix, iy]:
                cv = lib.cell(ix, iy)["com_vel"]
                np.testing.assert_allclose(cv[:, :2].mean(axis=0), [vx, vy], atol=0.01)
                assert cv[:, 1].std() > 0.01  # it is the intra-step velocity, not the command
    r = lib.reference(np.array([0.25]), np.array([0.5]), np.array([0.0]), fields=["com_vel"])
    assert r.com_vel.shape == (1, 3) and r.q is None
