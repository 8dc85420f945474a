"""The ``gaitopt`` command.

Sub-commands (``gaitopt <cmd> --help`` for each; every one takes ``--robot DIR``, default the
bundled ``robots/humanoid23``, and writes its file with ``-o/--out``):

- ``model [--robot DIR]``: joints, limits, masses, total mass, height and CoM height of a robot,
  computed in C++ (Pinocchio) from its URDF.
- ``solve --vx VX --vy VY [-o gait.h5] ...``: one periodic HZD walking gait (C++, Ipopt),
  summarised, verified and written to HDF5 (docs/gait-format.md). Exit 1 if no gait.
- ``verify GAIT.h5``: re-check a gait with numeric Pinocchio (exit 1 on a violation).
- ``library [-o library.h5] [--vx A:B:S] [--vy A:B:S] [--jobs N] ...``: solve a grid of commands
  into a gait library (continuation, parallel, resumable; :mod:`gaitopt.libbuild`). Exit 1 if
  some cells failed (the library is still written, with those cells marked failed).
- ``inspect LIBRARY.h5 [--plot DIR] [--video FILE] [--html DIR]``: table, plots, animation
  of a library (:mod:`gaitopt.inspect_lib`).
- ``kernels [--robot DIR] [options]``: compile the derivative kernels of every NLP variant of a
  robot and options into the kernel cache (the bundled robot's default ones ship with the
  package; :mod:`gaitopt.kernels`).

Bad input (missing path, malformed URDF, a robot without the expected joints, unknown
options) prints one line ``gaitopt <cmd>: error: ...`` (``gaitopt: error: ...`` before a
sub-command is known) and exits with code 2.  Old spellings still work: ``gaitopt model ROBOT``
(the robot as a positional) and ``--output`` for ``-o/--out``.
"""

from __future__ import annotations

import argparse
import contextlib
import os
import re
import sys
import tempfile
import time
from collections.abc import Callable, Iterator, Sequence

import h5py

from gaitopt import _core, inspect_lib, verify
from gaitopt import kernels as K
from gaitopt import libbuild as L
from gaitopt import solve as S
from gaitopt.atomic import OutputPathError, check_output_dir, check_output_path
from gaitopt.cliargs import Parser, add_jobs, add_out
from gaitopt.gaits.content import check_content
from gaitopt.gaits.metrics import gait_metrics
from gaitopt.gaits.naturalness import gait_naturalness, naturalness_attrs, robot_targets, summary_line
from gaitopt.gaits.reader import read_gait
from gaitopt.gaits.schema import GaitFileError, LibraryError
from gaitopt.gaits.writer import write_gait
from gaitopt.integrity import IntegrityError
from gaitopt.robot.errors import RobotError
from gaitopt.robot.resolve import robot_for_file
from gaitopt.robot.spec import load_robot

EXIT_USAGE = 2
#: The sub-commands (their names prefix error messages: ``gaitopt <cmd>: error: ...``).
COMMANDS = ("model", "solve", "verify", "library", "inspect", "kernels")


class CliError(Exception):
    """A user-facing error: printed as one line, exit code 2."""


class _Parser(Parser):
    def error(self, message: str):  # one line, printed by main() with the sub-command's name
        raise CliError(message)


def _load_core():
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
        detail = detail[: limit - 3] + "..."
    return f"{message}: {detail}" if detail else message


def load_core_model(robot_dir: str | None):
    """Load a robot directory (params.yaml + URDF) into the C++ core.

    Returns (RobotSpec, gaitopt._core.RobotModel). The C++ side checks that the URDF has
    exactly the joints of params.yaml, in order, and applies the armature.
    """
    core = _load_core()
    try:
        spec = load_robot(robot_dir)
    except RobotError as e:
        raise CliError(str(e)) from e
    native: list[str] = []
    try:
        with _native_stderr_to(native):
            model = K.robot_model(core, spec)
    except core.ModelError as e:
        raise CliError(_with_native_detail(str(e), "".join(native))) from e
    if native and native[0]:  # success: pass on any warnings unchanged
        sys.stderr.write(native[0])
    return spec, model


