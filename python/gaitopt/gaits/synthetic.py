"""Synthetic gait libraries, in the real library format, for tests and benchmarks.

The trajectories are simple analytic, walking-like functions of the cycle phase
and the command (leg swing growing with vx, lateral sway with vy, counter-swing
of the arms); they are NOT optimised gaits and are not dynamically consistent.
Every file written here carries the root attributes ``synthetic=True`` and
``created_by="gaitopt.synthetic"`` so that it can never be mistaken for an
optimiser output.

The library is exactly mirror-symmetric when the vy grid is symmetric: the
reference at (phase, vx, -vy) equals the reference at (phase + 0.5, vx, vy)
mirrored (left/right swapped, roll/yaw joints negated, feet y negated, base
roll/yaw negated).  To make that exact, the standing pose is symmetrised first.
"""

from __future__ import annotations

import sys
from typing import Sequence

import numpy as np

from gaitopt.cliargs import Parser
from gaitopt.gaits.writer import write_library
from gaitopt.robot.errors import RobotError
from gaitopt.robot.mirror import JointMirror, joint_mirror
from gaitopt.robot.rotations import euler_zyx_to_quat_wxyz
from gaitopt.robot.spec import load_robot

PROG = "python -m gaitopt.gaits.synthetic"

TWO_PI = 2.0 * np.pi


def synthetic_frequency(vx: np.ndarray, vy: np.ndarray) -> np.ndarray:
    """Gait-cycle frequency [Hz] of the synthetic gaits (even in vy)."""
    return 0.9 + 0.4 * np.abs(vx) + 0.5 * vy**2


def _swing(phi: np.ndarray) -> np.ndarray:
    """Smooth (C1) bump, non-zero during the first half of the side's cycle (swing)."""
    return np.maximum(np.sin(TWO_PI * phi), 0.0) ** 2


def _side_offset(kind: str, phi: np.ndarray, vx: np.ndarray, vys: np.ndarray) -> np.ndarray:
    """Joint offset for one side; vys is the lateral command seen by that side."""
    s, c, sw = np.sin(TWO_PI * phi), np.cos(TWO_PI * phi), _swing(phi)
    if kind == "hip_pitch":
        return -(0.08 + 0.3 * vx) * s
    if kind == "knee_pitch":
        return (0.35 + 0.3 * np.abs(vx)) * sw
    if kind == "ankle_pitch":
        return -0.5 * (0.35 + 0.3 * np.abs(vx)) * sw + 0.1 * vx * s
    if kind == "hip_roll":
        return 0.04 * c + 0.25 * vys * sw
    if kind == "ankle_roll":
        return -0.04 * c - 0.1 * vys * sw
    if kind == "hip_yaw":
        return 0.03 * s + 0.05 * vys
    if kind == "shoulder_pitch":
        return (0.1 + 0.3 * vx) * s
    if kind == "shoulder_roll":
        return 0.05 * sw + 0.05 * vys
    if kind == "shoulder_yaw":
        return 0.02 * s
    if kind == "elbow_pitch":
        return 0.1 * c + 0.1 * np.abs(vx)
    return np.zeros_like(phi)


def _center_offset(kind: str, phi: np.ndarray, vx: np.ndarray, vy: np.ndarray) -> np.ndarray:
    """Torso joint offsets: pitch even under mirroring, roll/yaw odd."""
    s = np.sin(TWO_PI * phi)
    if kind == "torso_pitch":
        return 0.03 * vx + 0.02 * np.cos(2 * TWO_PI * phi)
    if kind == "torso_yaw":
        return -0.1 * vx * s + 0.1 * vy
    if kind == "torso_roll":
        return 0.03 * s - 0.05 * vy
    return np.zeros_like(phi)


def _kind(name: str) -> str:
    for prefix in ("left_", "right_"):
        if name.startswith(prefix):
            return name[len(prefix) :]
    return name


def synthetic_mirror(joint_names: Sequence[str]) -> JointMirror:
    """The mirror map of the synthetic trajectories: THE rule of :mod:`gaitopt.robot.mirror`,
    with this generator's parity (it makes roll and yaw joints odd, pitch joints even, by
    name, :func:`synthetic_joints`) standing in for the joint axes."""
    names = list(joint_names)
    return joint_mirror(names, ["x" if ("roll" in n or "yaw" in n) else "y" for n in names])


