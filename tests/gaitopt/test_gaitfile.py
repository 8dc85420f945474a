"""gaitopt.gaits writer/reader: one gait as a 1x1 gait library -- round trip, atomic writes, library validity."""

import os
import sys

import h5py
import numpy as np
import pinocchio
import pytest

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from gaitdata import arm_swing_gait

import gaitopt.gaits.writer as gw
from gaitopt.gaits.reader import read_gait
from gaitopt.gaits.schema import GaitFileError
from gaitopt.gaits.writer import write_gait
from gaitopt.guess import walking_guess
from gaitopt.robot import load_robot
from gaitopt.robot.pinmodel import NB, build_model, frame_id
from gaitopt.robot.rotations import euler_zyx_to_quat_wxyz

OPTIONS = {
    "mu": 0.8,
    "min_normal_force": 10.0,
    "clearance": 0.0,
    "collocation": "hermite-simpson",
    "nodes": 11,
    "degree": 5,
    "symmetric": False,
    "unused": None,
}


@pytest.fixture(scope="module")
def spec():
    return load_robot()


@pytest.fixture(scope="module")
def gait(spec):
    g = arm_swing_gait(spec, nodes=11, with_mid=True)
    del g["options"]
    for d in (0, 1):
        g[f"domain{d}"]["bezier"] = np.arange(4 * 6, dtype=float).reshape(4, 6) * (d + 1)
        g[f"domain{d}"]["output_joints"] = np.array([0, 2, 6, 8])
    return g


@pytest.fixture(scope="module")
def walking(spec):
    """The IK walking guess as a gait dict (dynamics exact at the nodes; not a solved gait)."""
    g = walking_guess(spec, 0.4, 0.0, 0.4, 15)
    out = {"vx": 0.4, "vy": 0.0, "status": "guess", "period": 0.8}
    for d, nxt in ((0, 1), (1, 0)):
        D = g[f"domain{d}"]
        out[f"domain{d}"] = {k: D[k] for k in ("t", "q", "v", "a", "u", "wrench", "stance")}
        out[f"domain{d}"]["impact"] = {
            "v_minus": D["v"][-1],
            "v_plus": g[f"domain{nxt}"]["v"][0],
            "impulse": np.zeros(6),
        }
    return out


def test_round_trip(tmp_path, spec, gait):
    p = tmp_path / "gait.h5"
    write_gait(p, gait, spec, OPTIONS, num_samples=64)
    r = read_gait(p)
    for k in ("vx", "vy", "reason", "period", "iterations", "solve_time", "objective", "max_violation"):
        assert r[k] == gait[k], k
    assert r["valid"] is True
    assert r["status"] == "ok" and r["solver_status"] == gait["status"]  # library-format status
    assert r["joint_names"] == spec.joint_names
    assert r["attrs"]["robot_hash"] == spec.model_hash
    assert {k: v for k, v in r["options"].items()} == {k: v for k, v in OPTIONS.items() if v is not None}
    for d in ("domain0", "domain1"):
        for k in (
            "t",
            "q",
            "v",
            "a",
            "u",
            "wrench",
            "t_mid",
            "q_mid",
            "v_mid",
            "a_mid",
            "u_mid",
            "wrench_mid",
            "bezier",
        ):
            np.testing.assert_array_equal(r[d][k], gait[d][k], err_msg=f"{d}/{k}")
        np.testing.assert_array_equal(r[d]["output_joints"], gait[d]["output_joints"])
        assert r[d]["output_joints"].dtype.kind == "i"
        for k in ("stance", "phase_type", "phase_min", "phase_max"):
            assert r[d][k] == gait[d][k]
        for k in ("v_minus", "v_plus", "impulse"):
            np.testing.assert_array_equal(r[d]["impact"][k], gait[d]["impact"][k])
    with h5py.File(p) as f:  # layout of the spec
        assert f["cells/0_0/domain0/q"].shape == (11, NB + spec.nu)
        assert f["cells/0_0/domain1/impact/impulse"].shape == (6,)
        assert f["cells/0_0/options"].attrs["collocation"] == "hermite-simpson"
        np.testing.assert_array_equal(f["grid/vx"][()], [0.0])


def test_optional_fields_absent(tmp_path, spec, walking):
    p = tmp_path / "walk.h5"
    write_gait(p, walking, spec, {})
    r = read_gait(p)
    assert "t_mid" not in r["domain0"] and "bezier" not in r["domain0"]
    assert r["valid"] is False and r["status"] == "failed"  # "guess" is not a success status
    assert r["solver_status"] == "guess"
    assert r["domain1"]["phase_type"] == "time"
    assert r["domain1"]["phase_min"] == 0.0 and r["domain1"]["phase_max"] == pytest.approx(0.4)


