"""Throughput of the RL environment vs. the physics ceiling, measured in the same run.

* env: ``HumanoidEnv.step`` with rewards (preset gait2, all terms) and gait-library
  references (a synthetic library for the current robot), pushes and domain
  randomisation on — policy steps per second (N envs x steps / wall time);
  actions are fixed random arrays (no network).
* ceiling: ``mujoco.rollout`` (persistent thread pool, same thread count) of the
  same compiled model, same physics substeps per policy step, zero control.
* physics only: the env's own ``mujoco.batch.Batch.step`` calls alone.

Prints medians over repeats and the env/ceiling ratio (goal >= 0.8 and >= 3000
policy steps/s at 1 kHz), and writes the section "## RL environment
throughput" of docs/benchmarks.md (other sections are left as they are).

``--backend warp [--device cuda|cpu]`` measures the same environment on MuJoCo Warp
instead: *env* (the full step on torch tensors on the device), *physics only*
(``mujoco_warp`` stepping alone, the ceiling of this backend) and *with PPO* (rollout
plus rsl-rl update of the fast recipe, end to end, samples/s); section "## RL
environment throughput on MuJoCo Warp".

    python benchmarks/env_throughput.py [--envs 512] [--steps 10] [--repeats 7]
           [-j 0] [--pd-hz 1000 500] [--no-write]
    python benchmarks/env_throughput.py --backend warp [--device cuda] [--envs 1024 4096 8192]
           [--pd-hz 250]
"""

from __future__ import annotations

import argparse
import os
import platform
import re
import sys
import tempfile
import time
from dataclasses import replace

import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, os.path.join(ROOT, "python"))

import mujoco
import mujoco.rollout
from tqdm import tqdm

from gaitopt.atomic import atomic_write_text
from gaitopt.cliargs import Parser, add_jobs
from gaitopt.gaits.synthetic import write_synthetic_library
from gaitopt.robot import load_robot
from rl.config import apply_preset, default_config
from rl.env import HumanoidEnv

SECTION = "## RL environment throughput"
WARP_SECTION = "## RL environment throughput on MuJoCo Warp"


def _full_states(env) -> np.ndarray:
    """(N, nstate) mjSTATE_FULLPHYSICS of every simulation of the env (for the rollout ceiling)."""
    m = env.model
    spec = mujoco.mjtState.mjSTATE_FULLPHYSICS
    out = np.zeros((env.num_envs, mujoco.mj_stateSize(m, spec)))
    d = mujoco.MjData(m)
    for i in range(env.num_envs):
        env.batch.get_data(i, d)
        mujoco.mj_getState(m, d, out[i], spec)
    return out


def measure(robot, library: str, n: int, pd_hz: float, steps: int, repeats: int, threads: int, bar) -> dict:
    """Interleaved repeats of (env, physics only, rollout ceiling) from the same states; medians."""
    cfg = apply_preset(default_config(), "gait2").env
    cfg = replace(
        cfg,
        num_envs=n,
        library=library,
        sim_threads=threads,
        reference_state_init=0.5,
        control=replace(cfg.control, pd_hz=pd_hz),
    )
    env = HumanoidEnv(cfg, seed=0)
    rng = np.random.default_rng(0)
    actions = [rng.normal(scale=0.3, size=(n, env.num_actions)) for _ in range(steps)]
    nthread = env.batch.nthread
    model = env.model
    data = [mujoco.MjData(model) for _ in range(max(nthread, 1))]
    nstep = steps * env.decimation
    ctrl = np.zeros((n, nstep, model.nu))
    state = np.empty((n, nstep, mujoco.mj_stateSize(model, mujoco.mjtState.mjSTATE_FULLPHYSICS)))
    sens = np.empty((n, nstep, model.nsensordata))
    for a in actions[:3]:
        env.step(a)
    t_env, t_phys, t_roll = [], [], []
    with mujoco.rollout.Rollout(nthread=nthread if nthread > 1 else 0) as ro:
        for _ in range(repeats):
            # ceiling: mujoco.rollout of the same model, same substeps, zero control, from the env's states
            init = _full_states(env)
            t0 = time.perf_counter()
            ro.rollout(model, data, init, ctrl, nstep=nstep, state=state, sensordata=sens)
            t_roll.append(time.perf_counter() - t0)
            bar.update(1)
            t0 = time.perf_counter()
            for a in actions:
                env.step(a)
            t_env.append(time.perf_counter() - t0)
            bar.update(1)
            t0 = time.perf_counter()
            for _ in range(steps):
                env.batch.step(nstep=env.decimation)
            t_phys.append(time.perf_counter() - t0)
            bar.update(1)
    work = n * steps
    t_env, t_phys, t_roll = map(np.asarray, (t_env, t_phys, t_roll))
    out = {
        "envs": n,
        "pd_hz": pd_hz,
        "threads": nthread,
        "env": work / float(np.median(t_env)),
        "physics": work / float(np.median(t_phys)),
        "ceiling": work / float(np.median(t_roll)),
        # ratio per repeat (env and ceiling measured back to back), then the median
        "ratio": float(np.median(t_roll / t_env)),
    }
    env.close()
    return out