def synthetic_joints(joint_names: Sequence[str], q0: np.ndarray, phi, vx, vy) -> np.ndarray:
    """Joint positions (..., n) at phase phi (broadcast with vx, vy)."""
    phi, vx, vy = np.broadcast_arrays(*(np.asarray(a, np.float64) for a in (phi, vx, vy)))
    out = np.empty(phi.shape + (len(joint_names),))
    for j, name in enumerate(joint_names):
        kind = _kind(name)
        if name.startswith("left_"):
            off = _side_offset(kind, phi, vx, vy)
        elif name.startswith("right_"):
            sign = -1.0 if ("roll" in kind or "yaw" in kind) else 1.0
            off = sign * _side_offset(kind, phi + 0.5, vx, -vy)
        else:
            off = _center_offset(kind, phi, vx, vy)
        out[..., j] = q0[j] + off
    return out


def _left_foot(phi, vx, vys, period, com_height):
    c = np.cos(TWO_PI * phi)
    x = -0.25 * vx * period * c
    y = 0.1 + 0.02 * c - 0.25 * vys * period * c
    z = -com_height + 0.08 * _swing(phi)
    return np.stack([x, y, z], axis=-1)


def synthetic_feet(phi, vx, vy, com_height: float) -> np.ndarray:
    """(..., 2, 3) left/right sole positions relative to the CoM."""
    period = 1.0 / synthetic_frequency(vx, vy)
    left = _left_foot(phi, vx, vy, period, com_height)
    right = _left_foot(phi + 0.5, vx, -vy, period, com_height) * np.array([1.0, -1.0, 1.0])
    return np.stack([left, right], axis=-2)


def synthetic_base(phi, vx, vy, base_height: float) -> tuple[np.ndarray, np.ndarray]:
    """Base height (...) and orientation quaternion wxyz (..., 4)."""
    s = np.sin(TWO_PI * phi)
    h = base_height - 0.01 * np.cos(2 * TWO_PI * phi) - 0.02 * np.abs(vx)
    quat = euler_zyx_to_quat_wxyz(
        np.stack(np.broadcast_arrays(0.05 * s + 0.1 * vy, 0.02 + 0.05 * vx, 0.03 * s), axis=-1)
    )  # yaw, pitch, roll
    return h, quat


def build_reference(
    joint_names: Sequence[str],
    standing_q: np.ndarray,
    grid_vx: np.ndarray,
    grid_vy: np.ndarray,
    num_samples: int,
    base_height: float,
) -> dict[str, np.ndarray]:
    """Dense ``/reference`` arrays of the synthetic library (see docs/gait-format.md)."""
    phase = np.arange(num_samples) / num_samples
    VX, VY, PH = np.meshgrid(grid_vx, grid_vy, phase, indexing="ij")
    q = synthetic_joints(joint_names, standing_q, PH, VX, VY)
    freq = synthetic_frequency(grid_vx[:, None], grid_vy[None, :])
    h = 1e-6  # central difference; the swing bump is only C1, keep the error at its kink tiny
    dq = (
        (
            synthetic_joints(joint_names, standing_q, PH + h, VX, VY)
            - synthetic_joints(joint_names, standing_q, PH - h, VX, VY)
        )
        / (2 * h)
        * freq[:, :, None, None]
    )
    feet = synthetic_feet(PH, VX, VY, com_height=base_height + 0.05)
    bh, quat = synthetic_base(PH, VX, VY, base_height)
    return {
        "phase": phase,
        "q": q,
        "dq": dq,
        "feet_rel_com": feet,
        "base_height": bh,
        "base_quat": quat,
        "frequency": freq,
        "valid": np.ones(freq.shape, bool),
    }


def _bezier_fit(t: np.ndarray, y: np.ndarray, degree: int) -> np.ndarray:
    """Least-squares Bezier coefficients (n, degree+1) of y (nodes, n) over normalised t."""
    from math import comb

    s = (t - t[0]) / max(t[-1] - t[0], 1e-12)
    basis = np.stack([comb(degree, k) * s**k * (1 - s) ** (degree - k) for k in range(degree + 1)], axis=1)
    coef, *_ = np.linalg.lstsq(basis, y, rcond=None)
    return coef.T


