"""Record the behaviour lock of the RL layer: what two tiny PPO iterations of each preset see.

    python tests/rl/make_behaviour_fixture.py            # rewrite tests/rl/data/behaviour_<preset>.npz
    python tests/rl/make_behaviour_fixture.py --check    # compare with the recorded files, write nothing

``tests/rl/test_rl_behaviour.py`` trains the same runs and compares them with these files: the
observations of every step, the weighted reward of every term at every step (``w * dt *
term``, as ``rl.rewards.combine`` returns it), the summed rewards and dones, and the PPO losses
of each iteration. A change of the RL layer that is meant to keep its behaviour (a
refactoring, a redesign of its modules) must leave them as they are.

Regenerate the files ONLY when a behaviour change is intended (a new reward term, another
observation, another PPO setting, another robot model or gait library), and say so in the
commit that carries them.

Each run: the fast recipe of the preset, 8 environments, 24 steps per environment and
iteration (the recipe's, so that some episodes end and restart in the second iteration), 2
iterations, seed 3, one torch thread and one MuJoCo thread, the gait library
``gaitopt.gaits.synthetic`` writes for the default robot (gait1 and gait2). The runs go
through :func:`rl.train.train`; the quantities are captured by wrapping
``rl.vecenv.RslRlVecEnv.step``, ``rl.rewards.combine`` and ``rsl_rl.algorithms.PPO.update``
(a redesign that renames them moves these hooks, not the recorded numbers).
"""

from __future__ import annotations

import argparse
import contextlib
import json
import os
import sys
import tempfile
from dataclasses import replace

import numpy as np

PRESETS = ("gait1", "gait2", "gait3")
DATA = os.path.join(os.path.dirname(os.path.abspath(__file__)), "data")
NUM_ENVS, STEPS, ITERATIONS, SEED = 8, 24, 2, 3
#: the environments whose observations are kept (all of them feed the PPO losses; the size of the files)
OBS_ENVS = 3
#: observations, rewards and losses must agree to this (absolute and relative). Measured: repeated
#: runs on one machine agree bitwise (in one process, in either preset order, and in two
#: processes; with 1 or 2 torch and MuJoCo threads). The margin is a guess for another CPU's
#: float rounding (other vector instructions in torch's matmuls, another libm), not measured: a
#: rounding difference grows through 48 steps of contact dynamics and a PPO update, so a failure
#: on another machine with small differences everywhere is to be measured there, not widened here
RTOL, ATOL = 1e-5, 1e-6


def fixture_path(preset: str) -> str:
    return os.path.join(DATA, f"behaviour_{preset}.npz")


def write_library(path: str) -> str:
    """The synthetic gait library of the lock (that of tests/rl/conftest.py), for the default robot."""
    from gaitopt.gaits.synthetic import write_synthetic_library
    from gaitopt.robot import load_robot

    robot = load_robot()
    write_synthetic_library(
        path,
        robot.joint_names,
        robot.standing_q,
        robot_name=robot.name,
        robot_hash=robot.model_hash,
        base_height=float(robot.standing_base_height),
        grid_vx=(-1.0, 0.0, 1.0),
        grid_vy=(-0.4, 0.0, 0.4),
        num_samples=32,
    )
    return path


def lock_config(preset: str, out: str, library: str | None, weights: dict[str, float] | None = None, threads: int = 1):
    """The TrainConfig of the lock's run of ``preset`` (``weights`` replace some of the preset's;
    ``threads``: torch's and MuJoCo's, 1 in the lock)."""
    from rl.config import apply_preset, default_config, with_overrides
    from rl.presets import needs_library

    cfg = apply_preset(default_config("fast"), preset)
    cfg = with_overrides(
        cfg,
        num_envs=NUM_ENVS,
        iterations=ITERATIONS,
        out=out,
        seed=SEED,
        library=library if needs_library(cfg.env.rewards.weights) else None,
        sim_threads=threads,
        save_interval=ITERATIONS,
        weights=weights,
    )
    return replace(cfg, torch_threads=threads, walk_test_interval=0, ppo=replace(cfg.ppo, num_steps_per_env=STEPS))


@contextlib.contextmanager
def _captured(record: dict):
    """Wrap the three hooks for the duration of a run, appending what they see to ``record``."""
    from rsl_rl.algorithms import PPO

    import rl.rewards
    from rl.vecenv import RslRlVecEnv

    combine, step, update = rl.rewards.combine, RslRlVecEnv.step, PPO.update

    def combine_hook(terms, weights, dt, only_positive=True):
        total, weighted = combine(terms, weights, dt, only_positive)
        record["terms"].append({k: np.array(v, dtype=np.float64) for k, v in weighted.items()})
        return total, weighted

    def step_hook(self, actions):
        obs, rew, done, extras = step(self, actions)
        record["obs"].append(obs["policy"].cpu().numpy().copy())
        record["reward"].append(rew.cpu().numpy().copy())
        record["done"].append(done.cpu().numpy().copy())
        return obs, rew, done, extras

    def update_hook(self):
        losses = update(self)
        record["losses"].append({k: float(v) for k, v in losses.items() if v is not None})
        return losses

    rl.rewards.combine, RslRlVecEnv.step, PPO.update = combine_hook, step_hook, update_hook
    try:
        yield
    finally:
        rl.rewards.combine, RslRlVecEnv.step, PPO.update = combine, step, update


