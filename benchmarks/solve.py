"""Benchmark of `gaitopt solve`: cold and warm solve times over a set of commands.

Prints, for each node count, the median and max wall time of cold starts (heuristic
walking guess) and of warm starts (primal-dual point of the neighbouring command, as the
library build does), iterations, the share of time spent evaluating NLP functions
(the rest is Ipopt + MUMPS), and, measured in the same run, the ratio against a baseline:
the same NLP with MUMPS' automatic pivot ordering instead of METIS (our default).
Anchors from the literature (not measured here): RAPTOR 2.8 s median per Digit gait with
HSL MA57; FROST 323 s per 23-DoF DURUS gait.

    python benchmarks/solve.py [--nodes 10 16] [--quick]
"""

from __future__ import annotations

import argparse
import os
import statistics
import sys
import time

COMMANDS = [(0.0, 0.0), (0.2, 0.0), (0.4, 0.0), (0.6, 0.0), (0.3, 0.1), (0.5, 0.2)]


def run(nodes: int, commands, baseline: bool):
    if baseline:
        os.environ["GAITOPT_IPOPT"] = "mumps_pivot_order=7"
    else:
        os.environ.pop("GAITOPT_IPOPT", None)
    from gaitopt import _core as C
    from gaitopt import solve as S
    from gaitopt.robot import load_robot

    spec = load_robot()
    model = C.RobotModel.from_urdf(str(spec.urdf_path), list(spec.joint_names), spec.armature)
    opts = S.make_options(C, spec, {"nodes": nodes})
    problem = C.GaitProblem(model, opts)
    for vx, vy in commands:  # build every variant first: construction is not solve time
        problem.size(vx, vy)
    cold, warm = [], []
    for vx, vy in commands:
        guess = S.guess_for(C, spec, vx, vy, nodes, 0.45)
        r = problem.solve(vx, vy, guess=guess, standing_q=spec.standing_q)
        cold.append(r)
        print(f"  N={nodes:>2} {'base' if baseline else 'ours'} cold ({vx:+.1f},{vy:+.1f}) "
              f"{r.status:<28} it {r.iterations:>4} {r.solve_time:7.2f} s", flush=True)
        if r.success:
            problem.solve(vx + 0.1, vy, warm=r)  # the first warm call builds its solver
            w = problem.solve(vx + 0.1, vy, warm=r)  # a neighbouring grid cell, timed
            warm.append(w)
            print(f"  N={nodes:>2} {'base' if baseline else 'ours'} warm ({vx + 0.1:+.1f},{vy:+.1f}) "
                  f"{w.status:<28} it {w.iterations:>4} {w.solve_time:7.2f} s", flush=True)
    return cold, warm


def stats(results):
    ok = [r for r in results if r.success]
    if not ok:
        return None
    t = [r.solve_time for r in ok]
    ev = [r.eval_time / r.solve_time for r in ok]
    return {"n": len(ok), "of": len(results), "median": statistics.median(t), "max": max(t),
            "iters": statistics.median(r.iterations for r in ok), "eval": statistics.median(ev)}


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--nodes", type=int, nargs="+", default=[10, 16])
    p.add_argument("--quick", action="store_true", help="three commands only")
    args = p.parse_args(argv)
    commands = COMMANDS[:3] if args.quick else COMMANDS
    rows = []
    for n in args.nodes:
        for baseline in (False, True):
            cold, warm = run(n, commands, baseline)
            rows.append((n, "MUMPS auto ordering" if baseline else "ours (METIS)", stats(cold), stats(warm)))
    print("\n| nodes | solver | cold ok | cold median s | cold max s | cold iters | warm ok | "
          "warm median s | warm max s | warm iters | eval share (cold) |")
    print("|---|---|---|---|---|---|---|---|---|---|---|")
    for n, name, c, w in rows:
        cs = f"{c['n']}/{c['of']} | {c['median']:.2f} | {c['max']:.2f} | {c['iters']:.0f}" if c else "0 | - | - | -"
        ws = f"{w['n']}/{w['of']} | {w['median']:.2f} | {w['max']:.2f} | {w['iters']:.0f}" if w else "0 | - | - | -"
        print(f"| {n} | {name} | {cs} | {ws} | {c['eval'] * 100:.0f}% |" if c else f"| {n} | {name} | {cs} | {ws} | - |")
    by = {(n, name): (c, w) for n, name, c, w in rows}
    for n in args.nodes:
        o, b = by[(n, "ours (METIS)")], by[(n, "MUMPS auto ordering")]
        if o[0] and b[0]:
            print(f"N={n}: cold median speed-up over the baseline {b[0]['median'] / o[0]['median']:.2f}x", end="")
        if o[1] and b[1]:
            print(f", warm {b[1]['median'] / o[1]['median']:.2f}x", end="")
        print()
    return 0


if __name__ == "__main__":
    sys.exit(main())