def cmd_model(args: argparse.Namespace) -> int:
    """Print the robot summary computed by the C++ core."""
    core = _load_core()
    if args.robot is not None and args.robot_dir is not None and args.robot != args.robot_dir:
        raise CliError(f"two robots given: {args.robot_dir} and --robot {args.robot}")
    spec, model = load_core_model(args.robot if args.robot is not None else args.robot_dir)
    try:
        zero = core.summarize(model, spec.head_top_frame, list(spec.sole_frames))
        stand = core.summarize(model, spec.head_top_frame, list(spec.sole_frames), spec.standing_q)
    except core.ModelError as e:
        raise CliError(str(e)) from e
    out = [
        f"robot      {spec.name}  ({spec.urdf_path})",
        f"dofs       nq = {model.nq}, nv = {model.nv} (6 floating base: xyz + ZYX Euler), {model.nu} actuated joints",
        f"mass       {zero.total_mass:.3f} kg",
        f"height     {zero.height:.4f} m ({spec.head_top_frame} over the soles, zero pose)",
        f"CoM height {zero.com_height:.4f} m zero pose ({zero.com_height / zero.height:.3f}"
        f" of height), {stand.com_height:.4f} m standing pose",
        "",
        f"{'#':>2}  {'joint':<22}{'lower':>8}{'upper':>8}{'vel':>7}{'torque':>8}{'armature':>10}{'stand':>8}",
        f"{'':>2}  {'':<22}{'rad':>8}{'rad':>8}{'rad/s':>7}{'N m':>8}{'kg m2':>10}{'rad':>8}",
    ]
    for i, name in enumerate(zero.joint_names):
        out.append(
            f"{i:>2}  {name:<22}{zero.lower[i]:>8.3f}{zero.upper[i]:>8.3f}"
            f"{zero.velocity[i]:>7.1f}{zero.effort[i]:>8.1f}{zero.armature[i]:>10.4f}"
            f"{spec.standing_q[i]:>8.3f}"
        )
    out += ["", f"{'body':<24}{'mass kg':>9}"]
    out += [f"{b.name:<24}{b.mass:>9.3f}" for b in zero.bodies]
    print("\n".join(out))
    return 0


def _check_out(path: str, what: str, inputs: Sequence[str | None] = (), folder: bool = False) -> None:
    """The output-path rule (:func:`gaitopt.atomic.check_output_path`, a ``folder``:
    :func:`~gaitopt.atomic.check_output_dir`), before any work; the name must not be one of
    the command's ``inputs`` either (it would be replaced by the output)."""
    try:
        (check_output_dir if folder else check_output_path)(path, what)
    except OutputPathError as e:
        raise CliError(str(e)) from None
    for src in inputs:
        if src is not None and os.path.exists(src) and os.path.exists(path) and os.path.samefile(src, path):
            raise CliError(f"{what} {path} is also an input ({src}); choose another output name")


