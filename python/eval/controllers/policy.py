"""An exported RL policy (``policy.json`` + weights / TorchScript / ONNX) as a Controller.

The observation is built by :func:`rl.observation.build_observation` -- the
code the MuJoCo training environment uses -- from the PyBullet state in the
same conventions (quaternion wxyz, base linear velocity world, angular
velocity body, joints relative to the standing pose).  The phase advances by
``f * dt`` after every policy step, f the gait frequency of the command
(from the gait library when the policy was trained with one, else the
constant in ``policy.json``), as in ``rl.env``.

Every backend loads only what ``rl.policy`` has checked: ``policy.json`` (its own hash when
sealed) and the SHA-256 of every file it lists, whichever file the backend runs; a corrupt
file is refused with a one-line :class:`~eval.EvalError` naming it.
Before anything runs, the metadata is checked against the robot and the
harness; a mismatch is refused with a one-line :class:`~eval.EvalError`:
robot model hash, joint names / order, number of actions, observation layout
and size, and the policy rate (must divide the harness's 1 kHz physics rate).
The PD loop runs at every physics step whatever rate the policy was trained at:
MuJoCo's position actuators integrate the PD implicitly, the continuous law that
PyBullet's explicit 1 kHz loop approximates (holding the torque for 4 ms instead,
as a 250 Hz loop would, makes PyBullet's stiff ankles unstable: measured, a
policy that stands with the 1 kHz loop falls within 3 s).
"""

from __future__ import annotations

import os

import numpy as np

from eval import EvalError
from eval.sim import JointCommand, RobotState

BACKENDS = ("weights", "torchscript", "onnx")


def read_metadata(policy_dir: str) -> dict:
    """``policy.json`` of a policy directory, checked (rl.policy.read_policy_json; EvalError if
    absent, not JSON, not matching its hash, or not a policy)."""
    from rl.policy import PolicyError, read_policy_json

    if not os.path.isfile(os.path.join(policy_dir, "policy.json")):
        raise EvalError(f"policy {policy_dir!r}: no policy.json")
    try:
        return read_policy_json(policy_dir)
    except PolicyError as exc:
        raise EvalError(f"policy {policy_dir!r}: {exc}") from None


def check_metadata(meta: dict, robot, physics_hz: float, where: str = "policy") -> None:
    """Refuse a policy whose metadata does not match the robot / harness (EvalError, one line)."""
    from rl.observation import observation_layout, observation_size

    try:
        rh = meta["robot"]["model_hash"]
        names = list(meta["joint_names"])
        layout = [(str(a), int(b)) for a, b in meta["observation_layout"]]
        num_obs, num_act = int(meta["num_obs"]), int(meta["num_actions"])
        pd_hz, pol_hz = float(meta["control"]["pd_hz"]), float(meta["control"]["policy_hz"])
    except (KeyError, TypeError, ValueError) as exc:
        raise EvalError(f"{where}: policy.json lacks or has a malformed field ({exc})") from None
    if rh != robot.model_hash:
        raise EvalError(
            f"{where}: robot hash mismatch (policy {str(rh)[:12]}, robot {robot.name} "
            f"{robot.model_hash[:12]}): the policy was trained on another robot model"
        )
    if names != list(robot.joint_names):
        diff = next((i for i, (a, b) in enumerate(zip(names, robot.joint_names)) if a != b), min(len(names), robot.nu))
        raise EvalError(
            f"{where}: joint order mismatch at index {diff} "
            f"(policy {names[diff] if diff < len(names) else '-'}, robot "
            f"{robot.joint_names[diff] if diff < robot.nu else '-'})"
        )
    if num_act != robot.nu:
        raise EvalError(f"{where}: {num_act} actions, the robot has {robot.nu} joints")
    expected = observation_layout(robot.nu)
    if layout != expected or num_obs != observation_size(expected):
        raise EvalError(
            f"{where}: observation size/layout mismatch (policy {num_obs} {layout}, "
            f"rl.observation {observation_size(expected)})"
        )
    if not pd_hz > 0:
        raise EvalError(f"{where}: PD rate mismatch (policy.json gives {pd_hz:g} Hz)")
    dec = physics_hz / pol_hz if pol_hz > 0 else 0.0
    if pol_hz <= 0 or abs(dec - round(dec)) > 1e-9:
        raise EvalError(f"{where}: policy rate {pol_hz:g} Hz does not divide the physics rate {physics_hz:g} Hz")


def observation_from_state(state: RobotState, command, phase: float, prev_action, standing_q, scales) -> np.ndarray:
    """(D,) float32 observation of one :class:`RobotState` via :func:`rl.observation.build_observation`."""
    from rl.observation import build_observation

    return build_observation(
        base_quat=state.base_quat[None],
        base_lin_vel_world=state.base_lin_vel[None],
        base_ang_vel_body=state.base_ang_vel[None],
        joint_q=state.q[None],
        joint_dq=state.dq[None],
        command=np.asarray(command, float)[None],
        phase=np.array([phase]),
        prev_action=np.asarray(prev_action, float)[None],
        standing_q=standing_q,
        scales=scales,
    )[0]