def write_synthetic_library(
    path: str,
    joint_names: Sequence[str],
    standing_q: Sequence[float],
    *,
    robot_name: str = "synthetic",
    robot_hash: str = "synthetic",
    base_height: float = 0.9,
    grid_vx: Sequence[float] = (-1.0, -0.5, 0.0, 0.5, 1.0),
    grid_vy: Sequence[float] = (-0.4, 0.0, 0.4),
    num_samples: int = 64,
    nodes_per_domain: int = 11,
    bezier_degree: int = 5,
    failed_cells: Sequence[tuple[int, int]] = (),
) -> dict[str, np.ndarray]:
    """Write a synthetic library in the library format and return its dense reference arrays.

    Args:
        path: output HDF5 file (written atomically).
        joint_names, standing_q: the robot's joint order and standing pose; the
            pose is symmetrised (q0 <- (q0 + mirror(q0)) / 2) for exact symmetry.
        robot_name, robot_hash: stored in the root attributes.
        base_height: standing base height [m].
        grid_vx, grid_vy: command grid (ascending).
        num_samples: n_s, an even number so that a half-cycle shift is exact.
        failed_cells: (ix, iy) cells written with status "failed" and valid=False.
    """
    names = list(joint_names)
    m = synthetic_mirror(names)
    perm, signs = m.perm, m.sign
    q0 = np.asarray(standing_q, np.float64)
    q0 = 0.5 * (q0 + signs * q0[perm])
    gx, gy = np.asarray(grid_vx, np.float64), np.asarray(grid_vy, np.float64)
    ref = build_reference(names, q0, gx, gy, num_samples, base_height)
    cells = {}
    for ix, vx in enumerate(gx):
        for iy, vy in enumerate(gy):
            failed = (ix, iy) in set(map(tuple, failed_cells))
            if failed:
                ref["valid"][ix, iy] = False
                for k in ("q", "dq", "feet_rel_com", "base_height", "base_quat"):
                    ref[k][ix, iy] = np.nan
            period = 1.0 / float(ref["frequency"][ix, iy])
            cell = {
                "vx": float(vx),
                "vy": float(vy),
                "status": "failed" if failed else "ok",
                "reason": "synthetic failure for tests" if failed else "",
                "period": period,
                "iterations": 0,
                "solve_time": 0.0,
                "objective": 0.0,
                "max_violation": 0.0,
                "domains": [],
            }
            if not failed:
                for d in range(2):
                    phi = np.linspace(0.5 * d, 0.5 * (d + 1), nodes_per_domain)
                    t = phi * period
                    qj = synthetic_joints(names, q0, phi, vx, vy)
                    h, quat = synthetic_base(phi, vx, vy, base_height)
                    pos = np.stack([vx * t, vy * t, h], axis=1)
                    qfull = np.concatenate([pos, quat, qj], axis=1)
                    v = np.gradient(qfull, t, axis=0)
                    vfull = np.concatenate([v[:, :3], np.zeros((len(t), 3)), v[:, 7:]], axis=1)
                    wrench = np.zeros((len(t), 6))
                    wrench[:, 2] = 65.0 * 9.81
                    cell["domains"].append(
                        {
                            "t": t,
                            "q": qfull,
                            "v": vfull,
                            "u": np.zeros((len(t), len(names))),
                            "wrench": wrench,
                            "bezier": _bezier_fit(t, qj, bezier_degree),
                            "phase_min": 0.5 * d,
                            "phase_max": 0.5 * (d + 1),
                        }
                    )
            cells[(ix, iy)] = cell
    write_library(
        path,
        robot_name=robot_name,
        robot_hash=robot_hash,
        created_by="gaitopt.synthetic",
        joint_names=names,
        grid_vx=gx,
        grid_vy=gy,
        reference=ref,
        cells=cells,
        extra_attrs={"synthetic": True, "note": "analytic walking-like trajectories, NOT optimised gaits"},
    )
    return ref


def main(argv: Sequence[str] | None = None) -> int:
    """CLI: ``python -m gaitopt.gaits.synthetic OUT.h5 [--robot DIR]`` (or ``-o/--out OUT.h5``)."""
    p = Parser(prog=PROG, description=__doc__.splitlines()[0])
    p.add_argument("out", nargs="?", default=None, help="library file to write (HDF5)")
    p.add_argument(
        "-o",
        "--out",
        dest="out_flag",
        default=None,
        metavar="OUT",
        help="library file to write (same as the positional)",
    )
    p.add_argument("--robot", default="robots/humanoid23", help="robot directory (for joint names, pose, hash)")
    p.add_argument("--samples", type=int, default=64, help="samples per gait cycle")
    args = p.parse_args(argv)
    out = args.out_flag or args.out
    if not out:
        p.error("the output file is required (OUT or -o/--out)")
    try:
        spec = load_robot(args.robot)
    except RobotError as exc:
        print(f"{PROG}: error: cannot load robot {args.robot!r}: {exc}", file=sys.stderr)
        return 2
    write_synthetic_library(
        out,
        spec.joint_names,
        spec.standing_q,
        robot_name=spec.name,
        robot_hash=spec.model_hash,
        base_height=float(spec.standing_base_height),
        num_samples=args.samples,
        grid_vx=np.round(np.arange(-1.0, 1.0001, 0.1), 3),
        grid_vy=np.round(np.arange(-0.4, 0.4001, 0.1), 3),
    )
    print(f"wrote synthetic library {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
