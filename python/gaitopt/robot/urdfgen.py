"""The reduced URDF of an imported robot: one file for Pinocchio, the C++ core, PyBullet and
(through :mod:`gaitopt.robot.mjcfgen`) MuJoCo, so that the engines agree by construction.

From the source URDF and robot.yaml (:class:`~gaitopt.robot.describe.RobotDescription`):

* actuated joints get their canonical names (robot.yaml ``rename``);
* locked joints become ``fixed`` joints, the lock angle folded into the child's origin;
* each foot link's collision is replaced by the sole box, and a massless ``{side}_sole``
  frame link is added at the sole's bottom centre (axes = foot link axes); the other
  frames of robot.yaml (``head_top``, hands) are added the same way;
* a link without ``<inertial>`` gets an explicit zero one (PyBullet would give it 1 kg);
* ``package://`` and relative mesh paths become absolute paths of the installed files;
* the elements are written depth-first, siblings ordered by joint name (the order
  Pinocchio's URDF parser uses, so that every engine sees the same joint order).

:func:`reduce_urdf` returns the text and a :class:`Kinematics` (numpy forward kinematics of
the reduced tree) that the importer uses for the mirror map and the standing height.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from gaitopt.robot.describe import RobotDescription
from gaitopt.robot.errors import RobotError
from gaitopt.robot.rotations import euler_zyx_to_matrix, matrix_to_euler_zyx
from gaitopt.robot.symmetry import MIRROR_TOL, symmetrize

__all__ = ["JointInfo", "Kinematics", "reduce_urdf", "fmt"]

ACTUATED = ("revolute",)


def fmt(x: float) -> str:
    """A float as the generated files write it (``%.10g``, no ``-0``)."""
    return f"{float(x) + 0.0:.10g}"


def _vec3(text: str | None) -> np.ndarray:
    return np.array([float(v) for v in (text or "0 0 0").split()], dtype=float)


def _origin(el: ET.Element | None) -> np.ndarray:
    """4x4 transform of an ``<origin xyz rpy>`` element (identity if absent)."""
    T = np.eye(4)
    if el is None:
        return T
    rpy = _vec3(el.get("rpy"))
    T[:3, :3] = euler_zyx_to_matrix([rpy[2], rpy[1], rpy[0]])
    T[:3, 3] = _vec3(el.get("xyz"))
    return T


def _rot(axis: np.ndarray, angle: float) -> np.ndarray:
    """Rodrigues: rotation by ``angle`` about the unit ``axis``."""
    a = axis / np.linalg.norm(axis)
    K = np.array([[0, -a[2], a[1]], [a[2], 0, -a[0]], [-a[1], a[0], 0]])
    return np.eye(3) + np.sin(angle) * K + (1 - np.cos(angle)) * K @ K


def _set_origin(el: ET.Element, T: np.ndarray) -> None:
    o = el.find("origin")
    if o is None:
        o = ET.SubElement(el, "origin")
    ypr = matrix_to_euler_zyx(T[:3, :3])
    o.set("xyz", " ".join(fmt(v) for v in T[:3, 3]))
    o.set("rpy", " ".join(fmt(v) for v in (ypr[2], ypr[1], ypr[0])))


@dataclass(frozen=True)
class JointInfo:
    """An actuated joint of the reduced model."""

    name: str  # canonical
    source_name: str  # in the source URDF
    parent: str
    child: str
    axis: np.ndarray  # (3,) unit, in the child frame
    lower: float
    upper: float
    velocity: float
    effort: float


@dataclass(frozen=True)
class Kinematics:
    """The reduced tree: parent link, joint and fixed placement of each link."""

    base: str
    links: tuple[str, ...]  # depth-first
    parent: dict[str, str]  # link -> parent link
    placement: dict[str, np.ndarray]  # link -> 4x4 origin in the parent link frame
    joint_of: dict[str, str | None]  # link -> actuated joint name (None: fixed)
    joints: tuple[JointInfo, ...]  # actuated, depth-first

    def poses(self, q: np.ndarray | None = None) -> dict[str, np.ndarray]:
        """4x4 pose of every link (base at the identity) at joint angles ``q`` (n,)."""
        angle = {j.name: (0.0 if q is None else float(q[i])) for i, j in enumerate(self.joints)}
        axis = {j.name: j.axis for j in self.joints}
        out = {self.base: np.eye(4)}
        for link in self.links[1:]:
            T = out[self.parent[link]] @ self.placement[link]
            jn = self.joint_of[link]
            if jn is not None:
                R = np.eye(4)
                R[:3, :3] = _rot(axis[jn], angle[jn])
                T = T @ R
            out[link] = T
        return out


def _mesh_path(uri: str, desc: RobotDescription) -> str:
    if uri.startswith("package://"):
        pkg, _, rest = uri[len("package://") :].partition("/")
        if pkg not in desc.package_dirs:
            raise RobotError(f"{desc.path}: mesh {uri} is in package '{pkg}': add it to urdf.packages")
        p = desc.package_dirs[pkg] / rest
    elif uri.startswith("file://"):
        p = Path(uri[len("file://") :])
    else:
        p = Path(uri)
        if not p.is_absolute():
            p = desc.source.parent / p
    return str(p.resolve())


def _massless(name: str) -> ET.Element:
    link = ET.Element("link", name=name)
    inertial = ET.SubElement(link, "inertial")
    ET.SubElement(inertial, "origin", xyz="0 0 0", rpy="0 0 0")
    ET.SubElement(inertial, "mass", value="0")
    ET.SubElement(inertial, "inertia", ixx="0", ixy="0", ixz="0", iyy="0", iyz="0", izz="0")
    return link


def _fixed(name: str, parent: str, child: str, xyz) -> ET.Element:
    j = ET.Element("joint", name=name, type="fixed")
    ET.SubElement(j, "origin", xyz=" ".join(fmt(v) for v in xyz), rpy="0 0 0")
    ET.SubElement(j, "parent", link=parent)
    ET.SubElement(j, "child", link=child)
    return j


def _side(text: str, side: str) -> str:
    return text.replace("{side}", side)


def reduce_urdf(desc: RobotDescription, header: str) -> tuple[str, Kinematics]:
    """The reduced URDF text (``header`` as its first comment) and its kinematics."""
    try:
        root = ET.parse(desc.source).getroot()
    except (ET.ParseError, OSError) as e:
        raise RobotError(f"cannot parse {desc.source}: {e}") from None
    links = {el.get("name"): el for el in root.findall("link")}
    joints = root.findall("joint")
    child_of = {j.find("child").get("link"): j for j in joints}
    roots = [n for n in links if n not in child_of]
    base = desc.base or (roots[0] if len(roots) == 1 else None)
    if base is None or base not in links:
        raise RobotError(f"{desc.path}: base link {desc.base!r} not found (URDF roots: {roots})")
    if base in child_of:
        raise RobotError(f"{desc.path}: base link '{base}' is not the root of {desc.source.name}")

    # rename, lock, check
    names: dict[str, str] = {}
    for j in joints:
        jt = j.get("type")
        src = j.get("name")
        if jt in ("revolute", "continuous", "prismatic"):
            new = desc.canonical(src)
            lock = desc.locked(new)
            if lock is not None:
                axis = _vec3(j.find("axis").get("xyz") if j.find("axis") is not None else "1 0 0")
                T = _origin(j.find("origin"))
                T[:3, :3] = T[:3, :3] @ _rot(axis, lock)
                _set_origin(j, T)
                for tag in ("axis", "limit", "dynamics", "mimic", "safety_controller", "calibration"):
                    for el in j.findall(tag):
                        j.remove(el)
                j.set("type", "fixed")
            elif jt != "revolute":
                raise RobotError(f"{desc.path}: joint '{src}' is {jt}: only revolute joints can be actuated (lock it)")
            j.set("name", new)
        elif jt not in ("fixed",):
            raise RobotError(f"{desc.path}: joint '{src}' of type {jt} is not supported")
        names[j.get("name")] = src
    if len(names) != len(joints):
        raise RobotError(f"{desc.path}: the rename rules give two joints the same name")
    sym = ""
    if desc.symmetrize:
        dpos, dmom = symmetrize(
            links, joints, desc.sides, desc.symmetrize_tolerance or MIRROR_TOL, inertia_tol=desc.symmetrize_inertia
        )
        sym = f" Symmetrized: largest change {dpos:.2g} m, {dmom:.2g} kg m^2."

    # feet and frames
    new_links: list[ET.Element] = []
    new_joints: list[ET.Element] = []
    for s, sign in zip(desc.sides, (1.0, -1.0)):
        foot = _side(desc.sole_link, s)
        if foot not in links:
            raise RobotError(f"{desc.path}: sole.link '{foot}' is not a link of {desc.source.name}")
        el = links[foot]
        for c in el.findall("collision"):
            el.remove(c)
        c = np.array(desc.sole_center) * (1.0, sign, 1.0)
        coll = ET.SubElement(el, "collision", name=f"{s}_sole_box")
        ET.SubElement(coll, "origin", xyz=" ".join(fmt(v) for v in c + (0, 0, desc.sole_size[2] / 2)), rpy="0 0 0")
        geo = ET.SubElement(coll, "geometry")
        ET.SubElement(geo, "box", size=" ".join(fmt(v) for v in desc.sole_size))
        new_links.append(_massless(f"{s}_sole"))
        new_joints.append(_fixed(f"{s}_sole_joint", foot, f"{s}_sole", c))
    for fname, parent, xyz in desc.frames:
        for s, sign in zip(desc.sides, (1.0, -1.0)) if "{side}" in fname else [(None, 1.0)]:
            n = _side(fname, s) if s else fname
            p = _side(parent, s) if s else parent
            if p not in links:
                raise RobotError(f"{desc.path}: frames.{fname}: parent '{p}' is not a link")
            if n in links or n in names:
                raise RobotError(f"{desc.path}: frame '{n}' clashes with a link or joint of the URDF")
            new_links.append(_massless(n))
            new_joints.append(_fixed(f"{n}_joint", p, n, np.array(xyz) * (1.0, sign, 1.0)))
    for el in new_links:
        links[el.get("name")] = el
    joints = joints + new_joints
    child_of = {j.find("child").get("link"): j for j in joints}

    for name, el in links.items():
        if el.find("inertial") is None:
            el.insert(0, _massless(name).find("inertial"))
        for m in el.iter("mesh"):
            m.set("filename", _mesh_path(m.get("filename", ""), desc))
        for tag in ("visual", "collision"):
            for v in el.findall(tag):
                if v.find("geometry/mesh") is not None and tag == "visual":
                    el.remove(v)  # visuals are not needed by any engine here (MuJoCo discards them)

    # depth-first order, siblings by joint name
    children: dict[str, list[ET.Element]] = {n: [] for n in links}
    for j in joints:
        children[j.find("parent").get("link")].append(j)
    order: list[str] = []
    stack = [base]
    while stack:
        link = stack.pop()
        order.append(link)
        kids = sorted(children[link], key=lambda j: j.get("name"))
        stack.extend(j.find("child").get("link") for j in reversed(kids))
    # depth-first joint order (the joints sorted as Pinocchio's parser visits them)
    dfs_joints = [child_of[link] for link in order[1:]]
    unreachable = sorted(set(links) - set(order))
    if unreachable:
        raise RobotError(f"{desc.path}: links not connected to the base: {unreachable[:5]}")

    out = ET.Element("robot", name=desc.name)
    out.append(ET.Comment(f" {header}{sym} "))
    mj = ET.SubElement(out, "mujoco")
    ET.SubElement(mj, "compiler", strippath="false", fusestatic="true", discardvisual="true", balanceinertia="false")
    for link in order:
        out.append(links[link])
    for j in dfs_joints:
        out.append(j)
    for j in dfs_joints:
        if j.get("type") in ACTUATED:
            dyn = j.find("dynamics")
            if dyn is None:
                dyn = ET.SubElement(j, "dynamics")
            dyn.set("damping", fmt(desc.lookup(desc.damping, j.get("name"), "damping", 0.0)))
            dyn.set("friction", "0")
    ET.indent(out, space="  ")
    text = '<?xml version="1.0"?>\n' + ET.tostring(out, encoding="unicode") + "\n"

    info = []
    placement, joint_of, parent = {}, {base: None}, {}
    for link in order[1:]:
        j = child_of[link]
        parent[link] = j.find("parent").get("link")
        placement[link] = _origin(j.find("origin"))
        if j.get("type") in ACTUATED:
            lim = j.find("limit")
            if lim is None or lim.get("lower") is None or lim.get("upper") is None:
                raise RobotError(f"{desc.path}: joint '{names[j.get('name')]}' has no position limits")
            ax = _vec3(j.find("axis").get("xyz") if j.find("axis") is not None else "1 0 0")
            info.append(
                JointInfo(
                    j.get("name"),
                    names[j.get("name")],
                    parent[link],
                    link,
                    ax / np.linalg.norm(ax),
                    float(lim.get("lower")),
                    float(lim.get("upper")),
                    float(lim.get("velocity", "0")),
                    float(lim.get("effort", "0")),
                )
            )
            joint_of[link] = j.get("name")
        else:
            joint_of[link] = None
    return text, Kinematics(base, tuple(order), parent, placement, joint_of, tuple(info))
