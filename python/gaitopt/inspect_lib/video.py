"""``--video``: kinematic replay of a cell's gait, rendered offscreen by PyBullet's TinyRenderer
(``DIRECT`` mode, ``getCameraImage``), as an animated GIF (Pillow; both imported when a video
is made)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from gaitopt.inspect_lib.table import InspectError, cell_domains
from gaitopt.robot.errors import RobotError
from gaitopt.robot.pybullet import load_body
from gaitopt.robot.rotations import (
    euler_zyx_to_matrix,
    matrix_to_quat_wxyz,
    quat_to_matrix,
    quat_wxyz_to_xyzw,
    quat_xyzw_to_wxyz,
)

__all__ = ["VIEWS", "render_frames", "render_video", "render_strip"]


def _base_pose(qb: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(position, rotation matrix) from [x y z yaw pitch roll] or [x y z qw qx qy qz]."""
    if qb.shape[0] == 6:
        return qb[:3], euler_zyx_to_matrix(qb[3:6])
    return qb[:3], quat_to_matrix(qb[3:7] / np.linalg.norm(qb[3:7]))


#: Camera yaw [deg] of PyBullet's computeViewMatrixFromYawPitchRoll per view (the robot walks along +x).
VIEWS = {"three_quarter": 60.0, "side": 0.0, "front": 90.0}


def _cycle(path: str, ix: int, iy: int, spec):
    """(T, Q, period, displacement per cycle) of a cell's two domains."""
    doms = cell_domains(path, ix, iy, spec)
    if not doms:
        raise InspectError(f"cell {ix}_{iy} has no trajectories to animate")
    t_all, q_all = [], []
    t0 = 0.0
    for name in ("domain0", "domain1"):
        t = doms[name]["t"] - doms[name]["t"][0]
        t_all.append(t + t0)
        q_all.append(doms[name]["q"])
        t0 += t[-1]
    Q = np.concatenate(q_all)
    return np.concatenate(t_all), Q, t0, Q[-1, :2] - Q[0, :2]


def render_frames(
    path: str,
    ix: int,
    iy: int,
    spec,
    times,
    *,
    size: tuple[int, int] = (320, 240),
    view: str = "three_quarter",
    distance: float = 3.0,
):
    """PIL images of a cell's gait at ``times`` [s from the cycle start; later cycles are
    shifted by the cycle's displacement], kinematic replay in PyBullet's TinyRenderer, the
    camera following the pelvis from ``view`` (:data:`VIEWS`)."""
    import pybullet as pb  # only for --video / --strip / --html
    from PIL import Image

    T, Q, period, disp = _cycle(path, ix, iy, spec)
    nb = Q.shape[1] - spec.nu
    cid = pb.connect(pb.DIRECT)
    try:
        try:
            loaded = load_body(pb, spec, cid)
        except RobotError as exc:
            raise InspectError(str(exc)) from None
        body, joints = loaded.body, loaded.joints
        plane = pb.createCollisionShape(pb.GEOM_PLANE, physicsClientId=cid)
        vis = pb.createVisualShape(
            pb.GEOM_BOX, halfExtents=[20, 20, 0.001], rgbaColor=[0.85, 0.85, 0.8, 1], physicsClientId=cid
        )
        pb.createMultiBody(0, plane, vis, [0, 0, -0.001], physicsClientId=cid)
        loc_p, loc_o = loaded.base_inertial
        R_loc = quat_to_matrix(quat_xyzw_to_wxyz(loc_o))
        w, h = size
        frames = []
        for tc in times:
            c, tt = divmod(float(tc), period)
            q = np.array([np.interp(tt, T, Q[:, i]) for i in range(Q.shape[1])])
            q[:2] += c * disp
            p, R = _base_pose(q[:nb])
            # PyBullet places the base by its inertial frame
            pb.resetBasePositionAndOrientation(
                body,
                (p + R @ loc_p).tolist(),
                quat_wxyz_to_xyzw(matrix_to_quat_wxyz(R @ R_loc)).tolist(),
                physicsClientId=cid,
            )
            for j, v in zip(joints, q[nb:]):
                pb.resetJointState(body, j, float(v), physicsClientId=cid)
            target = [float(p[0]), float(p[1]), 0.8]
            pitch = -15.0 if view == "three_quarter" else -5.0
            viewm = pb.computeViewMatrixFromYawPitchRoll(
                target, distance, VIEWS[view], pitch, 0.0, 2, physicsClientId=cid
            )
            proj = pb.computeProjectionMatrixFOV(45.0, w / h, 0.1, 20.0, physicsClientId=cid)
            img = pb.getCameraImage(w, h, viewm, proj, renderer=pb.ER_TINY_RENDERER, physicsClientId=cid)
            rgb = np.reshape(np.asarray(img[2], dtype=np.uint8), (h, w, 4))[:, :, :3]
            frames.append(Image.fromarray(rgb))
    finally:
        pb.disconnect(cid)
    return frames, period


def render_video(
    path: str,
    ix: int,
    iy: int,
    spec,
    out_file: str,
    *,
    cycles: int = 2,
    fps: int = 20,
    size: tuple[int, int] = (320, 240),
) -> int:
    """Kinematic replay of a cell's q trajectory rendered by PyBullet TinyRenderer; GIF. Returns frames."""
    period = _cycle(path, ix, iy, spec)[2]
    n_frames = max(2, int(round(cycles * period * fps)))
    frames, _ = render_frames(path, ix, iy, spec, [k / fps for k in range(n_frames)], size=size)
    out = Path(out_file)
    frames[0].save(out, save_all=True, append_images=frames[1:], duration=int(1000 / fps), loop=0, optimize=False)
    return len(frames)


def render_strip(
    path: str,
    ix: int,
    iy: int,
    spec,
    out_file: str,
    *,
    frames: int = 8,
    size: tuple[int, int] = (200, 300),
    views=("side", "front"),
    label: str | None = None,
) -> int:
    """A PNG frame strip of one gait cycle: ``frames`` evenly spaced instants, one row per view
    (side, front), optional label above. Returns the number of frames per row."""
    from PIL import Image, ImageDraw

    period = _cycle(path, ix, iy, spec)[2]
    times = [period * k / frames for k in range(frames)]
    rows = [render_frames(path, ix, iy, spec, times, size=size, view=v, distance=2.6)[0] for v in views]
    w, h = size
    top = 18 if label else 0
    sheet = Image.new("RGB", (w * frames, h * len(rows) + top), (255, 255, 255))
    for r, row in enumerate(rows):
        for k, im in enumerate(row):
            sheet.paste(im, (k * w, top + r * h))
    if label:
        ImageDraw.Draw(sheet).text((4, 3), label, fill=(0, 0, 0))
    sheet.save(Path(out_file))
    return frames
