"""Benchmark of `gaitopt solve`: cold and warm solve times, accuracy against node count.

For each node count N it solves a set of one-step (vy = 0) and two-domain (vy != 0)
commands cold (QP-IK walking guess; two-domain and state-phase cold starts include their
pre-solve) and warm (primal-dual point of the neighbouring command vx - 0.1, as the
library build does; for two-domain commands also from the straight gait (vx, 0) through
its lift to the two-domain problem, GaitProblem.two_domain_start), verifies every converged
gait independently (`gaitopt verify`: numeric Pinocchio, mid-point dynamics included)
and prints median / max wall time, iterations, the share of time in NLP function evaluation (the rest is Ipopt + MUMPS),
the verify pass rate and the worst mid-point dynamics residual (discretisation error)
as a fraction of m g: the data that the default N is chosen from.

Measured in the same run, for the first N, against a baseline:
  --baseline threads   the same NLP with the BLAS under MUMPS on all cores
                       (the casadi wheel's default) instead of one thread (ours);
  --baseline ordering  MUMPS' automatic pivot ordering instead of METIS (slow: minutes);
  --baseline uniform   uniform node spacing (mesh_grading = 0) instead of the graded
                       default: same phase, same N (accuracy and time);
  --baseline warm-adaptive
                       warm starts at a new command with Ipopt's adaptive barrier
                       strategy from mu = 1e-4, Ipopt's default watchdog and no stall
                       guard (the first warm-start setting) instead of the monotone one from 1e-7 with an
                       eager watchdog under the stall guard (GaitOptions warm_mu_strategy /
                       warm_mu_init / warm_watchdog_trigger / warm_watchdog_trials /
                       warm_retry_mu_init); the cold solves are not repeated
                       (benchmarks/warm_start.py --baseline mu1e-6-ipopt-watchdog compares
                       with the setting before the eager watchdog, from fixed sources);
  --baseline vm        (default) the constraint Jacobian and the Lagrangian Hessian in CasADi's VM
                       (the NLP expanded to one SX graph; GaitOptions derivatives = "vm",
                       the path before the kernels) instead of the compiled per-node kernels (ours; they
                       are compiled, or found in the kernel cache, before timing);
  --baseline spral     the SPRAL sparse solver that the casadi wheel's Ipopt also ships
                       (linear_solver=spral, OpenMP as SPRAL requires) instead of MUMPS with
                       METIS (ours);
  --baseline coarse-off
                       cold starts from the guess on the N mesh itself (cold_coarse_nodes = 0)
                       instead of the coarse-to-fine start (ours: the cold start on an
                       8-node mesh first, the N problem from its trajectories);
  --ipopt "NAME=VALUE,..."
                       (repeatable; replaces --baseline) one baseline per value: the same
                       solves with these Ipopt / MUMPS options added (GAITOPT_IPOPT), e.g.
                       "mumps_mem_percent=50" or "mumps_pivtol=1e-8";
  --baseline none.

``--cold-only`` skips the warm and lifted starts (and their source solves). Every setting
also prints its cold median over all its commands (one-step and two-domain together).

``--whole-command`` measures what a user waits for instead: ``gaitopt solve`` as a
subprocess (``--repeats`` times each, medians), split into build (NLP variants, derivatives,
Ipopt instances), compile (derivative kernels), Ipopt and the rest (imports, library start,
verify, writing), for: a fresh install (empty kernel cache, the kernels the package build
compiled, the bundled library's primal-dual points: ours) at :data:`WHOLE_COMMANDS`; the same
from the library cells' trajectories only, vy < 0 solved itself (what a fresh install did
before: baseline); and at (0.5, 0), (0.5, 0.1): without the package's kernels (the CasADi
VM); the first ``--derivatives compiled`` into an empty cache; the cache warm after it; and
``--cold`` from the heuristic guess with the package's kernels.
Anchors from the literature (not measured here): RAPTOR 2.8 s median per Digit gait
with HSL MA57; FROST 323 s per 23-DoF DURUS gait.

The output is also written to benchmarks/results/solve_<date>.log (--log PATH, --no-log).

    python benchmarks/solve.py [--nodes 12 16 20] [--quick] [--baseline threads]
    python benchmarks/solve.py --whole-command [--repeats 3]
"""

from __future__ import annotations

