"""Watch an exported policy walk in MuJoCo: ``python -m rl.play --policy DIR``.

With a display, the MuJoCo viewer (``mujoco.viewer.launch_passive``) shows the policy walking,
and the keyboard sets the command (:data:`KEYS`): Up / Down = forward / back, Left / Right =
turn left / right, ``,`` / ``.`` = step left / right, space = stop.  With ``--video FILE``
(``.gif``, Pillow; ``.mp4`` where imageio-ffmpeg is installed), or without a display, the
commanded walk is rendered offscreen (``mujoco.Renderer``; ``MUJOCO_GL=egl`` unless set, or
``osmesa``) into that file.

The robot, physics and observation are the walking test's (:class:`rl.walktest.MujocoWalkTest`
with :func:`rl.walktest.env_config_for_policy`): one robot, randomisation off, deterministic
actions.  A robot that falls is reset, as in training, and the fall is counted.
"""

from __future__ import annotations

import os
import sys
import threading
import time

import numpy as np

__all__ = ["KEYS", "Commander", "make_player", "render_frames", "write_video", "main"]

#: GLFW key code -> (what it does, change of (vx, vy, yaw rate)); space stops.
KEYS = {
    265: ("forward", (0.1, 0.0, 0.0)),
    264: ("back", (-0.1, 0.0, 0.0)),
    263: ("turn left", (0.0, 0.0, 0.2)),
    262: ("turn right", (0.0, 0.0, -0.2)),
    44: ("step left", (0.0, 0.05, 0.0)),
    46: ("step right", (0.0, -0.05, 0.0)),
}
SPACE = 32
PROG = "python -m rl.play"


class Commander:
    """The velocity command set from the keyboard (thread-safe), kept in the policy's ranges."""

    def __init__(self, command, ranges) -> None:
        self.lo = np.array([r[0] for r in ranges], float)
        self.hi = np.array([r[1] for r in ranges], float)
        self._cmd = np.clip(np.asarray(command, float), self.lo, self.hi)
        self._changed = True
        self._lock = threading.Lock()

    def key(self, keycode: int) -> None:
        """The viewer's key callback."""
        with self._lock:
            if keycode == SPACE:
                self._cmd = np.zeros(3)
            elif keycode in KEYS:
                self._cmd = np.clip(np.round(self._cmd + KEYS[keycode][1], 6), self.lo, self.hi)
            else:
                return
            self._changed = True

    @property
    def command(self) -> np.ndarray:
        with self._lock:
            return self._cmd.copy()

    def take(self) -> np.ndarray | None:
        """The command if it changed since the last call, else None."""
        with self._lock:
            if not self._changed:
                return None
            self._changed = False
            return self._cmd.copy()


def command_ranges(meta: dict) -> list[tuple[float, float]]:
    """The (vx, vy, yaw rate) ranges the policy was trained on (policy.json ``commands``)."""
    c = meta.get("commands") or {}
    return [
        tuple(float(x) for x in c.get(k, d))
        for k, d in (("vx", (-1.0, 1.0)), ("vy", (-0.4, 0.4)), ("yaw_rate", (-1.5, 1.5)))
    ]


def make_player(policy_dir: str, command, seconds: float, robot: str | None = None, library: str | None = None):
    """(env, act, policy metadata) for one robot walking with ``command`` for up to ``seconds``."""
    from rl.config import WalkTestConfig
    from rl.policy import load_policy
    from rl.walktest import MujocoWalkTest, env_config_for_policy, policy_actor

    pol = load_policy(policy_dir)
    cmd = tuple(float(x) for x in command)
    cfg = WalkTestConfig(commands=(cmd,), envs_per_command=1, duration_s=float(seconds), window_s=0.0)
    env = MujocoWalkTest(env_config_for_policy(pol.metadata, robot, library), cfg).env
    env.hold_commands(np.asarray([cmd]))
    return env, policy_actor(pol), pol.metadata


def _sync(env, model, data) -> None:
    import mujoco

    data.qpos[:] = env._qpos[0]
    data.qvel[:] = env._qvel[0]
    mujoco.mj_forward(model, data)