def cmd_solve(args: argparse.Namespace) -> int:
    """Solve one gait; print the summary; verify; write the file only if it converged."""
    _check_out(args.out, "gait file", inputs=(None if args.cold else args.library,))
    core = _load_core()
    spec, model = load_core_model(args.robot)
    if not (abs(args.vx) <= 6.0 and abs(args.vy) <= 2.0):
        raise CliError(f"command out of range: need |vx| <= 6 and |vy| <= 2 m/s, got vx={args.vx}, vy={args.vy}")
    values = {k: getattr(args, k) for k in S.OPTION_FLAGS}
    try:
        opts = S.make_options(core, spec, values)
    except core.ModelError as e:
        raise CliError(str(e)) from e
    if args.library is not None and not args.cold:  # --cold ignores the library
        try:
            S.check_library(args.library, spec)
        except LibraryError as e:
            raise CliError(f"--library: {e}") from None
    warm = guess = None
    if args.warm_start:
        try:
            prev = read_gait(args.warm_start, spec=spec)
            check_content(args.warm_start)  # a hashless (legacy) file passes
        except (GaitFileError, IntegrityError) as e:
            raise CliError(f"--warm-start: {e}" if isinstance(e, IntegrityError) else str(e)) from None
        if prev.get("attrs", {}).get("robot_hash") not in (None, spec.model_hash):
            raise CliError(f"{args.warm_start} was made for another robot model")
        warm, guess = S.warm_from_gait(core, prev)
    problem = S.make_problem(core, model, spec, opts)
    # The robot is left-right symmetric (its mirror map): the gait of (vx, vy < 0) is the
    # mirror of the gait of (vx, -vy), which the library keeps as a solved cell.
    mirrored = args.vy < 0 and not args.no_mirror and not args.warm_start
    vx, vy = args.vx, (-args.vy if mirrored else args.vy)

    def cold_guess():
        return S.guess_for(core, spec, vx, vy, opts.nodes, S.guess_step_time(opts, vx, args.step_time, vy))

    direct, start = False, f"warm start from {args.warm_start}" if args.warm_start else ""
    from_library = False
    if not args.warm_start and not args.cold:
        try:
            guess, warm, direct, start = S.library_start(
                core, spec, opts, problem, vx, vy, path=args.library, strict=args.library is not None
            )
        except LibraryError as e:
            raise CliError(f"--library: {e}") from None
        from_library = guess is not None
        if guess is None:
            start = f"cold (heuristic guess; no library start: {start})"
    if guess is None and not args.warm_start:
        guess = cold_guess()
        start = start or "cold (heuristic guess, --cold)"
    if opts.derivatives == "compiled":
        t0 = time.perf_counter()
        try:
            n = problem.compile_kernels(vx, vy, progress=lambda line: print(f"kernels      {line}", flush=True))
        except core.ModelError as e:
            raise CliError(str(e)) from e
        print(
            f"kernels      compiled {n} node function(s) in {time.perf_counter() - t0:.1f} s"
            if n
            else "kernels      compiled derivative kernels found in the cache",
            flush=True,
        )
    if warm is not None and warm.variant != problem.variant_for(vx, vy):
        warm = None  # another NLP variant: its trajectories still make the initial guess
    print(f"start        {start}", flush=True)
    res = problem.solve(vx, vy, guess=guess, warm=warm, standing_q=spec.standing_q, direct=direct and warm is None)
    if from_library and not res.success:
        print(f"start        the library start ended with {res.status}; again from the heuristic guess", flush=True)
        res = problem.solve(vx, vy, guess=cold_guess(), standing_q=spec.standing_q)
    gait = S.result_to_gait(res, spec)
    if mirrored and res.success:
        gait = S.mirrored_result(gait, spec)
    metrics = gait_metrics(gait, spec, opts.mu) if res.success else None
    hint = opts.derivatives == "auto" and res.derivatives == "vm" and opts.collocation == "trapezoidal"
    print("\n".join(S.summary_lines(res, metrics, kernel_hint=hint, mirrored=mirrored and res.success)))
    if not res.success:
        print(
            f"gaitopt solve: no gait: Ipopt ended with {res.status}; worst constraint "
            f"{res.worst_constraint} violated by {res.max_violation:.3g}; nothing written",
            file=sys.stderr,
        )
        return 1
    try:
        nat = gait_naturalness(gait, spec=spec)
        targets = robot_targets(spec)
        print(f"natural      {summary_line(nat, args.vx, args.vy, targets)}")
        gait["extra"] = naturalness_attrs(nat, args.vx, args.vy, targets)
    except Exception as e:  # informative only (a robot without the named joints)
        print(f"natural      not measured ({type(e).__name__}: {e})")
    gait["options"] = S.options_dict(opts)
    try:
        report = verify.verify_gait(gait, spec)
    except verify.VerifyError as e:
        raise CliError(str(e)) from e
    failed = report.failed()
    print(f"verify       {'all checks pass' if not failed else 'FAILED: ' + ', '.join(failed)}")
    if failed:
        print(
            f"gaitopt solve: the solution fails independent verification ({', '.join(failed)}); nothing written",
            file=sys.stderr,
        )
        return 1
    try:
        write_gait(args.out, gait, spec, gait.pop("options"), created_by="gaitopt solve")
    except OSError as e:  # checked before the solve; e.g. the disk filled up meanwhile
        raise CliError(f"cannot write {args.out}: {e.strerror or e}; nothing written") from None
    print(f"written      {args.out}")
    return 0


