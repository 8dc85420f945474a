"""The whole-body QP baseline on a synthetic library: it stands, then steps in place without falling."""

import numpy as np


def test_qp_steps_in_place(robot, sim, tmp_path):
    from eval.controllers.qp import QPController
    from eval.experiments.common import run_episode
    from gaitopt.gaits.synthetic import write_synthetic_library

    lib = str(tmp_path / "syn.h5")
    write_synthetic_library(
        lib,
        robot.joint_names,
        robot.standing_q,
        robot_name=robot.name,
        robot_hash=robot.model_hash,
        base_height=float(robot.standing_base_height),
        grid_vx=(-0.5, 0.0, 0.5),
        grid_vy=(-0.4, 0.0, 0.4),
        num_samples=32,
    )
    ctrl = QPController(robot, lib)
    log = run_episode(sim, ctrl, lambda t: np.zeros(3), 1.5)
    assert not np.isfinite(log["fall_time"])
    assert ctrl.fail_count <= 3
    assert np.nanmax(log["phase"]) > 0.5  # the contact schedule advanced past one step
