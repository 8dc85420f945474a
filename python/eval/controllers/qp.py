"""Model-based baseline: the gait library tracked by a whole-body QP inverse-dynamics controller.

Model: Pinocchio, the URDF with a free-flyer root (q = [p, quat xyzw, joints],
v = [v_local, w_local, dq]), no armature (PyBullet has none).  Every control
step (``rate_hz``, 200 Hz by default: torques are held between steps) one QP
(proxsuite proxqp, dense) is solved over

    x = [a (nv), tau (n), f (3 per sole corner of each stance foot)]

subject to

* dynamics  M a + h = S^T tau + sum_k J_k^T f_k               (nv equalities)
* stance feet fixed: J_foot a + dJ_foot v = -K_c J_foot v      (6 per stance foot)
* friction pyramid |f_x|, |f_y| <= mu f_z / sqrt(2), 0 <= f_z  (per corner)
* torque limits |tau| <= tau_max

minimising the weighted sum of squared task errors:

* joint reference tracking  a_j -> ddq_ref + Kp (q_ref - q) + Kd (dq_ref - dq),
* base orientation (pelvis): upright with the reference roll/pitch and the
  commanded heading; base height to the reference; base horizontal velocity
  to the command,
* swing foot: position CoM + feet_rel_com (reference) rotated to the heading,
  flat orientation,
* small regularisation of a, tau, f.

The contact schedule comes from the reference phase (one cycle = right stance
then left stance, gaitopt.gaits.library); phase advances at the library frequency.
Around each touchdown (|phase - 0| or |phase - 0.5| < ``ds``) both feet are
treated as stance if both touch the ground.  The first ``t_stand`` s are spent
in double support on the standing pose before stepping starts.  The torques
are sent as feed-forward with a light joint damping around the QP's
joint-velocity prediction.
"""

from __future__ import annotations

import numpy as np

from eval import EvalError
from eval.sim import JointCommand, RobotState
from gaitopt.robot.rotations import axis_rotation, quat_to_matrix, quat_wxyz_to_xyzw


def _log3(R):
    import pinocchio as pin

    return pin.log3(R)