def cmd_kernels(args: argparse.Namespace) -> int:
    """Compile the derivative kernels of every NLP variant of a robot and options."""
    core = _load_core()
    spec, model = load_core_model(args.robot)
    values = {k: getattr(args, k) for k in S.OPTION_FLAGS}
    values["derivatives"] = "compiled"
    try:
        opts = S.make_options(core, spec, values)
        problem = S.make_problem(core, model, spec, opts)
        if not all(K.kernel_keys(problem).values()):  # something to write: the cache must take it
            _check_out(core.kernel_cache_dir(), "kernel cache", folder=True)
        keys, n = K.compile_covering(problem, lambda line: print(f"kernels      {spec.name}: {line}", flush=True))
    except core.ModelError as e:
        raise CliError(str(e)) from e
    print(f"kernels      {n} compiled, {len(keys) - n} found; solves with these options use them")
    return 0


def cmd_library(args: argparse.Namespace) -> int:
    """Build (or resume) a gait library over a grid of commands."""
    _check_out(args.out, "library file")
    store = L.store_dir(args.out)  # the resumable cell store next to it: a folder, or a free name
    if os.path.lexists(store):
        _check_out(os.fspath(store), "the cell store", folder=True)
    core = _load_core()
    spec, _ = load_core_model(args.robot)
    try:
        gx = L.parse_grid(args.vx, "--vx", 6.0)
        gy = L.parse_grid(args.vy, "--vy", 2.0)
    except L.GridError as e:
        raise CliError(str(e)) from e
    values = {k: getattr(args, k) for k in S.OPTION_FLAGS}
    try:
        S.make_options(core, spec, values)
    except core.ModelError as e:
        raise CliError(str(e)) from e
    jobs = args.jobs if args.jobs is not None else len(os.sched_getaffinity(0))
    if jobs < 1:
        raise CliError(f"--jobs must be >= 1, got {jobs}")
    engine = args.engine
    if engine in ("dask", "ray") and engine not in L.available_engines():
        raise CliError(
            f"engine {engine} is not installed (pip install {'dask distributed' if engine == 'dask' else 'ray'})"
        )
    if engine == "local" and jobs != 1:
        raise CliError("engine local runs one cell at a time: use --jobs 1 or another engine")
    cfg = L.BuildConfig(
        output=args.out,
        grid_vx=gx,
        grid_vy=gy,
        options=values,
        robot=args.robot,
        jobs=jobs,
        engine=engine,
        scheduler=args.scheduler,
        mirror=not args.no_mirror,
        retry_failed=args.retry_failed,
        step_time=args.step_time,
        progress=args.progress,
        solver_points=not args.slim,
    )
    try:
        res = L.build_library(cfg)
    except L.BuildError as e:
        raise CliError(str(e)) from e
    print(L.coverage_table(gx, gy, res.status))
    print(
        f"solved {len(res.solved)} cells, mirrored {len(res.mirrored)}, failed {len(res.failed)} "
        f"in this run; {res.skipped} from the store; wall {res.wall:.1f} s"
    )
    print(f"written      {res.output}  (cell store {res.store})")
    return 1 if any(s == "failed" for s in res.status.values()) else 0


def cmd_verify(args: argparse.Namespace) -> int:
    """Re-check a gait file; exit 1 on a violation."""
    args.robot = robot_for_file(args.gait, args.robot)  # no --robot: the file's bundled robot
    if args.seal and os.path.isfile(args.gait):  # --seal replaces the file: writable, before the checks
        _check_out(args.gait, "--seal: gait file")
    try:
        return verify.run(args)
    except verify.VerifyError as e:
        raise CliError(str(e)) from e


