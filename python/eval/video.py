"""Offscreen videos of a gait: PyBullet's TinyRenderer (no display needed) -> animated GIF.

:func:`render_walk` runs one controller at a constant command and grabs a
frame every 1/fps s with a camera that follows the pelvis from the side
(3/4 view); frames are written as a GIF with Pillow.
"""

from __future__ import annotations

import numpy as np


def render_walk(trial: dict) -> dict:
    """Trial params: {"vx", "duration", "fps", "width", "height", "path"}; returns {"path", "frames", "fell"}."""
    from PIL import Image

    from eval.experiments.common import get_controller, get_sim, initial_joints

    pr = trial["params"]
    sim = get_sim(trial["robot_dir"])
    ctrl = get_controller(trial["controller"], trial["robot_dir"], trial["library"], trial["backend"])
    p = sim.p
    sim.set_control_rate(ctrl.rate_hz)
    cmd = np.array([pr["vx"], 0.0, 0.0])
    state = sim.reset(q=initial_joints(sim.robot, trial["seed"]))
    ctrl.reset(state, cmd)
    W, H = int(pr.get("width", 320)), int(pr.get("height", 240))
    proj = p.computeProjectionMatrixFOV(45, W / H, 0.1, 30)
    frames, fell = [], False
    every = max(1, int(round(ctrl.rate_hz / pr.get("fps", 15))))
    K = int(round(pr["duration"] * ctrl.rate_hz))
    for k in range(K):
        state = sim.state(with_com=False)
        if k % every == 0:
            target = [float(state.base_pos[0]), float(state.base_pos[1]), 0.8]
            view = p.computeViewMatrixFromYawPitchRoll(target, 3.2, 50, -12, 0, 2)
            img = p.getCameraImage(W, H, view, proj, renderer=p.ER_TINY_RENDERER, physicsClientId=sim.cid)
            rgb = np.asarray(img[2], dtype=np.uint8).reshape(H, W, 4)[..., :3]
            frames.append(Image.fromarray(rgb))
        if sim.fallen(state):
            fell = True
            break
        sim.step(ctrl.act(state, cmd, sim.t))
    if frames:
        frames[0].save(
            pr["path"],
            save_all=True,
            append_images=frames[1:],
            loop=0,
            duration=int(1000 / pr.get("fps", 15)),
            optimize=True,
        )
    return {"path": pr["path"], "frames": len(frames), "fell": fell}
