"""The PyBullet harness: the robot on flat ground, a 1 kHz PD loop, 50 Hz controllers.

One :class:`PyBulletSim` owns one PyBullet client (``p.DIRECT``).  The robot is
loaded from the URDF of a :class:`gaitopt.robot.RobotSpec` the way the robot
tests load it (``tests/robot/engines.py``):

* ``URDF_USE_INERTIA_FROM_FILE``; PyBullet's default linear/angular damping
  (0.04) removed; the model's viscous joint damping set with ``jointDamping``;
* the default velocity motors disabled (``VELOCITY_CONTROL`` with zero force),
  every joint driven by ``TORQUE_CONTROL`` from our PD loop;
* PyBullet reports and sets the base pose of the base's *inertial* (CoM)
  frame; the harness converts to and from the pelvis *link* frame.

Conventions of :class:`RobotState` (the ones of :mod:`rl.observation`):
quaternion **wxyz** (world <- body), base linear velocity of the pelvis link
origin in the **world** frame, base angular velocity in the **body** frame,
joints in ``RobotSpec.joint_names`` order.

PyBullet has no rotor inertia (armature); the MuJoCo training model has one.
That gap is part of the sim-to-sim transfer and is documented in
docs/benchmark-protocol.md.

External forces in PyBullet last one ``stepSimulation``; an impulse ``J`` over a
duration ``T`` is applied as the force ``J / T`` on each of the ``round(T/dt)``
steps (:meth:`PyBulletSim.schedule_impulse`).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from gaitopt.robot import RobotError, RobotSpec
from gaitopt.robot.pybullet import load_body
from gaitopt.robot.rotations import quat_to_matrix, quat_wxyz_to_xyzw, quat_xyzw_to_wxyz, yaw_of_quat

__all__ = [
    "RobotState",
    "JointCommand",
    "Wrench",
    "SimSnapshot",
    "PyBulletSim",
    "quat_xyzw_to_wxyz",
    "quat_wxyz_to_xyzw",
    "quat_to_matrix",
    "yaw_of",
]


def yaw_of(quat_wxyz) -> float:
    """Heading (yaw about world z) of one wxyz quaternion [rad] (:func:`gaitopt.robot.rotations.yaw_of_quat`)."""
    return float(yaw_of_quat(quat_wxyz))


@dataclass
class RobotState:
    """The robot's state, in the conventions of :mod:`rl.observation`.

    Attributes:
        t: simulation time [s].
        base_pos: (3,) pelvis link origin, world [m].
        base_quat: (4,) pelvis orientation, wxyz, world <- body.
        base_lin_vel: (3,) velocity of the pelvis link origin, WORLD frame [m/s].
        base_ang_vel: (3,) pelvis angular velocity, BODY frame [rad/s].
        q, dq: (n,) joint positions [rad] / velocities [rad/s], canonical order.
        com, com_vel: (3,) whole-body CoM position / velocity, world (NaN if not computed).
        contact: (2,) bool, left / right foot touching the floor.
        foot_force: (2,) normal contact force of the left / right foot [N].
        soles: (2, 3) left / right sole-frame origins, world [m] (NaN if not computed).
    """

    t: float
    base_pos: np.ndarray
    base_quat: np.ndarray
    base_lin_vel: np.ndarray
    base_ang_vel: np.ndarray
    q: np.ndarray
    dq: np.ndarray
    com: np.ndarray = field(default_factory=lambda: np.full(3, np.nan))
    com_vel: np.ndarray = field(default_factory=lambda: np.full(3, np.nan))
    contact: np.ndarray = field(default_factory=lambda: np.zeros(2, bool))
    foot_force: np.ndarray = field(default_factory=lambda: np.zeros(2))
    soles: np.ndarray = field(default_factory=lambda: np.full((2, 3), np.nan))

    @property
    def yaw(self) -> float:
        return yaw_of(self.base_quat)

    @property
    def rotation(self) -> np.ndarray:
        """(3, 3) world <- body."""
        return quat_to_matrix(self.base_quat)


@dataclass
class JointCommand:
    """What a controller asks of the 1 kHz loop for one control period.

    tau = clip(tau_ff + kp (q_target - q) + kd (dq_target - dq), -limit, limit),
    recomputed every physics step from the measured q, dq.

    Attributes:
        q_target: (n,) joint position targets [rad].
        dq_target: (n,) joint velocity targets [rad/s] (None: zero).
        tau_ff: (n,) feed-forward torque [N m] (None: zero).
        kp, kd: (n,) PD gains (None: the harness's default gains, the robot's kp/kd).
    """

    q_target: np.ndarray
    dq_target: np.ndarray | None = None
    tau_ff: np.ndarray | None = None
    kp: np.ndarray | None = None
    kd: np.ndarray | None = None


@dataclass(frozen=True)
class SimSnapshot:
    """A saved harness state (:meth:`PyBulletSim.snapshot`): PyBullet's in-memory world state
    (``saveState``) and the harness's clock and last torques. Restoring it continues the
    episode bit for bit as if it had not been interrupted."""

    state_id: int
    step_count: int
    last_tau: np.ndarray


@dataclass
class Wrench:
    """A scheduled external force/torque, constant over ``steps`` physics steps.

    Attributes:
        link: PyBullet link index (-1: the base).
        force: (3,) world-frame force [N] at the link's CoM.
        torque: (3,) world-frame torque [N m].
        start_step: first physics step (0-based count since reset) it acts on.
        steps: number of steps it acts for.
    """

    link: int
    force: np.ndarray
    torque: np.ndarray
    start_step: int
    steps: int


class PyBulletSim:
    """The robot in PyBullet, stepped at the model's timestep (1 kHz) by a PD loop.

    Args:
        robot: the loaded :class:`RobotSpec`.
        control_hz: controller rate [Hz]; the physics rate divided by it must be an integer.
        record: if True, every physics step's torque (n,) and joint velocity (n,)
            are stored (for the cost of transport); see :meth:`take_record`.
    """

    def __init__(self, robot: RobotSpec, control_hz: float = 50.0, record: bool = False):
        import pybullet as p

        self.p = p
        self.robot = robot
        self.dt = float(robot.timestep)
        self.physics_hz = 1.0 / self.dt
        self.set_control_rate(control_hz)
        self.cid = p.connect(p.DIRECT)
        cid = self.cid
        p.setGravity(0, 0, -9.81, physicsClientId=cid)
        p.setTimeStep(self.dt, physicsClientId=cid)
        plane = p.createCollisionShape(p.GEOM_PLANE, physicsClientId=cid)
        self.floor = p.createMultiBody(0, plane, physicsClientId=cid)
        p.changeDynamics(self.floor, -1, lateralFriction=robot.friction, restitution=0.0, physicsClientId=cid)
        try:
            loaded = load_body(p, robot, cid)
        except RobotError as exc:
            from eval import EvalError

            raise EvalError(str(exc)) from None
        self.body = loaded.body
        self.link_index: dict[str, int] = dict(loaded.link_index)
        self.joints = list(loaded.joints)  # canonical order
        self.n = len(self.joints)
        damping = dict(zip(robot.joint_names, robot.damping))
        for link in self.link_index.values():
            jd = 0.0
            if link >= 0:
                jd = damping.get(p.getJointInfo(self.body, link, physicsClientId=cid)[1].decode(), 0.0)
            p.changeDynamics(
                self.body,
                link,
                linearDamping=0.0,
                angularDamping=0.0,
                jointDamping=float(jd),
                lateralFriction=robot.friction,
                restitution=0.0,
                physicsClientId=cid,
            )
        p.setJointMotorControlArray(
            self.body, self.joints, p.VELOCITY_CONTROL, forces=[0.0] * self.n, physicsClientId=cid
        )
        self._base_inertial = tuple(list(x) for x in loaded.base_inertial)
        self._base_inertial_inv = p.invertTransform(*self._base_inertial)
        self.num_links = p.getNumJoints(self.body, physicsClientId=cid)
        self.link_masses = np.array(
            [p.getDynamicsInfo(self.body, i, physicsClientId=cid)[0] for i in range(-1, self.num_links)]
        )
        self.link_inertia_diag = np.array(
            [p.getDynamicsInfo(self.body, i, physicsClientId=cid)[2] for i in range(-1, self.num_links)]
        )
        self.total_mass = float(self.link_masses.sum())
        self.feet = tuple(self._foot_link(robot, s) for s in (0, 1))
        #: the upper-body link the arms hang from (where the push experiments push): the parent of
        #: the left shoulder's first joint (links are numbered parents first)
        shoulder = [j for name, j in zip(robot.joint_names, self.joints) if name.startswith("left_shoulder")]
        self.torso = p.getJointInfo(self.body, min(shoulder), physicsClientId=cid)[16] if shoulder else -1
        # links whose floor contact is a foot contact (foot + its fixed sole link)
        self._foot_links = [{self.feet[s], self.link_index.get(robot.sole_frames[s], self.feet[s])} for s in (0, 1)]
        self._sole_links = [self.link_index.get(robot.sole_frames[s], self.feet[s]) for s in (0, 1)]
        self.torque_limit = np.asarray(robot.torque_limit, dtype=float)
        self.kp = np.asarray(robot.kp, dtype=float)
        self.kd = np.asarray(robot.kd, dtype=float)
        self.record = record
        self.wrenches: list[Wrench] = []
        self.step_count = 0
        self.last_tau = np.zeros(self.n)
        self._rec_tau: list[np.ndarray] = []
        self._rec_dq: list[np.ndarray] = []
        self.reset()

    # ------------------------------------------------------------------ setup
    def set_control_rate(self, control_hz: float) -> None:
        """Set the controller rate; physics_hz / control_hz must be an integer."""
        dec = self.physics_hz / float(control_hz)
        if abs(dec - round(dec)) > 1e-9 or round(dec) < 1:
            from eval import EvalError

            raise EvalError(f"control rate {control_hz} Hz does not divide the physics rate {self.physics_hz:g} Hz")
        self.control_hz = float(control_hz)
        self.decimation = int(round(dec))

    def close(self) -> None:
        try:
            self.p.disconnect(physicsClientId=self.cid)
        except Exception:  # already disconnected
            pass

    def _foot_link(self, robot, side: int) -> int:
        """The foot link of a side: the link the sole frame's fixed joint hangs from (the sole
        frame is a link of its own in PyBullet), else the link named like the sole with "foot"."""
        sole = robot.sole_frames[side]
        if sole in self.link_index:
            parent = self.p.getJointInfo(self.body, self.link_index[sole], physicsClientId=self.cid)[16]
            if parent >= 0:
                return parent
        return self.link_index[sole.replace("sole", "foot")]

    def reset(
        self, q=None, base_pos=None, base_quat=None, dq=None, base_lin_vel=None, base_ang_vel=None, drop: float = 0.002
    ) -> RobotState:
        """Put the robot in a state and clear time, wrenches and records.

        Args:
            q: (n,) joint angles (default: standing pose).
            base_pos: (3,) pelvis origin (default: above the origin at the standing
                height + ``drop``).
            base_quat: (4,) wxyz (default upright, heading +x).
            dq: (n,) joint velocities; base_lin_vel: (3,) world; base_ang_vel: (3,) body.
        Returns:
            the :class:`RobotState` after the reset.
        """
        rb = self.robot
        q = rb.standing_q if q is None else q
        if base_pos is None:
            base_pos = [0.0, 0.0, rb.standing_base_height + drop]
        self.set_state(base_pos, [1.0, 0, 0, 0] if base_quat is None else base_quat, q, dq, base_lin_vel, base_ang_vel)
        self.step_count = 0
        self.wrenches = []
        self._rec_tau, self._rec_dq = [], []
        self.last_tau = np.zeros(self.n)
        return self.state()

    def set_state(self, base_pos, base_quat_wxyz, q, dq=None, base_lin_vel_world=None, base_ang_vel_body=None):
        """Set the full state (pelvis LINK frame pose, converted to PyBullet's CoM frame).

        Args:
            base_pos: (3,) pelvis origin; base_quat_wxyz: (4,);
            q, dq: (n,); base_lin_vel_world: (3,) velocity of the pelvis origin, world;
            base_ang_vel_body: (3,) body frame.
        """
        p, cid = self.p, self.cid
        quat_xyzw = list(quat_wxyz_to_xyzw(base_quat_wxyz))
        com_pos, com_orn = p.multiplyTransforms(list(base_pos), quat_xyzw, *self._base_inertial)
        p.resetBasePositionAndOrientation(self.body, com_pos, com_orn, physicsClientId=cid)
        R = quat_to_matrix(base_quat_wxyz)
        w_world = R @ (np.zeros(3) if base_ang_vel_body is None else np.asarray(base_ang_vel_body, float))
        v_origin = np.zeros(3) if base_lin_vel_world is None else np.asarray(base_lin_vel_world, float)
        v_com = v_origin + np.cross(w_world, np.asarray(com_pos) - np.asarray(base_pos))
        p.resetBaseVelocity(self.body, v_com.tolist(), w_world.tolist(), physicsClientId=cid)
        dq = np.zeros(self.n) if dq is None else dq
        for j, qi, vi in zip(self.joints, q, dq):
            p.resetJointState(self.body, j, float(qi), float(vi), physicsClientId=cid)
        # contact points are those of the last stepSimulation until the next one: recompute
        # them for the new state (else a reset after a fall still reads the fallen robot's
        # body contacts, and the next episode "falls" at t = 0)
        p.performCollisionDetection(physicsClientId=cid)

    # ------------------------------------------------------------------ state
    @property
    def t(self) -> float:
        return self.step_count * self.dt

    def joint_states(self) -> tuple[np.ndarray, np.ndarray]:
        """(q (n,), dq (n,)) in canonical order."""
        st = self.p.getJointStates(self.body, self.joints, physicsClientId=self.cid)
        return np.array([s[0] for s in st]), np.array([s[1] for s in st])

    def base(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """Pelvis link frame: (pos (3,), quat wxyz (4,), lin vel of the origin, world (3,),
        ang vel, body (3,))."""
        p, cid = self.p, self.cid
        com_pos, com_orn = p.getBasePositionAndOrientation(self.body, physicsClientId=cid)
        pos, orn = p.multiplyTransforms(com_pos, com_orn, *self._base_inertial_inv)
        v_com, w_world = p.getBaseVelocity(self.body, physicsClientId=cid)
        pos = np.array(pos)
        w_world = np.array(w_world)
        v_origin = np.array(v_com) + np.cross(w_world, pos - np.array(com_pos))
        quat = quat_xyzw_to_wxyz(orn)
        R = quat_to_matrix(quat)
        return pos, quat, v_origin, R.T @ w_world

    def link_kinematics(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """Per link (base first, L = num_links + 1): CoM position (L, 3), CoM velocity (L, 3),
        angular velocity (L, 3), inertial-frame orientation xyzw (L, 4); world frame."""
        p, cid = self.p, self.cid
        pos, orn = p.getBasePositionAndOrientation(self.body, physicsClientId=cid)
        v, w = p.getBaseVelocity(self.body, physicsClientId=cid)
        sts = p.getLinkStates(self.body, list(range(self.num_links)), computeLinkVelocity=1, physicsClientId=cid)
        P = np.array([pos] + [s[0] for s in sts])
        V = np.array([v] + [s[6] for s in sts])
        W = np.array([w] + [s[7] for s in sts])
        O = np.array([orn] + [s[1] for s in sts])
        return P, V, W, O

    def com_state(self) -> tuple[np.ndarray, np.ndarray]:
        """Whole-body CoM position (3,) and velocity (3,), world."""
        P, V, _, _ = self.link_kinematics()
        m = self.link_masses[:, None]
        return (m * P).sum(0) / self.total_mass, (m * V).sum(0) / self.total_mass

    def momentum(self) -> tuple[np.ndarray, np.ndarray]:
        """Whole-body linear momentum (3,) [N s] and angular momentum about the CoM (3,) [N m s], world."""
        p = self.p
        P, V, W, O = self.link_kinematics()
        m = self.link_masses
        lin = (m[:, None] * V).sum(0)
        c = (m[:, None] * P).sum(0) / m.sum()
        ang = np.zeros(3)
        for i in range(len(m)):
            R = np.array(p.getMatrixFromQuaternion(O[i].tolist())).reshape(3, 3)
            Iw = R @ np.diag(self.link_inertia_diag[i]) @ R.T
            ang += m[i] * np.cross(P[i] - c, V[i]) + Iw @ W[i]
        return lin, ang

    def contacts(self) -> tuple[np.ndarray, np.ndarray, bool]:
        """(foot contact (2,) bool, foot normal force (2,) [N], other link touches the floor)."""
        cps = self.p.getContactPoints(self.body, self.floor, physicsClientId=self.cid)
        force = np.zeros(2)
        other = False
        for c in cps:
            link = c[3]
            if link in self._foot_links[0]:
                force[0] += c[9]
            elif link in self._foot_links[1]:
                force[1] += c[9]
            else:
                other = True
        return force > 1.0, force, other

    def sole_positions(self) -> np.ndarray:
        """(2, 3) world positions of the left / right sole frames (the URDF link frames)."""
        sts = self.p.getLinkStates(self.body, self._sole_links, computeForwardKinematics=1, physicsClientId=self.cid)
        return np.array([st[4] for st in sts], dtype=float)

    def state(self, with_com: bool = True) -> RobotState:
        """The current :class:`RobotState` (CoM and contacts included if ``with_com``)."""
        pos, quat, v, w = self.base()
        q, dq = self.joint_states()
        st = RobotState(self.t, pos, quat, v, w, q, dq)
        if with_com:
            st.com, st.com_vel = self.com_state()
            st.contact, st.foot_force, _ = self.contacts()
            st.soles = self.sole_positions()
        return st

    def fallen(self, state: RobotState | None = None) -> str:
        """Fall test; returns '' when standing, else the reason.

        A fall is: pelvis below 55 % of the standing pelvis height, pelvis tilt
        above 1.0 rad (57 deg), or any link other than the feet touching the floor.
        """
        pos, quat, _, _ = self.base() if state is None else (state.base_pos, state.base_quat, None, None)
        if pos[2] < 0.55 * self.robot.standing_base_height:
            return "base_low"
        R = quat_to_matrix(quat)
        if R[2, 2] < np.cos(1.0):
            return "tilt"
        if self.contacts()[2]:
            return "body_contact"
        return ""

    # ------------------------------------------------------------------ wrenches
    def schedule_impulse(
        self,
        link: str | int,
        linear_impulse=None,
        angular_impulse=None,
        duration: float = 0.1,
        start_time: float | None = None,
    ) -> Wrench:
        """Apply a linear (N s) and/or angular (N m s) impulse, world frame, spread over ``duration``.

        The force J / T and torque L / T act on each of the N = round(T / dt)
        physics steps starting at ``start_time`` (default: the next step), so the
        impulse delivered is exactly N dt (J / T) = J for T a multiple of dt.
        """
        idx = self.link_index[link] if isinstance(link, str) else int(link)
        steps = max(1, int(round(duration / self.dt)))
        T = steps * self.dt
        lin = np.zeros(3) if linear_impulse is None else np.asarray(linear_impulse, float)
        ang = np.zeros(3) if angular_impulse is None else np.asarray(angular_impulse, float)
        start = self.step_count if start_time is None else int(round(start_time / self.dt))
        w = Wrench(idx, lin / T, ang / T, start, steps)
        self.wrenches.append(w)
        return w

    def _apply_wrenches(self) -> None:
        p, cid, k = self.p, self.cid, self.step_count
        for w in self.wrenches:
            if w.start_step <= k < w.start_step + w.steps:
                if w.link < 0:
                    pos = p.getBasePositionAndOrientation(self.body, physicsClientId=cid)[0]
                else:
                    pos = p.getLinkState(self.body, w.link, computeForwardKinematics=1, physicsClientId=cid)[0]
                if np.any(w.force):
                    p.applyExternalForce(
                        self.body, w.link, w.force.tolist(), list(pos), p.WORLD_FRAME, physicsClientId=cid
                    )
                if np.any(w.torque):
                    p.applyExternalTorque(self.body, w.link, w.torque.tolist(), p.WORLD_FRAME, physicsClientId=cid)

    # ------------------------------------------------------------------ stepping
    def step(self, cmd: JointCommand | np.ndarray | None, steps: int | None = None) -> None:
        """Run one control period (``decimation`` physics steps, or ``steps``) with the PD loop.

        Args:
            cmd: a :class:`JointCommand`, an (n,) array of joint targets, or None
                (zero torque).
        """
        p, cid, body, joints = self.p, self.cid, self.body, self.joints
        lim = self.torque_limit
        if cmd is None:
            qt, dqt, ff, kp, kd = np.zeros(self.n), None, None, np.zeros(self.n), np.zeros(self.n)
        elif isinstance(cmd, JointCommand):
            qt, dqt, ff = cmd.q_target, cmd.dq_target, cmd.tau_ff
            kp = self.kp if cmd.kp is None else cmd.kp
            kd = self.kd if cmd.kd is None else cmd.kd
        else:
            qt, dqt, ff, kp, kd = np.asarray(cmd, float), None, None, self.kp, self.kd
        base = kp * np.asarray(qt, float)
        if dqt is not None:
            base = base + kd * np.asarray(dqt, float)
        if ff is not None:
            base = base + np.asarray(ff, float)
        torque = p.TORQUE_CONTROL
        wrenches = self.wrenches
        n = self.decimation if steps is None else int(steps)
        for _ in range(n):
            st = p.getJointStates(body, joints, physicsClientId=cid)
            q = np.fromiter((s[0] for s in st), float, self.n)
            dq = np.fromiter((s[1] for s in st), float, self.n)
            tau = np.clip(base - kp * q - kd * dq, -lim, lim)
            p.setJointMotorControlArray(body, joints, torque, forces=tau, physicsClientId=cid)
            if wrenches:
                self._apply_wrenches()
            if self.record:
                self._rec_tau.append(tau)
                self._rec_dq.append(dq)
            p.stepSimulation(physicsClientId=cid)
            self.step_count += 1
        self.last_tau = tau

    def snapshot(self) -> SimSnapshot:
        """Save the current state (no impulse may be pending, nothing recorded): see
        :meth:`restore`. PyBullet keeps the state in memory until the client closes."""
        from eval import EvalError

        if self.record or any(w.start_step + w.steps > self.step_count for w in self.wrenches):
            raise EvalError("snapshot: only of a state without recording and without pending impulses")
        sid = self.p.saveState(physicsClientId=self.cid)
        return SimSnapshot(sid, self.step_count, self.last_tau.copy())

    def restore(self, snap: SimSnapshot) -> RobotState:
        """Put the harness back into a :meth:`snapshot` (time, state, contacts), clear wrenches
        and records; the next steps are those that followed the snapshot."""
        self.p.restoreState(stateId=snap.state_id, physicsClientId=self.cid)
        self.step_count = snap.step_count
        self.last_tau = snap.last_tau.copy()
        self.wrenches = []
        self._rec_tau, self._rec_dq = [], []
        return self.state()

    def take_record(self) -> tuple[np.ndarray, np.ndarray]:
        """The recorded (T, n) torques and (T, n) joint velocities since the last call (then cleared).

        The velocity of row k is the one the torque of row k was computed from,
        i.e. the joint velocity at the start of physics step k.
        """
        tau = np.array(self._rec_tau).reshape(-1, self.n)
        dq = np.array(self._rec_dq).reshape(-1, self.n)
        self._rec_tau, self._rec_dq = [], []
        return tau, dq

    # ------------------------------------------------------------------ inertia
    def whole_body_inertia(self) -> np.ndarray:
        """(3, 3) composite rigid-body inertia about the whole-body CoM in the current pose, world."""
        p = self.p
        P, _, _, O = self.link_kinematics()
        m = self.link_masses
        c = (m[:, None] * P).sum(0) / m.sum()
        I = np.zeros((3, 3))
        for i in range(len(m)):
            R = np.array(p.getMatrixFromQuaternion(O[i].tolist())).reshape(3, 3)
            r = P[i] - c
            I += R @ np.diag(self.link_inertia_diag[i]) @ R.T + m[i] * (r @ r * np.eye(3) - np.outer(r, r))
        return I