def render_frames(env, act, seconds: float, fps: float, width: int, height: int):
    """Run the commanded walk for ``seconds``; return (frames (T, H, W, 3) uint8, falls, mean
    heading-frame (vx, vy) and yaw rate)."""
    import mujoco

    from rl.walktest import heading_velocity

    model = env.model
    model.vis.global_.offwidth = max(model.vis.global_.offwidth, width)
    model.vis.global_.offheight = max(model.vis.global_.offheight, height)
    data = mujoco.MjData(model)
    renderer = mujoco.Renderer(model, height, width)
    cam = mujoco.MjvCamera()
    cam.type = mujoco.mjtCamera.mjCAMERA_FREE
    cam.distance, cam.azimuth, cam.elevation = 3.2, 135.0, -15.0
    every = max(1, int(round(1.0 / (fps * env.dt))))
    o, v = env.index.base_qpos, env.index.base_qvel
    obs, frames, falls, vel = env.reset(), [], 0, np.zeros(3)
    steps = int(round(seconds / env.dt))
    try:
        for k in range(steps):
            if k % every == 0:
                _sync(env, model, data)
                cam.lookat[:] = [data.qpos[o], data.qpos[o + 1], 0.75]
                renderer.update_scene(data, cam)
                frames.append(renderer.render().copy())
            res = env.step(act(obs))
            obs = res.obs
            falls += int((res.done & ~res.time_out).sum())
            vel += heading_velocity(env._qpos[:, o + 3 : o + 7], env._qvel[:, v : v + 3], env._qvel[:, v + 3 : v + 6])[
                0
            ]
    finally:
        renderer.close()
    return np.stack(frames), falls, vel / max(steps, 1)


def write_video(path: str, frames: np.ndarray, fps: float) -> None:
    """Write (T, H, W, 3) uint8 frames to ``path`` (.gif with Pillow, .mp4 with imageio-ffmpeg), atomically."""
    from gaitopt.atomic import atomic_path

    with atomic_path(path) as tmp:
        if path.lower().endswith(".gif"):
            from PIL import Image

            images = [Image.fromarray(f) for f in frames]
            images[0].save(
                tmp, format="GIF", save_all=True, append_images=images[1:], duration=int(round(1000.0 / fps)), loop=0
            )
        else:
            import imageio.v2 as imageio

            imageio.mimwrite(tmp, list(frames), format="FFMPEG", fps=fps, codec="libx264", macro_block_size=8)


