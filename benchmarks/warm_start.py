"""Benchmark of warm starts at a new command (the library's continuation step): ours against
a baseline setting, from the same sources, measured in one run.

Each command (vx, vy) has a source: the converged gait at a neighbouring command 0.1 m/s
away (same variant, as the library's neighbours; solved cold once), faster or slower than
the command. Each setting then gets a fresh GaitProblem (same NLP, its own Ipopt instances)
and warm-starts every command from the same source:

  ours       GaitOptions defaults: monotone barrier from mu = 1e-7 with Ipopt's watchdog
             after 2 shortened steps for up to 6 iterations (warm_watchdog_trigger /
             warm_watchdog_trials), under the stall guard (warm_retry_mu_init = 1e-6);
             derivatives from the compiled node kernels (compiled, or found in the kernel
             cache, before timing)
  --baseline vm (default)
             the same, with the derivatives in CasADi's VM (derivatives = "vm", the path
             before the compiled kernels): the same Ipopt path, so the difference is the
             evaluation time
  --baseline mu1e-6-ipopt-watchdog
             the barrier before the eager watchdog: monotone from mu = 1e-6 towards a
             faster command, from 1e-7 towards a slower one (warm_mu_init_slower) under the
             stall guard, Ipopt's default watchdog (10 shortened steps, 3 iterations);
             derivatives as ours

It prints, per command, iterations / wall time / torque cost of both, whether the guard
restarted ours, and `gaitopt verify` of our gait; then per gait kind (one-step, two-domain)
the median, mean and max of time and iterations and the baseline / ours ratios. The output
is also written to benchmarks/results/warm_start_<date>.log (--log PATH, --no-log).

    python benchmarks/warm_start.py [--nodes 16] [--kind 1d 2d] [--baseline vm|mu1e-6-ipopt-watchdog]
"""

from __future__ import annotations

import os
import statistics
import sys
import time

sys.path.insert(0, os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "python"))

import results_log  # benchmarks/, the script's own folder
from gaitopt.cliargs import Parser

#: (command, source) pairs: sources at vx - 0.1 (faster commands, but for vx < 0) and a few
#: slower forward ones (vx + 0.1, vy - 0.1 towards 0).
COMMANDS = {
    "1d": [
        ((0.3, 0.0), (0.2, 0.0)),
        ((0.6, 0.0), (0.5, 0.0)),
        ((1.0, 0.0), (0.9, 0.0)),
        ((-0.6, 0.0), (-0.7, 0.0)),
        ((0.5, 0.0), (0.4, 0.0)),
        ((0.8, 0.0), (0.7, 0.0)),
        ((-0.4, 0.0), (-0.5, 0.0)),
        ((1.2, 0.0), (1.1, 0.0)),
        ((-0.9, 0.0), (-1.0, 0.0)),
        ((0.5, 0.0), (0.6, 0.0)),
        ((0.9, 0.0), (1.0, 0.0)),
    ],
    "2d": [
        ((0.3, 0.1), (0.2, 0.1)),
        ((0.6, 0.2), (0.5, 0.2)),
        ((0.0, 0.3), (-0.1, 0.3)),
        ((0.4, 0.2), (0.3, 0.2)),
        ((-0.3, 0.1), (-0.4, 0.1)),
        ((0.8, 0.1), (0.7, 0.1)),
        ((-0.5, 0.2), (-0.6, 0.2)),
        ((0.5, -0.1), (0.4, -0.1)),
        ((0.7, -0.3), (0.6, -0.3)),
        ((0.5, 0.2), (0.6, 0.2)),
        ((0.4, 0.1), (0.4, 0.2)),
    ],
}
OURS = ("ours (mu 1e-7, watchdog 2/6, stall guard, compiled kernels)", {"derivatives": "compiled"})
BASELINES = {
    "vm": ("baseline: derivatives in CasADi's VM", {"derivatives": "vm"}),
    "mu1e-6-ipopt-watchdog": (
        "baseline (mu 1e-6 faster, 1e-7 slower, Ipopt's watchdog)",
        {
            "derivatives": "compiled",
            "warm_mu_init": 1e-6,
            "warm_mu_init_slower": 1e-7,
            "warm_watchdog_trigger": 0,
            "warm_watchdog_trials": 0,
        },
    ),
}


def main(argv=None) -> int:
    p = Parser(description=__doc__.splitlines()[0])
    p.add_argument("--nodes", type=int, default=16, help="collocation nodes per step")
    p.add_argument("--kind", nargs="+", choices=sorted(COMMANDS), default=["1d", "2d"], help="command sets")
    p.add_argument("--baseline", choices=sorted(BASELINES), default="vm", help="baseline start")
    results_log.add_arguments(p, "warm_start")
    args = p.parse_args(argv)
    with results_log.tee(args, "warm_start"):
        return run_benchmark(args)


