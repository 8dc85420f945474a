"""rl.play: the keyboard commands, the offscreen video, one-line errors."""

import functools
import os
import subprocess
import sys

import numpy as np
import pytest

from rl.play import KEYS, SPACE, Commander, command_ranges

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
GAIT3 = os.path.join(ROOT, "robots", "humanoid23", "policies", "gait3")
PROBE = (
    "import mujoco\n"
    'xml = \'<mujoco><worldbody><geom type="sphere" size=".1"/></worldbody></mujoco>\'\n'
    "m = mujoco.MjModel.from_xml_string(xml)\n"
    "r = mujoco.Renderer(m, 16, 16); d = mujoco.MjData(m); r.update_scene(d); r.render()\n"
)


def _run(*args, gl=None, cwd=None):
    env = {**os.environ, "PYTHONPATH": os.path.join(ROOT, "python")}
    env.pop("DISPLAY", None)
    env.pop("WAYLAND_DISPLAY", None)
    if gl:
        env["MUJOCO_GL"] = gl
    return subprocess.run(
        [sys.executable, *args], capture_output=True, text=True, env=env, cwd=cwd or ROOT, timeout=120
    )


@functools.lru_cache(maxsize=None)
def _gl_backend():
    """The first offscreen GL backend that renders here (egl, osmesa), or None."""
    for gl in ("egl", "osmesa"):
        if _run("-c", PROBE, gl=gl).returncode == 0:
            return gl
    return None


def test_keys_change_the_command_within_the_ranges():
    c = Commander((0.5, 0.0, 0.0), [(-1.0, 1.0), (-0.4, 0.4), (-1.5, 1.5)])
    assert c.take().tolist() == [0.5, 0.0, 0.0] and c.take() is None
    up, left = (
        next(k for k, v in KEYS.items() if v[0] == "forward"),
        next(k for k, v in KEYS.items() if v[0] == "turn left"),
    )
    for _ in range(8):
        c.key(up)
    assert c.command[0] == 1.0  # clamped to the trained range
    c.key(left)
    c.key(next(k for k, v in KEYS.items() if v[0] == "step right"))
    assert c.take().tolist() == [1.0, -0.05, 0.2]
    c.key(ord("Z"))  # not a command key: nothing changes
    assert c.take() is None
    c.key(SPACE)
    assert c.take().tolist() == [0.0, 0.0, 0.0]


def test_command_ranges_from_policy_json():
    assert command_ranges({"commands": {"vx": [-1, 1], "vy": [-0.4, 0.4], "yaw_rate": [-3, 3]}}) == [
        (-1.0, 1.0),
        (-0.4, 0.4),
        (-3.0, 3.0),
    ]


@pytest.mark.parametrize(
    "args, msg",
    [
        (["--video", "x.avi"], "the file must end in .gif or .mp4"),
        (["--seconds", "-1", "--video", "x.gif"], "--seconds must be positive"),
        (["--vx", "3", "--video", "x.gif"], "--vx 3 is outside the policy's command range [-1, 1]"),
        (["--video", "x.gif", "--policy", "nowhere"], "'nowhere' has no policy.json"),
    ],
)
def test_bad_input_is_one_line(args, msg, tmp_path, monkeypatch, capsys):
    from rl.play import main

    monkeypatch.delenv("MUJOCO_GL", raising=False)  # main sets it for a video: restored after the test
    monkeypatch.chdir(tmp_path)
    try:
        rc = main(["--policy", GAIT3, *args])
    except SystemExit as exc:  # argparse's errors
        rc = exc.code
    err = capsys.readouterr().err
    assert rc == 2 and err.count("\n") == 1 and msg in err and err.startswith("python -m rl.play: error: ")
    assert not os.listdir(tmp_path)  # nothing written


def test_video_of_the_commanded_walk(tmp_path):
    gl = _gl_backend()
    if gl is None:
        pytest.skip("no offscreen GL backend (egl, osmesa) works here")
    from PIL import Image

    out = tmp_path / "walk.gif"
    r = _run(
        "-m",
        "rl.play",
        "--policy",
        GAIT3,
        "--vx",
        "0.5",
        "--seconds",
        "1",
        "--fps",
        "10",
        "--width",
        "96",
        "--height",
        "72",
        "--video",
        str(out),
        gl=gl,
    )
    assert r.returncode == 0, r.stderr
    assert "10 frames at 10 fps" in r.stdout and "falls 0" in r.stdout
    frames = []
    with Image.open(out) as im:
        assert im.n_frames == 10 and im.size == (96, 72)
        for i in (0, 9):
            im.seek(i)
            frames.append(np.asarray(im.convert("RGB"), dtype=float))
    # a lit scene (not a blank buffer) in which the robot moved
    assert all(f.std() > 10 for f in frames)
    assert np.abs(frames[0] - frames[1]).mean() > 0.5


def test_viewer_loop_follows_the_keys(monkeypatch, capsys):
    """The viewer's loop with a stand-in for the window: key presses become held commands."""
    import contextlib

    import mujoco.viewer

    from rl.play import make_player, view

    env, act, meta = make_player(GAIT3, (0.0, 0.0, 0.0), 60.0)
    seen = []

    class FakeViewer:
        cam = mujoco.MjvCamera()

        def __init__(self, key_callback):
            self.key, self.frames = key_callback, 0

        def is_running(self):
            return self.frames < 30

        def lock(self):
            return contextlib.nullcontext()

        def sync(self):
            self.frames += 1
            seen.append(env.commands[0].tolist())
            if self.frames == 10:
                self.key(265)  # Up: forward
            if self.frames == 20:
                self.key(SPACE)

    monkeypatch.setattr(
        mujoco.viewer,
        "launch_passive",
        lambda model, data, key_callback: contextlib.nullcontext(FakeViewer(key_callback)),
    )
    monkeypatch.setattr("time.sleep", lambda s: None)
    c = Commander((0.0, 0.0, 0.0), command_ranges(meta))
    assert view(env, act, c, None) == 0
    assert seen[5] == [0.0, 0.0, 0.0] and seen[15] == [0.1, 0.0, 0.0] and seen[25] == [0.0, 0.0, 0.0]
    assert "command vx +0.10 m/s" in capsys.readouterr().out and env.episode_length[0] == 30