import os
import statistics
import sys
import time

import results_log  # benchmarks/, the script's own folder
from gaitopt.cliargs import Parser

#: (vx, vy) of the cold starts; each is also reached warm from (vx - 0.1, vy).
COMMANDS = [(0.0, 0.0), (0.3, 0.0), (0.6, 0.0), (1.0, 0.0), (-0.6, 0.0), (0.3, 0.1), (0.0, 0.3), (0.6, 0.2)]
QUICK = [(0.3, 0.0), (1.0, 0.0), (0.3, 0.1)]


def run(nodes: int, commands, baseline: str | None, log=print, cold_only: bool = False):
    """Cold and warm results (with verify outcomes) for one N and solver setting."""
    if baseline and baseline.startswith("ipopt:"):
        os.environ["GAITOPT_IPOPT"] = baseline[len("ipopt:") :]
    elif baseline == "ordering":
        os.environ["GAITOPT_IPOPT"] = "mumps_pivot_order=7"
    elif baseline == "spral":
        os.environ["GAITOPT_IPOPT"] = "linear_solver=spral"
    else:
        os.environ.pop("GAITOPT_IPOPT", None)
    from gaitopt import _core as C
    from gaitopt import solve as S
    from gaitopt.robot import load_robot
    from gaitopt.verify import verify_gait

    spec = load_robot()
    model = C.RobotModel.from_urdf(str(spec.urdf_path), list(spec.joint_names), spec.armature)
    values = {"nodes": nodes, "derivatives": "vm" if baseline == "vm" else "compiled"}
    opts = S.make_options(C, spec, values)
    if baseline == "threads":
        opts.linear_solver_threads = os.cpu_count() or 1
    if baseline == "uniform":
        opts.mesh_grading = 0.0
    if baseline == "coarse-off":  # cold starts from the guess on the N mesh itself
        opts.cold_coarse_nodes = 0
    if baseline == "warm-adaptive":
        opts.warm_mu_strategy, opts.warm_mu_init = "adaptive", 1e-4
        opts.warm_mu_init_slower, opts.warm_retry_mu_init = 0.0, 0.0
        opts.warm_watchdog_trigger, opts.warm_watchdog_trials = 0, 0
    problem = C.GaitProblem(model, opts)
    t0 = time.perf_counter()
    for vx, vy in commands:  # build every variant first: construction is not solve time
        problem.size(vx, vy)
        if opts.derivatives == "compiled":
            for c in ((vx, vy), (round(vx - 0.1, 9), vy)):
                problem.compile_kernels(*c)
    if opts.derivatives == "compiled":
        log(f"  node kernels compiled or found in the cache in {time.perf_counter() - t0:.1f} s")
    tag = "ours" if baseline is None else f"base-{baseline}"
    mg = spec.total_mass * 9.81

    def checked(res):
        if not res.success:
            return res, False, float("nan")
        gait = S.result_to_gait(res, spec)
        gait["options"] = S.options_dict(opts)
        rep = verify_gait(gait, spec)
        mid = next((c.value for c in rep.checks if c.name == "dynamics (mid-points)"), float("nan"))
        return res, bool(rep.ok), mid / mg

    def report(kind, vx, vy, c):
        r, ok, mid = c
        log(
            f"  N={nodes:>2} {tag:<14} {kind} ({vx:+.1f},{vy:+.1f}) {r.variant:<9} {r.status:<26} it {r.iterations:>4} "
            f"{r.solve_time:7.2f} s  eval {r.eval_time / max(r.solve_time, 1e-9) * 100:3.0f}% ({r.derivatives})  "
            f"verify {'ok ' if ok else 'FAIL'} mid {mid:.4f} mg"
        )

    cold, warm, lift = [], [], []
    for vx, vy in commands:
        if baseline != "warm-adaptive":  # same cold solves as ours
            c = checked(
                problem.solve(vx, vy, guess=S.guess_for(C, spec, vx, vy, nodes, 0.45), standing_q=spec.standing_q)
            )
            cold.append(c)
            report("cold", vx, vy, c)
        if cold_only:
            continue
        vs = round(vx - 0.1, 9)  # as the library grid (0.3 - 0.1 is 0.2, a state-phase command)
        guess = S.guess_for(C, spec, vs, vy, nodes, 0.45)
        src = problem.solve(vs, vy, guess=guess, standing_q=spec.standing_q)
        if src.success:
            w = checked(problem.solve(vx, vy, warm=src))
            warm.append(w)
            report("warm", vx, vy, w)
        if vy != 0.0:  # warm from the straight gait (vx, 0): its lift (GaitProblem.two_domain_start)
            one = problem.solve(vx, 0.0, guess=S.guess_for(C, spec, vx, 0.0, nodes, 0.45), standing_q=spec.standing_q)
            if one.success:
                w = checked(problem.solve(vx, vy, warm=one))
                lift.append(w)
                report("lift", vx, vy, w)
    return cold, warm, lift


