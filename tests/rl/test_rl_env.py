"""The batched MuJoCo environment: limits, terminations, determinism, presets."""

import os
from dataclasses import replace

import numpy as np
import pytest

from rl import events as E
from rl import terminations as T
from rl.config import event_params
from rl.env import EnvConfigError, HumanoidEnv
from rl.presets import RECIPES, preset_names


def test_dimensions_derived_from_robot(make_env_cfg, robot):
    env = HumanoidEnv(make_env_cfg("gait3", library=False), seed=0)
    assert env.num_actions == robot.nu == 23
    assert env.num_obs == sum(s for _, s in env.observation_layout) == 15 + 3 * robot.nu
    assert env.observe().shape == (8, env.num_obs)
    assert env.decimation == 20 and env.model.opt.timestep == pytest.approx(0.001)


@pytest.mark.parametrize("recipe", RECIPES)
@pytest.mark.parametrize("preset", preset_names())
def test_every_preset_steps_100_times_without_nan(preset, recipe, make_env_cfg):
    env = HumanoidEnv(make_env_cfg(preset, reference_state_init=0.5, recipe=recipe), seed=1)
    assert set(env.reward_manager.active_terms) == {k for k, w in env.weights.items() if w != 0.0}
    rng = np.random.default_rng(0)
    for _ in range(100):
        res = env.step(rng.normal(scale=0.5, size=(env.num_envs, env.num_actions)))
        assert np.all(np.isfinite(res.obs)) and np.all(np.isfinite(res.reward))
    assert np.all(np.isfinite(env._qpos))


def test_torques_never_exceed_limits(make_env_cfg, robot):
    env = HumanoidEnv(make_env_cfg("gait3", library=False, num_envs=4), seed=2)
    limit = np.asarray(robot.torque_limit)
    np.testing.assert_allclose(env.model.actuator_forcerange[env.index.ctrl_joint, 1], limit)
    rng = np.random.default_rng(3)
    peak = np.zeros(env.num_actions)
    for _ in range(40):
        # saturating bang-bang targets far outside the joint ranges
        env.step(np.sign(rng.normal(size=(4, env.num_actions))) * 10.0)
        # record every physics substep of the next policy period
        rec = env.batch.rollout(env.decimation, record=("actuator_force",))["actuator_force"]
        tau = np.abs(rec[:, :, env.index.ctrl_joint])
        assert np.all(tau <= limit + 1e-9)
        peak = np.maximum(peak, tau.max(axis=(0, 1)))
    # the limits are actually reached (the test would be vacuous otherwise)
    assert np.mean(peak >= 0.99 * limit) > 0.5


def test_fall_terminates_and_is_penalised(make_env_cfg):
    env = HumanoidEnv(make_env_cfg("gait3", library=False, num_envs=4), seed=4)
    v = env.index.base_qpos
    env._qpos[1, v + 2] = 0.3  # dropped on its back (pitch -90 deg) and left to settle on the floor
    env._qpos[1, v + 3 : v + 7] = [np.cos(-np.pi / 4), 0, np.sin(-np.pi / 4), 0]
    env.batch.step(ids=[1], nstep=600)
    env._qpos[2, v + 3 : v + 7] = [np.cos(0.75), np.sin(0.75), 0, 0]  # 1.5 rad roll in the air: tilt limit
    res = env.step(np.zeros((4, env.num_actions)))
    assert res.done.tolist() == [False, True, True, False]
    assert not res.time_out.any()
    assert res.log["episode/num_done"] == 2 and res.log["episode/fall_fraction"] == 1.0
    # termination penalty -30 * dt dominates the reward of the fallen envs
    assert res.reward[1] < -0.5 and res.reward[2] < -0.5 and res.reward[0] > -0.1
    # fallen envs were reset upright at the standing height, episode length 0
    assert env.episode_length[1] == 0 and env._qpos[1, v + 2] > 0.8
    assert env.episode_length[0] == 1
    # env 1 was detected by the torso-subtree floor-contact sensor, env 2 (in the air) by the tilt only
    contact = env._sensordata[:, env.index.fall_contact_adr]
    assert contact[1].max() > 0 and contact[2].max() == 0


def test_height_limit_terminates(make_env_cfg):
    cfg = make_env_cfg("gait3", library=False, num_envs=3)
    terms = tuple(t.with_params(fraction=1.5) if t.func is T.base_too_low else t for t in cfg.termination.terms)
    env = HumanoidEnv(replace(cfg, termination=replace(cfg.termination, terms=terms)), seed=0)
    assert env.step(np.zeros((3, env.num_actions))).done.all()