def pd_rate_speedup(robot, n: int, steps: int, repeats: int, threads: int, bar) -> float:
    """Median per-repeat wall-time ratio of 1 kHz over 500 Hz physics (rollouts back to back, zero control)."""
    from rl.model import build_model

    times = {1000.0: [], 500.0: []}
    setups = {}
    for hz in times:
        model, _ = build_model(robot, hz, ("pelvis",), ("chest",))
        d = mujoco.MjData(model)
        mujoco.mj_resetDataKeyframe(model, d, 0) if model.nkey else mujoco.mj_resetData(model, d)
        mujoco.mj_forward(model, d)
        spec = mujoco.mjtState.mjSTATE_FULLPHYSICS
        x0 = np.zeros(mujoco.mj_stateSize(model, spec))
        mujoco.mj_getState(model, d, x0, spec)
        nstep = steps * int(round(hz / 50.0))
        ctrl = np.tile(d.ctrl, (n, nstep, 1))  # hold the standing targets
        setups[hz] = (model, [mujoco.MjData(model) for _ in range(max(threads, 1))], np.tile(x0, (n, 1)), ctrl, nstep)
    with mujoco.rollout.Rollout(nthread=threads if threads > 1 else 0) as ro:
        for _ in range(repeats):
            for hz, (model, data, init, ctrl, nstep) in setups.items():
                t0 = time.perf_counter()
                ro.rollout(model, data, init, ctrl, nstep=nstep)
                times[hz].append(time.perf_counter() - t0)
            bar.update(1)
    return float(np.median(np.asarray(times[1000.0]) / np.asarray(times[500.0])))


def _synthetic_library(robot, path: str) -> None:
    """A synthetic library of the robot on the training command grid (reference lookups cost the same)."""
    write_synthetic_library(
        path,
        robot.joint_names,
        robot.standing_q,
        robot_hash=robot.model_hash,
        base_height=float(robot.standing_base_height),
        num_samples=100,
        grid_vx=np.round(np.arange(-1.0, 1.0001, 0.1), 3),
        grid_vy=np.round(np.arange(-0.4, 0.4001, 0.1), 3),
    )


def _sync(env) -> None:
    """Wait for the device (CUDA kernels run asynchronously)."""
    env.backend.wp.synchronize_device(env.backend.wp_device)


