"""Thin adapters that load a robot model into Pinocchio, MuJoCo and
PyBullet and express one configuration / frame query in each.

A configuration is given engine-neutrally as
    base_pos (3,), base_quat_xyzw (4,) unit, q (n,) joint angles
with the base pose being the pose of the URDF/MJCF base link frame (``spec.base_link``:
humanoid23's and the G1's ``pelvis``).
Conventions handled here:

* Pinocchio free-flyer: q = [x y z, qx qy qz qw, joints], v = [v_lin, w] in
  the LOCAL base frame.
* MuJoCo freejoint: qpos = [x y z, qw qx qy qz, joints], qvel = [v_lin in
  WORLD, w in BODY, joints].
* PyBullet: the base pose it sets/reports is the base's inertial (CoM) frame,
  not the link frame, so we convert with the base's local inertial offset.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from gaitopt.robot import RobotSpec


def quat_to_mat(quat_xyzw: np.ndarray) -> np.ndarray:
    """(4,) unit quaternion [x y z w] -> (3, 3) rotation matrix."""
    x, y, z, w = quat_xyzw
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
            [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
            [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
        ]
    )


def random_config(spec: RobotSpec, rng: np.random.Generator):
    """Random base pose and joint angles strictly inside the limits.

    Returns:
        (base_pos (3,), base_quat_xyzw (4,), q (n,))
    """
    pos = rng.uniform([-1.0, -1.0, 0.5], [1.0, 1.0, 1.5])
    quat = rng.normal(size=4)
    quat /= np.linalg.norm(quat)
    q = rng.uniform(spec.q_min, spec.q_max)
    return pos, quat, q


# ------------------------------------------------------------ Pinocchio ----


class PinEngine:
    """Pinocchio model from the URDF with a free-flyer root and armature."""

    def __init__(self, spec: RobotSpec):
        import pinocchio as pin

        self.pin = pin
        self.spec = spec
        self.model = pin.buildModelFromUrdf(str(spec.urdf_path), pin.JointModelFreeFlyer())
        # the same model without armature, for checks that it is applied
        self.model_noarm = self.model.copy()
        self.data_noarm = self.model_noarm.createData()
        arm = np.zeros(self.model.nv)
        arm[6:] = spec.armature  # the URDF cannot carry armature
        self.model.armature = arm
        self.data = self.model.createData()

    @property
    def joint_names(self) -> list[str]:
        """Actuated joint names in model order (universe and root skipped)."""
        return [n for n in list(self.model.names)[2:]]

    def q(self, pos, quat_xyzw, q) -> np.ndarray:
        """(nq,) configuration vector."""
        return np.concatenate([pos, quat_xyzw, q])

    def frames(self, pos, quat_xyzw, q, names) -> dict[str, tuple[np.ndarray, np.ndarray]]:
        """{frame: (p (3,), R (3, 3))} in the world."""
        self.pin.framesForwardKinematics(self.model, self.data, self.q(pos, quat_xyzw, q))
        out = {}
        for n in names:
            fid = self.model.getFrameId(n)
            assert fid < self.model.nframes, n
            M = self.data.oMf[fid]
            out[n] = (M.translation.copy(), M.rotation.copy())
        return out

    def mass_matrix(self, pos, quat_xyzw, q) -> np.ndarray:
        """(nv, nv) joint-space inertia matrix incl. armature (local base velocity)."""
        M = self.pin.crba(self.model, self.data, self.q(pos, quat_xyzw, q)).copy()
        return np.triu(M) + np.triu(M, 1).T

    def gravity(self, pos, quat_xyzw, q) -> np.ndarray:
        """(nv,) generalized gravity force g(q) (M a + g = tau convention)."""
        return self.pin.computeGeneralizedGravity(self.model, self.data, self.q(pos, quat_xyzw, q)).copy()

    def com(self, pos, quat_xyzw, q) -> np.ndarray:
        return self.pin.centerOfMass(self.model, self.data, self.q(pos, quat_xyzw, q)).copy()

    def total_mass(self) -> float:
        return float(self.pin.computeTotalMass(self.model))


# --------------------------------------------------------------- MuJoCo ----


class MjEngine:
    """MuJoCo model from the MJCF."""

    def __init__(self, spec: RobotSpec):
        import mujoco

        self.mj = mujoco
        self.spec = spec
        self.model = mujoco.MjModel.from_xml_path(str(spec.mjcf_path))
        self.data = mujoco.MjData(self.model)

    @property
    def joint_names(self) -> list[str]:
        """Hinge joint names in qpos order (root freejoint skipped)."""
        m = self.model
        names = []
        for i in range(m.njnt):
            if m.jnt_type[i] == self.mj.mjtJoint.mjJNT_HINGE:
                names.append((m.jnt_qposadr[i], m.joint(i).name))
        return [n for _, n in sorted(names)]

    @property
    def actuator_joint_names(self) -> list[str]:
        m = self.model
        return [m.joint(m.actuator_trnid[i, 0]).name for i in range(m.nu)]

    def set(self, pos, quat_xyzw, q, qvel=None) -> None:
        d = self.data
        d.qpos[:] = np.concatenate([pos, np.roll(quat_xyzw, 1), q])
        d.qvel[:] = 0.0 if qvel is None else qvel
        self.mj.mj_forward(self.model, d)

    def frames(self, pos, quat_xyzw, q, names) -> dict[str, tuple[np.ndarray, np.ndarray]]:
        self.set(pos, quat_xyzw, q)
        out = {}
        for n in names:
            site = self.data.site(n)
            out[n] = (site.xpos.copy(), site.xmat.reshape(3, 3).copy())
        return out

    def mass_matrix(self, pos, quat_xyzw, q) -> np.ndarray:
        """(nv, nv) inertia matrix incl. armature (qvel convention: WORLD linear)."""
        self.set(pos, quat_xyzw, q)
        M = np.zeros((self.model.nv, self.model.nv))
        self.mj.mj_fullM(self.model, self.data, M)
        return M

    def gravity(self, pos, quat_xyzw, q) -> np.ndarray:
        """(nv,) bias force at zero velocity = gravity (qvel convention)."""
        self.set(pos, quat_xyzw, q)
        return self.data.qfrc_bias.copy()

    def total_mass(self) -> float:
        return float(self.mj.mj_getTotalmass(self.model))


def mj_velocity_map(quat_xyzw: np.ndarray, nv: int) -> np.ndarray:
    """T (nv, nv) with v_mujoco = T v_pinocchio (base linear velocity
    local -> world; angular and joint velocities unchanged)."""
    T = np.eye(nv)
    T[:3, :3] = quat_to_mat(quat_xyzw)
    return T


# ------------------------------------------------------------- PyBullet ----


@dataclass
class PbEngine:
    """PyBullet (DIRECT) body loaded from the URDF, default motors off."""

    spec: RobotSpec
    gravity_z: float = -9.81

    def __post_init__(self):
        import pybullet as p

        self.p = p
        self.cid = p.connect(p.DIRECT)
        p.setGravity(0, 0, self.gravity_z, physicsClientId=self.cid)
        p.setTimeStep(self.spec.timestep, physicsClientId=self.cid)
        # floor: a static plane at z = 0 with the model's friction
        plane = p.createCollisionShape(p.GEOM_PLANE, physicsClientId=self.cid)
        self.floor = p.createMultiBody(0, plane, physicsClientId=self.cid)
        p.changeDynamics(self.floor, -1, lateralFriction=self.spec.friction, physicsClientId=self.cid)
        self.body = p.loadURDF(str(self.spec.urdf_path), flags=p.URDF_USE_INERTIA_FROM_FILE, physicsClientId=self.cid)
        self.link_index = {self.spec.base_link: -1}
        self.revolute: list[int] = []
        names = []
        for i in range(p.getNumJoints(self.body, physicsClientId=self.cid)):
            info = p.getJointInfo(self.body, i, physicsClientId=self.cid)
            self.link_index[info[12].decode()] = i
            if info[2] == p.JOINT_REVOLUTE:
                self.revolute.append(i)
                names.append(info[1].decode())
        self.joint_names = names
        dmp = dict(zip(names, self.spec.damping))
        for link in self.link_index.values():
            jd = (
                dmp.get(p.getJointInfo(self.body, link, physicsClientId=self.cid)[1].decode(), 0.0)
                if link >= 0
                else 0.0
            )
            p.changeDynamics(
                self.body,
                link,
                linearDamping=0.0,
                angularDamping=0.0,
                jointDamping=jd,
                lateralFriction=self.spec.friction,
                physicsClientId=self.cid,
            )
        p.setJointMotorControlArray(
            self.body, self.revolute, p.VELOCITY_CONTROL, forces=[0.0] * len(self.revolute), physicsClientId=self.cid
        )
        dyn = p.getDynamicsInfo(self.body, -1, physicsClientId=self.cid)
        self.base_inertial_pos = np.array(dyn[3])
        self.base_inertial_orn = np.array(dyn[4])

    def close(self):
        self.p.disconnect(physicsClientId=self.cid)

    def total_mass(self) -> float:
        return float(
            sum(
                self.p.getDynamicsInfo(self.body, i, physicsClientId=self.cid)[0]
                for i in range(-1, self.p.getNumJoints(self.body, physicsClientId=self.cid))
            )
        )

    def set(self, pos, quat_xyzw, q, qd=None) -> None:
        """Set the LINK-frame base pose (converted to PyBullet's CoM frame) and joints."""
        p = self.p
        com_pos, com_orn = p.multiplyTransforms(
            list(pos), list(quat_xyzw), list(self.base_inertial_pos), list(self.base_inertial_orn)
        )
        p.resetBasePositionAndOrientation(self.body, com_pos, com_orn, physicsClientId=self.cid)
        p.resetBaseVelocity(self.body, [0, 0, 0], [0, 0, 0], physicsClientId=self.cid)
        qd = np.zeros(len(q)) if qd is None else qd
        for j, qi, vi in zip(self.revolute, q, qd):
            p.resetJointState(self.body, j, float(qi), float(vi), physicsClientId=self.cid)

    def base_pose(self) -> tuple[np.ndarray, np.ndarray]:
        """LINK-frame base pose (pos (3,), quat_xyzw (4,)) from PyBullet's CoM frame."""
        p = self.p
        com_pos, com_orn = p.getBasePositionAndOrientation(self.body, physicsClientId=self.cid)
        inv_pos, inv_orn = p.invertTransform(list(self.base_inertial_pos), list(self.base_inertial_orn))
        pos, orn = p.multiplyTransforms(com_pos, com_orn, inv_pos, inv_orn)
        return np.array(pos), np.array(orn)

    def joint_states(self) -> tuple[np.ndarray, np.ndarray]:
        st = self.p.getJointStates(self.body, self.revolute, physicsClientId=self.cid)
        return np.array([s[0] for s in st]), np.array([s[1] for s in st])

    def frames(self, pos, quat_xyzw, q, names) -> dict[str, tuple[np.ndarray, np.ndarray]]:
        """Set the configuration, then :meth:`current_frames`."""
        self.set(pos, quat_xyzw, q)
        return self.current_frames(names)

    def current_frames(self, names) -> dict[str, tuple[np.ndarray, np.ndarray]]:
        """{frame: (p (3,), R (3, 3))} of the URDF link frames in the current state."""
        out = {}
        for n in names:
            idx = self.link_index[n]
            if idx < 0:
                bp, bq = self.base_pose()
                out[n] = (bp, quat_to_mat(bq))
                continue
            st = self.p.getLinkState(self.body, idx, computeForwardKinematics=True, physicsClientId=self.cid)
            out[n] = (np.array(st[4]), quat_to_mat(np.array(st[5])))
        return out
