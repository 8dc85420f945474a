"""MuJoCo model of the robot for RL: the generated MJCF plus contact sensors.

The robot's MJCF (``robots/<name>/<name>.xml``) is loaded through ``MjSpec``
and, without touching the file, gets:

* per sole: a contact sensor (foot body vs. the floor) with the net contact
  force (``found`` count + 3-vector) — for no-fly / air-time rewards;
* per fall-detection body (pelvis) and subtree (torso with head and arms):
  a contact sensor (``found``);
* the physics timestep set to 1 / pd_hz (1 kHz by default; 500 Hz option).

The position actuators of the MJCF are the PD controllers (kp, kv) with
force limits equal to the torque limits; they are used as they are.
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np


@dataclass(frozen=True)
class ModelIndex:
    """Indices into MjData arrays, in the robot's canonical joint order."""

    qpos_joint: np.ndarray  # (n,) qpos addresses of the actuated joints
    qvel_joint: np.ndarray  # (n,) dof addresses
    ctrl_joint: np.ndarray  # (n,) actuator index of each joint
    base_qpos: int  # free-joint qpos address (pos 3 + quat 4)
    base_qvel: int  # free-joint dof address (lin 3 world + ang 3 body)
    root_body: int  # body id of the base (its subtree CoM = robot CoM)
    sole_sites: np.ndarray  # (2,) site ids, left, right
    foot_force_adr: np.ndarray  # (2,) sensordata address of each foot's force 3-vector
    fall_contact_adr: np.ndarray  # (k,) sensordata address of each fall body's "found" count
    floor_geom: int


def _floor_geom(model: mujoco.MjModel) -> int:
    for g in range(model.ngeom):
        if model.geom_bodyid[g] == 0 and model.geom_type[g] == mujoco.mjtGeom.mjGEOM_PLANE:
            return g
    raise ValueError("the MJCF has no floor (a plane geom of the world body)")


def default_fall_bodies(model: mujoco.MjModel) -> tuple[str, str]:
    """(base, torso) of a humanoid model: the body of the free joint, and the body the left arm
    hangs from (the parent of the first ``left_shoulder*`` joint's body; the base if none)."""
    free = [j for j in range(model.njnt) if model.jnt_type[j] == mujoco.mjtJoint.mjJNT_FREE]
    if len(free) != 1:
        raise ValueError("the MJCF must have exactly one free joint (the base)")
    base = model.jnt_bodyid[free[0]]
    shoulder = [j for j in range(model.njnt) if model.joint(j).name.startswith("left_shoulder")]
    torso = model.body_parentid[model.jnt_bodyid[min(shoulder)]] if shoulder else base
    return model.body(base).name, model.body(torso).name