def measure_warp(
    library: str, n: int, pd_hz: float, steps: int, repeats: int, device: str | None, ppo_iterations: int, bar
) -> dict:
    """Interleaved repeats of (env, mujoco_warp stepping alone) on the warp backend, then PPO end to end."""
    import torch

    cfg = apply_preset(default_config(), "gait2").env
    cfg = replace(cfg, num_envs=n, library=library, reference_state_init=0.5, control=replace(cfg.control, pd_hz=pd_hz))
    env = HumanoidEnv(cfg, seed=0, backend="warp", device=device)
    gen = torch.Generator(device=env.device).manual_seed(0)
    actions = [0.3 * torch.randn(n, env.num_actions, generator=gen, device=env.device) for _ in range(steps)]
    for a in actions[:3]:  # compiles the kernels (and captures the CUDA graph)
        env.step(a)
    _sync(env)
    t_env, t_phys = [], []
    for _ in range(repeats):
        t0 = time.perf_counter()
        for a in actions:
            env.step(a)
        _sync(env)
        t_env.append(time.perf_counter() - t0)
        bar.update(1)
        t0 = time.perf_counter()
        for _ in range(steps):
            env.backend.step(env.decimation)
        _sync(env)
        t_phys.append(time.perf_counter() - t0)
        bar.update(1)
    work = n * steps
    t_env, t_phys = np.asarray(t_env), np.asarray(t_phys)
    out = {
        "envs": n,
        "pd_hz": pd_hz,
        "device": env.device,
        "env": work / float(np.median(t_env)),
        "physics": work / float(np.median(t_phys)),
        "ratio": float(np.median(t_phys / t_env)),
        "ppo": float("nan"),
    }
    if ppo_iterations > 0:
        out["ppo"] = ppo_throughput(env, ppo_iterations)
    bar.update(1)
    env.close()
    return out


def ppo_throughput(env, iterations: int) -> float:
    """Samples/s of rsl-rl PPO (fast recipe) on ``env``: rollouts and updates, median over iterations."""
    import contextlib
    import io

    import torch
    from rsl_rl.algorithms import PPO

    from rl.train import rsl_rl_config
    from rl.vecenv import RslRlVecEnv

    tcfg = default_config()
    venv = RslRlVecEnv(env)
    with contextlib.redirect_stdout(io.StringIO()):
        alg = PPO.construct_algorithm(venv.get_observations(), venv, rsl_rl_config(tcfg), venv.device)
    obs = venv.get_observations()
    alg.train_mode()
    times = []
    for _ in range(iterations + 1):  # the first iteration warms up
        t0 = time.perf_counter()
        with torch.inference_mode():
            for _ in range(tcfg.ppo.num_steps_per_env):
                obs, rewards, dones, extras = venv.step(alg.act(obs))
                alg.process_env_step(obs, rewards, dones, extras)
            alg.compute_returns(obs)
        alg.update()
        _sync(env)
        times.append(time.perf_counter() - t0)
    return env.num_envs * tcfg.ppo.num_steps_per_env / float(np.median(times[1:]))


