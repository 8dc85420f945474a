"""Does compiling CasADi's generated C pay for the gait NLP?  Measured, not assumed.

The solver evaluates, at every Ipopt iteration, the constraint Jacobian and the
Lagrangian Hessian of the NLP; their cost is dominated by the per-node inverse
dynamics (Pinocchio RNEA on casadi::SX, from ``gaitopt._core``).  This script takes that
kernel for the bundled robot -- RNEA(q, v, a), its Jacobian in (q, v, a) and the Hessian
of lambda' RNEA -- and times, in one run:

* CasADi's virtual machine (what ``gaitopt`` uses: the NLP is expanded to one SX graph);
* the same functions generated as C (``casadi.CodeGenerator``), compiled with the system
  C compiler at -O1 and loaded with ``casadi.external``;

and prints the compile time, the per-call medians and the ratio.  Combined with the
share of solve time spent in function evaluation (``benchmarks/solve.py``) it gives the
expected saving per solve, against the compile cost per NLP variant.

``--node VX VY`` measures instead the whole per-node constraint function of the gait NLP for
that command (``GaitProblem.constraint_functions``: inverse dynamics, contact and swing-sole
kinematics, virtual constraints), which is mapped over every node of every domain: its
Jacobian and the Hessian of lambda' node, in the VM and compiled, with their instruction
counts and the totals over the variant's nodes (the NLP's Jacobian and Hessian are ~90 % these
blocks, the rest being the domain-end pieces).

Output also in benchmarks/results/codegen[_node]_<date>.log (--log PATH, --no-log).

    python benchmarks/codegen.py [--repeats 300] [--cc gcc] [--opt -O1] [--node 0.4 0.2]
"""

from __future__ import annotations

import os
import shutil
import statistics
import subprocess
import sys
import tempfile
import time

import casadi as ca
import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "python"))

import results_log  # benchmarks/, the script's own folder
from gaitopt.cliargs import Parser


def kernels():
    from gaitopt import _core as C
    from gaitopt.robot import load_robot

    spec = load_robot()
    model = C.RobotModel.from_urdf(str(spec.urdf_path), list(spec.joint_names), spec.armature)
    rnea = ca.Function.deserialize(C.symbolic_inverse_dynamics(model).decode("latin-1"))
    nv = rnea.size1_in(0)
    q, v, a = (ca.SX.sym(n, nv) for n in ("q", "v", "a"))
    return spec, nv, with_derivatives("rnea", [q, v, a], rnea(q, v, a))


def with_derivatives(name: str, xs: list, y, triu: bool = False) -> list:
    """[y(xs), its Jacobian in all of xs, the Hessian of lam' y] as SX Functions (the last
    takes lam, dim y, after xs; triu: its upper triangle only)."""
    z = ca.vertcat(*[ca.vec(x) for x in xs])
    lam = ca.SX.sym("lam", y.sparsity())
    hess = ca.hessian(ca.dot(lam, y), z)[0]
    return [
        ca.Function(name, xs, [y]),
        ca.Function(name + "_jac", xs, [ca.jacobian(y, z)]),
        ca.Function(name + "_hess", xs + [lam], [ca.triu(hess) if triu else hess]),
    ]


def node_kernels(vx: float, vy: float, nodes: int):
    """(spec, label, node count of the variant, [node, its Jacobian, Hessian of lambda' node])."""
    from gaitopt import _core as C
    from gaitopt import solve as S
    from gaitopt.robot import load_robot

    spec = load_robot()
    model = C.RobotModel.from_urdf(str(spec.urdf_path), list(spec.joint_names), spec.armature)
    opts = S.make_options(C, spec, {"nodes": nodes})
    problem = C.GaitProblem(model, opts)
    variant = problem.variant_for(vx, vy)
    node = ca.Function.deserialize(problem.constraint_functions(vx, vy, 0)["node"].decode("latin-1"))
    xs = [ca.SX.sym(f"in{i}", node.sparsity_in(i)) for i in range(node.n_in())]
    y = ca.vertcat(*[ca.vec(o) for o in node.call(xs)])
    per_domain = 2 * nodes - 1 if opts.collocation == "hermite-simpson" else nodes  # + mid-points
    count = per_domain * (2 if variant.two_domain else 1)
    return spec, variant, count, with_derivatives("node", xs, y, triu=True)