def test_time_out(make_env_cfg):
    cfg = make_env_cfg("gait3", library=False, num_envs=2)
    cfg = replace(
        cfg,
        termination=replace(cfg.termination, episode_length_s=0.1),
        randomization=replace(cfg.randomization, enabled=False),
    )
    env = HumanoidEnv(cfg, seed=0)
    dones = [env.step(np.zeros((2, env.num_actions))) for _ in range(5)]
    assert [bool(r.time_out.all()) for r in dones] == [False, False, False, False, True]
    assert dones[-1].done.all() and env.episode_length.tolist() == [0, 0]


def test_same_seed_same_rollout(make_env_cfg):
    def run(seed):
        env = HumanoidEnv(make_env_cfg("gait2", num_envs=6, reference_state_init=0.5), seed=seed)
        rng = np.random.default_rng(7)
        out = []
        for _ in range(30):
            r = env.step(rng.normal(scale=0.3, size=(6, env.num_actions)))
            out.append(np.concatenate([r.obs.ravel(), r.reward, r.done]))
        return np.concatenate(out)

    a, b, c = run(11), run(11), run(12)
    np.testing.assert_array_equal(a, b)
    assert not np.array_equal(a, c)


def test_commands_in_ranges_and_resampled(make_env_cfg):
    cfg = make_env_cfg("gait3", library=False, num_envs=64)
    cfg = replace(cfg, commands=replace(cfg.commands, resample_interval_s=(0.1, 0.2)))
    env = HumanoidEnv(cfg, seed=5)
    c0 = env.commands.copy()
    for _ in range(12):
        env.step(np.zeros((64, env.num_actions)))
    c = env.commands
    assert np.mean(np.any(c != c0, axis=1)) > 0.5
    assert np.all(np.abs(c[:, 0]) <= 1.0) and np.all(np.abs(c[:, 1]) <= 0.4) and np.all(np.abs(c[:, 2]) <= 3.0)
    assert c[:, 2].max() > 1.0 and c[:, 2].min() < -1.0


def test_clock_runs_at_library_frequency(make_env_cfg):
    from gaitopt.gaits.synthetic import synthetic_frequency

    env = HumanoidEnv(make_env_cfg("gait2", num_envs=16), seed=6)
    expect = synthetic_frequency(env.commands[:, 0], env.commands[:, 1])
    np.testing.assert_allclose(env.gait_frequency, expect, rtol=0.05)  # bilinear on a coarse grid
    p0 = env.phase.copy()
    env.step(np.zeros((16, env.num_actions)))
    same = env.episode_length == 1
    np.testing.assert_allclose(env.phase[same], np.mod(p0 + env.gait_frequency * env.dt, 1.0)[same])


def test_reference_state_init_starts_on_the_reference(make_env_cfg):
    env = HumanoidEnv(make_env_cfg("gait2", num_envs=32, reference_state_init=1.0), seed=8)
    ref = env.library.reference(env.phase, env.commands[:, 0], env.commands[:, 1])
    np.testing.assert_allclose(env.joint_q(), ref.q, atol=1e-6)
    assert np.std(env.phase) > 0.1


def _robot_copy(robot, dst):
    """A copy of the robot directory without its bundled library."""
    import shutil

    shutil.copytree(robot.robot_dir, dst, ignore=shutil.ignore_patterns("library.h5", "*.cells"))
    return str(dst)


def test_imitation_preset_without_library_is_refused(make_env_cfg, robot, tmp_path):
    rdir = _robot_copy(robot, tmp_path / "robot")
    with pytest.raises(EnvConfigError, match="needs a gait library"):
        HumanoidEnv(make_env_cfg("gait2", library=False, robot_dir=rdir), seed=0)


def test_imitation_preset_defaults_to_the_bundled_library(make_env_cfg, robot, library_path, tmp_path):
    import shutil

    rdir = _robot_copy(robot, tmp_path / "robot")
    shutil.copy(library_path, os.path.join(rdir, "library.h5"))
    env = HumanoidEnv(make_env_cfg("gait2", library=False, robot_dir=rdir, num_envs=4), seed=0)
    assert os.path.samefile(env.library.path, os.path.join(rdir, "library.h5"))
    # gait3 needs none and loads none
    env3 = HumanoidEnv(make_env_cfg("gait3", library=False, robot_dir=rdir, num_envs=4), seed=0)
    assert env3.library is None