def cmd_inspect(args: argparse.Namespace) -> int:
    """Table, plots, video, HTML of a library: its content hash and every output checked first."""
    args.robot = robot_for_file(args.library, args.robot)  # no --robot: the file's bundled robot
    inputs = (args.library,)
    for flag in ("video", "strip"):
        if getattr(args, flag) is not None:
            _check_out(getattr(args, flag), f"--{flag}", inputs=inputs)
    for flag in ("plot", "html"):
        if getattr(args, flag) is not None:
            _check_out(getattr(args, flag), f"--{flag}", folder=True)
    if os.path.isfile(args.library) and h5py.is_hdf5(args.library):  # else inspect says what it is
        try:
            check_content(args.library)  # a hashless (legacy) library passes
        except IntegrityError as e:
            raise CliError(str(e)) from None
    try:
        return inspect_lib.run(args)
    except inspect_lib.InspectError as e:
        raise CliError(str(e)) from e


def _add_out(p: argparse.ArgumentParser, default: str, help: str) -> None:
    """``-o/--out`` (and the old spelling ``--output``, hidden)."""
    add_out(p, help, default=default)
    p.add_argument("--output", dest="out", default=argparse.SUPPRESS, help=argparse.SUPPRESS)


def _add_robot(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "--robot",
        default=None,
        help="robot directory (params.yaml, or robot.yaml naming a "
        "URDF) or a bundled robot's name: humanoid23 (default), g1, talos",
    )


def _add_options(p: argparse.ArgumentParser) -> None:
    """The GaitOptions flags, from the core's option descriptors, grouped as they are."""
    groups: dict[str, argparse._ArgumentGroup] = {}
    for d in S.OPTION_DESCRIPTORS:
        if d.name not in S.OPTION_FLAGS:
            continue
        if d.group not in groups:
            groups[d.group] = p.add_argument_group(d.group.replace("_", " ") + " options")
        typ, hlp = S.OPTION_FLAGS[d.name]
        if "default" not in hlp:  # the core's default (None below: a robot.yaml may set its own)
            hlp += f" (default: {d.default})"
        groups[d.group].add_argument(
            "--" + d.name.replace("_", "-"),
            dest=d.name,
            type=typ,
            choices=list(d.choices) or None,
            default=None,
            help=hlp.replace("%", "%%"),
        )  # argparse formats help


