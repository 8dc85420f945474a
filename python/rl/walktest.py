"""The walking test: does a policy walk? (MuJoCo; the PyBullet twin is eval.experiments.walktest.)

A fixed set of commands (vx [m/s], vy [m/s], yaw rate [rad/s]) is held for
``duration_s`` each, on ``envs_per_command`` robots, with domain randomisation
and pushes off and deterministic actions (the policy's mean).  A command
**passes** when no robot falls and, over the last ``window_s``, the mean planar
velocity in the heading frame is within ``lin_tol`` of the command (Euclidean
norm of the (vx, vy) error) and the mean world yaw rate within ``yaw_tol``.
The policy **walks** when every command passes.

The criterion (:func:`judge`) works on plain arrays so that both simulators
use the same code.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from typing import Callable, Sequence

import numpy as np

from gaitopt.gaits.library import recorded_library
from gaitopt.robot.rotations import heading_velocity
from rl.config import WALK_COMMANDS, WalkTestConfig
from rl.env import HumanoidEnv

__all__ = [
    "WALK_COMMANDS",
    "WalkTestConfig",
    "CommandResult",
    "WalkTestResult",
    "heading_velocity",
    "judge",
    "run_commands",
    "MujocoWalkTest",
    "policy_actor",
]


@dataclass
class CommandResult:
    command: tuple[float, float, float]
    passed: bool
    falls: int
    runs: int
    #: mean (vx, vy) in the heading frame and world yaw rate over the window, averaged over the runs
    mean_velocity: tuple[float, float, float]
    #: worst run's planar-velocity error norm [m/s] and yaw-rate error [rad/s]
    lin_error: float
    yaw_error: float


@dataclass
class WalkTestResult:
    results: list[CommandResult] = field(default_factory=list)

    @property
    def pass_fraction(self) -> float:
        return float(np.mean([r.passed for r in self.results])) if self.results else 0.0

    @property
    def walks(self) -> bool:
        return bool(self.results) and all(r.passed for r in self.results)

    def table(self) -> str:
        lines = ["command (vx, vy, wz)   pass  falls  mean (vx, vy, wz)        |e_xy|  |e_wz|"]
        for r in self.results:
            c, m = r.command, r.mean_velocity
            lines.append(
                f"({c[0]:+.1f}, {c[1]:+.1f}, {c[2]:+.1f})     {'yes' if r.passed else 'no ':>4}  "
                f"{r.falls}/{r.runs}    ({m[0]:+.2f}, {m[1]:+.2f}, {m[2]:+.2f})   "
                f"{r.lin_error:.3f}   {r.yaw_error:.3f}"
            )
        lines.append(f"pass fraction {self.pass_fraction:.2f}: {'WALKS' if self.walks else 'does not walk'}")
        return "\n".join(lines)

    def as_dict(self) -> dict:
        return {"walks": self.walks, "pass_fraction": self.pass_fraction, "commands": [vars(r) for r in self.results]}


def judge(cfg: WalkTestConfig, commands: np.ndarray, fell: np.ndarray, mean_vel: np.ndarray) -> WalkTestResult:
    """Apply the criterion to R runs.

    Args:
        commands: (R, 3) each run's command.
        fell: (R,) bool, the robot fell during the run.
        mean_vel: (R, 3) mean heading-frame (vx, vy) and world yaw rate over the window.
    """
    out = WalkTestResult()
    commands, fell, mean_vel = np.asarray(commands, float), np.asarray(fell, bool), np.asarray(mean_vel, float)
    for c in cfg.commands:
        rows = np.flatnonzero(np.all(np.isclose(commands, c), axis=1))
        if rows.size == 0:
            raise ValueError(f"no run of command {c}")
        e_xy = np.linalg.norm(mean_vel[rows, :2] - np.asarray(c[:2]), axis=1)
        e_wz = np.abs(mean_vel[rows, 2] - c[2])
        falls = int(fell[rows].sum())
        # a fallen run's velocities say nothing: judged by the fall alone
        ok = falls == 0 and bool(np.all(e_xy <= cfg.lin_tol)) and bool(np.all(e_wz <= cfg.yaw_tol))
        out.results.append(
            CommandResult(
                command=tuple(float(x) for x in c),
                passed=ok,
                falls=falls,
                runs=int(rows.size),
                mean_velocity=tuple(float(x) for x in mean_vel[rows].mean(axis=0)),
                lin_error=float(e_xy.max()),
                yaw_error=float(e_wz.max()),
            )
        )
    return out


def run_commands(cfg: WalkTestConfig) -> np.ndarray:
    """(R, 3) the command of every run: each command repeated ``envs_per_command`` times."""
    return np.repeat(np.asarray(cfg.commands, dtype=np.float64), cfg.envs_per_command, axis=0)


class MujocoWalkTest:
    """The walking test on the training environment's MuJoCo model (built once, reused).

    Args:
        env_cfg: the training :class:`rl.config.EnvConfig`; the test uses it with
            randomisation off, R = len(commands) x envs_per_command envs and an
            episode at least ``duration_s`` long.
        cfg: the test's settings.
    """

    def __init__(self, env_cfg, cfg: WalkTestConfig = WalkTestConfig(), robot=None, library=None) -> None:
        self.cfg = cfg
        self.commands = run_commands(cfg)
        term = replace(
            env_cfg.termination, episode_length_s=max(env_cfg.termination.episode_length_s, cfg.duration_s + 1.0)
        )
        ecfg = replace(
            env_cfg,
            num_envs=len(self.commands),
            reference_state_init=0.0,
            randomization=replace(env_cfg.randomization, enabled=False),
            termination=term,
            commands=replace(env_cfg.commands, curriculum_start=1.0),
        )
        self.env = HumanoidEnv(ecfg, seed=0, robot=robot, library=library)

    def run(self, act: Callable[[np.ndarray], np.ndarray]) -> WalkTestResult:
        """Run the test with ``act``: (R, D) float32 observations -> (R, n) actions (deterministic)."""
        env, cfg = self.env, self.cfg
        env.reseed(0)
        env.hold_commands(self.commands)
        obs = env.reset()
        steps = int(round(cfg.duration_s / env.dt))
        first = steps - int(round(cfg.window_s / env.dt))
        fell = np.zeros(len(self.commands), dtype=bool)
        vel_sum = np.zeros((len(self.commands), 3))
        o, v = env.index.base_qpos, env.index.base_qvel
        for k in range(steps):
            res = env.step(act(obs))
            obs = res.obs
            fell |= res.done & ~res.time_out
            if k >= first:
                vel_sum += heading_velocity(
                    env._qpos[:, o + 3 : o + 7], env._qvel[:, v : v + 3], env._qvel[:, v + 3 : v + 6]
                )
        env.hold_commands(None)
        return judge(cfg, self.commands, fell, vel_sum / max(steps - first, 1))


def policy_actor(policy) -> Callable[[np.ndarray], np.ndarray]:
    """Deterministic numpy actor: (R, D) float32 -> (R, n).

    ``policy`` is an rsl-rl model (called on a TensorDict ``{"policy": obs}``; its
    deterministic output, the distribution's mean) or any callable on an (R, D) tensor
    (e.g. :func:`rl.policy.load_policy`'s network).
    """
    import torch
    from tensordict import TensorDict

    wants_dict = type(policy).__module__.startswith("rsl_rl")
    params = list(policy.parameters()) if hasattr(policy, "parameters") else []
    device = params[0].device if params else torch.device("cpu")  # a policy trained on a GPU stays there

    def act(obs: np.ndarray) -> np.ndarray:
        with torch.inference_mode():
            t = torch.from_numpy(np.asarray(obs, dtype=np.float32)).to(device)
            out = policy(TensorDict({"policy": t}, batch_size=[t.shape[0]])) if wants_dict else policy(t)
            return out.detach().cpu().numpy()

    return act


def format_commands(commands: Sequence[Sequence[float]]) -> str:
    return ", ".join(f"({c[0]:g}, {c[1]:g}, {c[2]:g})" for c in commands)


def env_config_for_policy(meta: dict, robot_dir: str | None = None, library: str | None = None):
    """The :class:`rl.config.EnvConfig` an exported policy was trained with (rates, scales, library)."""
    from rl.config import ObservationScales, apply_preset, default_config

    base = apply_preset(default_config("paper"), "gait3").env  # rewards are not judged here
    c = meta["control"]
    control = replace(
        base.control,
        policy_hz=float(c["policy_hz"]),
        pd_hz=float(c["pd_hz"]),
        action_scale=float(c["action_scale"]),
        action_clip=float(c["action_clip"]),
    )
    lib = (
        library
        if library
        else (recorded_library(meta.get("library"), robot_dir) if meta.get("gait_frequency") == "library" else None)
    )
    commands = base.commands
    if meta.get("gait_frequency") not in (None, "library"):
        commands = replace(commands, default_gait_frequency=float(meta["gait_frequency"]))
    return replace(
        base,
        control=control,
        commands=commands,
        library=lib,
        robot_dir=robot_dir or base.robot_dir,
        observation=ObservationScales(**meta.get("observation_scales", {})),
    )


def main(argv=None) -> int:
    """``python -m rl.walktest --policy DIR``: the walking test in MuJoCo (exit 0 walks, 1 not, 2 bad input)."""
    import json
    import sys

    from gaitopt.cliargs import Parser

    p = Parser(prog="python -m rl.walktest", description="The walking test in MuJoCo.")
    p.add_argument(
        "--policy",
        required=True,
        help="exported policy directory (policy.json, actor.pt) or a training run's directory (its policy/)",
    )
    p.add_argument("--robot", default=None, help="robot directory (default robots/humanoid23)")
    p.add_argument("--library", default=None, help="gait library for the clock (default: policy.json's)")
    p.add_argument("--json", default=None, help="write the result as JSON here")
    a = p.parse_args(argv)
    from gaitopt.atomic import OutputPathError, atomic_write_text, check_output_path
    from rl.policy import PolicyError, load_policy
    from rl.rundir import policy_dir_of

    a.policy = policy_dir_of(a.policy)
    try:  # the output path, policy.json and every file it lists (load_policy), before the test runs
        if a.json:
            check_output_path(a.json, "--json")
        pol = load_policy(a.policy)
        wt = MujocoWalkTest(env_config_for_policy(pol.metadata, a.robot, a.library))
    except (PolicyError, OutputPathError, OSError, ValueError) as exc:
        print(f"python -m rl.walktest: error: {str(exc).splitlines()[0]}", file=sys.stderr)
        return 2
    res = wt.run(policy_actor(pol))
    print(res.table())
    if a.json:
        atomic_write_text(a.json, json.dumps(res.as_dict(), indent=1))
    return 0 if res.walks else 1


if __name__ == "__main__":
    raise SystemExit(main())