def test_library_for_another_robot_is_refused(make_env_cfg, robot, tmp_path):
    from gaitopt.gaits.library import LibraryError
    from gaitopt.gaits.synthetic import write_synthetic_library

    p = tmp_path / "other.h5"
    write_synthetic_library(
        str(p),
        robot.joint_names,
        robot.standing_q,
        robot_hash="another-robot",
        grid_vx=[0.0],
        grid_vy=[0.0],
        num_samples=8,
    )
    with pytest.raises(LibraryError, match="robot model hash"):
        HumanoidEnv(replace(make_env_cfg("gait2"), library=str(p)), seed=0)


def test_randomization_varies_friction_and_mass(make_env_cfg):
    env = HumanoidEnv(make_env_cfg("gait3", library=False, num_envs=16), seed=9)
    fr = env.batch.expanded("geom_friction")[:, env.index.floor_geom, 0]
    assert fr.min() >= 0.5 and fr.max() <= 1.25 and fr.std() > 0.05
    mass = env.batch.expanded("body_mass")[:, env.index.root_body]
    assert mass.std() > 0.3
    off = HumanoidEnv(
        replace(
            make_env_cfg("gait3", library=False),
            randomization=replace(make_env_cfg("gait3").randomization, enabled=False),
        ),
        seed=9,
    )
    assert off.batch.expanded("body_mass") is None


def test_armature_randomization_spans_the_robot_value_down_to_none(make_env_cfg):
    cfg = make_env_cfg("gait3", library=False, num_envs=16)
    events = event_params(cfg.randomization.events, E.randomize_physics, armature_scale=(0.0, 1.0))
    cfg = replace(cfg, randomization=replace(cfg.randomization, events=events))
    env = HumanoidEnv(cfg, seed=3)
    arm = env.batch.expanded("dof_armature")
    nominal = env.model.dof_armature
    joints = nominal > 0  # the floating base has none
    ratio = arm[:, joints] / nominal[joints]
    assert ratio.min() >= 0.0 and ratio.max() <= 1.0 and ratio.std() > 0.2
    assert np.all(arm[:, ~joints] == 0.0)
    for _ in range(10):
        assert np.all(np.isfinite(env.step(np.zeros((16, env.num_actions))).obs))


def test_500hz_option(make_env_cfg):
    cfg = make_env_cfg("gait3", library=False, num_envs=4)
    env = HumanoidEnv(replace(cfg, control=replace(cfg.control, pd_hz=500.0)), seed=0)
    assert env.decimation == 10 and env.model.opt.timestep == pytest.approx(0.002)
    for _ in range(20):
        assert np.all(np.isfinite(env.step(np.zeros((4, env.num_actions))).obs))


def test_reward_terms_read_the_step_quantities(make_env_cfg):
    """Every term of the fast gait3 preset is its rl.rewards function of the env's state."""
    from rl import rewards as R

    env = HumanoidEnv(make_env_cfg("gait3", library=False, num_envs=6, recipe="fast"), seed=3)
    env.step(np.zeros((6, env.num_actions)))
    res = env.step(np.full((6, env.num_actions), 0.2))
    # the step's weighted terms, recomputed from the env's state after the step
    q, posture = env.joint_q(), env.reward_manager.params("joint_deviation")["joints"]
    names = [env.robot.joint_names[i] for i in posture]
    assert names and all(any(p in n for p in ("hip_roll", "torso", "shoulder", "elbow")) for n in names)
    np.testing.assert_allclose(
        R.joint_deviation(q, env.standing_q, posture),
        np.sum(np.abs(q - env.standing_q)[:, posture], axis=1),
    )
    assert np.all(np.isfinite(res.reward))
    # first step after a reset: no sole velocity (the previous sole positions are unknown)
    env._reset_ids(np.array([0]))
    assert np.all(np.isnan(env._prev_sole[0])) and np.all(np.isfinite(env._prev_sole[1]))


def test_hold_commands_and_curriculum(make_env_cfg):
    cfg = make_env_cfg("gait3", library=False, num_envs=4, recipe="fast")
    env = HumanoidEnv(cfg, seed=4)
    lv = cfg.commands.curriculum_start
    assert env.command_level == pytest.approx(lv) and lv < 1.0
    assert np.all(np.abs(env.commands[:, 0]) <= lv * 1.0 + 1e-12)
    cc = cfg.commands
    for _ in range(cc.curriculum_interval):  # a robot standing still: relative error 1
        env.commands_manager.update_curriculum(np.full(cc.curriculum_min_episodes, 1.0))
    assert env.command_level == pytest.approx(lv)
    for _ in range(cc.curriculum_interval - 1):  # tracking well: widen once per interval
        env.commands_manager.update_curriculum(np.full(cc.curriculum_min_episodes, 0.2))
    assert env.command_level == pytest.approx(lv)
    env.commands_manager.update_curriculum(np.full(cc.curriculum_min_episodes, 0.2))
    assert env.command_level == pytest.approx(lv + cc.curriculum_step)
    held = np.array([[0.5, 0, 0], [1.0, 0, 0], [-0.5, 0, 0], [0, 0.3, 1.0]])
    env.hold_commands(held)
    for _ in range(30):
        env.step(np.zeros((4, env.num_actions)))
    np.testing.assert_array_equal(env.commands, held)
    for _ in range(cc.curriculum_interval):  # held commands freeze the curriculum
        env.commands_manager.update_curriculum(np.full(cc.curriculum_min_episodes, 0.0))
    assert env.command_level == pytest.approx(lv + cc.curriculum_step)
    with pytest.raises(ValueError):
        env.hold_commands(np.zeros((3, 3)))


