"""Benchmark of `gaitopt library`: wall time of a small grid with --jobs 1 vs --jobs 2.

Each build runs as a fresh `gaitopt library` process in an empty directory (so variant
construction, ~5-10 s per NLP variant and process, is included, as in a real build), and
the per-cell lines of its log give the solve time of each kind of cell start (cold, warm
= primal-dual from a same-variant neighbour, guess = a neighbour's trajectories across
variants, mirror).  The script prints the wall times, the ratio, and an extrapolation to
the default 21 x 9 grid from the measured per-kind times.

Output also in benchmarks/results/library_build_<date>.log (--log PATH, --no-log).

    python benchmarks/library_build.py [--vx 0:0.4:0.1] [--vy 0:0.1:0.1] [--nodes 12] [--phase time]
"""

from __future__ import annotations

import os
import re
import statistics
import subprocess
import sys
import tempfile
import time

import results_log  # benchmarks/, the script's own folder
from gaitopt.cliargs import Parser

LINE = re.compile(r"^\[\d+/\d+\] (\S+) (\w+)\s+(\S+)\s+it\s+(\d+)\s+([\d.]+) s")


def build(jobs: int, args) -> tuple[float, list[tuple[str, str, str, int, float]], str]:
    with tempfile.TemporaryDirectory() as d:
        cmd = [
            "gaitopt",
            "library",
            "-o",
            os.path.join(d, "lib.h5"),
            f"--vx={args.vx}",
            f"--vy={args.vy}",
            "--nodes",
            str(args.nodes),
            "--phase",
            args.phase,
            "--jobs",
            str(jobs),
            "--no-progress",
        ]
        t = time.perf_counter()
        p = subprocess.run(cmd, capture_output=True, text=True)
        wall = time.perf_counter() - t
    cells = []
    for ln in p.stdout.splitlines():
        m = LINE.match(ln)
        if m:
            cells.append((m[1], m[2], m[3].split(":")[0], int(m[4]), float(m[5])))
    cov = next((ln for ln in p.stdout.splitlines() if ln.startswith("coverage")), f"rc {p.returncode}")
    if p.returncode not in (0, 1):
        sys.exit(f"build failed: {p.stderr.strip()}")
    return wall, cells, cov


def main(argv=None) -> int:
    ap = Parser(description=__doc__.splitlines()[0])
    ap.add_argument("--vx", default="0:0.4:0.1", help="vx grid START:STOP:STEP")
    ap.add_argument("--vy", default="0:0.1:0.1", help="vy grid START:STOP:STEP")
    ap.add_argument("--nodes", type=int, default=12, help="collocation nodes per step")
    ap.add_argument("--phase", default="time", help="phase variable of the NLP")
    ap.add_argument("-j", "--jobs", type=int, nargs="+", default=[1, 2], help="worker counts to time")
    results_log.add_arguments(ap, "library_build")
    args = ap.parse_args(argv)
    with results_log.tee(args, "library_build"):
        return run_benchmark(args)


def run_benchmark(args) -> int:
    print(f"machine: {os.cpu_count()} CPUs, load average {os.getloadavg()[0]:.1f} (1 min) before the runs")
    print(f"grid --vx {args.vx} --vy {args.vy}, --nodes {args.nodes} --phase {args.phase}")
    res = {}
    for j in args.jobs:
        wall, cells, cov = build(j, args)
        res[j] = (wall, cells)
        print(f"jobs {j}: wall {wall:6.1f} s, {len(cells)} cells; {cov}")
    if 1 in res and len(res) > 1:
        for j in res:
            if j != 1:
                print(f"speed-up jobs {j} vs 1: {res[1][0] / res[j][0]:.2f}x (ideal {j}x)")
    kinds: dict[str, list[float]] = {}
    for _, st, kind, _, t in res[min(res)][1]:
        if st == "ok":
            kinds.setdefault(kind, []).append(t)
    print("per-cell solve time by start (jobs %d run):" % min(res))
    for k, ts in sorted(kinds.items()):
        print(f"  {k:<7} n={len(ts):>2}  median {statistics.median(ts):6.2f} s  max {max(ts):6.2f} s")
    # extrapolation to the default grid: 105 solved cells (21 x 5, vy >= 0), 84 mirrored.
    # Of the solved: 1 cold, ~5 cross-variant (guess) starts per plan, the rest warm.
    if "warm" in kinds:
        warm = statistics.median(kinds["warm"])
        guess = statistics.median(kinds.get("guess", kinds["warm"]))
        cold = statistics.median(kinds.get("cold", [guess]))
        mirror = statistics.median(kinds.get("mirror", [0.0]))
        serial = cold + 5 * guess + 99 * warm + 84 * mirror
        print(
            f"extrapolated serial solve time for 21 x 9 at these settings: {serial / 60:.1f} min "
            f"(+ variant construction, ~1 min per worker); with J workers roughly / min(J, ~6) "
            "(the continuation tree is ~14 cells deep)"
        )
    return 0


if __name__ == "__main__":
    sys.exit(main())