def build_model(
    robot, pd_hz: float, fall_bodies: tuple[str, ...] | None = None, fall_subtrees: tuple[str, ...] | None = None
) -> tuple[mujoco.MjModel, ModelIndex]:
    """Compile the robot MJCF with the RL sensors and timestep.

    Args:
        robot: a ``gaitopt.robot.RobotSpec``.
        pd_hz: physics (= PD) rate [Hz].
        fall_bodies: bodies whose own geoms touching the floor end an episode (None: the base).
        fall_subtrees: bodies whose subtree's geoms touching the floor end an episode (None: the
            torso, :func:`default_fall_bodies`, with the head and arms).

    Returns:
        (model, index).
    """
    spec = mujoco.MjSpec.from_file(str(robot.mjcf_path))
    spec.option.timestep = 1.0 / float(pd_hz)
    probe = spec.compile()
    floor = _floor_geom(probe)
    floor_name = probe.geom(floor).name
    if not floor_name:
        raise ValueError("the floor geom of the MJCF has no name")
    sole_bodies = []
    for site in robot.sole_frames:
        sid = mujoco.mj_name2id(probe, mujoco.mjtObj.mjOBJ_SITE, site)
        if sid < 0:
            raise ValueError(f"the MJCF has no site {site!r}")
        sole_bodies.append(probe.body(probe.site_bodyid[sid]).name)
    base, torso = default_fall_bodies(probe)
    fall_bodies = (base,) if fall_bodies is None else tuple(fall_bodies)
    fall_subtrees = (torso,) if fall_subtrees is None else tuple(fall_subtrees)
    for b in fall_bodies + fall_subtrees:
        if mujoco.mj_name2id(probe, mujoco.mjtObj.mjOBJ_BODY, b) < 0:
            raise ValueError(f"fall-detection body {b!r} is not in the MJCF")

    def contact_sensor(name: str, body: str, data_bits: int, subtree: bool = False) -> None:
        s = spec.add_sensor()
        s.name = name
        s.type = mujoco.mjtSensor.mjSENS_CONTACT
        s.objtype = mujoco.mjtObj.mjOBJ_XBODY if subtree else mujoco.mjtObj.mjOBJ_BODY
        s.objname = body
        s.reftype = mujoco.mjtObj.mjOBJ_GEOM
        s.refname = floor_name
        # intprm: (data fields bitmask, reduce mode 3 = net force, num = 1)
        s.intprm[0] = data_bits
        s.intprm[1] = 3
        s.intprm[2] = 1

    found = 1 << int(mujoco.mjtConDataField.mjCONDATA_FOUND)
    force = 1 << int(mujoco.mjtConDataField.mjCONDATA_FORCE)
    for side, body in zip(("left", "right"), sole_bodies):
        contact_sensor(f"rl_{side}_foot_contact", body, found | force)
    fall_names = []
    for b in fall_bodies:
        fall_names.append(f"rl_{b}_floor_contact")
        contact_sensor(fall_names[-1], b, found)
    for b in fall_subtrees:
        fall_names.append(f"rl_{b}_subtree_floor_contact")
        contact_sensor(fall_names[-1], b, found, subtree=True)
    model = spec.compile()

    def jnt(name: str) -> int:
        j = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, name)
        if j < 0:
            raise ValueError(f"the MJCF has no joint {name!r}")
        return j

    joints = [jnt(n) for n in robot.joint_names]
    act_of_joint = {}
    for a in range(model.nu):
        if model.actuator_trntype[a] == mujoco.mjtTrn.mjTRN_JOINT:
            act_of_joint[int(model.actuator_trnid[a, 0])] = a
    missing = [robot.joint_names[i] for i, j in enumerate(joints) if j not in act_of_joint]
    if missing:
        raise ValueError(f"joints without an actuator in the MJCF: {missing}")
    free = [j for j in range(model.njnt) if model.jnt_type[j] == mujoco.mjtJoint.mjJNT_FREE]
    if len(free) != 1:
        raise ValueError("the MJCF must have exactly one free joint (the base)")

    def sensor_adr(name: str) -> int:
        return int(model.sensor_adr[mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SENSOR, name)])

    index = ModelIndex(
        qpos_joint=np.array([model.jnt_qposadr[j] for j in joints]),
        qvel_joint=np.array([model.jnt_dofadr[j] for j in joints]),
        ctrl_joint=np.array([act_of_joint[j] for j in joints]),
        base_qpos=int(model.jnt_qposadr[free[0]]),
        base_qvel=int(model.jnt_dofadr[free[0]]),
        root_body=int(model.jnt_bodyid[free[0]]),
        sole_sites=np.array([mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SITE, s) for s in robot.sole_frames]),
        foot_force_adr=np.array([sensor_adr(f"rl_{s}_foot_contact") + 1 for s in ("left", "right")]),
        fall_contact_adr=np.array([sensor_adr(n) for n in fall_names], dtype=np.int64),
        floor_geom=floor,
    )
    return model, index


def as_slice(idx: np.ndarray) -> slice | np.ndarray:
    """A contiguous ascending index array as a slice (views instead of copies), else the array."""
    idx = np.asarray(idx)
    if idx.size and np.array_equal(idx, np.arange(idx[0], idx[0] + idx.size)):
        return slice(int(idx[0]), int(idx[0] + idx.size))
    return idx
