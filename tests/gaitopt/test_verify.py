"""gaitopt.verify: passes a physically consistent gait, and each perturbation trips its own check."""

import copy
import dataclasses
import os
import sys

import numpy as np
import pinocchio
import pytest

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from gaitdata import arm_swing_gait, static_gait

from gaitopt.cli import main
from gaitopt.gaits.writer import write_gait
from gaitopt.guess import contact_wrench_and_torque, walking_guess
from gaitopt.robot import load_robot
from gaitopt.robot.pinmodel import NB, build_model, frame_id
from gaitopt.verify import VerifyError, check_impact, verify_gait


def main_verify(argv):
    return main(["verify", *argv])


@pytest.fixture(scope="module")
def spec():
    return load_robot()


@pytest.fixture(scope="module")
def static(spec):
    return static_gait(spec)


def _fresh(g):
    return copy.deepcopy(g)


def test_static_gait_passes(spec, static):
    rep = verify_gait(static, spec)
    assert rep.ok, rep.table()
    assert rep["dynamics (nodes)"].value < 1e-9
    assert rep["dynamics (mid-points)"].value < 1e-9
    assert rep["yaw friction torque"].applicable and rep["foot separation"].applicable
    g = _fresh(static)
    del g["options"]["yaw_friction"]
    rep = verify_gait(g, spec)
    assert rep.ok and not rep["yaw friction torque"].applicable  # option absent: skipped


def test_arm_swing_gait_passes_and_mid_points(spec):
    g = arm_swing_gait(spec, nodes=11, with_mid=True)
    rep = verify_gait(g, spec)
    assert rep.ok, rep.table()
    assert rep["dynamics (mid-points)"].value < 1e-9  # stored exact mid-points
    assert "stored" in rep["dynamics (mid-points)"].where
    # without stored mid-points: interpolation error, > 0 and O(h^2)
    errs = []
    for n in (11, 21):
        rep = verify_gait(arm_swing_gait(spec, nodes=n), spec)
        assert rep.ok, rep.table()
        assert "interpolated" in rep["dynamics (mid-points)"].where
        errs.append(rep["dynamics (mid-points)"].value)
    assert errs[0] > 1e-3
    assert 3.0 < errs[0] / errs[1] < 5.0  # halving h divides the error by ~4


@pytest.mark.parametrize(
    "what, check",
    [
        ("u", "dynamics (nodes)"),
        ("wrench", "dynamics (nodes)"),
        ("u_mid", "dynamics (mid-points)"),
        ("periodicity", "periodicity q"),
        ("v_plus", "periodicity v"),
        ("command", "average base velocity"),
        ("min_normal_force", "normal force >= 1000"),
        ("clearance", "swing clearance at mid-step"),
        ("yaw", "yaw friction torque"),
        ("separation", "foot separation"),
    ],
)
def test_each_perturbation_fails_its_check(spec, static, what, check):
    g = _fresh(static)
    d0, d1 = g["domain0"], g["domain1"]
    if what == "u":
        d0["u"][2, 3] += 1.0
    elif what == "wrench":
        d1["wrench"][1, 2] += 5.0
    elif what == "u_mid":
        for d in (d0, d1):
            d["t_mid"] = 0.5 * (d["t"][1:] + d["t"][:-1])
            for k in ("q", "v", "a", "u", "wrench"):
                d[k + "_mid"] = d[k][:-1].copy()
        d0["u_mid"][1, 4] += 50.0
    elif what == "periodicity":  # an arm joint at the last node, dynamics kept exact
        model, data = build_model(spec)
        j = NB + spec.joint_names.index("left_shoulder_yaw")
        d1["q"][-1, j] += 0.01
        d1["u"][-1], d1["wrench"][-1] = contact_wrench_and_torque(
            model, data, d1["q"][-1], d1["v"][-1], d1["a"][-1], frame_id(model, spec.sole_frames[0])
        )
    elif what == "v_plus":
        d1["impact"]["v_plus"][NB + 20] = 0.01  # an arm joint: no effect on the impact map
        d1["impact"]["v_minus"][NB + 20] = 0.01
        d1["v"][-1, NB + 20] = 0.01
    elif what == "command":
        g["vx"] = 0.2
    elif what == "min_normal_force":
        g["options"]["min_normal_force"] = 1000.0
    elif what == "clearance":
        g["options"]["clearance"] = 0.05
    elif what == "yaw":
        g["options"]["yaw_friction"] = 0.0
        d0["wrench"][:, 5] += 1.0  # dynamics fails too; the yaw check must fail on its own
    elif what == "separation":
        g["options"]["foot_separation"] = 0.09  # the static feet are 0.08 apart
    rep = verify_gait(g, spec)
    assert check in rep.failed(), rep.table()
    # the edited last node (q, or v) breaks the collocation of its interval too
    also = {"periodicity": ["collocation defects q"], "v_plus": ["collocation defects q", "collocation defects v"]}
    if what in ("periodicity", "v_plus", "command", "min_normal_force", "clearance", "separation"):
        assert rep.failed() == [check, *also.get(what, [])], rep.table()  # nothing else is affected