def main_warp(a) -> int:
    import warp as wp

    results = []
    load_before = os.getloadavg()[0]
    robot = load_robot()
    with tempfile.TemporaryDirectory() as tmp:
        lib = os.path.join(tmp, "synthetic.h5")
        _synthetic_library(robot, lib)
        combos = [(n, h) for h in a.pd_hz for n in a.envs]
        with tqdm(total=len(combos) * (a.repeats * 2 + 1), desc="warp env throughput", unit="run") as bar:
            for n, h in combos:
                results.append(measure_warp(lib, n, h, a.steps, a.repeats, a.device, a.ppo_iterations, bar))
    load_after = os.getloadavg()[0]
    dev = results[0]["device"]
    card = wp.get_device(dev).name if dev.startswith("cuda") else f"{os.cpu_count()} CPUs ({cpu_name()})"
    import mujoco_warp

    lines = [
        f"Device: `{dev}`, {card}; 1-min load average {load_before:.1f} before, {load_after:.1f} after the run; "
        f"MuJoCo Warp {getattr(mujoco_warp, '__version__', '?')}, Warp {wp.__version__}; "
        f"`python benchmarks/env_throughput.py --backend warp --device {dev} --envs {' '.join(map(str, a.envs))} "
        f"--pd-hz {' '.join(f'{h:g}' for h in a.pd_hz)} --steps {a.steps} --repeats {a.repeats}`, "
        f"{time.strftime('%Y-%m-%d')}. Medians over {a.repeats} repeats of {a.steps} policy steps (50 Hz).",
        "*env*: the full `HumanoidEnv.step` on the warp backend (gait2 rewards, library references, pushes, "
        "randomised friction/mass/armature), torch tensors on the device; *physics only*: its `mujoco_warp` "
        "steps alone, the ceiling of this backend; *with PPO*: rollout + rsl-rl update of the fast recipe "
        f"(networks 256-128-64, 24 steps per env), samples/s end to end, median over {a.ppo_iterations} iterations.",
        "",
        "| PD rate | worlds | env (steps/s) | physics only | env / physics | with PPO (samples/s) |",
        "|---|---|---|---|---|---|",
    ]
    for r in results:
        lines.append(
            f"| {r['pd_hz']:.0f} Hz | {r['envs']} | {r['env']:.0f} | {r['physics']:.0f} | {r['ratio']:.2f} | "
            f"{r['ppo']:.0f} |"
        )
        print(
            f"warp {r['device']} pd {r['pd_hz']:.0f} Hz, {r['envs']} worlds: env {r['env']:.0f} steps/s, "
            f"physics-only {r['physics']:.0f}, ratio {r['ratio']:.2f}, with PPO {r['ppo']:.0f} samples/s"
        )
    if not a.no_write:
        write_section(os.path.join(ROOT, "docs", "benchmarks.md"), "\n".join(lines), WARP_SECTION)
        print("updated docs/benchmarks.md")
    return 0


def cpu_name() -> str:
    try:
        with open("/proc/cpuinfo", encoding="utf-8") as f:
            for line in f:
                if line.startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown cpu"


def write_section(path: str, text: str, section: str = SECTION) -> None:
    old = open(path, encoding="utf-8").read() if os.path.isfile(path) else "# Benchmarks\n"
    pattern = re.compile(rf"^{re.escape(section)}\n.*?(?=^## |\Z)", re.S | re.M)
    body = f"{section}\n\n{text.strip()}\n\n"
    new = pattern.sub(lambda _: body, old) if pattern.search(old) else old.rstrip() + "\n\n" + body
    atomic_write_text(path, new.rstrip() + "\n")