def stats(results):
    ok = [r for r, _, _ in results if r.success]
    if not ok:
        return None
    t = [r.solve_time for r in ok]
    return {
        "n": len(ok),
        "of": len(results),
        "median": statistics.median(t),
        "max": max(t),
        "iters": statistics.median(r.iterations for r in ok),
        "eval": statistics.median(r.eval_time / r.solve_time for r in ok),
        "per_it": statistics.median(r.solve_time / max(r.iterations, 1) for r in ok),
        "verified": sum(v for _, v, _ in results),
        "mid": max((m for r, _, m in results if r.success), default=float("nan")),
    }


def main(argv=None) -> int:
    p = Parser(description=__doc__.splitlines()[0])
    p.add_argument("--nodes", type=int, nargs="+", default=[16, 12, 20], help="collocation node counts to time")
    p.add_argument("--quick", action="store_true", help=f"three commands only: {QUICK}")
    p.add_argument("--commands", default=None, help='e.g. "0.3,0;0.3,0.1" (replaces the default set)')
    p.add_argument(
        "--baseline",
        choices=["threads", "ordering", "uniform", "warm-adaptive", "vm", "spral", "coarse-off", "none"],
        default="vm",
    )
    p.add_argument(
        "--ipopt",
        action="append",
        default=[],
        metavar="NAME=VALUE,...",
        help="a baseline with these Ipopt options added (repeatable; replaces --baseline)",
    )
    p.add_argument("--cold-only", action="store_true", help="cold solves only (no warm or lifted starts)")
    p.add_argument(
        "--whole-command",
        action="store_true",
        help="time `gaitopt solve` as a user runs it (fresh install, caches), split into its parts",
    )
    p.add_argument("--repeats", type=int, default=3, help="runs per setting of --whole-command (medians)")
    results_log.add_arguments(p, "solve_command" if "--whole-command" in (argv or sys.argv) else "solve")
    args = p.parse_args(argv)
    if args.baseline == "spral":  # SPRAL refuses to run unless OpenMP is set so, before it starts
        os.environ.setdefault("OMP_CANCELLATION", "TRUE")
        os.environ.setdefault("OMP_PROC_BIND", "TRUE")
    with results_log.tee(args, "solve_command" if args.whole_command else "solve"):
        return run_whole_command(args) if args.whole_command else run_benchmark(args)


#: The commands of --whole-command: the README's two, on the library grid, then one between
#: grid cells and one with vy < 0 (whose library cell is stored as a mirror).
WHOLE_COMMANDS = ((0.5, 0.0), (0.5, 0.1), (0.45, 0.05), (0.5, -0.1))

#: (label, extra `gaitopt solve` flags, kernel setting, commands) of --whole-command, in run
#: order: "shipped" = empty cache + the package's kernels; "none" = empty cache, no kernel
#: path; "fill" = the cache of the first compiled run, no kernel path. "{slim}" stands for a
#: copy of the bundled library without its primal-dual points (the start from a cell's
#: trajectories; vy < 0 then solved itself, --no-mirror).
WHOLE_SETTINGS = (
    ("fresh install (package kernels): ours", [], "shipped", WHOLE_COMMANDS),
    (
        "fresh install, library trajectories only: baseline",
        ["--library", "{slim}", "--no-mirror"],
        "shipped",
        WHOLE_COMMANDS,
    ),
    ("fresh install without package kernels (VM): baseline", [], "none", WHOLE_COMMANDS[:2]),
    ("first --derivatives compiled, empty cache", ["--derivatives", "compiled"], "fill", WHOLE_COMMANDS[:2]),
    ("--derivatives compiled, cache warm", ["--derivatives", "compiled"], "fill", WHOLE_COMMANDS[:2]),
    ("--cold, package kernels", ["--cold"], "shipped", WHOLE_COMMANDS[:2]),
)


