"""Compiled derivative kernels of a robot's gait NLPs, made before the first solve.

The NLP's constraint Jacobian and Lagrangian Hessian are assembled from per-node kernels
(docs/hzd.md "Derivatives"). Compiled, they cost a C compiler and ~30 s of CPU per node
function once; they depend on the robot and the formulation options, not on the command or
the node count. The package build compiles the bundled robot's kernels for the default
options (``CMakeLists.txt`` runs ``cmake/compile_kernels.py``, which calls :func:`main`), and
the package ships them in ``gaitopt/kernels`` (``_core.package_kernel_dir()``, on the kernel
search path), so ``derivatives auto`` finds them on a fresh install. ``gaitopt kernels``
compiles those of another robot or other options into the user's kernel cache.

    gaitopt kernels [--robot DIR] [formulation options]
"""

from __future__ import annotations

import glob
import os
import re
import sys
import time
from collections.abc import Callable, Iterable, Sequence

from gaitopt import _core
from gaitopt.cliargs import Parser, add_out
from gaitopt.problem import make_options, make_problem
from gaitopt.robot.spec import RobotSpec, load_robot

#: Commands whose solves, together, use every NLP variant and its pre-solves: one-step and
#: two-domain, state phase forward and backward, time phase (|vx| below the state-phase speed).
COVERING_COMMANDS: tuple[tuple[float, float], ...] = (
    (0.5, 0.0),
    (-0.5, 0.0),
    (0.0, 0.0),
    (0.5, 0.1),
    (-0.5, 0.1),
    (0.0, 0.1),
)

_KERNEL_FILE = re.compile(r"node_([0-9a-f]{16})_(jac|hess)\.so$")


def robot_model(core, spec: RobotSpec):
    """The C++ robot model of a robot spec (the URDF with the spec's joints and armature)."""
    return core.RobotModel.from_urdf(str(spec.urdf_path), list(spec.joint_names), spec.armature)


def kernel_keys(problem, commands: Iterable[tuple[float, float]] = COVERING_COMMANDS) -> dict[str, bool]:
    """Key -> found (in the cache or on the search path) of every kernel the commands' solves use."""
    keys: dict[str, bool] = {}
    for vx, vy in commands:
        for key, found in problem.kernel_keys(vx, vy):
            keys[key] = keys.get(key, False) or found
    return keys


def compile_kernels(
    problem, commands: Iterable[tuple[float, float]] = COVERING_COMMANDS, progress: Callable[[str], None] | None = None
) -> int:
    """Compile, into the kernel cache, the kernels the commands' solves use and nothing holds
    yet; returns the number of node functions compiled."""
    return sum(problem.compile_kernels(vx, vy, progress=progress) for vx, vy in commands)


def compile_covering(problem, log: Callable[[str], None]) -> tuple[dict[str, bool], int]:
    """Compile what :data:`COVERING_COMMANDS` need and nothing holds, into the kernel cache,
    saying so through ``log``; returns (key -> found before, number compiled)."""
    keys = kernel_keys(problem)
    missing = sum(not found for found in keys.values())
    log(f"{len(keys)} node function(s), {missing} to compile into {_core.kernel_cache_dir()}")
    return keys, compile_kernels(problem, progress=log)


def prune(directory: str, keep: Iterable[str]) -> list[str]:
    """Remove the kernel libraries in ``directory`` whose key is not in ``keep``; returns them."""
    keep = set(keep)
    removed = []
    for path in sorted(glob.glob(os.path.join(directory, "node_*.so"))):
        m = _KERNEL_FILE.search(os.path.basename(path))
        if m and m.group(1) not in keep:
            os.remove(path)
            removed.append(path)
    return removed


def build_step(robot_dir: str | None, out: str, log: Callable[[str], None] = print) -> int:
    """The package build's step: the default-option kernels of a robot compiled into ``out``
    (which then holds exactly those), whatever the user's cache holds."""
    os.environ["GAITOPT_KERNEL_CACHE"] = os.path.abspath(out)
    os.environ["GAITOPT_KERNEL_PATH"] = "none"  # compile what `out` lacks, not what is installed
    core = _core
    spec = load_robot(robot_dir)
    opts = make_options(core, spec, {"derivatives": "compiled"})
    problem = make_problem(core, robot_model(core, spec), spec, opts)
    t0 = time.perf_counter()
    keys, n = compile_covering(problem, lambda line: log(f"gaitopt kernels: {spec.name}: {line}"))
    removed = prune(out, keys)
    log(
        f"gaitopt kernels: {n} compiled, {len(keys) - n} kept, {len(removed)} stale removed, "
        f"{time.perf_counter() - t0:.0f} s"
    )
    return 0


def main(argv: Sequence[str] | None = None) -> int:
    """``python cmake/compile_kernels.py``'s entry: ``--out DIR [--robot DIR]``."""
    p = Parser(prog="gaitopt.kernels", description="compile a robot's derivative kernels into a directory")
    add_out(p, "directory that will hold the kernels", required=True)
    p.add_argument("--robot", default=None, help="robot directory (default: the bundled robot)")
    a = p.parse_args(argv)
    try:
        return build_step(a.robot, a.out, log=lambda line: print(line, flush=True))
    except (_core.ModelError, OSError) as e:
        print(f"gaitopt.kernels: error: {e}", file=sys.stderr)
        return 1