def main(argv=None) -> int:
    p = Parser(description=__doc__.splitlines()[0])
    p.add_argument("--envs", type=int, nargs="+", default=[512], help="numbers of environments to time")
    p.add_argument(
        "--pd-hz",
        type=float,
        nargs="+",
        default=None,
        help="physics rates [Hz] (default: 1000 500; warp: 250, the fast recipe's)",
    )
    p.add_argument("--steps", type=int, default=10, help="policy steps per repeat")
    p.add_argument("--repeats", type=int, default=7, help="timed repeats (medians)")
    add_jobs(p, "MuJoCo threads (0: all CPUs)", default=0)
    p.add_argument("--threads", dest="jobs", type=int, help=argparse.SUPPRESS)
    p.add_argument("--no-write", action="store_true", help="do not update docs/benchmarks.md")
    p.add_argument("--backend", default="mujoco", choices=("mujoco", "warp"), help="physics engine")
    p.add_argument("--device", default=None, help="warp device (default: a GPU if any, else cpu)")
    p.add_argument("--ppo-iterations", type=int, default=3, help="warp: PPO iterations timed end to end (0: none)")
    a = p.parse_args(argv)
    if a.pd_hz is None:
        a.pd_hz = [250.0] if a.backend == "warp" else [1000.0, 500.0]
    if a.backend == "warp":
        if (
            min(a.envs) < 1
            or a.steps < 1
            or a.repeats < 1
            or a.ppo_iterations < 0
            or any(h not in (1000.0, 500.0, 250.0) for h in a.pd_hz)
        ):
            print("error: --envs/--steps/--repeats must be >= 1 and --pd-hz 1000, 500 or 250", file=sys.stderr)
            return 2
        from rl.backend import BackendError

        try:
            return main_warp(a)
        except BackendError as exc:
            print(f"error: {exc}", file=sys.stderr)
            return 2
    if min(a.envs) < 1 or a.steps < 1 or a.repeats < 1 or any(h not in (1000.0, 500.0) for h in a.pd_hz):
        print("error: --envs/--steps/--repeats must be >= 1 and --pd-hz 1000 or 500", file=sys.stderr)
        return 2
    robot = load_robot()
    results = []
    load_before = os.getloadavg()[0]
    with tempfile.TemporaryDirectory() as tmp:
        lib = os.path.join(tmp, "synthetic.h5")
        _synthetic_library(robot, lib)
        combos = [(n, h) for h in a.pd_hz for n in a.envs]
        with tqdm(total=len(combos) * a.repeats * 3 + a.repeats, desc="env throughput", unit="run") as bar:
            for n, h in combos:
                results.append(measure(robot, lib, n, h, a.steps, a.repeats, a.jobs, bar))
            nthreads = results[0]["threads"]
            speedup = pd_rate_speedup(robot, max(a.envs), a.steps, a.repeats, nthreads, bar)
    load_after = os.getloadavg()[0]
    lines = [
        f"Machine: {platform.machine()}, {os.cpu_count()} CPUs ({cpu_name()}), "
        f"shared (1-min load average {load_before:.1f} before, {load_after:.1f} after the run), "
        f"MuJoCo {mujoco.__version__}; `python benchmarks/env_throughput.py "
        f"--envs {' '.join(map(str, a.envs))} --steps {a.steps} --repeats {a.repeats}`, "
        f"{time.strftime('%Y-%m-%d')}. Medians over {a.repeats} repeats of {a.steps} policy steps (50 Hz).",
        "Policy steps/s = envs x policy steps / wall time. *env*: full `HumanoidEnv.step` (gait2 rewards, "
        "library references, pushes, randomised friction/mass); *physics only*: its `mujoco.batch` calls alone; "
        "*ceiling*: `mujoco.rollout` of the same model, same substeps, zero control, same threads, started "
        "from the env's current states. Each repeat times ceiling, env and physics back to back; the ratio is "
        "the median of the per-repeat ratios, so that load from other processes affects both sides alike.",
        "",
        "| PD rate | envs | threads | env (steps/s) | physics only | ceiling (rollout) | env / ceiling |",
        "|---|---|---|---|---|---|---|",
    ]
    for r in results:
        lines.append(
            f"| {r['pd_hz']:.0f} Hz | {r['envs']} | {r['threads']} | {r['env']:.0f} | {r['physics']:.0f} | "
            f"{r['ceiling']:.0f} | {r['ratio']:.2f} |"
        )
        print(
            f"pd {r['pd_hz']:.0f} Hz, {r['envs']} envs, {r['threads']} threads: env {r['env']:.0f} steps/s, "
            f"physics-only {r['physics']:.0f}, ceiling {r['ceiling']:.0f}, ratio {r['ratio']:.2f}"
        )
    k1 = [r for r in results if r["pd_hz"] == 1000.0]
    if k1:
        best = max(k1, key=lambda r: r["env"])
        ok = best["ratio"] >= 0.8 and best["env"] >= 3000
        lines += [
            "",
            f"Goal at 1 kHz (>= 0.8 of ceiling and >= 3000 steps/s): "
            f"{'met' if ok else 'NOT met'} ({best['env']:.0f} steps/s, ratio {best['ratio']:.2f}).",
        ]
    lines += [
        "",
        f"500 Hz vs 1 kHz physics ({max(a.envs)} robots standing on their PD targets, rollouts back to back): "
        f"1 kHz takes {speedup:.2f}x the wall time of 500 Hz for the same simulated time.",
    ]
    print(f"1 kHz / 500 Hz physics wall time: {speedup:.2f}")
    text = "\n".join(lines)
    if not a.no_write:
        write_section(os.path.join(ROOT, "docs", "benchmarks.md"), text)
        print("updated docs/benchmarks.md")
    return 0


if __name__ == "__main__":
    sys.exit(main())