def _slim_copy(src: str, dst: str) -> str:
    """A copy of a gait library without the cells' primal-dual points (as ``--slim``)."""
    import shutil

    import h5py

    from gaitopt.gaits.schema import SOLVER_POINTS

    shutil.copyfile(src, dst)
    with h5py.File(dst, "r+") as f:
        for c in f["cells"].values():
            for k in SOLVER_POINTS:
                if "solver" in c and k in c["solver"]:
                    del c["solver"][k]
        f.attrs["solver_points"] = False
    return dst


def _parse_summary(text: str) -> dict:
    import re

    out = {}
    for key, pat in (
        ("ipopt", r"^wall time\s+([0-9.]+) s"),
        ("build", r"^build\s+([0-9.]+) s"),
        ("compile", r"^kernels\s+compiled .* in ([0-9.]+) s"),
        ("iterations", r"^iterations\s+(\d+)"),
        ("derivatives", r"derivatives (from compiled|in CasADi)"),
    ):
        m = re.search(pat, text, re.M)
        out[key] = (m.group(1) if key == "derivatives" else float(m.group(1))) if m else None
    out["compile"] = out["compile"] or 0.0
    return out


def run_whole_command(args) -> int:
    import subprocess
    import tempfile

    from gaitopt.gaits.library import bundled_library
    from gaitopt.robot.spec import load_robot

    rows = []
    with tempfile.TemporaryDirectory(prefix="solve-bench-") as tmp:
        fill_cache = os.path.join(tmp, "fill")
        slim = _slim_copy(bundled_library(load_robot().robot_dir), os.path.join(tmp, "slim.h5"))
        for label, flags, kern, commands in WHOLE_SETTINGS:
            flags = [slim if f == "{slim}" else f for f in flags]
            for vx, vy in commands:
                runs = []
                reps = 1 if label.startswith("first") else args.repeats
                for rep in range(reps):
                    env = dict(os.environ)
                    if kern == "fill":
                        env["GAITOPT_KERNEL_CACHE"], env["GAITOPT_KERNEL_PATH"] = fill_cache, "none"
                        if label.startswith("first"):
                            subprocess.run(["rm", "-rf", fill_cache], check=True)
                    else:
                        env["GAITOPT_KERNEL_CACHE"] = tempfile.mkdtemp(dir=tmp)  # empty every run
                        if kern == "none":
                            env["GAITOPT_KERNEL_PATH"] = "none"
                        else:
                            env.pop("GAITOPT_KERNEL_PATH", None)
                    cmd = [
                        "gaitopt",
                        "solve",
                        "--vx",
                        str(vx),
                        "--vy",
                        str(vy),
                        "-o",
                        os.path.join(tmp, "g.h5"),
                        *flags,
                    ]
                    t0 = time.perf_counter()
                    p = subprocess.run(cmd, env=env, capture_output=True, text=True)
                    wall = time.perf_counter() - t0
                    if p.returncode != 0:
                        print(f"  {label} ({vx}, {vy}): exit {p.returncode}: {p.stderr.strip()[-300:]}", flush=True)
                        continue
                    r = _parse_summary(p.stdout)
                    r["wall"] = wall
                    r["rest"] = wall - r["ipopt"] - r["build"] - r["compile"]
                    runs.append(r)
                    print(
                        f"  {label:<52} ({vx:.2f}, {vy:.2f}) run {rep + 1}: {wall:6.2f} s whole, build "
                        f"{r['build']:.2f}, compile {r['compile']:.1f}, Ipopt {r['ipopt']:.2f} "
                        f"({r['iterations']} it, {r['derivatives']}), rest {r['rest']:.2f}",
                        flush=True,
                    )
                if runs:
                    med = {
                        k: statistics.median(r[k] for r in runs)
                        for k in ("wall", "build", "compile", "ipopt", "rest", "iterations")
                    }
                    rows.append((label, vx, vy, len(runs), med))
    print("\n| setting | command | runs | whole command s | build s | compile s | Ipopt s | iterations | rest s |")
    print("|---|---|---|---|---|---|---|---|---|")
    for label, vx, vy, n, m in rows:
        print(
            f"| {label} | ({vx}, {vy}) | {n} | **{m['wall']:.2f}** | {m['build']:.2f} | {m['compile']:.1f} | "
            f"{m['ipopt']:.2f} | {m['iterations']:.0f} | {m['rest']:.2f} |"
        )
    by = {(label, vx, vy): m for label, vx, vy, _, m in rows}
    for vx, vy in WHOLE_COMMANDS:
        a = by.get((WHOLE_SETTINGS[0][0], vx, vy))
        for base, what in (
            (WHOLE_SETTINGS[1][0], "from the library cell's trajectories only"),
            (WHOLE_SETTINGS[2][0], "without the package's kernels"),
        ):
            b = by.get((base, vx, vy))
            if a and b:
                print(
                    f"({vx}, {vy}): fresh install {a['wall']:.2f} s against {b['wall']:.2f} s {what}: "
                    f"{b['wall'] / a['wall']:.2f}x (medians, this run)"
                )
    return 0


