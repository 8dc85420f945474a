"""Cold-start initial guess for the HZD gait optimizer: a heuristic walking cycle by IK.

One cycle is two single-support domains of duration ``T = step_time`` each:
domain0 = right stance (left swings), domain1 = left stance (right swings).
As in the optimizer's ``DomainTrajectory``, each domain's node times ``t``
are measured from the start of that domain (both span ``[0, T]``); the cycle
time of domain1's node k is ``T + t[k]``.  Configuration convention:
:mod:`gaitopt.robot.pinmodel` (``q = [x, y, z, yaw, pitch, roll, joints]``, ``v = dq/dt``).

Heuristic pattern (all in the world frame, yaw = 0):

* pelvis: ``x = vx t``, ``y = vy t - sway sin(pi t / T)`` (toward the stance
  foot: right, -y, in domain0), constant height ``standing_base_height - drop``,
  upright;
* footprints: the stance foot of a domain is under the pelvis at mid-stance
  (plus the standing-pose sole offset, i.e. +-half the nominal stance width
  laterally); consecutive footprints are ``(vx T, vy T)`` apart in the plane,
  so the swing foot travels ``2 vx T`` per step;
* swing sole: flat, horizontal motion by a minimum-jerk blend from the
  previous to the next footprint, height ``clearance * 64 s^3 (1 - s)^3``
  (``clearance`` at mid-step, zero velocity at lift-off and touchdown);
* arms: shoulder pitch counter-swinging the legs, amplitude ``arm_swing * vx``.

Each node is solved by a QP inverse kinematics (:func:`solve_ik`, proxsuite):
the soles' and pelvis 6-D poses as linearised equality constraints, posture
regularisation toward the (arm-swung) standing pose as the cost, joint limits
as bounds, iterated (Gauss-Newton) to convergence, warm-started from the
previous node.  ``v`` and ``a`` are second-order finite differences over the
node times of each domain; ``u`` and ``wrench`` (stance-sole LOCAL frame) are
the unique solution of the inverse dynamics ``rnea(q, v, a) = B u + J^T w``.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np
import pinocchio
import proxsuite

from gaitopt.robot.pinmodel import NB, build_model, frame_id
from gaitopt.robot.spec import RobotSpec

__all__ = ["IKResult", "solve_ik", "walking_guess", "contact_wrench_and_torque"]

_BIG = 1e10


@dataclass
class IKResult:
    """Result of :func:`solve_ik`.

    Attributes:
        q: (nq,) solution.
        residual: worst task error, max(|position error| [m], |angle error| [rad]).
        iterations: Gauss-Newton iterations used.
        converged: residual <= tol.
    """

    q: np.ndarray
    residual: float
    iterations: int
    converged: bool


def _pose_error(oMf: pinocchio.SE3, p_des: np.ndarray, R_des: np.ndarray) -> np.ndarray:
    """(6,) world-aligned error [p_des - p; log3(R_des R^T)]."""
    return np.concatenate([p_des - oMf.translation, pinocchio.log3(R_des @ oMf.rotation.T)])


def solve_ik(
    model: pinocchio.Model,
    data: pinocchio.Data,
    q0: np.ndarray,
    targets: dict[int, tuple[np.ndarray, np.ndarray]],
    q_ref: np.ndarray,
    q_min: np.ndarray,
    q_max: np.ndarray,
    *,
    tol: float = 1e-10,
    max_iter: int = 50,
    max_step: float = 0.5,
) -> IKResult:
    """QP inverse kinematics for 6-D frame pose targets.

    Each iteration solves ``min_dq |dq_j - (q_ref - q)_j|^2 w + mu |dq|^2``
    subject to ``J_f dq = e_f`` for every target frame f (LOCAL_WORLD_ALIGNED
    Jacobian, (6, nv); world-aligned pose error) and
    ``q_min - q_j <= dq_j <= q_max - q_j`` (plus a trust region ``max_step``).
    If that QP fails (e.g. targets unreachable within the limits), the
    iteration falls back to the weighted least-squares version (tasks as a
    cost with weight 1e3).

    Args:
        model, data: from :func:`gaitopt.robot.pinmodel.build_model`.
        q0: (nq,) warm start.
        targets: {frame id: (p (3,), R (3, 3))} world poses.
        q_ref: (nq - 6,) posture reference for the joints.
        q_min, q_max: (nq - 6,) joint limits.
        tol: convergence threshold on the worst task error.
    Returns:
        :class:`IKResult`.
    """
    nv = model.nv
    n_j = nv - NB
    q = np.array(q0, dtype=float)
    q[NB:] = np.clip(q[NB:], q_min, q_max)
    fids = list(targets)
    n_eq = 6 * len(fids)
    w_post, mu = 1.0, 1e-6
    H = mu * np.eye(nv)
    H[NB:, NB:] += w_post * np.eye(n_j)
    qp = proxsuite.proxqp.dense.QP(nv, n_eq, 0, True)
    qp.settings.eps_abs = 1e-12
    qp.settings.verbose = False
    residual = np.inf
    it = 0
    for it in range(max_iter + 1):
        pinocchio.computeJointJacobians(model, data, q)
        pinocchio.updateFramePlacements(model, data)
        A = np.empty((n_eq, nv))
        e = np.empty(n_eq)
        for i, f in enumerate(fids):
            p_des, R_des = targets[f]
            e[6 * i : 6 * i + 6] = _pose_error(data.oMf[f], p_des, R_des)
            A[6 * i : 6 * i + 6] = pinocchio.getFrameJacobian(
                model, data, f, pinocchio.ReferenceFrame.LOCAL_WORLD_ALIGNED
            )
        residual = float(np.max(np.abs(e))) if n_eq else 0.0
        if residual <= tol or it == max_iter:
            break
        g = np.zeros(nv)
        g[NB:] = -w_post * (q_ref - q[NB:])
        lo = np.full(nv, -_BIG)
        hi = np.full(nv, _BIG)
        lo[NB:] = q_min - q[NB:]
        hi[NB:] = q_max - q[NB:]
        lo = np.maximum(lo, -max_step)
        hi = np.minimum(hi, max_step)
        qp.init(H, g, A, e, None, None, None, lo, hi)
        qp.solve()
        dq = np.asarray(qp.results.x)
        ok = qp.results.info.status == proxsuite.proxqp.QPSolverOutput.PROXQP_SOLVED and np.all(np.isfinite(dq))
        if not ok:  # weighted fallback: tasks as a (heavy) cost
            w_task = 1e3
            qpw = proxsuite.proxqp.dense.QP(nv, 0, 0, True)
            qpw.settings.verbose = False
            qpw.init(H + w_task * A.T @ A, g - w_task * A.T @ e, None, None, None, None, None, lo, hi)
            qpw.solve()
            dq = np.asarray(qpw.results.x)
        q = q + dq
        q[NB:] = np.clip(q[NB:], q_min, q_max)
    return IKResult(q=q, residual=residual, iterations=it, converged=residual <= tol)


def contact_wrench_and_torque(
    model: pinocchio.Model, data: pinocchio.Data, q: np.ndarray, v: np.ndarray, a: np.ndarray, stance_frame: int
) -> tuple[np.ndarray, np.ndarray]:
    """Joint torques and stance-sole wrench that realise (q, v, a) exactly.

    Solves the square system ``rnea(q, v, a) = B u + J^T w`` with J the
    (6, nv) LOCAL Jacobian of ``stance_frame``.

    Args:
        q, v, a: (nq,), (nv,), (nv,).
    Returns:
        u (nv - 6,) [N m], w (6,) [fx fy fz mx my mz] in the sole's LOCAL frame.
    """
    tau = pinocchio.rnea(model, data, q, v, a)
    J = pinocchio.computeFrameJacobian(model, data, q, stance_frame, pinocchio.ReferenceFrame.LOCAL)
    # base rows: J_b^T w = tau_b
    w = np.linalg.solve(J[:, :NB].T, tau[:NB])
    u = tau[NB:] - J[:, NB:].T @ w
    return u, w


def _max_base_height(model, data, spec, q_stand, base_xy, footprint, T, clearance, extension):
    """Highest pelvis height keeping hip-to-ankle within ``extension`` of the straight leg.

    Uses the standing-pose offsets hip-pitch joint <- pelvis and ankle-pitch
    joint <- sole (flat sole, upright pelvis).  Returns +inf for robots without
    ``{side}_hip_pitch`` / ``{side}_knee_pitch`` / ``{side}_ankle_pitch`` joints.
    """
    pinocchio.framesForwardKinematics(model, data, q_stand)
    best = np.inf
    ts = np.linspace(0.0, 2 * T, 41)
    for side, sole in zip(("left", "right"), spec.sole_frames):
        ids = [model.getJointId(f"{side}_{j}") for j in ("hip_pitch", "knee_pitch", "ankle_pitch")]
        if any(i >= model.njoints for i in ids):
            return np.inf
        hip, knee, ankle = (data.oMi[i].translation for i in ids)
        base = data.oMi[1].translation
        length = extension * (np.linalg.norm(knee - hip) + np.linalg.norm(ankle - knee))
        hip_off = hip - base
        ankle_off = ankle - data.oMf[model.getFrameId(sole)].translation
        d_max = 0.0
        for t in ts:  # the stance/swing footprints around time t (horizontal distances)
            feet = [footprint(side, k) for k in (-1, 0, 1)]
            h = base_xy(t) + hip_off[:2]
            d_max = max(d_max, min(np.linalg.norm(f + ankle_off[:2] - h) for f in feet))
        # worst case also covers the swing foot midway between footprints (it is lifted)
        if d_max >= length:
            continue
        best = min(best, np.sqrt(length**2 - d_max**2) + ankle_off[2] - hip_off[2])
    return best


def _min_jerk(s: np.ndarray) -> np.ndarray:
    return s**3 * (10.0 - 15.0 * s + 6.0 * s * s)


def walking_guess(
    spec: RobotSpec,
    vx: float,
    vy: float,
    step_time: float,
    nodes: int,
    *,
    clearance: float = 0.05,
    sway: float = 0.02,
    height_drop: float = 0.02,
    arm_swing: float = 0.4,
    max_leg_extension: float = 0.98,
    ik_tol: float = 1e-10,
) -> dict:
    """Heuristic walking cycle (see the module docstring) as an optimizer initial guess.

    Args:
        spec: the robot.
        vx, vy: commanded average base velocity [m/s].
        step_time: duration T of one step (domain) [s]; the period is 2 T.
        nodes: N, nodes per domain (>= 3), uniformly spaced including both ends.
        clearance: swing sole height at mid-step [m].
        sway: lateral pelvis sway amplitude toward the stance foot [m].
        height_drop: pelvis height below ``spec.standing_base_height`` [m]
            (at least; see ``max_leg_extension``).
        max_leg_extension: the pelvis is lowered further, if needed, so that
            every hip-pitch-to-ankle distance of the pattern is at most this
            fraction of the straight-leg length (long / lateral steps).
        arm_swing: shoulder-pitch counter-swing amplitude per m/s of vx [rad s/m].
        ik_tol: IK convergence tolerance (worst pose error, m / rad).
    Returns:
        dict with ``vx, vy, step_time, period, clearance`` and ``domain0``,
        ``domain1``: dicts of ``t (N,)`` (from the domain start), ``q (N, nq)``, ``v (N, nv)``,
        ``a (N, nv)``, ``u (N, n)``, ``wrench (N, 6)``, ``stance``
        ("right"/"left"), ``sole_targets``: {"left"/"right": (N, 3) positions},
        ``ik_residual (N,)``; plus ``ik_residual`` (worst over the cycle),
        ``ik_iterations`` (total), ``ik_converged`` (bool) and ``time`` [s].
    Raises:
        ValueError: bad arguments (one-line message).
    """
    if int(nodes) != nodes or nodes < 3:
        raise ValueError(f"nodes must be an integer >= 3, got {nodes!r}")
    if not (np.isfinite(step_time) and step_time > 0):
        raise ValueError(f"step_time must be > 0, got {step_time!r}")
    if not (np.isfinite(vx) and np.isfinite(vy)):
        raise ValueError("vx and vy must be finite")
    t_start = time.perf_counter()
    nodes = int(nodes)
    T = float(step_time)
    model, data = build_model(spec)
    nq, n_j = model.nq, spec.nu
    f_sole = {"left": frame_id(model, spec.sole_frames[0]), "right": frame_id(model, spec.sole_frames[1])}
    f_pelvis = frame_id(model, spec.base_link)

    # nominal sole offsets from the pelvis in the standing pose (x forward, y lateral)
    z_base = spec.standing_base_height - height_drop
    q_stand = np.concatenate([[0.0, 0.0, spec.standing_base_height, 0.0, 0.0, 0.0], spec.standing_q])
    pinocchio.framesForwardKinematics(model, data, q_stand)
    offset = {s: data.oMf[f].translation[:2].copy() for s, f in f_sole.items()}
    vel = np.array([vx, vy], dtype=float)

    def base_xy(t):
        return vel * t + np.array([0.0, -sway * np.sin(np.pi * t / T)])

    def footprint(side: str, k: int) -> np.ndarray:
        """Footprint k of a side: right stance k at domain 2k, left at 2k+1 (mid-stance times)."""
        t_mid = (2 * k + (0.5 if side == "right" else 1.5)) * T
        return vel * t_mid + offset[side]

    z_base = min(
        z_base, _max_base_height(model, data, spec, q_stand, base_xy, footprint, T, clearance, max_leg_extension)
    )

    # joint indices of the shoulder pitches for the arm counter-swing
    names = list(spec.joint_names)
    arm = {s: names.index(f"{s}_shoulder_pitch") for s in ("left", "right") if f"{s}_shoulder_pitch" in names}
    eye = np.eye(3)
    q_min, q_max = np.asarray(spec.q_min), np.asarray(spec.q_max)

    out: dict = {"vx": float(vx), "vy": float(vy), "step_time": T, "period": 2 * T, "clearance": float(clearance)}
    q_prev = q_stand.copy()
    q_prev[2] = z_base
    total_it, worst = 0, 0.0
    for d, (stance, swing) in enumerate((("right", "left"), ("left", "right"))):
        t_cycle = np.linspace(d * T, (d + 1) * T, nodes)
        s = (t_cycle - d * T) / T
        t = t_cycle - d * T  # node times from the domain start
        p_stance = footprint(stance, 0)
        # swing foot: from its previous footprint to the next one
        k_next = 0 if swing == "left" else 1
        p_from, p_to = footprint(swing, k_next - 1), footprint(swing, k_next)
        Q = np.empty((nodes, nq))
        res = np.empty(nodes)
        soles = {stance: np.empty((nodes, 3)), swing: np.empty((nodes, 3))}
        for k in range(nodes):
            b = base_xy(t_cycle[k])
            m = _min_jerk(s[k])
            p_sw = np.array([*(p_from + m * (p_to - p_from)), clearance * 64.0 * s[k] ** 3 * (1.0 - s[k]) ** 3])
            p_st = np.array([*p_stance, 0.0])
            soles[stance][k], soles[swing][k] = p_st, p_sw
            targets = {
                f_sole[stance]: (p_st, eye),
                f_sole[swing]: (p_sw, eye),
                f_pelvis: (np.array([b[0], b[1], z_base]), eye),
            }
            q_ref = np.array(spec.standing_q, dtype=float)
            # left arm forward (negative pitch) while the left foot is behind
            phase = np.cos(np.pi * t_cycle[k] / T)  # +1 at t = 0 (left foot behind)
            for side, j in arm.items():
                sign = -1.0 if side == "left" else 1.0
                q_ref[j] += sign * arm_swing * vx * phase
            q_ref = np.clip(q_ref, q_min, q_max)
            r = solve_ik(model, data, q_prev, targets, q_ref, q_min, q_max, tol=ik_tol)
            Q[k], res[k] = r.q, r.residual
            total_it += r.iterations
            q_prev = r.q
        worst = max(worst, float(res.max()))
        V = np.gradient(Q, t, axis=0, edge_order=2)
        A = np.gradient(V, t, axis=0, edge_order=2)
        U = np.empty((nodes, n_j))
        W = np.empty((nodes, 6))
        for k in range(nodes):
            U[k], W[k] = contact_wrench_and_torque(model, data, Q[k], V[k], A[k], f_sole[stance])
        out[f"domain{d}"] = {
            "t": t,
            "q": Q,
            "v": V,
            "a": A,
            "u": U,
            "wrench": W,
            "stance": stance,
            "sole_targets": soles,
            "ik_residual": res,
        }
    out["ik_residual"] = worst
    out["ik_iterations"] = total_it
    out["ik_converged"] = bool(worst <= max(ik_tol, 1e-8))
    out["time"] = time.perf_counter() - t_start
    return out