def time_calls(fun, args, repeats: int) -> float:
    for _ in range(5):
        fun(*args)
    ts = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        fun(*args)
        ts.append(time.perf_counter() - t0)
    return statistics.median(ts)


def main(argv=None) -> int:
    p = Parser(description=__doc__.splitlines()[0])
    p.add_argument("--repeats", type=int, default=300, help="timed evaluations per kernel")
    p.add_argument("--cc", default=os.environ.get("CC", "gcc"), help="C compiler of the generated code")
    p.add_argument("--opt", default="-O1", help="optimisation flag of the generated code")
    p.add_argument(
        "--node",
        type=float,
        nargs=2,
        metavar=("VX", "VY"),
        default=None,
        help="measure the gait NLP's per-node constraint function for this command instead",
    )
    p.add_argument("--nodes", type=int, default=16, help="N of that NLP")
    results_log.add_arguments(p, "codegen")
    a = p.parse_args(argv)
    with results_log.tee(a, "codegen" if a.node is None else "codegen_node"):
        return run_benchmark(a)


def run_benchmark(a) -> int:
    if shutil.which(a.cc) is None:
        print(f"error: no C compiler {a.cc!r}", file=sys.stderr)
        return 2
    rng = np.random.default_rng(0)
    count = 0
    if a.node is None:
        spec, nv, funs = kernels()
        x = [rng.normal(size=nv) * 0.3 for _ in range(4)]
        label = f"nv = {nv}"
    else:
        spec, variant, count, funs = node_kernels(a.node[0], a.node[1], a.nodes)
        hess = funs[2]
        x = [rng.normal(size=hess.size_in(i)) * 0.3 for i in range(hess.n_in())]
        label = f"variant {variant} (N = {a.nodes}): {count} node calls per NLP evaluation"
    with tempfile.TemporaryDirectory() as tmp:
        cg = ca.CodeGenerator("kernels.c", {"with_header": False})
        for f in funs:
            cg.add(f)
        t0 = time.perf_counter()
        cg.generate(tmp + os.sep)
        t_gen = time.perf_counter() - t0
        src = os.path.join(tmp, "kernels.c")
        so = os.path.join(tmp, "kernels.so")
        t0 = time.perf_counter()
        subprocess.run([a.cc, a.opt, "-shared", "-fPIC", src, "-o", so, "-lm"], check=True)
        t_cc = time.perf_counter() - t0
        size_mb = os.path.getsize(src) / 1e6
        print(
            f"robot {spec.name}, {label}; generated C {size_mb:.1f} MB in {t_gen * 1e3:.0f} ms, "
            f"compiled ({a.cc} {a.opt}) in {t_cc:.1f} s"
        )
        print("| kernel | SX nodes | instructions | CasADi VM (us) | compiled C (us) | VM / C |")
        print("|---|---|---|---|---|---|")
        ratios, totals = [], []
        for f in funs:
            ext = ca.external(f.name(), so)
            args = x[: f.n_in()]
            out_vm, out_c = np.asarray(f(*args)), np.asarray(ext(*args))
            err = float(np.max(np.abs(out_vm - out_c)) / max(1.0, float(np.max(np.abs(out_vm)))))
            if err > 1e-9:
                print(f"error: {f.name()} compiled output differs from the VM by {err:.2e}", file=sys.stderr)
                return 1
            t_vm, t_c = time_calls(f, args, a.repeats), time_calls(ext, args, a.repeats)
            ratios.append(t_vm / t_c)
            totals.append((f.name(), t_vm, t_c))
            print(
                f"| {f.name()} | {f.n_nodes()} | {f.n_instructions()} | {t_vm * 1e6:.1f} | {t_c * 1e6:.1f} | "
                f"{t_vm / t_c:.2f}x |"
            )
    print(
        f"median speed-up of compiled code on these kernels: {statistics.median(ratios):.2f}x "
        f"(Python call overhead included on both sides)"
    )
    if count:
        for name, t_vm, t_c in totals[1:]:
            print(
                f"{name} over the {count} node calls of one NLP evaluation: VM {t_vm * count * 1e3:.1f} ms, "
                f"compiled {t_c * count * 1e3:.1f} ms"
            )
    return 0


if __name__ == "__main__":
    sys.exit(main())
