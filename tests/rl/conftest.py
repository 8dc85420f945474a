"""Fixtures of the RL tests: the robot, a synthetic gait library for it, small env configs."""

from dataclasses import replace

import pytest

from rl.config import apply_preset, default_config, with_overrides


@pytest.fixture(scope="package")
def robot():
    from gaitopt.robot import load_robot

    return load_robot()


@pytest.fixture(scope="package")
def library_path(robot, tmp_path_factory):
    """A synthetic (analytic, labelled synthetic) library for the current robot model."""
    from gaitopt.gaits.synthetic import write_synthetic_library

    path = tmp_path_factory.mktemp("library") / "synthetic.h5"
    write_synthetic_library(
        str(path),
        robot.joint_names,
        robot.standing_q,
        robot_name=robot.name,
        robot_hash=robot.model_hash,
        base_height=float(robot.standing_base_height),
        grid_vx=(-1.0, 0.0, 1.0),
        grid_vy=(-0.4, 0.0, 0.4),
        num_samples=32,
    )
    return str(path)


@pytest.fixture()
def make_env_cfg(library_path):
    """make_env_cfg(preset, num_envs=8, recipe="paper", **env_overrides) -> EnvConfig (library set unless gait3)."""

    def make(preset="gait2", num_envs=8, library=True, recipe="paper", **kw):
        cfg = apply_preset(default_config(recipe), preset).env
        return replace(cfg, num_envs=num_envs, library=library_path if library else None, sim_threads=1, **kw)

    return make


def tiny(preset, out, library, iterations=2, seed=0, **kw):
    """A TrainConfig for a tiny run: 8 envs, `iterations` PPO iterations, a checkpoint every iteration."""
    cfg = apply_preset(default_config(), preset)
    cfg = with_overrides(
        cfg,
        num_envs=8,
        iterations=iterations,
        out=str(out),
        seed=seed,
        library=library,
        sim_threads=1,
        save_interval=1,
        **kw,
    )
    return cfg


@pytest.fixture(scope="package")
def tiny_run(library_path, tmp_path_factory):
    out = tmp_path_factory.mktemp("run") / "gait2"
    from rl.train import train

    summary = train(tiny("gait2", out, library_path, auto_balance=True), progress=False)
    return out, summary


@pytest.fixture()
def tiny_cfg():
    """The `tiny(preset, out, library, iterations=2, seed=0, **overrides)` TrainConfig factory."""
    return tiny
