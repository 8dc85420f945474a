"""The RL layer of a base commit against the working tree's, side by side in one run.

    python benchmarks/rl_ab.py --base de4079f [--rounds 5] [--train-rounds 3]

Each measurement runs in its own process, old and new alternating, so that load from other
processes falls on both alike: *env* policy steps/s of ``HumanoidEnv.step`` (fast gait2, 512
envs, 250 Hz, a synthetic library, 2 MuJoCo threads, fixed random actions), and *train* the
median seconds per PPO iteration of ``rl.train`` (fast gait3, 1024 envs, 20 iterations, from
its TensorBoard timings).  Only the ``rl`` package differs between the two: the base's comes
from ``git archive``, everything below it (gaitopt, MuJoCo) is the installed one.  Prints each
measurement, the medians and the ratios new / old.
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))

#: run in a child: load ``rl`` from RLDIR (bypassing the editable install's finder), then measure
_CHILD = r"""
import os, sys, time, tempfile, shutil, importlib.util
import numpy as np
import gaitopt.arrays, gaitopt.atomic, gaitopt.integrity, gaitopt.gaits.library, gaitopt.gaits.synthetic
import gaitopt.robot, gaitopt.robot.rotations
sys.meta_path[:] = [f for f in sys.meta_path if "editable" not in (repr(f) + type(f).__module__).lower()]
d = os.environ["RLDIR"]
spec = importlib.util.spec_from_file_location("rl", os.path.join(d, "rl", "__init__.py"),
                                              submodule_search_locations=[os.path.join(d, "rl")])
rl = importlib.util.module_from_spec(spec); sys.modules["rl"] = rl; spec.loader.exec_module(rl)
kind, tmp = sys.argv[1], sys.argv[2]
if kind == "env":
    from gaitopt.robot import load_robot
    from rl.config import apply_preset, default_config, with_overrides
    from rl.env import HumanoidEnv
    rb = load_robot()
    lib = os.path.join(tmp, "lib.h5")
    if not os.path.exists(lib):
        gaitopt.gaits.synthetic.write_synthetic_library(lib, rb.joint_names, rb.standing_q, robot_name=rb.name,
            robot_hash=rb.model_hash, base_height=float(rb.standing_base_height), grid_vx=(-1.0, 0.0, 1.0),
            grid_vy=(-0.4, 0.0, 0.4), num_samples=32)
    cfg = with_overrides(apply_preset(default_config("fast"), "gait2"), num_envs=512, library=lib, sim_threads=0)
    env = HumanoidEnv(cfg.env, seed=1)
    acts = [np.random.default_rng(0).normal(0, 0.3, (512, env.num_actions)) for _ in range(10)]
    for a in acts[:3]:
        env.step(a)
    ts = []
    for _ in range(5):
        t = time.perf_counter()
        for a in acts:
            env.step(a)
        ts.append(time.perf_counter() - t)
    print(512 * 10 / float(np.median(ts)))
else:
    from tensorboard.backend.event_processing.event_accumulator import EventAccumulator
    from rl.train import main
    out = os.path.join(tmp, "run")
    shutil.rmtree(out, ignore_errors=True)
    rc = main(["--preset", "gait3", "--envs", "1024", "--iterations", "20", "--walk-test-every", "0",
               "--no-progress", "--out", out])
    ea = EventAccumulator(os.path.join(out, "tb")); ea.Reload()
    sps = [e.value for e in ea.Scalars("perf/collect_steps_per_s")][1:]
    learn = [e.value for e in ea.Scalars("perf/learn_time_s")][1:]
    print(float(np.median([1024 * 24 / c + l for c, l in zip(sps, learn)])) if rc == 0 else "nan")
"""


def measure(rl_parent: str, kind: str, tmp: str) -> float:
    env = dict(os.environ, RLDIR=rl_parent, PYTHONWARNINGS="ignore")
    r = subprocess.run([sys.executable, "-c", _CHILD, kind, tmp], capture_output=True, text=True, env=env, cwd=ROOT)
    try:
        return float(r.stdout.strip().splitlines()[-1])
    except (IndexError, ValueError):
        msg = f"python benchmarks/rl_ab.py: error: the {kind} measurement failed: {r.stderr[-300:]}"
        raise SystemExit(msg) from None


def main(argv=None) -> int:
    p = argparse.ArgumentParser(prog="python benchmarks/rl_ab.py", description=__doc__.splitlines()[0])
    p.add_argument("--base", required=True, help="the commit whose rl package is the old side")
    p.add_argument("--rounds", type=int, default=5, help="env measurements per side")
    p.add_argument("--train-rounds", type=int, default=3, help="training measurements per side (0: none)")
    a = p.parse_args(argv)
    with tempfile.TemporaryDirectory(prefix="rl-ab-") as tmp:
        old = os.path.join(tmp, "old")
        os.makedirs(old)
        arch = subprocess.run(["git", "archive", a.base, "python/rl"], cwd=ROOT, capture_output=True)
        if arch.returncode:
            p.error(f"--base {a.base}: {arch.stderr.decode(errors='replace').strip().splitlines()[-1]}")
        subprocess.run(["tar", "-x", "-C", old, "--strip-components=1"], input=arch.stdout, check=True)
        sides = {"old": old, "new": os.path.join(ROOT, "python")}
        print(f"# rl of {a.base} (old) vs the working tree (new); load average {os.getloadavg()[0]:.2f}")
        for kind, rounds, unit in (("env", a.rounds, "policy steps/s"), ("train", a.train_rounds, "s / iteration")):
            vals = {"old": [], "new": []}
            for i in range(rounds):
                for side, path in sides.items():
                    vals[side].append(measure(path, kind, tmp))
                    print(f"{kind} round {i + 1} {side}: {vals[side][-1]:.3f} {unit}", flush=True)
            if rounds:
                med = {s: statistics.median(v) for s, v in vals.items()}
                ratio = med["new"] / med["old"]
                print(f"{kind}: median old {med['old']:.3f}, new {med['new']:.3f} {unit}; new / old {ratio:.3f}")
        print(f"# load average after {os.getloadavg()[0]:.2f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
