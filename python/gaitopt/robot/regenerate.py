"""``python -m gaitopt.robot.regenerate DIR [--check]``: the generated models of a robot.yaml folder.

An imported robot's reduced URDF and its MJCF (:mod:`gaitopt.robot.importer`) live in the
robot cache; :func:`gaitopt.robot.load_robot` regenerates them when they are missing or
changed.  This command (re)writes them and prints their paths, or with ``--check`` exits 1
naming those that differ from a fresh generation (exit 2 on bad input, one line).
"""

from __future__ import annotations

import sys
from pathlib import Path
from typing import Sequence

from gaitopt.cliargs import Parser
from gaitopt.robot.describe import DESCRIPTION_FILE
from gaitopt.robot.errors import RobotError
from gaitopt.robot.importer import check, write_generated

__all__ = ["main"]

PROG = "python -m gaitopt.robot.regenerate"


def main(argv: Sequence[str] | None = None) -> int:
    p = Parser(
        prog=PROG, description="generate (or --check) the URDF and MJCF of a robot.yaml folder in the robot cache"
    )
    p.add_argument("robot_dir", help="robot folder with a robot.yaml")
    p.add_argument("--check", action="store_true", help="exit 1 if a generated file is missing or stale")
    a = p.parse_args(argv)
    try:
        if not (Path(a.robot_dir) / DESCRIPTION_FILE).is_file():
            raise RobotError(f"no {DESCRIPTION_FILE} in {a.robot_dir}")
        if a.check:
            stale = check(a.robot_dir)
            for f in stale:
                print(f"{PROG}: stale or missing: {f}", file=sys.stderr)
            return 1 if stale else 0
        for path in write_generated(a.robot_dir):
            print(path)
        return 0
    except RobotError as e:
        print(f"{PROG}: error: {e}", file=sys.stderr)
        return 2


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