def test_reference_passes_library_validation(tmp_path, spec, walking):
    from gaitopt.gaits import library

    p = tmp_path / "walk.h5"
    walking = dict(walking, status="solved")
    write_gait(p, walking, spec, {"mu": 1.0}, num_samples=40)
    lib = library.GaitLibrary.open(p, robot_hash=spec.model_hash)
    assert lib.joint_names == spec.joint_names
    assert lib.num_samples == 40
    np.testing.assert_allclose(lib.frequency(0.4, 0.0), 1.0 / 0.8, rtol=1e-6)
    # phase 0 and 0.5 are the first nodes of domain0 and domain1
    model, data = build_model(spec)
    for phase, q in ((0.0, walking["domain0"]["q"][0]), (0.5, walking["domain1"]["q"][0])):
        ref = lib.reference(np.array([phase]), np.array([0.4]), np.array([0.0]))
        np.testing.assert_allclose(ref.q[0], q[NB:], atol=1e-5)
        assert ref.base_height[0] == pytest.approx(q[2], abs=1e-5)
        np.testing.assert_allclose(ref.base_quat[0], euler_zyx_to_quat_wxyz(q[3:6]), atol=1e-5)
        pinocchio.framesForwardKinematics(model, data, q)
        com = pinocchio.centerOfMass(model, data, q)
        for i, fr in enumerate(spec.sole_frames):
            np.testing.assert_allclose(
                ref.feet_rel_com[0, i], data.oMf[frame_id(model, fr)].translation - com, atol=1e-5
            )
        assert bool(ref.valid[0])
    # between nodes the reference follows the Hermite spline of (q, v): close to the node values
    ref = lib.reference(np.arange(40) / 40, np.full(40, 0.4), np.zeros(40))
    D0 = walking["domain0"]
    k = 7  # node 7 of 15 in domain0 is at t = 0.2 s = phase 0.25 = sample 10
    np.testing.assert_allclose(ref.q[10], D0["q"][k, NB:], atol=1e-5)
    np.testing.assert_allclose(ref.dq[10], D0["v"][k, NB:], atol=1e-4)


def test_atomic_on_failure_mid_write(tmp_path, spec, gait, monkeypatch):
    p = tmp_path / "gait.h5"
    write_gait(p, gait, spec, OPTIONS)
    before = p.read_bytes()

    def boom(*args, **kwargs):
        raise RuntimeError("disk full")

    monkeypatch.setattr(gw, "write_reference", boom)
    with pytest.raises(RuntimeError, match="disk full"):
        write_gait(p, gait, spec, OPTIONS)
    assert p.read_bytes() == before  # old file untouched
    q = tmp_path / "new.h5"
    with pytest.raises(RuntimeError):
        write_gait(q, gait, spec, OPTIONS)
    assert not q.exists()
    assert sorted(os.listdir(tmp_path)) == ["gait.h5"]  # no temporary file left


def test_invalid_gait_writes_nothing(tmp_path, spec, gait):
    p = tmp_path / "bad.h5"
    bad = dict(gait, domain0=dict(gait["domain0"], u=gait["domain0"]["u"][:, :-1]))
    with pytest.raises(GaitFileError, match=r"domain0.u: shape"):
        write_gait(p, bad, spec, {})
    bad = dict(gait, period=1.23)
    with pytest.raises(GaitFileError, match="period"):
        write_gait(p, bad, spec, {})
    bad = dict(gait, domain1=dict(gait["domain1"], stance="right"))
    with pytest.raises(GaitFileError, match="stance"):
        write_gait(p, bad, spec, {})
    with pytest.raises(GaitFileError, match="unsupported attribute"):
        write_gait(p, gait, spec, {"nested": {"a": 1}})
    assert os.listdir(tmp_path) == []


def test_read_errors_are_one_line(tmp_path):
    with pytest.raises(GaitFileError, match="does not exist"):
        read_gait(tmp_path / "missing.h5")
    junk = tmp_path / "junk.h5"
    junk.write_bytes(b"not hdf5 at all")
    with pytest.raises(GaitFileError) as e:
        read_gait(junk)
    assert "\n" not in str(e.value)
    other = tmp_path / "other.h5"
    with h5py.File(other, "w") as f:
        f.attrs["format"] = "something-else"
    with pytest.raises(GaitFileError, match="not a gait file"):
        read_gait(other)


def test_atomic_path_gives_the_usual_permissions(tmp_path):
    from gaitopt.atomic import atomic_path

    dst = tmp_path / "x.bin"
    with atomic_path(dst) as tmp:
        with open(tmp, "wb") as f:
            f.write(b"1")
    umask = os.umask(0)
    os.umask(umask)
    assert (dst.stat().st_mode & 0o777) == (0o666 & ~umask)
