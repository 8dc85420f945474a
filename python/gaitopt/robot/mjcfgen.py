"""The MJCF of an imported robot, made from its reduced URDF with :class:`mujoco.MjSpec`.

MuJoCo compiles a URDF as a fixed-base model without actuators; here the spec gets what the
toolkit's MJCF has for humanoid23 (docs/robot.md): the free joint ``root`` on the base, a
floor, the contact parameters on every geom (robot geoms collide with the floor only),
armature and damping, one ``position`` actuator per joint in canonical order (kp, kv, force
range = the URDF effort limit), a site per frame (soles, hands, head_top) and the keyframe
``stand``.  Imports mujoco (a dependency of the package) when called.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from typing import Mapping, Sequence

import numpy as np

from gaitopt.robot.errors import RobotError

__all__ = ["build_mjcf"]


def build_mjcf(
    urdf_path: str,
    *,
    header: str,
    base: str,
    base_height: float,
    joints: Sequence[str],
    armature: Sequence[float],
    damping: Sequence[float],
    kp: Sequence[float],
    kd: Sequence[float],
    effort: Sequence[float],
    frames: Mapping[str, str],
    sole_links: Sequence[str],
    contact: Mapping,
    timestep: float,
    standing_q: Sequence[float],
    standing_height: float,
) -> str:
    """MJCF text of the reduced URDF ``urdf_path`` with actuators, free base, sites, floor.

    Args:
        frames: site name -> the URDF link that carries it (a massless frame link, its own
            origin: MuJoCo fuses it into its parent body, the site moves with it).
        sole_links: the foot links (their box geoms are the soles).
    """
    import mujoco

    try:
        s = mujoco.MjSpec.from_file(str(urdf_path))
    except Exception as e:  # MuJoCo raises plain ValueError / mujoco.FatalError
        raise RobotError(f"MuJoCo cannot read {urdf_path}: {e}") from None
    s.modelname = s.modelname or "robot"
    s.comment = f" {header} "
    s.option.timestep = float(timestep)
    s.option.gravity = [0.0, 0.0, -9.81]
    s.option.integrator = mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    s.compiler.degree = False
    s.compiler.autolimits = True

    body = s.body(base)
    if body is None:
        raise RobotError(f"{urdf_path}: MuJoCo has no body '{base}'")
    body.pos = [0.0, 0.0, float(base_height)]
    body.add_freejoint(name="root")
    for name, arm, dmp in zip(joints, armature, damping):
        j = s.joint(name)
        if j is None:
            raise RobotError(f"{urdf_path}: MuJoCo has no joint '{name}'")
        j.armature = float(arm)
        j.damping = [float(dmp), 0.0, 0.0]  # MuJoCo 4: (linear, polynomial terms)
        j.frictionloss = 0.0
    fr = [float(v) for v in contact["friction"]]
    soles = set(sole_links)
    for g in s.geoms:
        g.contype, g.conaffinity = 1, 0
        g.condim = int(contact["condim"])
        g.friction = fr
        g.solref = [float(v) for v in contact["solref"]]
        g.solimp = [float(v) for v in contact["solimp"]]
        g.rgba = [0.2, 0.2, 0.25, 1.0] if g.parent.name in soles else [0.7, 0.7, 0.75, 1.0]
    s.worldbody.add_light(name="sun", pos=[0, 0, 4], dir=[0, 0, -1], type=mujoco.mjtLightType.mjLIGHT_DIRECTIONAL)
    s.worldbody.add_geom(
        name="floor",
        type=mujoco.mjtGeom.mjGEOM_PLANE,
        size=[0, 0, 0.05],
        contype=0,
        conaffinity=1,
        condim=int(contact["condim"]),
        friction=fr,
        solref=[float(v) for v in contact["solref"]],
        solimp=[float(v) for v in contact["solimp"]],
        rgba=[0.8, 0.8, 0.8, 1],
    )
    for site, link in frames.items():
        b = s.body(link)
        if b is None:
            raise RobotError(f"{urdf_path}: MuJoCo has no body '{link}' for site '{site}'")
        b.add_site(name=site, pos=[0, 0, 0], size=[0.01, 0.01, 0.01], rgba=[1, 0.2, 0.2, 1], group=3)
    for name, p, d, e in zip(joints, kp, kd, effort):
        a = s.add_actuator(name=name, target=name, trntype=mujoco.mjtTrn.mjTRN_JOINT)
        a.set_to_position(kp=float(p), kv=float(d))
        a.ctrllimited = mujoco.mjtLimited.mjLIMITED_FALSE
        a.forcelimited = mujoco.mjtLimited.mjLIMITED_TRUE
        a.forcerange = [-float(e), float(e)]
    qpos = np.concatenate([[0.0, 0.0, float(standing_height), 1.0, 0.0, 0.0, 0.0], standing_q])
    s.add_key(name="stand", qpos=[float(v) for v in qpos], ctrl=[float(v) for v in standing_q])
    try:
        model = s.compile()
        xml = s.to_xml()
    except Exception as e:  # MuJoCo raises plain ValueError / mujoco.FatalError
        raise RobotError(f"MuJoCo cannot compile the model of {urdf_path}: {e}") from None
    return full_precision(xml, model, mujoco)


def _f(v) -> str:
    return " ".join(f"{float(x) + 0.0:.17g}" for x in np.atleast_1d(v))


def _lift(el: ET.Element, parent: dict, body: ET.Element) -> None:
    """Make ``el`` a direct child of its ``body`` (out of any ``<frame>``: its compiled
    placement is relative to the body)."""
    holder = parent[el]
    if holder is not body:
        holder.remove(el)
        body.append(el)


def full_precision(xml: str, model, mujoco) -> str:
    """``xml`` (MjSpec.to_xml: 6 significant digits) with the compiled ``model``'s own
    values (17 digits) for everything the engines must agree on: body placements, inertials,
    joints, sites, named geoms (the soles), actuators and the keyframe.

    Mesh geoms keep MuJoCo's text (their compiled placement includes the mesh's re-centring,
    which MuJoCo applies again on loading); so do ``<frame>`` elements that hold only them.
    The result is checked: reloaded, it must give the same numbers (1e-12).
    """
    root = ET.fromstring(xml, parser=ET.XMLParser(target=ET.TreeBuilder(insert_comments=True)))
    parent = {c: p for p in root.iter() for c in p}
    world = root.find("worldbody")

    def body_of(el):
        p = parent[el]
        while p.tag not in ("body", "worldbody"):
            p = parent[p]
        return p

    for b in list(world.iter("body")):
        i = model.body(b.get("name")).id
        holder = body_of(b)
        _lift(b, parent, holder)
        parent[b] = holder
        b.set("pos", _f(model.body_pos[i]))
        b.set("quat", _f(model.body_quat[i]))
        ine = b.find("inertial")
        if ine is not None:
            for k in ("fullinertia", "diaginertia"):
                ine.attrib.pop(k, None)
            ine.set("pos", _f(model.body_ipos[i]))
            ine.set("quat", _f(model.body_iquat[i]))
            ine.set("mass", _f(model.body_mass[i]))
            ine.set("diaginertia", _f(model.body_inertia[i]))
    parent = {c: p for p in root.iter() for c in p}
    for j in world.iter("joint"):
        jid = model.joint(j.get("name")).id
        if model.jnt_type[jid] != mujoco.mjtJoint.mjJNT_HINGE:
            continue
        d = model.jnt_dofadr[jid]
        j.set("pos", _f(model.jnt_pos[jid]))
        j.set("axis", _f(model.jnt_axis[jid]))
        j.set("range", _f(model.jnt_range[jid]))
        j.set("armature", _f(model.dof_armature[d]))
        j.set("damping", _f(model.dof_damping[d]))
    for tag, obj, pos, quat in (
        ("site", model.site, model.site_pos, model.site_quat),
        ("geom", model.geom, model.geom_pos, model.geom_quat),
    ):
        for el in list(world.iter(tag)):
            if not el.get("name") or el.get("type") == "mesh" or el.get("mesh") or parent[el] is world:
                continue
            i = obj(el.get("name")).id
            _lift(el, parent, body_of(el))
            el.set("pos", _f(pos[i]))
            el.set("quat", _f(quat[i]))
            if tag == "geom":
                el.set("size", _f(model.geom_size[i][:3]))
    for a in root.iter("general"):
        i = model.actuator(a.get("name")).id
        a.set("gainprm", _f(model.actuator_gainprm[i, :1]))
        a.set("biasprm", _f(model.actuator_biasprm[i, :3]))
        a.set("forcerange", _f(model.actuator_forcerange[i]))
    for k in root.iter("key"):
        i = model.key(k.get("name")).id
        k.set("qpos", _f(model.key_qpos[i]))
        k.set("ctrl", _f(model.key_ctrl[i]))
    for fr in list(root.iter("frame")):  # frames emptied by the lifting above
        if len(fr) == 0:
            parent[fr].remove(fr)
    ET.indent(root, space="  ")
    out = ET.tostring(root, encoding="unicode") + "\n"
    _check_same(model, mujoco.MjModel.from_xml_string(out))
    return out


def _check_same(a, b) -> None:
    fields = (
        "body_pos",
        "body_quat",
        "body_ipos",
        "body_iquat",
        "body_mass",
        "body_inertia",
        "jnt_pos",
        "jnt_axis",
        "jnt_range",
        "dof_armature",
        "dof_damping",
        "site_pos",
        "site_quat",
        "actuator_gainprm",
        "actuator_biasprm",
        "actuator_forcerange",
        "key_qpos",
        "key_ctrl",
    )
    for f in fields:
        x, y = getattr(a, f), getattr(b, f)
        if x.shape != y.shape or not np.allclose(x, y, rtol=0, atol=1e-12):
            raise RobotError(f"the generated MJCF does not reproduce the compiled model's {f}")
