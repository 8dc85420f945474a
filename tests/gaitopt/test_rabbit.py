"""The test robot robots/rabbit (planar five-link biped with small flat feet, docs/robot.md):
its generated model files are current, it loads, `gaitopt model` summarises it, and the
same HZD optimizer as for humanoid23 finds a periodic gait on it that passes the
independent verification.

One solve (12 nodes, time-based phase, vx = 0.3 m/s, cold start from the CLI's guess),
shared by the gait tests; the whole module takes ~15-25 s on 2 cores (most of it the
guess's inverse kinematics, see docs/robot.md).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pinocchio
import pytest

from gaitopt import solve as S
from gaitopt.cli import main
from gaitopt.gaits.metrics import gait_metrics
from gaitopt.robot import load_robot, modelgen
from gaitopt.robot.pinmodel import build_model, frame_id
from gaitopt.verify import verify_gait

RABBIT = Path(__file__).resolve().parents[2] / "robots" / "rabbit"
VX, VY = 0.3, 0.0
NODES = 12
# The soles' centres are 0.04 m apart laterally (fixed: the robot has pitch joints only),
# so the no-crossing margin must be below that (the default 0.14 m is for humanoid23).
OPTIONS = {"nodes": NODES, "phase": "time", "foot_separation": 0.02}


def test_generated_files_match_fresh_generation(tmp_path):
    paths = modelgen.write_files(RABBIT, out_dir=tmp_path)
    assert {p.name for p in paths} == {"rabbit.urdf", "rabbit.xml"}
    for p in paths:
        assert p.read_bytes() == (RABBIT / p.name).read_bytes(), f"{p.name} is stale: regenerate"
    assert modelgen.check_files(RABBIT) == []


def test_load_rabbit():
    spec = load_robot("robots/rabbit")
    assert spec.joint_names == (
        "left_hip_pitch",
        "left_knee_pitch",
        "left_ankle_pitch",
        "right_hip_pitch",
        "right_knee_pitch",
        "right_ankle_pitch",
    )
    assert set(spec.joint_axes) == {"y"}
    assert spec.total_mass == pytest.approx(33.0, abs=1e-12)
    assert spec.base_link == "torso"
    assert spec.sole_frames == ("left_sole", "right_sole")
    assert spec.hand_frames == () and spec.head_frame is None
    assert spec.head_top_frame == "head_top"
    np.testing.assert_array_equal(spec.mirror_perm, [3, 4, 5, 0, 1, 2])
    np.testing.assert_array_equal(spec.mirror_sign, np.ones(6))


def test_cli_model(capsys):
    assert main(["model", str(RABBIT)]) == 0
    out = capsys.readouterr().out
    assert "robot      rabbit" in out
    assert "nq = 12, nv = 12" in out and "6 actuated joints" in out
    assert "mass       33.000 kg" in out
    assert "height     1.4650 m" in out


@pytest.fixture(scope="module")
def solved():
    from gaitopt import _core as C

    spec = load_robot(RABBIT)
    model = C.RobotModel.from_urdf(str(spec.urdf_path), list(spec.joint_names), spec.armature)
    opts = S.make_options(C, spec, OPTIONS)
    guess = S.guess_for(C, spec, VX, VY, opts.nodes, 0.45)
    res = C.GaitProblem(model, opts).solve(VX, VY, guess=guess, standing_q=spec.standing_q)
    gait = S.result_to_gait(res, spec)
    gait["options"] = S.options_dict(opts)
    return spec, opts, res, gait


def test_rabbit_walks(solved):
    spec, opts, res, gait = solved
    assert res.success, f"{res.status}: worst {res.worst_constraint} {res.max_violation:.3g}"
    assert res.max_violation <= 1e-5
    assert res.variant and not res.two_domain  # vy = 0: one step + its mirror image
    d0, d1 = gait["domain0"], gait["domain1"]
    assert d0["stance"] == "right" and d1["stance"] == "left"
    assert d0["phase_type"] == "time"
    assert len(d0["t"]) == NODES
    # average base velocity over the cycle, from the trajectories
    period = (d0["t"][-1] - d0["t"][0]) + (d1["t"][-1] - d1["t"][0])
    assert period == pytest.approx(res.period, abs=1e-9)
    assert opts.min_step_time - 1e-9 <= period / 2 <= opts.max_step_time + 1e-9
    disp = d1["q"][-1, :2] - d0["q"][0, :2]
    np.testing.assert_allclose(disp / period, [VX, VY], atol=1e-6)
    # planar: no lateral, roll or yaw motion of the base
    for d in (d0, d1):
        np.testing.assert_allclose(d["q"][:, [1, 3, 5]], 0.0, atol=1e-8)


def test_rabbit_swing_clearance(solved):
    spec, opts, res, gait = solved
    model, data = build_model(spec)
    for dom in ("domain0", "domain1"):
        d = gait[dom]
        swing = spec.sole_frames[0] if d["stance"] == "right" else spec.sole_frames[1]
        fid = frame_id(model, swing)
        z = []
        for q in d["q"]:
            pinocchio.framesForwardKinematics(model, data, q)
            z.append(data.oMf[fid].translation[2])
        z = np.array(z)
        assert z[(NODES - 1) // 2] >= opts.clearance - 1e-5  # the optimizer's node
        assert z.max() >= opts.clearance - 1e-5
        assert np.all(z[:-1] >= -1e-5) and abs(z[-1]) <= 1e-5  # above ground, touchdown


def test_rabbit_gait_verifies(solved):
    spec, opts, res, gait = solved
    rep = verify_gait(gait, spec)
    assert rep.ok, rep.table()
    assert not rep.failed()


def test_rabbit_gait_metrics(solved):
    spec, opts, res, gait = solved
    m = gait_metrics(gait, spec, opts.mu)
    # the rabbit has no torso or arm joints: only the legs group is reported
    assert set(m["peak_torque_ratio"]) == {"legs"}
    assert m["speed"] == pytest.approx(VX, abs=1e-6)
    assert m["period"] == pytest.approx(res.period, abs=1e-9)
    # symmetric gait: a step is half the cycle distance
    assert m["step_length"] == pytest.approx(m["distance"] / 2, abs=1e-6)
    assert m["step_width"] == pytest.approx(0.04, abs=1e-9)
    assert 0 < m["C_et"] < 1 and 0 < m["C_mt"] <= m["C_et"]
    assert 0 < m["peak_torque_ratio"]["legs"] <= 1 + 1e-9
    assert 0 < m["peak_friction_use"] <= 1 + 1e-6