@pytest.mark.parametrize(
    "field, scale, check",
    [
        ("torque_limit", 0.1, "torque limits"),
        ("sole_half_extents", 0.5, "CoP inside the sole"),
    ],
)
def test_robot_limits(spec, static, field, scale, check):
    small = dataclasses.replace(spec, **{field: np.asarray(getattr(spec, field)) * scale})
    rep = verify_gait(static, small)
    assert rep.failed() == [check], rep.table()


def test_joint_position_and_velocity_limits(spec, static):
    q_max = np.asarray(spec.q_max).copy()
    k = 3  # left knee
    q_max[k] = static["domain0"]["q"][0, NB + k] - 0.01
    rep = verify_gait(static, dataclasses.replace(spec, q_max=q_max))
    assert rep.failed() == ["joint position limits"], rep.table()
    assert rep["joint position limits"].value == pytest.approx(0.01)
    g = arm_swing_gait(spec, nodes=11)
    rep = verify_gait(g, dataclasses.replace(spec, v_max=np.full(spec.nu, 0.5)))
    assert "joint velocity limits" in rep.failed()


def test_friction(spec):
    g = arm_swing_gait(spec, nodes=11)  # the swinging arms need horizontal contact forces
    rep = verify_gait(g, spec)
    fx = max(np.abs(g[d]["wrench"][:, :2]).max() for d in ("domain0", "domain1"))
    fz = min(g[d]["wrench"][:, 2].min() for d in ("domain0", "domain1"))
    assert rep.ok
    g["options"]["mu"] = 0.5 * fx / fz
    assert "friction pyramid (mu=%g)" % g["options"]["mu"] in verify_gait(g, spec).failed()


@pytest.fixture(scope="module")
def impact_case(spec):
    """Left-foot touchdown at the end of a walking guess, with a downward swing-foot velocity,
    and the exact plastic impact from the KKT system [[M, -J^T], [J, 0]] [v+; L] = [M v-; 0]."""
    model, data = build_model(spec)
    g = walking_guess(spec, 0.4, 0.0, 0.4, 11)
    q = g["domain0"]["q"][-1]
    fid = frame_id(model, spec.sole_frames[0])
    J = pinocchio.computeFrameJacobian(model, data, q, fid, pinocchio.ReferenceFrame.LOCAL)
    rng = np.random.default_rng(3)
    v_minus = g["domain0"]["v"][-1] + 0.05 * rng.normal(size=model.nv)
    v_minus -= np.linalg.pinv(J) @ (J @ v_minus - np.array([0.05, 0, -0.3, 0, 0.1, 0]))  # landing
    M = pinocchio.crba(model, data, q)
    M = np.triu(M) + np.triu(M, 1).T
    nv = model.nv
    K = np.block([[M, -J.T], [J, np.zeros((6, 6))]])
    sol = np.linalg.solve(K, np.concatenate([M @ v_minus, np.zeros(6)]))
    return model, data, q, v_minus, sol[:nv], sol[nv:], fid


def test_impact_map_kkt(impact_case):
    model, data, q, vm, vp, lam, fid = impact_case
    r1, r2 = check_impact(model, data, q, vm, vp, lam, fid)
    assert r1 < 1e-9 and r2 < 1e-9
    assert lam[2] > 0  # the ground pushes up
    r1, _ = check_impact(model, data, q, vm, vp, lam + np.array([0, 0, 1.0, 0, 0, 0]), fid)
    assert r1 > 0.5
    _, r2 = check_impact(model, data, q, vm, vm, np.zeros(6), fid)  # no impact: the foot keeps moving
    assert r2 > 0.05


