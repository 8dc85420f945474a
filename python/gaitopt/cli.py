"""The ``gaitopt`` command.

Sub-commands (``gaitopt <cmd> --help`` for each):

- ``model [ROBOT]``: joints, limits, masses, total mass, height and CoM height of a robot,
  computed in C++ (Pinocchio) from its URDF.

Bad input (missing path, malformed URDF, a robot without the expected joints, unknown
options) prints one line ``gaitopt: error: ...`` and exits with code 2.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Callable, Sequence

EXIT_USAGE = 2


class CliError(Exception):
    """A user-facing error: printed as one line, exit code 2."""


class _Parser(argparse.ArgumentParser):
    def error(self, message: str):  # argparse prints usage + message; keep it one line
        raise CliError(message)


def _load_core():
    try:
        from gaitopt import _core
    except ImportError as e:  # pragma: no cover - only on a broken install
        raise CliError(f"the compiled core gaitopt._core is not importable ({e}); "
                       "reinstall with `pip install -e .`") from e
    return _core


def load_core_model(robot_dir: str | None):
    """Load a robot directory (params.yaml + URDF) into the C++ core.

    Returns (RobotSpec, gaitopt._core.RobotModel). The C++ side checks that the URDF has
    exactly the joints of params.yaml, in order, and applies the armature.
    """
    from gaitopt.robot import RobotError, load_robot

    core = _load_core()
    try:
        spec = load_robot(robot_dir)
    except RobotError as e:
        raise CliError(str(e)) from e
    try:
        model = core.RobotModel.from_urdf(str(spec.urdf_path), list(spec.joint_names),
                                          spec.armature)
    except core.ModelError as e:
        raise CliError(str(e)) from e
    return spec, model


def cmd_model(args: argparse.Namespace) -> int:
    """Print the robot summary computed by the C++ core."""
    core = _load_core()
    spec, model = load_core_model(args.robot)
    try:
        zero = core.summarize(model, spec.head_top_frame, list(spec.sole_frames))
        stand = core.summarize(model, spec.head_top_frame, list(spec.sole_frames),
                               spec.standing_q)
    except core.ModelError as e:
        raise CliError(str(e)) from e
    out = [f"robot      {spec.name}  ({spec.urdf_path})",
           f"dofs       nq = {model.nq}, nv = {model.nv} (6 floating base: xyz + ZYX Euler),"
           f" {model.nu} actuated joints",
           f"mass       {zero.total_mass:.3f} kg",
           f"height     {zero.height:.4f} m ({spec.head_top_frame} over the soles, zero pose)",
           f"CoM height {zero.com_height:.4f} m zero pose ({zero.com_height / zero.height:.3f}"
           f" of height), {stand.com_height:.4f} m standing pose",
           "",
           f"{'#':>2}  {'joint':<22}{'lower':>8}{'upper':>8}{'vel':>7}{'torque':>8}"
           f"{'armature':>10}{'stand':>8}",
           f"{'':>2}  {'':<22}{'rad':>8}{'rad':>8}{'rad/s':>7}{'N m':>8}{'kg m2':>10}{'rad':>8}"]
    for i, name in enumerate(zero.joint_names):
        out.append(f"{i:>2}  {name:<22}{zero.lower[i]:>8.3f}{zero.upper[i]:>8.3f}"
                   f"{zero.velocity[i]:>7.1f}{zero.effort[i]:>8.1f}{zero.armature[i]:>10.4f}"
                   f"{spec.standing_q[i]:>8.3f}")
    out += ["", f"{'body':<24}{'mass kg':>9}"]
    out += [f"{b.name:<24}{b.mass:>9.3f}" for b in zero.bodies]
    print("\n".join(out))
    return 0


def build_parser() -> argparse.ArgumentParser:
    p = _Parser(prog="gaitopt", description="Full-order HZD gait optimization toolkit.")
    sub = p.add_subparsers(dest="command", required=True, parser_class=_Parser)
    m = sub.add_parser("model", help="print the robot model summary (C++ core)")
    m.add_argument("robot", nargs="?", default=None,
                   help="robot directory with params.yaml and the URDF "
                        "(default: the bundled robots/humanoid23)")
    m.set_defaults(func=cmd_model)
    return p


def main(argv: Sequence[str] | None = None) -> int:
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
        func: Callable[[argparse.Namespace], int] = args.func
        return func(args)
    except CliError as e:
        print(f"gaitopt: error: {e}", file=sys.stderr)
        return EXIT_USAGE
    except BrokenPipeError:  # e.g. `gaitopt model | head`
        sys.stderr.close()
        return 0
    except KeyboardInterrupt:
        print("gaitopt: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