class PolicyController:
    """Runs an exported policy at its rate.

    Args:
        policy_dir: the exported directory (policy.json, actor.pt, policy.ts, policy.onnx).
        robot: :class:`gaitopt.robot.RobotSpec` of the simulated robot.
        library: gait library file for the gait frequency (default: the path in policy.json).
        backend: 'weights' (rl.policy.load_policy, no code from the directory is run),
            'torchscript' (policy.ts) or 'onnx' (policy.onnx, needs onnxruntime).
    """

    #: what changes while it runs (eval.controllers.base.controller_state)
    STATE = ("phase", "prev_action", "frequency")

    def __init__(self, policy_dir: str, robot, library: str | None = None, backend: str = "weights"):
        from rl.observation import ObservationScales

        self.dir = policy_dir
        self.name = os.path.basename(os.path.normpath(policy_dir))
        meta = read_metadata(policy_dir)
        check_metadata(meta, robot, 1.0 / robot.timestep, where=f"policy {policy_dir!r}")
        self.meta = meta
        self.robot = robot
        c = meta["control"]
        self.rate_hz = float(c["policy_hz"])
        self.action_scale = float(c["action_scale"])
        self.action_clip = float(c["action_clip"])
        self.standing_q = np.asarray(meta["standing_q"], float)
        self.kp = np.asarray(meta["pd_gains"]["kp"], float)
        self.kd = np.asarray(meta["pd_gains"]["kd"], float)
        self.scales = ObservationScales(**meta.get("observation_scales", {}))
        try:
            import torch

            torch.set_num_threads(1)  # one trial per process; batch of one
        except ImportError:
            pass
        self._infer = self._load(backend)
        gf = meta.get("gait_frequency", 1.0)
        self._lib = None
        if gf == "library":
            from gaitopt.gaits.library import GaitLibrary, recorded_library

            path = library or recorded_library(meta.get("library"), robot.robot_dir)
            if not path or not os.path.isfile(path):
                named = (meta.get("library") or {}).get("path")
                raise EvalError(
                    f"policy {policy_dir!r} takes its gait frequency from a gait library; "
                    f"pass it with --library (policy.json names {named!r})"
                )

            self._lib = GaitLibrary.open(path)
            self._const_freq = float("nan")
        else:
            self._const_freq = float(gf)
        self.phase = 0.0
        self.frequency = self._freq(np.zeros(3))
        self.prev_action = np.zeros(robot.nu)

    def _load(self, backend):
        if backend not in BACKENDS:
            raise EvalError(f"unknown policy backend {backend!r} (one of {', '.join(BACKENDS)})")
        from rl.policy import PolicyError, load_policy, load_torchscript, onnx_path

        try:  # each checks policy.json and every file it lists first
            if backend == "weights":
                pol = load_policy(self.dir)
                return lambda obs: pol(obs[None])[0]
            if backend == "torchscript":
                import torch

                mod = load_torchscript(self.dir)
                mod.eval()

                def run(obs):
                    with torch.no_grad():
                        return mod(torch.as_tensor(obs[None])).numpy()[0]

                return run
            path = onnx_path(self.dir)
        except PolicyError as exc:
            raise EvalError(f"policy {self.dir!r}: {exc}") from None
        try:
            import onnxruntime as ort  # type: ignore
        except ImportError:
            raise EvalError("the onnx backend needs onnxruntime (pip install onnxruntime)") from None
        sess = ort.InferenceSession(path, providers=["CPUExecutionProvider"])
        return lambda obs: sess.run(None, {"obs": obs[None].astype(np.float32)})[0][0]

    def _freq(self, command) -> float:
        if self._lib is None:
            return self._const_freq
        return float(self._lib.frequency(np.array([command[0]]), np.array([command[1]]))[0])

    def reset(self, state: RobotState, command) -> None:
        self.phase = 0.0
        self.prev_action = np.zeros(self.robot.nu)
        self.frequency = self._freq(command)

    def observe(self, state: RobotState, command) -> np.ndarray:
        """(D,) observation for the current state, phase and previous action."""
        return observation_from_state(state, command, self.phase, self.prev_action, self.standing_q, self.scales)

    def act(self, state: RobotState, command, t: float) -> JointCommand:
        obs = self.observe(state, command)
        a = np.clip(np.asarray(self._infer(obs), float), -self.action_clip, self.action_clip)
        self.prev_action = a
        self.frequency = self._freq(command)
        self.phase = float(np.mod(self.phase + self.frequency / self.rate_hz, 1.0))
        return JointCommand(q_target=self.standing_q + self.action_scale * a, kp=self.kp, kd=self.kd)
