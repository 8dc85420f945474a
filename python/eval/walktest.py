"""The walking test of ``rl.walktest`` in PyBullet, on an exported policy or a model-based controller.

    python -m eval.walktest --policy runs/gait3/policy [--library FILE] [--robot DIR] [--json OUT]
    python -m eval.walktest --controller step [--library FILE]

Each command of the test runs once (PyBullet is deterministic) from the standing
pose for ``duration_s``; the criterion is :func:`rl.walktest.judge`, the same
code as in MuJoCo: no fall, and over the last ``window_s`` the mean planar
velocity in the heading frame within ``lin_tol`` of the command and the mean
world yaw rate within ``yaw_tol``.  Exit status 0 when the policy walks, 1 when
it does not, 2 on bad input.
"""

from __future__ import annotations

import json
import os
import sys
from dataclasses import replace

import numpy as np

from gaitopt.cliargs import Parser
from rl.walktest import WalkTestConfig, WalkTestResult, judge, run_commands


def controller_walk_test(
    spec: str,
    robot_dir: str | None = None,
    library: str | None = None,
    cfg: WalkTestConfig = WalkTestConfig(),
    backend: str = "weights",
    reload: bool = False,
    on_command=None,
) -> tuple[WalkTestResult, list[dict]]:
    """Run the walking test in PyBullet (one run per command) with the controller ``spec``
    (``policy:DIR``, ``step``, ``qp``, ``stand``; :func:`eval.controllers.make_controller`) and
    judge it; also one dict per command (command, fell, fall time and reason, mean velocity,
    wall seconds), each passed to ``on_command`` as it finishes."""
    import time

    from eval.experiments.common import get_controller, get_sim, run_episode

    cfg = replace(cfg, envs_per_command=1)
    sim = get_sim(robot_dir)
    ctrl = get_controller(spec, robot_dir, library, backend, reload=reload)
    commands = run_commands(cfg)
    fell = np.zeros(len(commands), dtype=bool)
    mean_vel = np.zeros((len(commands), 3))
    details = []
    for i, c in enumerate(commands):
        t0 = time.perf_counter()
        log = run_episode(sim, ctrl, lambda t, c=c: c, cfg.duration_s, stop_on_fall=True)
        fell[i] = bool(np.isfinite(log["fall_time"]))
        window = log["t"] >= cfg.duration_s - cfg.window_s - 1e-9
        if window.any() and not fell[i]:
            mean_vel[i, :2] = np.mean(log["v_heading"][window], axis=0)
            mean_vel[i, 2] = np.mean(log["yaw_rate"][window])
        d = {
            "command": np.asarray(c, float).tolist(),
            "fell": bool(fell[i]),
            "fall_time": float(log["fall_time"]),
            "fall_reason": log.get("fall_reason", ""),
            "mean_velocity": mean_vel[i].tolist(),
            "wall_s": time.perf_counter() - t0,
        }
        details.append(d)
        if on_command is not None:
            on_command(d)
    return judge(cfg, commands, fell, mean_vel), details


def pybullet_walk_test(
    policy_dir: str,
    robot_dir: str | None = None,
    library: str | None = None,
    cfg: WalkTestConfig = WalkTestConfig(),
    backend: str = "weights",
) -> WalkTestResult:
    """Run the walking test in PyBullet on an exported policy and judge it."""
    # reloaded: a training run exports each candidate to the same directory
    return controller_walk_test(f"policy:{policy_dir}", robot_dir, library, cfg, backend, reload=True)[0]


def main(argv=None) -> int:
    p = Parser(prog="python -m eval.walktest", description=__doc__.splitlines()[0])
    who = p.add_mutually_exclusive_group(required=True)
    who.add_argument(
        "--policy",
        help="exported policy directory (policy.json, actor.pt, ...) or a training run's directory (its policy/)",
    )
    who.add_argument(
        "--controller",
        choices=["step", "qp", "stand"],
        help="a model-based controller instead (eval.controllers; it tracks --library)",
    )
    p.add_argument(
        "--library",
        default=None,
        help="gait library (default: policy.json's; for --controller the robot's bundled one)",
    )
    p.add_argument("--robot", default=None, help="robot directory (default robots/humanoid23)")
    p.add_argument("--json", default=None, help="write the result as JSON here")
    a = p.parse_args(argv)
    from eval import EvalError
    from gaitopt.atomic import OutputPathError, atomic_write_text, check_output_path
    from rl.policy import PolicyError, read_policy_json, verify_files
    from rl.rundir import policy_dir_of

    if a.policy is not None:
        a.policy = policy_dir_of(a.policy)
        if not os.path.isdir(a.policy):
            print(f"python -m eval.walktest: error: --policy {a.policy!r}: no such directory", file=sys.stderr)
            return 2
    try:  # the output path, policy.json and every file it lists, before PyBullet starts (its banner, its time)
        if a.json:
            check_output_path(a.json, "--json")
        if a.policy is not None:
            verify_files(a.policy, read_policy_json(a.policy))
            res = pybullet_walk_test(a.policy, a.robot, a.library)
        else:
            from gaitopt.gaits.library import bundled_library
            from gaitopt.robot.spec import default_robot_dir

            library = a.library or bundled_library(a.robot or default_robot_dir())
            res = controller_walk_test(a.controller, a.robot, library)[0]
    except (EvalError, PolicyError, OutputPathError) as exc:
        print(f"python -m eval.walktest: error: {str(exc).splitlines()[0]}", file=sys.stderr)
        return 2
    print(res.table())
    if a.json:
        atomic_write_text(a.json, json.dumps(res.as_dict(), indent=1))
    return 0 if res.walks else 1


if __name__ == "__main__":
    sys.exit(main())