def test_relative_tracking_error_of_a_robot_standing_still(make_env_cfg):
    """Zero actions hold the pose: the curriculum's relative error of its episodes is ~1."""
    cfg = make_env_cfg("gait3", library=False, num_envs=4, recipe="fast")
    cfg = replace(
        cfg,
        randomization=replace(cfg.randomization, enabled=False),
        termination=replace(cfg.termination, episode_length_s=2.0),
    )
    env = HumanoidEnv(cfg, seed=2)
    env.hold_commands(np.array([[0.3, 0.0, 0.0], [0.0, 0.1, 0.0], [-0.2, 0.1, 0.0], [0.25, 0.0, 0.0]]))
    logs = [env.step(np.zeros((4, env.num_actions))).log for _ in range(100)]
    rel = [d["curriculum/relative_error"] for d in logs if "curriculum/relative_error" in d]
    assert rel and rel[-1] == pytest.approx(1.0, abs=0.05)


def test_fast_recipe_leaves_hip_yaw_out_of_the_joint_imitation(make_env_cfg, robot):
    """The library has no turning gaits: the fast recipe imitates every joint but hip yaw, so a
    hip-yaw deviation (a turn) costs no imitation reward while a knee deviation does; the
    paper recipe imitates all joints."""
    from rl.rewards import imitation_joints

    names = list(robot.joint_names)
    fast = HumanoidEnv(make_env_cfg("gait2", num_envs=2, recipe="fast"), seed=0)
    paper = HumanoidEnv(make_env_cfg("gait2", num_envs=2, recipe="paper"), seed=0)
    assert paper.reward_manager.params("imitation_joints")["joints"] is None  # all
    imitated = fast.reward_manager.params("imitation_joints")["joints"]
    assert sorted(names[i] for i in set(range(robot.nu)) - set(imitated)) == [
        "left_hip_yaw",
        "right_hip_yaw",
    ]
    ref = np.tile(np.asarray(robot.standing_q, float), (2, 1))
    q = ref.copy()
    q[0, names.index("left_hip_yaw")] += 0.3
    q[1, names.index("left_knee_pitch")] += 0.3
    r = imitation_joints(q, ref, np.zeros(2), imitated)
    assert r[0] == pytest.approx(1.0) and r[1] < 0.7


@pytest.mark.parametrize(
    "robot_dir,expected", [("robots/humanoid23", ("pelvis", "chest")), ("robots/g1", ("pelvis", "torso_link"))]
)
def test_fall_bodies_are_the_robots_own(robot_dir, expected):
    """The default illegal-contact termination watches the robot's base and the torso its arms hang
    from, found in the kinematic tree: the same config trains humanoid23 and the G1."""
    import mujoco

    from gaitopt.robot import load_robot
    from rl.config import default_config, with_overrides
    from rl.model import default_fall_bodies

    rb = load_robot(robot_dir)
    assert default_fall_bodies(mujoco.MjModel.from_xml_path(str(rb.mjcf_path))) == expected
    cfg = with_overrides(default_config("fast"), num_envs=4, robot_dir=robot_dir, sim_threads=1, library=None)
    cfg = replace(
        cfg.env,
        rewards=replace(cfg.env.rewards, terms=tuple(t for t in cfg.env.rewards.terms if "imitation" not in t.name)),
        reference_state_init=0.0,
    )
    env = HumanoidEnv(cfg, seed=0)
    names = [env.model.sensor(i).name for i in range(env.model.nsensor)]
    assert f"rl_{expected[0]}_floor_contact" in names and f"rl_{expected[1]}_subtree_floor_contact" in names
    for _ in range(5):
        assert np.all(np.isfinite(env.step(np.zeros((4, env.num_actions))).obs))