def _have_display() -> bool:
    return sys.platform in ("darwin", "win32") or bool(os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"))


def view(env, act, commander: Commander, seconds: float | None) -> int:
    """The interactive viewer, in real time, until it is closed (or ``seconds`` have passed)."""
    import mujoco
    import mujoco.viewer

    model = env.model
    data = mujoco.MjData(model)
    print(
        "keys: "
        + ", ".join(
            f"{name} = {n}"
            for name, n in (
                ("Up/Down", "forward/back"),
                ("Left/Right", "turn"),
                (",/.", "step left/right"),
                ("space", "stop"),
            )
        )
    )
    obs, falls, t = env.reset(), 0, 0.0
    o = env.index.base_qpos
    with mujoco.viewer.launch_passive(model, data, key_callback=commander.key) as viewer:
        while viewer.is_running() and (seconds is None or t < seconds):
            start = time.perf_counter()
            cmd = commander.take()
            if cmd is not None:
                env.hold_commands(cmd[None, :])
                print(f"command vx {cmd[0]:+.2f} m/s, vy {cmd[1]:+.2f} m/s, yaw rate {cmd[2]:+.2f} rad/s")
            res = env.step(act(obs))
            obs, t = res.obs, t + env.dt
            falls += int((res.done & ~res.time_out).sum())
            with viewer.lock():
                _sync(env, model, data)
                viewer.cam.lookat[:] = [data.qpos[o], data.qpos[o + 1], 0.75]
            viewer.sync()
            time.sleep(max(0.0, env.dt - (time.perf_counter() - start)))
    print(f"{t:.1f} s, falls {falls}")
    return 0


def main(argv=None) -> int:
    """``python -m rl.play``: exit 0, 2 on bad input."""
    from gaitopt.cliargs import Parser

    p = Parser(prog=PROG, description="Watch a policy walk (viewer with keyboard commands, or a video file).")
    p.add_argument("--policy", required=True, help="exported policy directory (or a training run's directory)")
    p.add_argument("--robot", default=None, help="robot directory (default robots/humanoid23)")
    p.add_argument("--library", default=None, help="gait library for the clock (default: policy.json's)")
    p.add_argument("--vx", type=float, default=0.5, help="forward velocity command [m/s]")
    p.add_argument("--vy", type=float, default=0.0, help="lateral velocity command [m/s]")
    p.add_argument("--wz", type=float, default=0.0, help="yaw-rate command [rad/s]")
    p.add_argument(
        "--seconds", type=float, default=None, help="how long (default: 10 s for a video, until the viewer is closed)"
    )
    p.add_argument(
        "--video",
        default=None,
        help="render offscreen to this .gif or .mp4 instead of the viewer (default play.gif without a display)",
    )
    p.add_argument("--fps", type=float, default=25.0, help="video frame rate (at most the policy rate)")
    p.add_argument("--width", type=int, default=480, help="video width [px]")
    p.add_argument("--height", type=int, default=360, help="video height [px]")
    a = p.parse_args(argv)
    if a.video is None and not _have_display():
        a.video = "play.gif"
        print(f"{PROG}: no display: rendering to {a.video}")
    if a.seconds is not None and not (a.seconds > 0 and np.isfinite(a.seconds)):
        p.error(f"--seconds must be positive, got {a.seconds:g}")
    if a.video is not None:
        if not a.video.lower().endswith((".gif", ".mp4")):
            p.error(f"--video {a.video!r}: the file must end in .gif or .mp4")
        if not (0 < a.fps <= 1000) or a.width < 16 or a.height < 16:
            p.error("--fps must be in (0, 1000], --width and --height at least 16")
        if a.video.lower().endswith(".mp4"):
            try:
                import imageio.v2  # noqa: F401
                import imageio_ffmpeg  # noqa: F401
            except ImportError:
                p.error(
                    "--video .mp4 needs imageio and imageio-ffmpeg (pip install imageio imageio-ffmpeg); use a .gif"
                )
        os.environ.setdefault("MUJOCO_GL", "egl")  # before mujoco is imported
    from gaitopt.atomic import OutputPathError, check_output_path
    from rl.policy import PolicyError
    from rl.rundir import policy_dir_of

    seconds = a.seconds if a.seconds is not None else (10.0 if a.video else None)
    try:
        if a.video:
            check_output_path(a.video, "--video")
        policy = policy_dir_of(a.policy)
        from rl.policy import read_policy_json

        ranges = command_ranges(read_policy_json(policy))
        for name, x, (lo, hi) in zip(("--vx", "--vy", "--wz"), (a.vx, a.vy, a.wz), ranges):
            if not lo - 1e-9 <= x <= hi + 1e-9:
                raise ValueError(f"{name} {x:g} is outside the policy's command range [{lo:g}, {hi:g}]")
        env, act, meta = make_player(policy, (a.vx, a.vy, a.wz), seconds or 3600.0, a.robot, a.library)
    except (PolicyError, OutputPathError, OSError, ValueError) as exc:
        print(f"{PROG}: error: {str(exc).splitlines()[0]}", file=sys.stderr)
        return 2
    if a.video is None:
        return view(env, act, Commander((a.vx, a.vy, a.wz), ranges), seconds)
    fps = min(a.fps, 1.0 / env.dt)
    try:
        frames, falls, vel = render_frames(env, act, seconds, fps, a.width, a.height)
    except Exception as exc:  # no working GL backend is an environment problem, one line
        print(
            f"{PROG}: error: offscreen rendering failed (MUJOCO_GL={os.environ.get('MUJOCO_GL')}): "
            f"{type(exc).__name__}: {str(exc).splitlines()[0] if str(exc) else ''}",
            file=sys.stderr,
        )
        return 2
    write_video(a.video, frames, fps)
    print(
        f"{a.video}: {len(frames)} frames at {fps:g} fps, {seconds:g} s of command "
        f"({a.vx:+.2f}, {a.vy:+.2f}, {a.wz:+.2f}); falls {falls}; mean (vx, vy, wz) "
        f"({vel[0]:+.2f}, {vel[1]:+.2f}, {vel[2]:+.2f})"
    )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