def run_benchmark(args) -> int:
    os.environ.pop("GAITOPT_IPOPT", None)
    from gaitopt import _core as C
    from gaitopt import solve as S
    from gaitopt.robot import load_robot
    from gaitopt.verify import verify_gait

    spec = load_robot()
    model = C.RobotModel.from_urdf(str(spec.urdf_path), list(spec.joint_names), spec.armature)

    def problem(over):
        opts = S.make_options(C, spec, {"nodes": args.nodes})
        for k, v in over.items():
            setattr(opts, k, v)
        return C.GaitProblem(model, opts), opts

    summary = []
    for kind in args.kind:
        cmds = [c for c, _ in COMMANDS[kind]]
        base, _ = problem({})
        t0 = time.time()
        sources = []
        for _, (sx, sy) in COMMANDS[kind]:
            src = base.solve(sx, sy, guess=S.guess_for(C, spec, sx, sy, args.nodes, 0.45), standing_q=spec.standing_q)
            sources.append(src)
        print(
            f"{kind}: {len(cmds)} sources solved cold in {time.time() - t0:.0f} s "
            f"({sum(s.success for s in sources)} converged)",
            flush=True,
        )
        results = {}
        for name, over in (("ours", OURS[1]), ("baseline", BASELINES[args.baseline][1])):
            prob, opts = problem(over)
            for (vx, vy), _src in zip(cmds, sources):
                prob.size(vx, vy)  # build the variant outside the timing
                if opts.derivatives == "compiled":
                    prob.compile_kernels(vx, vy)
            rows = []
            for (vx, vy), src in zip(cmds, sources):
                rows.append(prob.solve(vx, vy, warm=src) if src.success else None)
            results[name] = (rows, opts)
        ours, oopts = results["ours"]
        base_rows, _ = results["baseline"]
        print(
            f"  {'command':<13} {'from':<13} {'ours: it   s    cost     retried verify':<42} baseline: it   s    cost"
        )
        for ((vx, vy), (sx, sy)), r, b in zip(COMMANDS[kind], ours, base_rows):
            slower = "slower" if (vx * vx + vy * vy) < (sx * sx + sy * sy) else "faster"
            if r is None:
                print(f"  ({vx:+.1f},{vy:+.1f})  source did not converge")
                continue
            gait = S.result_to_gait(r, spec)
            gait["options"] = S.options_dict(oopts)
            ok = r.success and verify_gait(gait, spec).ok
            print(
                f"  ({vx:+.1f},{vy:+.1f})   ({sx:+.1f},{sy:+.1f}) {slower}  {r.iterations:>4} "
                f"{r.solve_time:5.2f} {r.objective * 1e3:7.4f}e-3 "
                f"{'yes' if r.retried else 'no ':<7} {'ok' if ok else 'FAIL':<6}"
                f"{b.iterations:>13} {b.solve_time:5.2f} {b.objective * 1e3:7.4f}e-3  "
                f"eval {100 * r.eval_time / r.solve_time:.0f}% / {100 * b.eval_time / b.solve_time:.0f}%",
                flush=True,
            )

        def stats(rows):
            ok = [r for r in rows if r is not None and r.success]
            t = [r.solve_time for r in ok]
            it = [r.iterations for r in ok]
            return {
                "n": len(ok),
                "t_med": statistics.median(t),
                "t_mean": statistics.mean(t),
                "t_max": max(t),
                "it_med": statistics.median(it),
                "it_mean": statistics.mean(it),
                "it_max": max(it),
                "eval": statistics.median(r.eval_time / r.solve_time for r in ok),
                "retried": sum(r.retried for r in ok),
            }

        slower = [(vx * vx + vy * vy) < (sx * sx + sy * sy) for (vx, vy), (sx, sy) in COMMANDS[kind]]
        for label, keep in (
            ("all", lambda i: True),
            ("slower", lambda i, slower=slower: slower[i]),
            ("faster", lambda i, slower=slower: not slower[i]),
        ):
            idx = [i for i in range(len(cmds)) if keep(i)]
            if idx:
                summary.append((f"{kind} {label}", stats([ours[i] for i in idx]), stats([base_rows[i] for i in idx])))

    print(
        "\n| gaits (commands) | setting | converged | median s | mean s | max s | median its | mean its | max its "
        "| eval share | retried |"
    )
    print("|" + "---|" * 11)
    for kind, o, b in summary:
        for name, s in ((OURS[0], o), (BASELINES[args.baseline][0], b)):
            print(
                f"| {kind} | {name} | {s['n']} | {s['t_med']:.2f} | {s['t_mean']:.2f} | {s['t_max']:.2f} | "
                f"{s['it_med']:.0f} | {s['it_mean']:.1f} | {s['it_max']} | {s['eval'] * 100:.0f}% | {s['retried']} |"
            )
    for kind, o, b in summary:
        print(
            f"{kind}: baseline / ours (measured in this run): median time {b['t_med'] / o['t_med']:.2f}x, "
            f"mean time {b['t_mean'] / o['t_mean']:.2f}x, mean iterations {b['it_mean'] / o['it_mean']:.2f}x"
        )
    return 0


if __name__ == "__main__":
    sys.exit(main())
