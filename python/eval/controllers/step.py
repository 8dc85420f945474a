"""Model-based walking controller: the gait library tracked by a whole-body QP, with stance
switched on measured touchdown and the step location chosen from the measured CoM state.

Where :mod:`eval.controllers.qp` plays the library's reference on a clock (feet land where the
reference says, whatever the CoM does), this controller closes the loop at the step level:

1. **Timing and stance** (event-based).  A step lasts nominally ``T = 1 / (2 f)``, f the
   library's gait frequency at the command, clipped to [``min_step_time``, ``max_step_time``].  The swing foot
   becomes the stance foot when the
   harness reports its contact *and* at least ``min_swing`` of the step has passed (a scuff
   early in swing is ignored); if it has not touched down at ``T`` it keeps descending at
   ``descend_speed`` until it does.  The library's phase follows the step: right stance =
   phase [0, 0.5), left stance = [0.5, 1) (gaitopt.gaits.library), phase = offset + 0.5 s / T.
2. **Foot placement** (ALIP, :mod:`eval.controllers.alip`; Gong & Grizzle 2022).  Every control
   step the CoM position relative to the stance sole and the ALIP velocity (angular momentum
   about the stance sole over m H, from the measured base and joint velocities) are rolled
   forward to the end of the step; the swing foot's landing point is the one-step deadbeat
   placement that makes the next step end on the desired orbit: forward/backward and lateral
   period-one walks at the (rate-limited) command plus the period-two lateral sway of step
   width ``width`` (widened for sideways walks so the trailing foot keeps clear of the other),
   the goal turned by the yaw the heading will have turned by the end of the next step.  The
   goal velocity is the command (rate limited by ``accel`` from the first step) plus an
   integral term: ``k_int`` times the last step's mean velocity error, accumulated per step
   (what the pendulum model misses; measured, the robot is slower than the LIP for a given
   foothold).  The landing point is frozen after ``freeze`` of the step, clipped to
   ``max_step`` (sagittal) and to a lateral band that keeps the feet apart (``min_width``,
   ``max_width``).
3. **Whole-body QP** (proxsuite, the formulation of :mod:`eval.controllers.qp`: x = [a, tau,
   corner forces], dynamics, stance-sole acceleration, friction pyramid, torque limits), with
   tasks: CoM height above the stance sole (the library's, ``kp_h``/``kd_h``); CoM horizontal
   acceleration of the LIP about the stance sole centre (the pendulum; the ankles add
   ``k_ankle`` of velocity feedback within the support polygon); pelvis orientation (the
   library's roll/pitch at the commanded heading); swing sole position (a minimum-jerk path
   from lift-off to the landing point, clearance ``clearance``) and orientation (flat, at the
   heading at touchdown); the library's joint reference (posture, arms; leg joints weighted
   ``w_leg_posture``, so the foot tasks dominate); small regularisation.  A QP that is
   infeasible (a touchdown at speed) is solved again with the stance-sole rows as a task.
4. **Start** from the standing pose: ``t_stand`` s of double support, then ``t_shift`` s of
   moving the CoM over the right foot to the sway orbit's mid-stance offset
   (:func:`~eval.controllers.alip.sway_start_offset`), then the first (left) swing starts at
   mid-stance.

Measured inputs only: the harness's RobotState (base pose and velocity, joint angles and
velocities, the two foot contact flags), the state a policy gets; the CoM, momentum and sole
positions are computed from it with the Pinocchio model.  Torques are sent as feed-forward with
a light joint damping around the QP's joint-velocity prediction, as in :mod:`eval.controllers.qp`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from eval.controllers import alip
from eval.controllers.qp import QPController, _log3, _skew, run_qp
from eval.sim import JointCommand, RobotState
from gaitopt.robot.rotations import axis_rotation, quat_to_matrix

__all__ = ["StepParams", "StepController"]


@dataclass(frozen=True)
class StepParams:
    """Parameters of :class:`StepController` (SI units)."""

    rate_hz: float = 200.0  #: control rate [Hz]; torques held between control steps
    min_step_time: float = 0.28  #: the library's step time 1 / (2 f) is clipped to
    max_step_time: float = 0.36  #: [min_step_time, max_step_time] [s] (long steps diverge)
    t_stand: float = 0.3  #: initial double support on the standing pose [s]
    t_shift: float = 0.5  #: then the CoM is moved over the right foot [s]
    min_swing: float = 0.5  #: touchdown is accepted after this fraction of the step
    descend_speed: float = 0.4  #: a late swing foot descends at this speed [m/s]
    freeze: float = 0.8  #: landing point frozen after this fraction of the step
    clearance: float = 0.07  #: swing sole apex height above the stance sole [m]
    width: float = 0.18  #: nominal step width (lateral distance of the soles) [m]
    min_width: float = 0.12  #: soles kept at least this far apart laterally [m]
    sway_margin: float = 0.06  #: sideways walks widen the sway so the feet keep this margin [m]
    max_width: float = 0.55  #: and at most this far [m]
    max_step: float = 0.40  #: |sagittal landing point - CoM| limit [m]
    max_lateral_step: float = 0.30  #: |lateral landing point - CoM| limit [m]
    accel: float = 0.7  #: rate limit of the command used for placement [m/s^2], from the first step
    placement_gain: float = 0.75  #: 1 = deadbeat (alip.placement); < 1 softens the correction
    alip_velocity: bool = True  #: placement from the ALIP velocity (angular momentum); False: CoM velocity
    k_ff: float = 0.0  #: feed-forward: the placement aims at (1 + k_ff) x the command
    k_int: float = 0.2  #: per step, the placement's velocity goal moves by k_int x the
    max_int: float = 1.0  #: last step's mean velocity error (|.| <= max_int [m/s])
    k_ankle: float = 3.0  #: CoM velocity feedback through the stance ankle [1/s]
    kp_h: float = 100.0  #: CoM height task stiffness [1/s^2]
    kd_h: float = 20.0  #: CoM height task damping [1/s]
    kp_rot: float = 150.0  #: pelvis orientation stiffness [1/s^2]
    kd_rot: float = 25.0  #: pelvis orientation damping [1/s]
    kp_foot: float = 300.0  #: swing sole position stiffness [1/s^2]
    kd_foot: float = 35.0  #: swing sole position damping [1/s]
    kp_joint: float = 400.0  #: posture task stiffness [1/s^2]
    kd_joint: float = 40.0  #: posture task damping [1/s]
    w_com: float = 20.0  #: weight of the CoM height task
    w_com_xy: float = 50.0  #: weight of the CoM horizontal (pendulum) task
    w_rot: float = 50.0  #: weight of the pelvis orientation task
    w_foot: float = 40.0  #: weight of the swing sole position task
    w_foot_rot: float = 10.0  #: weight of the swing sole orientation task
    w_posture: float = 1.0  #: weight of the posture task (upper body)
    w_leg_posture: float = 0.02  #: weight of the posture task on the leg joints
    kd_scale: float = 0.2  #: joint damping = kd_scale * robot kd around the QP's velocity
    qp_max_iter: int = 1000  #: proxsuite iterations per control step
    w_contact_soft: float = 1e3  #: weight of the stance-sole rows when they cannot be met exactly
    contact_kd: float = 20.0  #: stance sole velocity damping in the contact constraint [1/s]


class StepController(QPController):
    """Whole-body QP walking with ALIP foot placement and event-based stance (module docstring).

    Args:
        robot: :class:`gaitopt.robot.RobotSpec`.
        library: gait library file (reference posture, step time, CoM height).
        params: :class:`StepParams`.
    """

    name = "step"
    STATE = (
        "mode",
        "stance",
        "t_step0",
        "s0",
        "airborne",
        "t0",
        "yaw_des",
        "v_cmd",
        "p_lift",
        "p_land",
        "phase",
        "frequency",
        "fail_count",
        "last_solve_ok",
        "touchdowns",
        "_H_stand",
        "v_int",
        "com_step0",
    )

    def __init__(self, robot, library: str, params: StepParams = StepParams()):
        super().__init__(robot, library, rate_hz=params.rate_hz)
        self.P = params
        self.leg = np.array(["hip" in n or "knee" in n or "ankle" in n for n in robot.joint_names])
        self.mode = "stand"
        self.stance = 1
        self.touchdowns = 0
        self.s0 = 0.0
        self.airborne = False
        self._H_stand = float("nan")
        self.v_int = np.zeros(2)
        self.com_step0 = None

    # ------------------------------------------------------------------ gait figures
    def _gait(self, cmd):
        """(T, H, f): step time, CoM height above the stance sole and the gait frequency of the
        reference's phase at the command (the library's, with T clipped)."""
        f = float(self.lib.frequency(np.array([cmd[0]]), np.array([cmd[1]]))[0])
        r = self._ref(0.25, cmd)
        H = float(-np.asarray(r.feet_rel_com)[0][1, 2])  # right stance at phase 0.25
        T = min(max(0.5 / f, self.P.min_step_time), self.P.max_step_time)
        return T, H, 0.5 / T

    def reset(self, state: RobotState, command) -> None:
        cmd = np.asarray(command, float)
        self.t0 = state.t
        self.yaw_des = state.yaw
        self.mode = "stand"
        self.stance = 1  # the first stance foot is the right one (library phase 0)
        self.t_step0 = state.t
        self.v_cmd = np.zeros(2)
        self.p_lift = None
        self.p_land = None
        self.phase = 0.0
        self.frequency = self._gait(cmd)[2]
        self.fail_count = 0
        self.touchdowns = 0
        self.s0 = 0.0
        self.airborne = False
        self._H_stand = float("nan")
        self.v_int = np.zeros(2)
        self.com_step0 = None

    # ------------------------------------------------------------------ control
    def act(self, state: RobotState, command, t: float) -> JointCommand:
        pin, m, d, P = self.pin, self.model, self.data, self.P
        cmd = np.asarray(command, float)
        dt = 1.0 / self.rate_hz
        q, v, R = self._pin_state(state)
        pin.centerOfMass(m, d, q, v, np.zeros(self.nv))
        com, vcom, acom0 = d.com[0].copy(), d.vcom[0].copy(), d.acom[0].copy()
        pin.computeJointJacobians(m, d, q)
        pin.updateFramePlacements(m, d)
        Jcom = pin.jacobianCenterOfMass(m, d, q).copy()
        hg = pin.computeCentroidalMomentum(m, d, q, v)
        L_com = np.asarray(hg.angular).copy()
        M = pin.crba(m, d, q)
        M = np.triu(M) + np.triu(M, 1).T
        h = pin.nonLinearEffects(m, d, q, v)
        soles = [d.oMf[f].translation.copy() for f in self.sole]
        T, H, f = self._gait(cmd)
        self.frequency = f
        w = alip.omega(H)
        # ---- command, rate limited (what placement aims at)
        if self.mode == "walk":  # the ramp starts with the first step
            self.v_cmd = self.v_cmd + np.clip(cmd[:2] - self.v_cmd, -P.accel * dt, P.accel * dt)
        Rz = axis_rotation("z", self.yaw_des)
        ground = min(s[2] for s in soles)

        # ---- mode machine
        el = t - self.t0
        if self.mode == "stand" and el >= P.t_stand:
            self.mode = "shift"
        if self.mode == "shift" and el >= P.t_stand + P.t_shift:
            self.mode = "walk"
            self.stance = 1
            self.s0 = 0.5 * T
            self.t_step0 = t - self.s0  # start at mid-stance of a right-stance step
            self.p_lift = soles[0].copy()
            self.p_land = None
            self.airborne = False
        s_el = t - self.t_step0
        if self.mode == "walk":
            sw = 1 - self.stance
            self.airborne = self.airborne or not bool(state.contact[sw])
            if self.airborne and state.contact[sw] and s_el >= max(P.min_swing * T, self.s0):
                self.stance, self.t_step0, s_el, self.s0 = sw, t, 0.0, 0.0
                self.p_lift = soles[1 - sw].copy()
                self.p_land = None
                self.airborne = False
                self.touchdowns += 1
                if self.com_step0 is not None and np.allclose(self.v_cmd, cmd[:2]):
                    # integral action on the mean step velocity (not while the command ramps)
                    c0, t_0 = self.com_step0
                    # displacement in the heading frame of mid-step (a turning walk's chord)
                    yaw_mid = self.yaw_des - 0.5 * cmd[2] * (t - t_0)
                    v_step = axis_rotation("z", yaw_mid)[:2, :2].T @ (com[:2] - c0) / max(t - t_0, 1e-3)
                    self.v_int = np.clip(self.v_int + P.k_int * (self.v_cmd - v_step), -P.max_int, P.max_int)
                self.com_step0 = (com[:2].copy(), t)
        stance = [True, True] if self.mode != "walk" else [self.stance == 0, self.stance == 1]
        st = self.stance
        sw = 1 - st
        frac = min(s_el / T, 0.999) if self.mode == "walk" else 0.0
        self.phase = ((0.0 if st == 1 else 0.5) + 0.5 * frac) % 1.0 if self.mode == "walk" else 0.0
        if self.mode == "walk":
            self.yaw_des = self.yaw_des + cmd[2] * dt
            Rz = axis_rotation("z", self.yaw_des)

        # ---- reference posture
        eps = 0.01
        r0 = self._ref(self.phase, cmd)
        r1, rm = self._ref(self.phase + eps, cmd), self._ref(self.phase - eps, cmd)
        dph = 0.5 / T if self.mode == "walk" else 0.0
        if self.mode == "walk":
            q_ref = np.asarray(r0.q)[0, self.cols]
            f_lib = float(self.lib.frequency(np.array([cmd[0]]), np.array([cmd[1]]))[0])
            dq_ref = np.asarray(r0.dq)[0, self.cols] * (dph / f_lib)  # the library's dq is at f_lib
            ddq_ref = (
                (np.asarray(r1.dq)[0, self.cols] - np.asarray(rm.dq)[0, self.cols]) / (2 * eps) * dph * (dph / f_lib)
            )
            bq = np.asarray(r0.base_quat)[0]
            H_des = float(-np.asarray(r0.feet_rel_com)[0][st, 2])
        else:
            q_ref = np.asarray(self.robot.standing_q, float)
            dq_ref = ddq_ref = np.zeros(self.n)
            bq = np.array([1.0, 0, 0, 0])
            H_des = com[2] - ground if el < 0.05 else self._H_stand
        if el < 0.05 and self.mode == "stand":
            self._H_stand = com[2] - ground
        R_des = Rz @ quat_to_matrix(bq)

        # ---- CoM / foot targets
        a_com = np.zeros(3)
        a_com[2] = P.kp_h * (H_des - (com[2] - ground)) - P.kd_h * vcom[2]
        foot_tasks = []
        if self.mode == "walk":
            p_st = soles[st]
            a_com[:2] = w * w * (com[:2] - p_st[:2])
            v_world = (Rz @ np.r_[self.v_cmd, 0.0])[:2]
            a_com[:2] += P.k_ankle * (v_world - vcom[:2])
            foot_tasks.append(self._swing_target(sw, st, s_el, T, w, H, com, vcom, L_com, soles, ground, cmd))
        else:
            mid = 0.5 * (soles[0][:2] + soles[1][:2])
            target = mid
            if self.mode == "shift":
                # towards the right sole, to the sway orbit's mid-stance offset
                T0, H0 = T, H
                off = alip.sway_start_offset(P.width, T0, alip.omega(H0))
                lat = Rz[:2, 1]
                right = soles[1][:2] + lat * off
                a = min((el - P.t_stand) / (0.6 * P.t_shift), 1.0)
                a = a * a * (3 - 2 * a)
                target = (1 - a) * mid + a * right
            a_com[:2] = 40.0 * (target - com[:2]) - 12.0 * vcom[:2]

        # ---- QP
        nv, n = self.nv, self.n
        st_ids = [i for i in (0, 1) if stance[i]]
        nc = len(self.corners)
        nf = 3 * nc * len(st_ids)
        nx = nv + n + nf
        ia, it = slice(0, nv), slice(nv, nv + n)
        A_dyn = np.zeros((nv, nx))
        A_dyn[:, ia] = M
        A_dyn[self.iv, nv + np.arange(n)] = -1.0
        A_c, b_c = [], []
        col = nv + n
        for i in st_ids:
            fid = self.sole[i]
            J = pin.getFrameJacobian(m, d, fid, pin.LOCAL_WORLD_ALIGNED)
            dJv = pin.getFrameClassicalAcceleration(m, d, fid, pin.LOCAL_WORLD_ALIGNED).vector
            Rf = d.oMf[fid].rotation
            for c in self.corners:
                A_dyn[:, col : col + 3] = -(J[:3] - _skew(Rf @ c) @ J[3:]).T
                col += 3
            row = np.zeros((6, nx))
            row[:, ia] = J
            A_c.append(row)
            b_c.append(-dJv - P.contact_kd * (J @ v))
        A = np.vstack([A_dyn] + A_c)
        b = np.concatenate([-h] + b_c)
        # friction pyramid and unilateral corner forces, torque limits
        mu = self.mu / math.sqrt(2)
        k = nf // 3
        Cf = np.zeros((5 * k, nx))
        lo = np.full(5 * k, -1e20)
        hi = np.zeros(5 * k)
        for j in range(k):
            c0 = nv + n + 3 * j
            for r_, (ax, sg) in enumerate(((0, 1), (0, -1), (1, 1), (1, -1))):
                Cf[5 * j + r_, c0 + ax] = sg
                Cf[5 * j + r_, c0 + 2] = -mu
            Cf[5 * j + 4, c0 + 2] = 1.0
            lo[5 * j + 4], hi[5 * j + 4] = 0.0, 3.0 * self.mass * 9.81
        Ct = np.zeros((n, nx))
        Ct[:, it] = np.eye(n)
        C = np.vstack([Cf, Ct])
        l = np.concatenate([lo, -self.tau_max])
        u = np.concatenate([hi, self.tau_max])
        Hq = np.zeros((nx, nx))
        g = np.zeros(nx)

        def task(Jt, r, wt):
            nonlocal Hq, g
            Hq += wt * Jt.T @ Jt
            g -= wt * Jt.T @ r

        def rows(J):
            out = np.zeros((J.shape[0], nx))
            out[:, ia] = J
            return out

        # posture
        a_j = ddq_ref + P.kp_joint * (q_ref - state.q) + P.kd_joint * (dq_ref - state.dq)
        wj = np.where(self.leg, P.w_leg_posture, P.w_posture)
        Jj = np.zeros((n, nx))
        Jj[np.arange(n), self.iv] = 1.0
        task(Jj * np.sqrt(wj)[:, None], a_j * np.sqrt(wj), 1.0)
        # CoM
        task(rows(Jcom[2:3]), a_com[2:3] - acom0[2:3], P.w_com)
        task(rows(Jcom[:2]), a_com[:2] - acom0[:2], P.w_com_xy)
        # pelvis orientation
        Jb = pin.getFrameJacobian(m, d, self.pelvis, pin.LOCAL_WORLD_ALIGNED)
        dJb = pin.getFrameClassicalAcceleration(m, d, self.pelvis, pin.LOCAL_WORLD_ALIGNED).vector
        wb = Jb[3:] @ v
        w_des = np.array([0.0, 0.0, cmd[2] if self.mode == "walk" else 0.0])
        a_ang = P.kp_rot * (R @ _log3(R.T @ R_des)) + P.kd_rot * (w_des - wb)
        task(rows(Jb[3:]), a_ang - dJb[3:], P.w_rot)
        # swing sole
        for i, p_des, v_des, a_ff, R_f in foot_tasks:
            fid = self.sole[i]
            J = pin.getFrameJacobian(m, d, fid, pin.LOCAL_WORLD_ALIGNED)
            dJv = pin.getFrameClassicalAcceleration(m, d, fid, pin.LOCAL_WORLD_ALIGNED).vector
            vel = J @ v
            a_f = a_ff + P.kp_foot * (p_des - d.oMf[fid].translation) + P.kd_foot * (v_des - vel[:3])
            Rm = d.oMf[fid].rotation
            a_fr = P.kp_foot * (Rm @ _log3(Rm.T @ R_f)) - P.kd_foot * vel[3:]
            task(rows(J[:3]), a_f - dJv[:3], P.w_foot)
            task(rows(J[3:]), a_fr - dJv[3:], P.w_foot_rot)
        reg = np.full(nx, 1e-4)
        reg[it] = 1e-5
        reg[nv + n :] = 1e-6
        Hq += np.diag(reg)
        tau, acc = self._solve(Hq, g, A, b, C, l, u, nx, it, ia, h, M)
        dq_pred = state.dq + acc[self.iv] * dt
        return JointCommand(
            q_target=state.q,
            dq_target=dq_pred,
            tau_ff=tau,
            kp=np.zeros(n),
            kd=P.kd_scale * np.asarray(self.robot.kd, float),
        )

    def _solve(self, H, g, A, b, C, l, u, nx, it, ia, h, M):
        """The QP (proxsuite dense, up to ``qp_max_iter`` iterations).  When it is infeasible
        (a touchdown at speed can ask the new stance sole for more deceleration than the
        torque limits and friction allow), it is solved again with the stance-sole rows
        (those after the nv dynamics rows) as a task of weight ``w_contact_soft``; if that
        fails too, :meth:`QPController._solve`'s fallback (bias compensation of the joints)."""
        x, ok = run_qp(H, g, A, b, C, l, u, nx, self.P.qp_max_iter)
        if not ok and A.shape[0] > self.nv:
            Ac, bc, w = A[self.nv :], b[self.nv :], self.P.w_contact_soft
            x, ok = run_qp(
                H + w * Ac.T @ Ac, g - w * Ac.T @ bc, A[: self.nv], b[: self.nv], C, l, u, nx, self.P.qp_max_iter
            )
        return self._outcome(x, ok, it, ia, h)

    # ------------------------------------------------------------------ swing foot
    def _swing_target(self, sw, st, s_el, T, w, H, com, vcom, L_com, soles, ground, cmd):
        """(foot, p_des, v_des, a_ff, R_des) of the swing sole: landing point by ALIP placement."""
        P = self.P
        Rz = axis_rotation("z", self.yaw_des)
        R2 = Rz[:2, :2]
        p_st = soles[st]
        if s_el < P.freeze * T or self.p_land is None:
            # ALIP state in the heading frame, relative to the stance sole
            v_eff = alip.alip_velocity(com, vcom, L_com, p_st, self.mass, H) if P.alip_velocity else vcom[:2]
            x = R2.T @ (com[:2] - p_st[:2])
            vx = R2.T @ v_eff
            x_T, v_T = alip.predict(x, vx, max(T - s_el, 0.0), w)
            sgn_next = 1.0 if st == 0 else -1.0  # next step's swing foot = this stance foot (left +y)
            goal = (1.0 + P.k_ff) * self.v_cmd + self.v_int
            # sway width: wide enough that the trailing foot of a sideways walk (its steps are
            # the width minus the lateral stride) stays min_width + sway_margin from the other
            width = max(P.width, P.min_width + P.sway_margin + abs(goal[1]) * T)
            v_tgt = np.array(
                [
                    alip.orbit_end_velocity(goal[0], T, w),
                    alip.orbit_end_velocity(goal[1], T, w) + sgn_next * alip.sway_end_velocity(width, T, w),
                ]
            )
            nominal = np.array([0.5 * goal[0] * T, 0.5 * goal[1] * T - sgn_next * 0.5 * width])
            # a turning walk: the goal is in the heading of the next step's end, which is
            # cmd[2] (T - s + T) ahead of the current one (the pendulum is isotropic, so the
            # targets rotate as vectors)
            Rn = axis_rotation("z", cmd[2] * (max(T - s_el, 0.0) + T))[:2, :2]
            v_tgt, nominal = Rn @ v_tgt, Rn @ nominal
            u = nominal + P.placement_gain * (alip.placement(v_T, v_tgt, T, w) - nominal)
            u[0] = np.clip(u[0], -P.max_step, P.max_step)
            u[1] = np.clip(u[1], -P.max_lateral_step, P.max_lateral_step)
            land = x_T + u  # relative to the stance sole, heading frame
            side = 1.0 if sw == 0 else -1.0
            land[1] = side * np.clip(side * land[1], P.min_width, P.max_width)
            self.p_land = p_st[:2] + R2 @ land
        p0 = self.p_lift
        Ts = T - self.s0  # this swing's nominal duration (the first one starts at mid-stance)
        ss = s_el - self.s0
        Tl = 0.9 * Ts  # horizontal motion done a little before the nominal touchdown
        sg = min(max(ss / Tl, 0.0), 1.0)
        b = 10 * sg**3 - 15 * sg**4 + 6 * sg**5
        db = (30 * sg**2 - 60 * sg**3 + 30 * sg**4) / Tl if ss < Tl else 0.0
        dd = (60 * sg - 180 * sg**2 + 120 * sg**3) / Tl**2 if ss < Tl else 0.0
        p_des = np.zeros(3)
        v_des = np.zeros(3)
        a_ff = np.zeros(3)
        delta = self.p_land - p0[:2]
        p_des[:2] = p0[:2] + delta * b
        v_des[:2] = delta * db
        a_ff[:2] = delta * dd
        z0 = ground
        if ss <= Ts:
            sz = ss / Ts
            p_des[2] = z0 + P.clearance * 16 * sz**2 * (1 - sz) ** 2
            v_des[2] = P.clearance * 16 * (2 * sz * (1 - sz) ** 2 - 2 * sz**2 * (1 - sz)) / Ts
        else:
            p_des[2] = z0 - min(P.descend_speed * (s_el - T), 0.03)
            v_des[2] = -P.descend_speed
        R_f = axis_rotation("z", self.yaw_des + cmd[2] * max(T - s_el, 0.0))
        return sw, p_des, v_des, a_ff, R_f