class QPController:
    """Whole-body QP tracking of a gait library (see the module docstring).

    Args:
        robot: :class:`gaitopt.robot.RobotSpec`.
        library: gait library file.
        rate_hz: control rate [Hz].
    """

    name = "qp"

    #: what changes while it runs (eval.controllers.base.controller_state); a QP is built anew each step
    STATE = ("phase", "t0", "yaw_des", "frequency", "fail_count", "last_solve_ok")

    def __init__(self, robot, library: str, rate_hz: float = 200.0, t_stand: float = 0.5, ds: float = 0.04):
        import pinocchio as pin
        from proxsuite import proxqp  # noqa: F401 - fail early if missing

        from gaitopt.gaits.library import GaitLibrary, LibraryError

        self.pin = pin
        self.robot = robot
        self.rate_hz = float(rate_hz)
        self.t_stand, self.ds = float(t_stand), float(ds)
        try:
            self.lib = GaitLibrary.open(library)
        except (LibraryError, OSError) as exc:
            raise EvalError(f"qp: gait library {library!r}: {exc}") from None
        if set(self.lib.joint_names) != set(robot.joint_names):
            raise EvalError("qp: the gait library's joints differ from the robot's")
        self.cols = np.array([list(self.lib.joint_names).index(n) for n in robot.joint_names])
        self.model = pin.buildModelFromUrdf(str(robot.urdf_path), pin.JointModelFreeFlyer())
        self.data = self.model.createData()
        m = self.model
        self.nv, self.n = m.nv, robot.nu
        self.iq = np.array([m.joints[m.getJointId(nm)].idx_q for nm in robot.joint_names])
        self.iv = np.array([m.joints[m.getJointId(nm)].idx_v for nm in robot.joint_names])
        self.sole = [m.getFrameId(f) for f in robot.sole_frames]
        self.pelvis = m.getFrameId(robot.base_link)
        hx, hy, _ = robot.sole_half_extents
        self.corners = np.array([[sx * hx, sy * hy, 0.0] for sx in (1, -1) for sy in (1, -1)])
        self.mu = float(robot.friction) * 0.7
        self.tau_max = np.asarray(robot.torque_limit, float)
        self.mass = float(robot.total_mass)
        self.kp_j, self.kd_j = 400.0, 40.0
        self.w_xy = 50.0  # weight of the base horizontal-velocity task
        self.phase = 0.0
        self.frequency = float(self.lib.frequency(np.array([0.0]), np.array([0.0]))[0])
        self.last_solve_ok = True
        self.fail_count = 0
        self._tables: dict = {}

    # -------------------------------------------------------------- helpers
    def _pin_state(self, s: RobotState):
        R = quat_to_matrix(s.base_quat)
        q = np.zeros(self.model.nq)
        q[:3] = s.base_pos
        q[3:7] = quat_wxyz_to_xyzw(s.base_quat)
        q[self.iq] = s.q
        v = np.zeros(self.nv)
        v[:3] = R.T @ s.base_lin_vel
        v[3:6] = s.base_ang_vel
        v[self.iv] = s.dq
        return q, v, R

    def _ref(self, phase, cmd):
        """Reference at one phase: exact linear interpolation in a per-command table of the
        library's own phase samples (one batched library query per new command)."""
        key = (round(float(cmd[0]), 6), round(float(cmd[1]), 6))
        if key not in self._tables:
            ns = int(self.lib.num_samples)
            ph = np.arange(ns) / ns
            r = self.lib.reference(ph, np.full(ns, key[0]), np.full(ns, key[1]))
            self._tables[key] = {
                k: np.asarray(getattr(r, k), float) for k in ("q", "dq", "feet_rel_com", "base_height", "base_quat")
            }
            if len(self._tables) > 64:
                self._tables.pop(next(iter(self._tables)))
        tab = self._tables[key]
        ns = len(tab["q"])
        s = (phase % 1.0) * ns
        k0 = int(np.floor(s)) % ns
        k1 = (k0 + 1) % ns
        a = s - np.floor(s)
        out = {k: ((1 - a) * v[k0] + a * v[k1])[None] for k, v in tab.items()}
        out["base_quat"] = out["base_quat"] / np.linalg.norm(out["base_quat"])
        from types import SimpleNamespace

        return SimpleNamespace(**out)

    def reset(self, state: RobotState, command) -> None:
        self.phase = 0.0
        self.t0 = state.t
        self.yaw_des = state.yaw
        self.frequency = float(self.lib.frequency(np.array([command[0]]), np.array([command[1]]))[0])
        self.fail_count = 0

    # -------------------------------------------------------------- control
    def act(self, state: RobotState, command, t: float) -> JointCommand:
        pin, m, d = self.pin, self.model, self.data
        cmd = np.asarray(command, float)
        dt = 1.0 / self.rate_hz
        walking = (t - self.t0) >= self.t_stand
        q, v, R = self._pin_state(state)
        pin.forwardKinematics(m, d, q, v, np.zeros(self.nv))
        pin.computeJointJacobians(m, d, q)
        pin.updateFramePlacements(m, d)
        M = pin.crba(m, d, q)
        M = np.triu(M) + np.triu(M, 1).T
        h = pin.nonLinearEffects(m, d, q, v)
        com = pin.centerOfMass(m, d, q, v)
        # ---- reference
        if walking:
            self.frequency = float(self.lib.frequency(np.array([cmd[0]]), np.array([cmd[1]]))[0])
            ph = self.phase
            eps = 0.01
            r0 = self._ref(ph, cmd)
            r1 = self._ref(ph + eps, cmd)
            rm = self._ref(ph - eps, cmd)
            dph = self.frequency  # d phase / dt
            q_ref = np.asarray(r0.q)[0, self.cols]
            dq_ref = np.asarray(r0.dq)[0, self.cols]
            ddq_ref = (np.asarray(r1.dq)[0, self.cols] - np.asarray(rm.dq)[0, self.cols]) / (2 * eps) * dph
            feet = np.asarray(r0.feet_rel_com)[0]
            dfeet = (np.asarray(r1.feet_rel_com)[0] - np.asarray(rm.feet_rel_com)[0]) / (2 * eps) * dph
            h_ref = float(np.asarray(r0.base_height)[0])
            bq = np.asarray(r0.base_quat)[0]
            ph_mod = ph % 1.0
            stance = [ph_mod >= 0.5, ph_mod < 0.5]  # left, right
            near_td = min(abs(ph_mod - 0.5), ph_mod, 1 - ph_mod) < self.ds
            if near_td:
                stance = [stance[i] or bool(state.contact[i]) for i in (0, 1)]
            self.yaw_des = self.yaw_des + cmd[2] * dt
        else:
            q_ref = np.asarray(self.robot.standing_q, float)
            dq_ref = ddq_ref = np.zeros(self.n)
            feet = dfeet = None
            h_ref = float(self.robot.standing_base_height)
            bq = np.array([1.0, 0, 0, 0])
            stance = [True, True]
        if not any(stance):
            stance = [bool(state.contact[0]) or True, bool(state.contact[1])]
        Rz = axis_rotation("z", self.yaw_des)
        R_des = Rz @ quat_to_matrix(bq)
        # ---- variables
        nv, n = self.nv, self.n
        st_ids = [i for i in (0, 1) if stance[i]]
        nf = 3 * len(self.corners) * len(st_ids)
        nx = nv + n + nf
        ia, it, iff = slice(0, nv), slice(nv, nv + n), slice(nv + n, nx)
        # ---- equality: dynamics and stance feet
        A_dyn = np.zeros((nv, nx))
        A_dyn[:, ia] = M
        A_dyn[:, it][self.iv, np.arange(n)] = -1.0  # - S^T tau
        col = nv + n
        A_c, b_c = [], []
        for i in st_ids:
            fid = self.sole[i]
            J = pin.getFrameJacobian(m, d, fid, pin.LOCAL_WORLD_ALIGNED)
            dJv = pin.getFrameClassicalAcceleration(m, d, fid, pin.LOCAL_WORLD_ALIGNED).vector
            vel = J @ v
            Rf = d.oMf[fid].rotation
            for c in self.corners:
                r = Rf @ c
                Jc = J[:3] - _skew(r) @ J[3:]
                A_dyn[:, col : col + 3] = -Jc.T
                col += 3
            row = np.zeros((6, nx))
            row[:, ia] = J
            A_c.append(row)
            b_c.append(-dJv - 20.0 * vel)
        A = np.vstack([A_dyn] + A_c)
        b = np.concatenate([-h] + b_c)
        # ---- inequalities: friction pyramid, torque limits
        C_rows, lo, hi = [], [], []
        mu = self.mu / np.sqrt(2)
        for k in range(nf // 3):
            j = nv + n + 3 * k
            for ax in (0, 1):
                for sgn in (1, -1):
                    r_ = np.zeros(nx)
                    r_[j + ax] = sgn
                    r_[j + 2] = -mu
                    C_rows.append(r_)
                    lo.append(-1e20)
                    hi.append(0.0)
            r_ = np.zeros(nx)
            r_[j + 2] = 1.0
            C_rows.append(r_)
            lo.append(0.0)
            hi.append(3.0 * self.mass * 9.81)
        Ct = np.zeros((n, nx))
        Ct[:, it] = np.eye(n)
        C = np.vstack(C_rows + [Ct]) if C_rows else Ct
        l = np.concatenate([np.array(lo), -self.tau_max]) if C_rows else -self.tau_max
        u = np.concatenate([np.array(hi), self.tau_max]) if C_rows else self.tau_max
        # ---- tasks (least squares): rows W (J x - r)
        H = np.zeros((nx, nx))
        g = np.zeros(nx)

        def task(Jt, r, w):
            nonlocal H, g
            H += w * Jt.T @ Jt
            g -= w * Jt.T @ r

        qj, dqj = state.q, state.dq
        a_j = ddq_ref + self.kp_j * (q_ref - qj) + self.kd_j * (dq_ref - dqj)
        Jj = np.zeros((n, nx))
        Jj[np.arange(n), self.iv] = 1.0
        task(Jj, a_j, 1.0)
        # base orientation / height / horizontal velocity (pelvis frame, world-aligned)
        Jb = pin.getFrameJacobian(m, d, self.pelvis, pin.LOCAL_WORLD_ALIGNED)
        dJb = pin.getFrameClassicalAcceleration(m, d, self.pelvis, pin.LOCAL_WORLD_ALIGNED).vector
        vb = Jb @ v
        w_des = np.array([0.0, 0.0, cmd[2] if walking else 0.0])
        e_rot = R @ _log3(R.T @ R_des)
        a_ang = 150.0 * e_rot + 25.0 * (w_des - vb[3:])
        v_des_xy = (Rz @ np.array([cmd[0], cmd[1], 0.0]))[:2] if walking else np.zeros(2)
        a_lin = np.zeros(3)
        a_lin[:2] = 5.0 * (v_des_xy - vb[:2])
        a_lin[2] = 100.0 * (h_ref - state.base_pos[2]) - 20.0 * vb[2]
        Jrow = np.zeros((6, nx))
        Jrow[:, ia] = Jb
        task(Jrow[3:], a_ang - dJb[3:], 50.0)
        task(Jrow[2:3], a_lin[2:3] - dJb[2:3], 50.0)
        task(Jrow[:2], a_lin[:2] - dJb[:2], self.w_xy)
        # swing foot
        for i in (0, 1):
            if stance[i] or feet is None:
                continue
            fid = self.sole[i]
            J = pin.getFrameJacobian(m, d, fid, pin.LOCAL_WORLD_ALIGNED)
            dJv = pin.getFrameClassicalAcceleration(m, d, fid, pin.LOCAL_WORLD_ALIGNED).vector
            vel = J @ v
            p = d.oMf[fid].translation
            p_des = com + Rz @ feet[i]
            p_des[2] = max(p_des[2], 0.0)
            v_des = vel[:3] * 0 + Rz @ dfeet[i]
            a_f = 200.0 * (p_des - p) + 30.0 * (v_des - vel[:3])
            e_f = d.oMf[fid].rotation @ _log3(d.oMf[fid].rotation.T @ Rz)
            a_fr = 200.0 * e_f - 30.0 * vel[3:]
            Jrow = np.zeros((6, nx))
            Jrow[:, ia] = J
            task(Jrow[:3], a_f - dJv[:3], 30.0)
            task(Jrow[3:], a_fr - dJv[3:], 10.0)
        # regularisation
        reg = np.full(nx, 1e-4)
        reg[it] = 1e-5
        reg[iff] = 1e-6
        H += np.diag(reg)
        tau, a = self._solve(H, g, A, b, C, l, u, nx, it, ia, h, M)
        self.phase = float((self.phase + self.frequency * dt) % 1.0) if walking else 0.0
        dq_pred = state.dq + a[self.iv] * dt
        return JointCommand(
            q_target=state.q, dq_target=dq_pred, tau_ff=tau, kp=np.zeros(n), kd=0.2 * np.asarray(self.robot.kd, float)
        )

    def _solve(self, H, g, A, b, C, l, u, nx, it, ia, h, M):
        return self._outcome(*run_qp(H, g, A, b, C, l, u, nx, max_iter=200), it, ia, h)

    def _outcome(self, x, ok, it, ia, h):
        """(torques, accelerations) of a QP solution; when it failed, the fallback: gravity/bias
        compensation of the joints only, zero accelerations (counted in ``fail_count``)."""
        self.last_solve_ok = bool(ok)
        if not ok:
            self.fail_count += 1
            tau = np.clip(h[self.iv], -self.tau_max, self.tau_max)
            return tau, np.zeros(self.nv)
        return np.clip(x[it], -self.tau_max, self.tau_max), x[ia]


def run_qp(H, g, A, b, C, l, u, nx: int, max_iter: int) -> tuple[np.ndarray, bool]:
    """(x, solved) of the dense QP min 1/2 x'Hx + g'x s.t. A x = b, l <= C x <= u (proxsuite)."""
    from proxsuite import proxqp  # fail early if missing

    qp = proxqp.dense.QP(nx, A.shape[0], C.shape[0])
    qp.settings.eps_abs = 1e-5
    qp.settings.max_iter = max_iter
    qp.settings.verbose = False
    qp.init(H, g, A, b, C, l, u)
    qp.solve()
    x = qp.results.x
    return x, qp.results.info.status == proxqp.PROXQP_SOLVED and bool(np.all(np.isfinite(x)))


def _skew(r):
    return np.array([[0, -r[2], r[1]], [r[2], 0, -r[0]], [-r[1], r[0], 0]])