def run(
    preset: str, library: str | None, weights: dict[str, float] | None = None, threads: int = 1
) -> dict[str, np.ndarray]:
    """Train the lock's run of ``preset``; the arrays the fixture holds (see :func:`compare`)."""
    import torch

    from rl.train import train

    record: dict = {"obs": [], "reward": [], "done": [], "terms": [], "losses": []}
    saved_threads = torch.get_num_threads()
    try:
        with tempfile.TemporaryDirectory(prefix="rl-behaviour-") as out, _captured(record):
            train(lock_config(preset, os.path.join(out, preset), library, weights, threads), progress=False)
    finally:
        torch.set_num_threads(saved_threads)  # train() sets the process's torch threads
    n = ITERATIONS * STEPS
    if not (len(record["obs"]) == len(record["terms"]) == n and len(record["losses"]) == ITERATIONS):
        raise RuntimeError(
            f"the capture hooks saw {len(record['obs'])} steps, {len(record['terms'])} reward "
            f"combinations and {len(record['losses'])} PPO updates, expected {n}, {n} and "
            f"{ITERATIONS}: rl.train no longer goes through them; move the hooks of "
            "tests/rl/make_behaviour_fixture.py, not the recorded numbers"
        )
    names = sorted(record["terms"][0])
    loss_names = sorted(record["losses"][0])
    return {
        "obs": np.stack(record["obs"])[:, :OBS_ENVS],  # (steps, OBS_ENVS, D) float32
        "reward": np.stack(record["reward"]),  # (steps, N) float32
        "done": np.stack(record["done"]),  # (steps, N) bool
        "term_names": np.array(names),
        # (steps, N, T), float32 to keep the files small (the lock's tolerance is above its rounding)
        "terms": np.stack([np.stack([t[k] for k in names], axis=-1) for t in record["terms"]]).astype(np.float32),
        "loss_names": np.array(loss_names),
        "losses": np.array([[d[k] for k in loss_names] for d in record["losses"]]),  # (iterations, L)
    }


def compare(got: dict, want: dict, rtol: float = RTOL, atol: float = ATOL) -> list[str]:
    """What differs between two records (empty if they agree): one line per quantity."""
    problems = []
    for key in ("term_names", "loss_names"):
        if list(got[key]) != list(want[key]):
            problems.append(f"{key}: {list(got[key])} != recorded {list(want[key])}")
    for key in ("obs", "reward", "done", "terms", "losses"):
        a, b = np.asarray(got[key]), np.asarray(want[key])
        if a.shape != b.shape:
            problems.append(f"{key}: shape {a.shape} != recorded {b.shape}")
        elif a.dtype == bool or b.dtype == bool:
            if not np.array_equal(a, b):
                problems.append(f"{key}: {int(np.sum(a != b))} of {a.size} differ")
        elif not np.allclose(a, b, rtol=rtol, atol=atol):
            bad = ~np.isclose(a, b, rtol=rtol, atol=atol)
            first = tuple(int(i) for i in np.argwhere(bad)[0])
            problems.append(
                f"{key}: {int(bad.sum())} of {a.size} differ (max |diff| "
                f"{float(np.max(np.abs(a.astype(np.float64) - b))):.3g}; first at {first}: "
                f"{a[first]!r} vs recorded {b[first]!r})"
            )
    return problems


def max_difference(got: dict, want: dict) -> dict[str, float]:
    """Largest absolute difference of each numeric quantity (to measure determinism)."""
    return {
        k: float(np.max(np.abs(np.asarray(got[k], dtype=np.float64) - np.asarray(want[k], dtype=np.float64))))
        for k in ("obs", "reward", "terms", "losses")
    }


def load(preset: str) -> dict[str, np.ndarray]:
    with np.load(fixture_path(preset), allow_pickle=False) as f:
        return {k: f[k] for k in f.files}


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--check", action="store_true", help="compare with the recorded files; write nothing")
    p.add_argument("--json", default=None, help="also write the records' max differences (--check) here")
    a = p.parse_args(argv)
    from gaitopt.atomic import atomic_path

    failed = False
    diffs = {}
    with tempfile.TemporaryDirectory(prefix="rl-behaviour-lib-") as d:
        library = write_library(os.path.join(d, "synthetic.h5"))
        for preset in PRESETS:
            rec = run(preset, library)
            if a.check:
                problems = compare(rec, load(preset))
                diffs[preset] = max_difference(rec, load(preset))
                print(f"{preset}: {'same' if not problems else 'DIFFERS'} {json.dumps(diffs[preset])}")
                for line in problems:
                    print("  " + line)
                failed |= bool(problems)
            else:
                os.makedirs(DATA, exist_ok=True)
                with atomic_path(fixture_path(preset)) as tmp:
                    with open(tmp, "wb") as f:
                        np.savez_compressed(f, **rec)
                print(f"wrote {fixture_path(preset)} ({os.path.getsize(fixture_path(preset))} bytes)")
    if a.json:
        with open(a.json, "w", encoding="utf-8") as f:
            json.dump(diffs, f, indent=1)
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
