"""Benchmark of the vectorised gait-library query (GaitLibrary.reference).

Builds a synthetic library with the paper's grid (vx in [-1, 1], vy in
[-0.4, 0.4], 0.1 m/s steps; 21 x 9 cells), then times ``reference()`` for N
random (phase, vx, vy) queries.  Prints the median over repeats (goal: <= 1 ms
per call at 4096 envs).

Output also in benchmarks/results/library_query_<date>.log (--log PATH, --no-log).

    python benchmarks/library_query.py [--envs 4096] [--repeats 200] [--library FILE]
"""

from __future__ import annotations

import os
import sys
import tempfile
import time

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "python"))

import results_log  # benchmarks/, the script's own folder
from gaitopt.cliargs import Parser
from gaitopt.gaits.library import GaitLibrary
from gaitopt.gaits.synthetic import write_synthetic_library

LEG = ["hip_yaw", "hip_roll", "hip_pitch", "knee_pitch", "ankle_pitch", "ankle_roll"]
ARM = ["shoulder_pitch", "shoulder_roll", "shoulder_yaw", "elbow_pitch"]
JOINTS = (
    [f"left_{j}" for j in LEG]
    + [f"right_{j}" for j in LEG]
    + ["torso_yaw", "torso_pitch", "torso_roll"]
    + [f"left_{j}" for j in ARM]
    + [f"right_{j}" for j in ARM]
)


def main(argv=None) -> int:
    p = Parser(description=__doc__.splitlines()[0])
    p.add_argument("--envs", type=int, default=4096, help="environments queried at once")
    p.add_argument("--repeats", type=int, default=200, help="timed queries (medians)")
    p.add_argument("--samples", type=int, default=100, help="phase samples of the synthetic library")
    p.add_argument("--library", default=None, help="time this library instead of a synthetic one")
    results_log.add_arguments(p, "library_query")
    args = p.parse_args(argv)
    with results_log.tee(args, "library_query"):
        return run_benchmark(args)


def run_benchmark(args) -> int:
    if args.envs < 1 or args.repeats < 1:
        print("error: --envs and --repeats must be >= 1", file=sys.stderr)
        return 2
    with tempfile.TemporaryDirectory() as tmp:
        path = args.library
        if path is None:
            path = os.path.join(tmp, "synthetic.h5")
            write_synthetic_library(
                path,
                JOINTS,
                np.zeros(23),
                num_samples=args.samples,
                grid_vx=np.round(np.arange(-1.0, 1.0001, 0.1), 3),
                grid_vy=np.round(np.arange(-0.4, 0.4001, 0.1), 3),
            )
        lib = GaitLibrary.open(path)
    rng = np.random.default_rng(0)
    n = args.envs
    ph, vx, vy = rng.random(n), rng.uniform(-1.1, 1.1, n), rng.uniform(-0.45, 0.45, n)
    grid = f"{len(lib.grid_vx)}x{len(lib.grid_vy)} cells x {lib.num_samples} phase samples"
    for label, fields in (("all fields", None), ("q + feet_rel_com (the env's per-step query)", ("q", "feet_rel_com"))):
        for _ in range(5):
            lib.reference(ph, vx, vy, fields=fields)
        times = []
        for _ in range(args.repeats):
            t0 = time.perf_counter()
            lib.reference(ph, vx, vy, fields=fields)
            times.append(time.perf_counter() - t0)
        med = float(np.median(times)) * 1e3
        print(
            f"library query, {label}: {n} envs, {grid}: median {med:.3f} ms per call "
            f"(p10 {np.percentile(times, 10) * 1e3:.3f}, p90 {np.percentile(times, 90) * 1e3:.3f}) "
            f"over {args.repeats} calls; goal <= 1 ms: {'met' if med <= 1.0 else 'NOT met'}"
        )
    return 0


if __name__ == "__main__":
    sys.exit(main())
