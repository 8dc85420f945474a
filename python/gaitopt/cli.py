"""The ``gaitopt`` command.

Sub-commands (``gaitopt <cmd> --help`` for each):

- ``model [ROBOT]``: joints, limits, masses, total mass, height and CoM height of a robot,
  computed in C++ (Pinocchio) from its URDF.

Bad input (missing path, malformed URDF, a robot without the expected joints, unknown
options) prints one line ``gaitopt: error: ...`` and exits with code 2.
"""

from __future__ import annotations

import argparse
import contextlib
import os
import sys
import tempfile
from collections.abc import Callable, Iterator, Sequence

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


@contextlib.contextmanager
def _native_stderr_to(sink: list[str]) -> Iterator[None]:
    """Redirect file descriptor 2 while C++ runs; append what was written to ``sink``.

    urdfdom (via console_bridge) prints URDF parse errors straight to fd 2, several lines,
    before the C++ core raises its one-line ``ModelError``; this keeps bad input to one line.
    """
    try:
        saved = os.dup(2)
    except OSError:  # fd 2 closed: nothing to redirect
        yield
        return
    with tempfile.TemporaryFile() as tmp:
        with contextlib.suppress(OSError, ValueError):
            sys.stderr.flush()
        os.dup2(tmp.fileno(), 2)
        try:
            yield
        finally:
            os.dup2(saved, 2)
            os.close(saved)
            tmp.seek(0)
            sink.append(tmp.read().decode("utf-8", errors="replace"))


def _with_native_detail(message: str, native: str, limit: int = 200) -> str:
    """``message`` plus the first line the C++ libraries printed (e.g. the XML line)."""
    first = next((ln for ln in native.splitlines() if ln.strip()), "")
    detail = " ".join(first.split()).removeprefix("Error:").strip()
    if len(detail) > limit:
        detail = detail[:limit - 3] + "..."
    return f"{message}: {detail}" if detail else message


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
    native: list[str] = []
    try:
        with _native_stderr_to(native):
            model = core.RobotModel.from_urdf(str(spec.urdf_path), list(spec.joint_names),
                                              spec.armature)
    except core.ModelError as e:
        raise CliError(_with_native_detail(str(e), "".join(native))) from e
    if native and native[0]:  # success: pass on any warnings unchanged
        sys.stderr.write(native[0])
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