def run_benchmark(args) -> int:
    commands = QUICK if args.quick else COMMANDS
    if args.commands:
        commands = [tuple(float(x) for x in c.split(",")) for c in args.commands.split(";")]
    print(f"commands (cold; warm from vx - 0.1): {commands}", flush=True)
    rows = []
    baselines = [f"ipopt:{o}" for o in args.ipopt] or ([] if args.baseline == "none" else [args.baseline])
    cold_all = {}  # (N, setting) -> cold solve times of every command that converged
    for i, n in enumerate(args.nodes):
        settings = [None] + (baselines if i == 0 else [])
        for b in settings:
            name = "ours" if b is None else f"baseline: {b}"
            for kind, sel in (("1d", lambda c: c[1] == 0.0), ("2d", lambda c: c[1] != 0.0)):
                cmds = [c for c in commands if sel(c)]
                if not cmds:
                    continue
                cold, warm, lift = run(n, cmds, b, log=lambda s: print(s, flush=True), cold_only=args.cold_only)
                cold_all.setdefault((n, name), []).extend(r.solve_time for r, _, _ in cold if r.success)
                rows.append((n, kind, name, stats(cold), stats(warm)))
                if lift:
                    rows.append((n, "2d, warm = lifted (vx, 0)", name, None, stats(lift)))

    def cell(s):
        if not s:
            return "0 | - | - | - | - | -"
        return (
            f"{s['n']}/{s['of']} | {s['median']:.2f} | {s['max']:.2f} | {s['iters']:.0f} | "
            f"{s['verified']}/{s['of']} | {s['mid'] * 100:.2f}%"
        )

    print(
        "\n| N | gaits | solver | cold ok | cold median s | cold max s | cold iters | cold verified | "
        "cold worst mid-point residual / mg | warm ok | warm median s | warm max s | warm iters | "
        "warm verified | warm worst mid / mg | eval share (cold) | eval share (warm) | "
        "median ms / iteration (cold / warm) |"
    )
    print("|" + "---|" * 18)
    for n, kind, name, c, w in rows:
        ev = f"{c['eval'] * 100:.0f}%" if c else "-"
        evw = f"{w['eval'] * 100:.0f}%" if w else "-"
        pit = " / ".join(f"{s['per_it'] * 1e3:.0f}" if s else "-" for s in (c, w))
        print(f"| {n} | {kind} | {name} | {cell(c)} | {cell(w)} | {ev} | {evw} | {pit} |")
    for (n, name), t in cold_all.items():
        if t:
            print(f"N={n} {name}: cold median over all {len(t)} converged commands {statistics.median(t):.2f} s")
    by = {(n, k, name): (c, w) for n, k, name, c, w in rows}
    for b in baselines:
        for n, k, name, c, w in rows:
            if name == "ours" and (n, k, f"baseline: {b}") in by:
                bc, bw = by[(n, k, f"baseline: {b}")]
                parts = []
                if c and bc:
                    parts.append(f"cold median {bc['median'] / c['median']:.2f}x")
                if w and bw:
                    parts.append(f"warm median {bw['median'] / w['median']:.2f}x")
                if parts:
                    print(f"N={n} {k}: speed-up over the {b} baseline (measured in this run): " + ", ".join(parts))
    return 0


if __name__ == "__main__":
    sys.exit(main())