def build_parser() -> argparse.ArgumentParser:
    p = _Parser(prog="gaitopt", description="Full-order HZD gait optimization toolkit.")
    sub = p.add_subparsers(dest="command", required=True, parser_class=_Parser)
    m = sub.add_parser("model", help="print the robot model summary (C++ core)")
    _add_robot(m)
    m.add_argument("robot_dir", nargs="?", default=None, help=argparse.SUPPRESS)  # old: positional
    m.set_defaults(func=cmd_model)

    s = sub.add_parser("solve", help="compute one periodic walking gait for (vx, vy)")
    s.add_argument("--vx", type=float, default=0.0, help="forward velocity, m/s")
    s.add_argument("--vy", type=float, default=0.0, help="lateral velocity, m/s")
    _add_out(s, "gait.h5", "gait file to write (HDF5)")
    _add_robot(s)
    s.add_argument(
        "--warm-start",
        default=None,
        metavar="FILE",
        help="start from this gait file (primal-dual if the NLP variant matches)",
    )
    s.add_argument(
        "--cold",
        action="store_true",
        help="start from the heuristic guess (default: the nearest cell of the robot's bundled "
        "library when it was built with the same formulation)",
    )
    s.add_argument(
        "--library",
        default=None,
        metavar="FILE",
        help="start from the nearest cell of this gait library (default: the robot's bundled one)",
    )
    s.add_argument(
        "--no-mirror",
        action="store_true",
        help="solve a vy < 0 command itself (default: solve (vx, -vy) and mirror the gait, "
        "as the library does for its vy < 0 cells)",
    )
    s.add_argument(
        "--step-time",
        type=float,
        default=None,
        help="step duration of the cold-start guess, s (default: the middle of the command's step-time window)",
    )
    _add_options(s)
    s.set_defaults(func=cmd_solve)

    k = sub.add_parser("kernels", help="compile the derivative kernels of a robot and options (once)")
    _add_robot(k)
    _add_options(k)
    k.set_defaults(func=cmd_kernels)

    v = sub.add_parser("verify", help="re-check a gait file with numeric Pinocchio")
    verify.add_arguments(v)
    v.set_defaults(func=cmd_verify)

    lb = sub.add_parser("library", help="solve a grid of commands into a gait library (resumable)")
    _add_out(lb, "library.h5", "library file to write (HDF5); finished cells are kept in OUT.cells/ for resuming")
    lb.add_argument(
        "--vx", default=L.DEFAULT_VX, help=f"vx grid START:STOP:STEP, V or V1,V2,... (default {L.DEFAULT_VX})"
    )
    lb.add_argument(
        "--vy", default=L.DEFAULT_VY, help=f"vy grid (default {L.DEFAULT_VY}); vy < 0 cells are mirrored from +vy"
    )
    add_jobs(lb)
    lb.add_argument(
        "--engine",
        default="auto",
        choices=["auto", "local", "process", "dask", "ray"],
        help="auto: local for --jobs 1, else process",
    )
    lb.add_argument("--scheduler", default=None, help="dask/ray scheduler address (default: a local cluster)")
    _add_robot(lb)
    lb.add_argument("--no-mirror", action="store_true", help="solve the vy < 0 half too")
    lb.add_argument("--retry-failed", action="store_true", help="re-solve cells stored as failed")
    lb.add_argument(
        "--step-time",
        type=float,
        default=None,
        help="step duration of cold guesses, s (default: the middle of the command's window)",
    )
    lb.add_argument(
        "--slim",
        action="store_true",
        help="omit the solver's primal-dual points from the library file (the cell store "
        "keeps them); for a small file to commit",
    )
    lb.add_argument(
        "--progress",
        dest="progress",
        action="store_true",
        default=None,
        help="progress bar even when stderr is not a terminal",
    )
    lb.add_argument(
        "--no-progress", dest="progress", action="store_false", help="one line per finished cell instead of the bar"
    )
    _add_options(lb)
    lb.set_defaults(func=cmd_library)

    ins = sub.add_parser("inspect", help="table, plots, video and HTML report of a gait library")
    inspect_lib.add_arguments(ins)
    ins.set_defaults(func=cmd_inspect)
    return p


def _join_negative_values(argv: list[str]) -> list[str]:
    """``--vy -0.4:0.4:0.1`` -> ``--vy=-0.4:0.4:0.1`` (argparse would take it for an option)."""
    out: list[str] = []
    i = 0
    while i < len(argv):
        a = argv[i]
        if a in ("--vx", "--vy") and i + 1 < len(argv) and re.match(r"^-\.?\d", argv[i + 1]):
            out.append(f"{a}={argv[i + 1]}")
            i += 2
            continue
        out.append(a)
        i += 1
    return out


def main(argv: Sequence[str] | None = None) -> int:
    argv = _join_negative_values(list(sys.argv[1:] if argv is None else argv))
    command = next((a for a in argv if not a.startswith("-")), None)
    prog = f"gaitopt {command}" if command in COMMANDS else "gaitopt"
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
        func: Callable[[argparse.Namespace], int] = args.func
        return func(args)
    except CliError as e:
        print(f"{prog}: error: {e}", file=sys.stderr)
        return EXIT_USAGE
    except BrokenPipeError:  # e.g. `gaitopt model | head`
        sys.stderr.close()
        return 0
    except KeyboardInterrupt:
        print(f"{prog}: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
