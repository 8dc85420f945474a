"""The walking test of :mod:`eval.walktest` for any controller spec (model-based ones too).

    python -m eval.controllers.walkcheck [--controller step] [--library FILE] [--duration S]
        [--commands "vx,vy,wz;..."] [--json OUT]

Each command runs once from the standing pose for ``duration`` s (PyBullet, the benchmark's
harness, :func:`eval.experiments.common.run_episode`) and is judged by
:func:`rl.walktest.judge`, the walking test's criterion: no fall and, over the last
``window`` s, mean heading-frame planar velocity within 0.1 m/s of the command and mean yaw
rate within 0.2 rad/s.  Default commands: the walking test's (rl.config.WALK_COMMANDS).
``--speeds`` instead runs forward walks at those speeds (the benchmark's walk sweep).
Exit status 0 when every command passes, 1 otherwise, 2 on bad input.
"""

from __future__ import annotations

import json
import sys
from dataclasses import replace

import numpy as np

from gaitopt.atomic import atomic_write_text
from gaitopt.cliargs import Parser


def walk_check(
    spec: str,
    library: str | None,
    commands,
    duration: float,
    window: float,
    robot_dir: str | None = None,
    verbose: bool = True,
):
    """(WalkTestResult, per-run details) of ``commands`` (R, 3) with the controller ``spec``
    (:func:`eval.walktest.controller_walk_test` with these commands, duration and window)."""
    from eval.walktest import controller_walk_test
    from rl.walktest import WalkTestConfig

    cfg = replace(
        WalkTestConfig(),
        commands=tuple(tuple(float(x) for x in c) for c in commands),
        duration_s=float(duration),
        window_s=float(window),
        envs_per_command=1,
    )

    def show(d):
        if verbose:
            state = f"FELL at {d['fall_time']:.2f} s ({d['fall_reason']})" if d["fell"] else "no fall"
            print(
                f"  {d['command']}: {state}, mean v {np.round(d['mean_velocity'], 3).tolist()}, "
                f"{d['wall_s']:.0f} s wall",
                flush=True,
            )

    return controller_walk_test(spec, robot_dir, library, cfg, on_command=show)


def main(argv=None) -> int:
    p = Parser(prog="python -m eval.controllers.walkcheck", description=__doc__.splitlines()[0])
    p.add_argument("--controller", default="step", help="controller spec (step, qp, stand, policy:DIR)")
    p.add_argument("--library", default=None, help="gait library (default: the robot's bundled one)")
    p.add_argument("--robot", default=None, help="robot directory (default robots/humanoid23)")
    p.add_argument("--duration", type=float, default=20.0, help="seconds per command (walking test: 20)")
    p.add_argument("--window", type=float, default=None, help="judged window [s] (default: duration * 0.75)")
    p.add_argument("--commands", default=None, help='"vx,vy,wz;vx,vy,wz;..." (default: the walking test\'s)')
    p.add_argument("--speeds", default=None, help='forward speeds instead, e.g. "0.25,0.5,0.75,1.0"')
    p.add_argument("--json", default=None, help="write the result as JSON here")
    a = p.parse_args(argv)
    from eval import EvalError
    from gaitopt.gaits.library import bundled_library
    from gaitopt.robot.spec import default_robot_dir
    from rl.config import WALK_COMMANDS

    try:
        if a.speeds:
            cmds = [(float(v), 0.0, 0.0) for v in a.speeds.split(",")]
        elif a.commands:
            cmds = [tuple(float(x) for x in c.split(",")) for c in a.commands.split(";")]
        else:
            cmds = list(WALK_COMMANDS)
        if any(len(c) != 3 for c in cmds):
            raise ValueError("each command needs 3 numbers")
    except ValueError as exc:
        print(f"python -m eval.controllers.walkcheck: error: {exc}", file=sys.stderr)
        return 2
    library = a.library or bundled_library(a.robot or default_robot_dir())
    window = a.window if a.window is not None else 0.75 * a.duration
    try:
        res, details = walk_check(a.controller, library, cmds, a.duration, window, a.robot)
    except EvalError as exc:
        print(f"python -m eval.controllers.walkcheck: error: {str(exc).splitlines()[0]}", file=sys.stderr)
        return 2
    print(res.table())
    if a.json:
        atomic_write_text(
            a.json,
            json.dumps(
                {
                    **res.as_dict(),
                    "controller": a.controller,
                    "duration_s": a.duration,
                    "window_s": window,
                    "runs": details,
                },
                indent=1,
            ),
        )
    return 0 if res.walks else 1


if __name__ == "__main__":
    sys.exit(main())
