"""The walking test of ``rl.walktest`` in PyBullet, on an exported policy.

    python -m eval.walktest --policy runs/gait3/policy [--library FILE] [--robot DIR] [--json OUT]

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


def pybullet_walk_test(policy_dir: str, robot_dir: str | None = None, library: str | None = None,
                       cfg: WalkTestConfig = WalkTestConfig(), backend: str = "weights") -> WalkTestResult:
    """Run the walking test in PyBullet (one run per command) and judge it."""
    from eval.experiments.common import get_controller, get_sim, run_episode

    cfg = replace(cfg, envs_per_command=1)
    sim = get_sim(robot_dir)
    # reloaded: a training run exports each candidate to the same directory
    ctrl = get_controller(f"policy:{policy_dir}", robot_dir, library, backend, reload=True)
    commands = run_commands(cfg)
    fell = np.zeros(len(commands), dtype=bool)
    mean_vel = np.zeros((len(commands), 3))
    for i, c in enumerate(commands):
        log = run_episode(sim, ctrl, lambda t, c=c: c, cfg.duration_s, stop_on_fall=True)
        fell[i] = bool(np.isfinite(log["fall_time"]))
        window = log["t"] >= cfg.duration_s - cfg.window_s - 1e-9
        if window.any() and not fell[i]:
            mean_vel[i, :2] = np.mean(log["v_heading"][window], axis=0)
            mean_vel[i, 2] = np.mean(log["yaw_rate"][window])
    return judge(cfg, commands, fell, mean_vel)


def main(argv=None) -> int:
    p = Parser(prog="python -m eval.walktest", description=__doc__.splitlines()[0])
    p.add_argument("--policy", required=True, help="exported policy directory (policy.json, actor.pt, ...) or a "
                   "training run's directory (its policy/)")
    p.add_argument("--library", default=None, help="gait library for the gait frequency (default: policy.json's)")
    p.add_argument("--robot", default=None, help="robot directory (default robots/humanoid23)")
    p.add_argument("--json", default=None, help="write the result as JSON here")
    a = p.parse_args(argv)
    from eval import EvalError
    from rl.policy import policy_dir_of

    a.policy = policy_dir_of(a.policy)
    if not os.path.isdir(a.policy):
        print(f"python -m eval.walktest: error: --policy {a.policy!r}: no such directory", file=sys.stderr)
        return 2
    from gaitopt.atomic import OutputPathError, atomic_write_text, check_output_path
    from rl.policy import PolicyError, read_policy_json, verify_files

    try:  # the output path, policy.json and every file it lists, before PyBullet starts (its banner, its time)
        if a.json:
            check_output_path(a.json, "--json")
        verify_files(a.policy, read_policy_json(a.policy))
        res = pybullet_walk_test(a.policy, a.robot, a.library)
    except (EvalError, PolicyError, OutputPathError) as exc:
        print(f"python -m eval.walktest: error: {str(exc).splitlines()[0]}", file=sys.stderr)
        return 2
    print(res.table())
    if a.json:
        atomic_write_text(a.json, json.dumps(res.as_dict(), indent=1))
    return 0 if res.walks else 1


if __name__ == "__main__":
    sys.exit(main())
