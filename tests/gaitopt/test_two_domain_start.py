"""GaitProblem.two_domain_start: a one-step (mirrored) gait at (vx, 0) made an explicit
two-domain primal-dual point, the start of the vy continuation of two-domain cold solves.

Hand-checkable properties: the lifted point is feasible for the two-domain problem at
vy = 0 (same tolerance as a converged gait), has the same objective (the one-step problem
counts its step twice), its second step is the mirror image of the first shifted by one
step length, its first stance sole is at y = 0 (the two-domain anchor); and a two-domain
solve started from it converges.
"""

from __future__ import annotations

import numpy as np
import pytest

from gaitopt import _core as C
from gaitopt import solve as S
from gaitopt.robot import load_robot

VX = 0.3
OPTS = {"nodes": 8, "phase": "time"}


@pytest.fixture(scope="module")
def setup():
    spec = load_robot()
    model = C.RobotModel.from_urdf(str(spec.urdf_path), list(spec.joint_names), spec.armature)
    problem = C.GaitProblem(model, S.make_options(C, spec, OPTS))
    one = problem.solve(VX, 0.0, guess=S.guess_for(C, spec, VX, 0.0, OPTS["nodes"], 0.45), standing_q=spec.standing_q)
    assert one.success and not one.two_domain
    return spec, problem, one, problem.two_domain_start(one)


def test_lifted_point_is_a_feasible_two_domain_gait(setup):
    spec, problem, one, lifted = setup
    assert lifted.variant == problem.variant_for(VX, 0.1) == "2d-time"
    assert len(lifted.x) == problem.size(VX, 0.1)[0]
    assert len(lifted.lam_g) == problem.size(VX, 0.1)[1]
    assert lifted.max_violation <= 10 * problem.options.tol, lifted.worst_constraint
    assert lifted.objective == pytest.approx(one.objective, rel=1e-9)


def test_second_step_is_the_mirrored_first(setup):
    spec, problem, one, lifted = setup
    mirror = C.MirrorMap.from_joint_names(list(spec.joint_names))
    d0, d1 = lifted.domains
    step = VX * d0.t[-1]
    # y is mirrored about the plane of the y offset both steps got: d1.y + d0.y is constant
    ysum = d1.q[:, 1] + d0.q[:, 1]
    assert np.ptp(ysum) < 1e-12
    for k in range(len(d0.t)):
        m = np.asarray(mirror.state(d0.q[k]))
        m[0] += step
        m[1] = d1.q[k][1]
        assert np.allclose(d1.q[k], m, atol=1e-12)
        assert np.allclose(d1.v[k], mirror.state(d0.v[k]), atol=1e-12)
        assert np.allclose(d1.u[k], mirror.joints(d0.u[k]), atol=1e-12)
    assert d1.t[-1] == pytest.approx(d0.t[-1])


def test_anchor_first_stance_sole_at_y_zero(setup):
    import pinocchio

    from gaitopt.robot.pinmodel import build_model, frame_id

    spec, problem, one, lifted = setup
    model, data = build_model(spec)[:2]
    q = np.asarray(lifted.domains[0].q[0])
    pinocchio.framesForwardKinematics(model, data, q)
    assert abs(data.oMf[frame_id(model, spec.sole_frames[1])].translation[1]) < 1e-9  # right sole


def test_two_domain_solve_from_the_lifted_point(setup):
    spec, problem, one, lifted = setup
    r = problem.solve(VX, 0.1, warm=lifted)
    assert r.success, (r.status, r.worst_constraint)
    assert r.two_domain and r.variant == "2d-time"


def test_refuses_a_two_domain_result(setup):
    spec, problem, one, lifted = setup
    with pytest.raises(ValueError, match="one-step"):
        problem.two_domain_start(lifted)


def test_one_step_warm_start_of_a_two_domain_command_goes_through_the_lift(setup):
    spec, problem, one, lifted = setup
    r = problem.solve(VX, -0.1, warm=one)  # a one-step result: lifted, then warm-started
    assert r.success and r.two_domain, (r.status, r.worst_constraint)
    direct = problem.solve(VX, -0.1, warm=lifted)
    assert r.iterations == direct.iterations  # the very same start
    assert r.objective == pytest.approx(direct.objective, rel=1e-9)


def test_warm_from_a_gait_file_carries_its_command(setup, tmp_path):
    spec, problem, one, lifted = setup
    from gaitopt.gaits.reader import read_gait
    from gaitopt.gaits.writer import write_gait

    gait = S.result_to_gait(one, spec)
    path = tmp_path / "straight.h5"
    write_gait(path, gait, spec)
    warm, _ = S.warm_from_gait(C, read_gait(path))
    assert warm is not None and warm.vx == pytest.approx(VX) and warm.vy == 0.0
    assert problem.two_domain_start(warm).max_violation <= 10 * problem.options.tol


def test_coarse_to_fine_cold_start_is_the_coarse_solve_then_the_fine_one():
    """A two-domain time-phase cold start with cold_coarse_nodes is exactly: the whole cold start
    on the coarse mesh, then the fine variant from its trajectories; both solves' iterations count."""
    spec = load_robot()
    model = C.RobotModel.from_urdf(str(spec.urdf_path), list(spec.joint_names), spec.armature)

    def problem(nodes, coarse):
        o = S.make_options(C, spec, {"nodes": nodes, "phase": "time"})
        o.cold_coarse_nodes = coarse
        return C.GaitProblem(model, o)

    vx, vy = 0.0, 0.1
    guess = S.guess_for(C, spec, vx, vy, 10, 0.45)
    ours = problem(10, 6).solve(vx, vy, guess=guess, standing_q=spec.standing_q)
    coarse = problem(6, 0).solve(vx, vy, guess=guess, standing_q=spec.standing_q)
    assert coarse.success and coarse.two_domain and len(coarse.domains[0].t) == 6
    traj = [C.DomainGuess(d.t, d.q, d.v, d.a) for d in coarse.domains]
    fine = problem(10, 0).solve(vx, vy, guess=traj, standing_q=spec.standing_q, direct=True)
    assert ours.success and ours.two_domain and len(ours.domains[0].t) == 10
    assert ours.iterations == coarse.iterations + fine.iterations
    assert ours.objective == pytest.approx(fine.objective, rel=1e-12)
    assert ours.max_violation <= 10 * problem(10, 6).options.tol


def test_cold_coarse_nodes_is_validated():
    spec = load_robot()
    o = S.make_options(C, spec, {"nodes": 8})
    o.cold_coarse_nodes = 3
    with pytest.raises(C.ModelError, match="cold_coarse_nodes"):
        o.validate()