def test_impact_in_gait(spec, static, impact_case):
    """The static gait with a (KKT-consistent) impact velocity jump at the end of domain0."""
    model, data = impact_case[:2]
    g = _fresh(static)
    # reuse the static configuration: recompute a KKT impact there
    q0 = g["domain0"]["q"][-1]
    fl = frame_id(model, spec.sole_frames[0])
    J = pinocchio.computeFrameJacobian(model, data, q0, fl, pinocchio.ReferenceFrame.LOCAL)
    M = pinocchio.crba(model, data, q0)
    M = np.triu(M) + np.triu(M, 1).T
    v_minus = np.linalg.pinv(J) @ np.array([0, 0, -0.2, 0, 0, 0])
    K = np.block([[M, -J.T], [J, np.zeros((6, 6))]])
    sol = np.linalg.solve(K, np.concatenate([M @ v_minus, np.zeros(6)]))
    g["domain0"]["impact"] = {"v_minus": v_minus, "v_plus": sol[: model.nv], "impulse": sol[model.nv :]}
    rep = verify_gait(g, spec)
    # v- differs from the (static) domain0 end velocity and v+ from domain1's start: continuity fails,
    # but the impact map itself holds
    assert rep["impact momentum M dv = J^T L"].passed
    assert rep["impact post velocity J v+"].passed
    assert not rep["impact continuity v-, v+"].passed
    g["domain0"]["impact"]["impulse"] = sol[model.nv :] * 1.1
    assert "impact momentum M dv = J^T L" in verify_gait(g, spec).failed()


def test_symmetric_option_checks_half_cycle(spec):
    g = walking_guess(spec, 0.3, 0.0, 0.4, 11)
    gait = {"vx": 0.3, "vy": 0.0, "options": {"symmetric": True}}
    for d, nxt in ((0, 1), (1, 0)):
        D = g[f"domain{d}"]
        gait[f"domain{d}"] = dict(
            D, impact={"v_minus": D["v"][-1], "v_plus": g[f"domain{nxt}"]["v"][0], "impulse": np.zeros(6)}
        )
    rep = verify_gait(gait, spec)
    assert rep["half-cycle mirror q"].passed and rep["half-cycle mirror v"].passed
    no_opt = dict(gait, options={}, two_domain=False)  # the optimizer's cell attribute
    assert "half-cycle mirror q" in verify_gait(no_opt, spec).names()
    assert "half-cycle mirror q" not in verify_gait(dict(gait, options={}), spec).names()
    gait["domain0"]["q"] = gait["domain0"]["q"].copy()
    gait["domain0"]["q"][-1, NB + 13] += 0.02  # torso pitch
    assert "half-cycle mirror q" in verify_gait(gait, spec).failed()


def test_cli(tmp_path, spec, static, capsys):
    p = tmp_path / "static.h5"
    opts = static["options"]
    write_gait(p, static, spec, opts)
    assert main_verify([str(p)]) == 0
    out = capsys.readouterr().out
    assert "dynamics (nodes)" in out and "PASS" in out and "FAIL" not in out
    bad = _fresh(static)
    bad["domain0"]["u"][0, 0] += 10.0
    write_gait(p, bad, spec, opts)
    assert main_verify([str(p)]) == 1
    assert "FAIL" in capsys.readouterr().out
    assert main_verify([str(tmp_path / "missing.h5")]) == 2
    err = capsys.readouterr().err
    assert err.startswith("gaitopt verify: error:") and err.count("\n") == 1
    junk = tmp_path / "junk.h5"
    junk.write_bytes(b"\x00" * 100)
    assert main_verify([str(junk)]) == 2
    assert capsys.readouterr().err.count("\n") == 1
    assert main_verify([str(p), "--no-such-option"]) == 2
    with pytest.raises(VerifyError, match="robot model hash"):
        verify_gait(p, dataclasses.replace(spec, model_hash="0" * 64))
    # a looser tolerance from the command line makes the perturbed gait pass
    assert main_verify([str(p), "--dyn-rtol", "1e-1"]) == 0
