"""Run an exported walking policy with onnxruntime and numpy alone (no torch, MuJoCo or gaitopt).

Everything comes from the policy directory: ``policy.json`` (observation layout and scales,
joint order, standing pose, action scale and clip, control rate, gait clock) and
``policy.onnx`` (input ``obs`` (B, D) float32, output ``actions`` (B, n)).  Both files are
checked against the hashes in ``policy.json`` before use.

At 50 Hz (``control.policy_hz``), give :meth:`OnnxPolicy.step` the robot's state and the
velocity command; it returns the joint position targets [rad] for the joint PD controllers
(gains in ``policy.json: pd_gains``), in the order of ``policy.json: joint_names``.  The state
is a dict of numpy arrays:

* ``base_quat`` (4,): pelvis orientation, w x y z, world <- body;
* ``base_lin_vel`` (3,): pelvis linear velocity in the **world** frame [m/s] (a state estimator's);
* ``base_ang_vel`` (3,): pelvis angular velocity in the **body** frame [rad/s] (the IMU gyro);
* ``joint_pos``, ``joint_vel`` (n,): joint positions [rad] and velocities [rad/s].

The command is (vx [m/s], vy [m/s], yaw rate [rad/s]) in the pelvis heading frame.

    python examples/deploy_onnx.py robots/humanoid23/policies/gait2 --vx 0.5
"""

from __future__ import annotations

import argparse
import hashlib
import json
import math
import os

import numpy as np
import onnxruntime as ort


def _sha256(path: str) -> str:
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for chunk in iter(lambda: f.read(1 << 20), b""):
            h.update(chunk)
    return h.hexdigest()


def read_metadata(policy_dir: str) -> dict:
    """policy.json, checked: its own hash when it is sealed (sha256 of its canonical JSON
    without the ``sha256`` key: sorted keys, no spaces, UTF-8)."""
    with open(os.path.join(policy_dir, "policy.json"), encoding="utf-8") as f:
        meta = json.load(f)
    if "sha256" in meta:
        body = {k: v for k, v in meta.items() if k != "sha256"}
        canon = json.dumps(body, sort_keys=True, separators=(",", ":"), ensure_ascii=False, allow_nan=False)
        if hashlib.sha256(canon.encode("utf-8")).hexdigest() != meta["sha256"]:
            raise ValueError(f"{policy_dir}/policy.json: content does not match its hash")
        meta = body
    if "clock" not in meta:
        raise ValueError(f"{policy_dir}/policy.json has no clock table (python -m rl.policy_meta add-clock)")
    return meta


def clock_frequency(clock: dict, vx: float, vy: float) -> float:
    """The gait-cycle frequency [Hz] for the command: constant, or bilinear in (vx, vy) on the
    table's grid with the command clamped to it, rounded as the table says."""
    if clock["kind"] == "constant":
        return float(clock["frequency"])
    if clock["kind"] != "bilinear":
        raise ValueError(f"unknown clock kind {clock['kind']!r}")
    table = np.asarray(clock["frequency"], np.float64)

    def axis(grid, x):
        g = np.asarray(grid, np.float64)
        if len(g) == 1:
            return 0, 0, 0.0
        x = min(max(float(x), g[0]), g[-1])
        i = int(min(max(np.searchsorted(g, x, side="right") - 1, 0), len(g) - 2))
        return i, i + 1, (x - g[i]) / (g[i + 1] - g[i])

    i0, i1, wx = axis(clock["grid_vx"], vx)
    j0, j1, wy = axis(clock["grid_vy"], vy)
    f = (
        (1 - wx) * (1 - wy) * table[i0, j0]
        + (1 - wx) * wy * table[i0, j1]
        + wx * (1 - wy) * table[i1, j0]
        + wx * wy * table[i1, j1]
    )
    return float(np.float32(f)) if clock.get("rounding") == "float32" else float(f)


def _rotate_inverse(q: np.ndarray, v: np.ndarray) -> np.ndarray:
    """World-frame vector v into the body frame of the wxyz quaternion q: R(q)^T v."""
    w, u = q[0], q[1:4]
    return v * (2.0 * w * w - 1.0) - 2.0 * w * np.cross(u, v) + 2.0 * u * np.dot(u, v)


class OnnxPolicy:
    """A walking policy for one robot: :meth:`step` once per policy period."""

    def __init__(self, policy_dir: str) -> None:
        meta = read_metadata(policy_dir)
        onnx = meta["files"]["onnx"]
        path = os.path.join(policy_dir, onnx["name"])
        if _sha256(path) != onnx["sha256"]:
            raise ValueError(f"{path}: sha256 differs from the one in policy.json")
        self.meta = meta
        self.layout = [(str(name), int(size)) for name, size in meta["observation_layout"]]
        self.scales = meta["observation_scales"]
        self.joint_names = list(meta["joint_names"])
        self.standing_q = np.asarray(meta["standing_q"], np.float64)
        c = meta["control"]
        self.dt = 1.0 / float(c["policy_hz"])
        self.action_scale, self.action_clip = float(c["action_scale"]), float(c["action_clip"])
        self.clock = meta["clock"]
        self.session = ort.InferenceSession(path, providers=["CPUExecutionProvider"])
        self.reset()

    def reset(self) -> None:
        """Start of an episode: phase 0, no previous action."""
        self.phase = 0.0
        self.prev_action = np.zeros(len(self.joint_names))

    def observation(self, state: dict, command) -> np.ndarray:
        """The (D,) float32 observation, block by block as ``policy.json: observation_layout`` says."""
        s, n = self.scales, len(self.joint_names)
        q = np.asarray(state["base_quat"], np.float64)
        cmd = np.asarray(command, np.float64)
        ang = 2.0 * math.pi * self.phase
        blocks = {
            "clock": np.array([self.phase, math.sin(ang), math.cos(ang)]),
            "base_lin_vel": _rotate_inverse(q, np.asarray(state["base_lin_vel"], np.float64)) * s["lin_vel"],
            "base_ang_vel": np.asarray(state["base_ang_vel"], np.float64) * s["ang_vel"],
            "projected_gravity": _rotate_inverse(q, np.array([0.0, 0.0, -1.0])),
            "command": cmd * np.array([s["lin_vel"], s["lin_vel"], s["ang_vel"]]),
            "joint_pos": (np.asarray(state["joint_pos"], np.float64) - self.standing_q) * s["joint_pos"],
            "joint_vel": np.asarray(state["joint_vel"], np.float64) * s["joint_vel"],
            "prev_action": self.prev_action,
        }
        parts = []
        for name, size in self.layout:
            if name not in blocks:
                raise ValueError(f"observation block {name!r} is not known to this example")
            b = np.asarray(blocks[name], np.float64).reshape(-1)
            if b.shape[0] != size:
                raise ValueError(
                    f"observation block {name!r} has {b.shape[0]} values, policy.json says {size} ({n} joints)"
                )
            parts.append(b)
        return np.clip(np.concatenate(parts), -s["clip"], s["clip"]).astype(np.float32)

    def act(self, state: dict, command) -> np.ndarray:
        """The raw action (n,) (clipped) for the state; advances the clock by one period."""
        obs = self.observation(state, command)
        out = self.session.run(["actions"], {"obs": obs[None, :]})[0][0]
        a = np.clip(out.astype(np.float64), -self.action_clip, self.action_clip)
        self.prev_action = a
        f = clock_frequency(self.clock, command[0], command[1])
        self.phase = (self.phase + f * self.dt) % 1.0
        return a

    def step(self, state: dict, command) -> np.ndarray:
        """Joint position targets [rad] (n,): standing_q + action_scale * action."""
        return self.standing_q + self.action_scale * self.act(state, command)


def standing_state(policy: OnnxPolicy) -> dict:
    """The state of the robot standing still upright in its standing pose."""
    n = len(policy.joint_names)
    return {
        "base_quat": np.array([1.0, 0.0, 0.0, 0.0]),
        "base_lin_vel": np.zeros(3),
        "base_ang_vel": np.zeros(3),
        "joint_pos": policy.standing_q.copy(),
        "joint_vel": np.zeros(n),
    }


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description="Joint targets of an ONNX policy for a standing robot.")
    p.add_argument("policy", help="exported policy directory (policy.json, policy.onnx)")
    p.add_argument("--vx", type=float, default=0.5)
    p.add_argument("--vy", type=float, default=0.0)
    p.add_argument("--wz", type=float, default=0.0)
    p.add_argument("--steps", type=int, default=3)
    a = p.parse_args(argv)
    pol = OnnxPolicy(a.policy)
    state = standing_state(pol)
    for k in range(a.steps):
        targets = pol.step(state, (a.vx, a.vy, a.wz))
        print(f"step {k}: phase {pol.phase:.3f}, targets[:6] {np.round(targets[:6], 4).tolist()}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
