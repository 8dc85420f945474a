"""Making an imported URDF exactly left-right symmetric (robot.yaml ``symmetrize: true``).

The optimizer's two-domain start (``GaitProblem::twoDomainStart``) finds the mirrored
domain's constraint rows of a one-step gait by value, which needs a robot that is the exact
mirror image of itself about the base's x-z plane; real URDFs carry CAD round-off (the G1:
shoulder joints 1e-5 m and 2e-4 rad apart from the mirror, trunk CoM 3e-4 m off the plane).
:func:`symmetrize` rewrites, in place,

* every right-side joint (its name has the word ``<right>``: ``right_hip_pitch``,
  ``arm_right_5_joint``; the partner has ``<left>`` instead, :func:`partner_name`) as the
  mirror of its left partner: origin, axis (sign kept), position limits;
* every right-side link's inertial as the mirror of its partner's;
* joints and links on the plane (no side word) by averaging them with their mirror image
  (CoM y -> 0, I_xy = I_yz = 0, origin y -> 0, the rotation -> the nearest mirror-invariant
  one); a leaf turned off the plane (TALOS's imu_link) keeps its frame, its inertial is made
  symmetric in the parent's frame;
* a right subtree of fixed links whose first joint is not the mirror of its partner's
  (TALOS's grippers): placements kept, its composite inertial in the moving body's frame
  made the mirror of the left one's (carried by its first link, the others massless);
* subtrees without mass (camera and sensor frames) are left alone.

It returns the largest change of a position (m) and of an inertia entry (kg m^2).
"""

from __future__ import annotations

import xml.etree.ElementTree as ET

import numpy as np

from gaitopt.robot.errors import RobotError
from gaitopt.robot.rotations import euler_zyx_to_matrix, matrix_to_euler_zyx

__all__ = ["MIRROR_TOL", "symmetrize", "side_of", "partner_name"]

_M = np.diag([1.0, -1.0, 1.0])
#: Largest mirror asymmetry accepted (joint positions in m, angles in rad, axes as
#: 1 - |cos|): real URDFs carry CAD round-off (the G1's shoulders: 1e-5 m, 2e-4 rad).
MIRROR_TOL = 1e-3


def side_of(name: str, sides: tuple[str, str]) -> int | None:
    """0 / 1 if ``name`` carries the side token ``sides[0]`` / ``sides[1]`` as a word of its
    ``_``-separated name (``left_hip_pitch``, ``leg_left_1_link``), None if neither."""
    words = name.split("_")
    for k, s in enumerate(sides):
        if s in words:
            return k
    return None


def partner_name(name: str, sides: tuple[str, str]) -> str:
    """``name`` with its side word swapped (``leg_left_1_link`` -> ``leg_right_1_link``)."""
    k = side_of(name, sides)
    if k is None:
        return name
    return "_".join(sides[1 - k] if w == sides[k] else w for w in name.split("_"))


def _fmt(x: float) -> str:
    return f"{float(x) + 0.0:.10g}"


def _vec(text: str | None) -> np.ndarray:
    return np.array([float(v) for v in (text or "0 0 0").split()], dtype=float)


def _rot(rpy: np.ndarray) -> np.ndarray:
    return euler_zyx_to_matrix([rpy[2], rpy[1], rpy[0]])


def _on_plane(R: np.ndarray) -> np.ndarray:
    """rpy of the mirror-invariant rotation (M R M = R) nearest ``R``: the polar factor of
    (R + M R M) / 2 (exactly invariant, as the polar decomposition commutes with M)."""
    U, _, Vt = np.linalg.svd(0.5 * (R + _M @ R @ _M))
    ypr = matrix_to_euler_zyx(U @ Vt)
    return np.array([ypr[2], ypr[1], ypr[0]])


def _inertial(link: ET.Element) -> tuple[float, np.ndarray, np.ndarray] | None:
    el = link.find("inertial")
    if el is None:
        return None
    o = el.find("origin")
    R = _rot(_vec(o.get("rpy") if o is not None else None))
    c = _vec(o.get("xyz") if o is not None else None)
    i = el.find("inertia")
    g = {k: float(i.get(k, "0")) for k in ("ixx", "ixy", "ixz", "iyy", "iyz", "izz")}
    I = np.array([[g["ixx"], g["ixy"], g["ixz"]], [g["ixy"], g["iyy"], g["iyz"]], [g["ixz"], g["iyz"], g["izz"]]])
    return float(el.find("mass").get("value")), c, R @ I @ R.T


def _set_inertial(link: ET.Element, mass: float, c: np.ndarray, I: np.ndarray) -> None:
    el = link.find("inertial")
    if el is None:
        el = ET.SubElement(link, "inertial")
        ET.SubElement(el, "mass")
        ET.SubElement(el, "inertia")
    o = el.find("origin")
    if o is None:
        o = ET.SubElement(el, "origin")
    o.set("xyz", " ".join(_fmt(v) for v in c))
    o.set("rpy", "0 0 0")
    el.find("mass").set("value", _fmt(mass))
    i = el.find("inertia")
    for k, (r, s) in {"ixx": (0, 0), "ixy": (0, 1), "ixz": (0, 2), "iyy": (1, 1), "iyz": (1, 2), "izz": (2, 2)}.items():
        i.set(k, _fmt(I[r, s]))


def _origin(j: ET.Element) -> tuple[np.ndarray, np.ndarray]:
    o = j.find("origin")
    return _vec(o.get("xyz") if o is not None else None), _vec(o.get("rpy") if o is not None else None)


def _set_origin(j: ET.Element, xyz: np.ndarray, rpy: np.ndarray) -> None:
    o = j.find("origin")
    if o is None:
        o = ET.SubElement(j, "origin")
    o.set("xyz", " ".join(_fmt(v) for v in xyz))
    o.set("rpy", " ".join(_fmt(v) for v in rpy))


def _in_body(link: str, child_joint: dict[str, ET.Element]) -> np.ndarray:
    """4x4 placement of ``link`` in the moving body it is fixed to (its nearest ancestor
    that a non-fixed joint moves, or the root)."""
    T = np.eye(4)
    while link in child_joint and child_joint[link].get("type") == "fixed":
        j = child_joint[link]
        xyz, rpy = _origin(j)
        A = np.eye(4)
        A[:3, :3], A[:3, 3] = _rot(rpy), xyz
        T = A @ T
        link = j.find("parent").get("link")
    return T


def symmetrize(
    links: dict[str, ET.Element],
    joints: list[ET.Element],
    sides: tuple[str, str],
    tol: float,
    inertia_tol: float = 0.05,
) -> tuple[float, float]:
    """Make the tree exactly mirror-symmetric (see the module docstring); changes larger than
    ``tol`` (m, rad) or, for an inertia entry, ``inertia_tol`` times the link's largest entry
    are refused."""
    dpos = dmom = 0.0
    jmap = {j.get("name"): j for j in joints}
    parents = {j.find("parent").get("link") for j in joints}

    kids: dict[str, list[str]] = {}
    for j in joints:
        kids.setdefault(j.find("parent").get("link"), []).append(j.find("child").get("link"))

    def massless(link: str) -> bool:  # a subtree without mass: sensor frames (camera, imu)
        ine = _inertial(links[link]) if link in links else None
        return (ine is None or ine[0] == 0.0) and all(massless(k) for k in kids.get(link, ()))

    def massless_leaf(j: ET.Element) -> bool:
        return massless(j.find("child").get("link"))

    def subtree(link: str) -> list[str]:
        return [link] + [d for k in kids.get(link, ()) for d in subtree(k)]

    # A fixed right-side joint turned otherwise than the mirror of its partner (TALOS's
    # wrist_*_tool_joint: the grippers are not mirror images) starts a "loose" subtree: its
    # placements are kept; the right subtree's links become massless but for its first link,
    # which carries the mirror of the left subtree's composite inertial in the frame of the
    # moving body they are fixed to (what every engine sees once fixed links are merged).
    # Nothing in it may move.
    loose: set[str] = set()
    roots: list[tuple[str, str]] = []  # (left, right) first links of the loose subtrees
    for name, j in jmap.items():
        other = jmap.get(partner_name(name, sides))
        if side_of(name, sides) != 1 or other is None or j.get("type") != "fixed" or massless_leaf(j):
            continue
        _, lr = _origin(other)
        if np.abs(_rot(np.array([-lr[0], lr[1], -lr[2]])) - _rot(_origin(j)[1])).max() > tol:
            roots.append((other.find("child").get("link"), j.find("child").get("link")))
            for side_joint in (j, other):
                for link in subtree(side_joint.find("child").get("link")):
                    loose.add(link)
    child_joint = {j.find("child").get("link"): j for j in joints}
    if any(child_joint[k].get("type") != "fixed" for k in loose):
        raise RobotError("symmetrize: a moving joint below a fixed joint that is not the mirror of its partner")

    leaf_rot: dict[str, np.ndarray] = {}
    for name, j in jmap.items():
        if massless_leaf(j) or j.find("child").get("link") in loose:
            continue
        xyz, rpy = _origin(j)
        if side_of(name, sides) == 1:
            other = jmap.get(partner_name(name, sides))
            if other is None:
                raise RobotError(f"symmetrize: joint '{name}' has no partner")
            lx, lr = _origin(other)
            new_xyz, new_rpy = _M @ lx, np.array([-lr[0], lr[1], -lr[2]])  # R -> M R M
        elif side_of(name, sides) is None:
            new_xyz, new_rpy = xyz * (1, 0, 1), _on_plane(_rot(rpy))
            child = j.find("child").get("link")
            if child not in parents and np.abs(_rot(new_rpy) - _rot(rpy)).max() > tol:
                # a leaf turned off the plane (TALOS's imu_link, roll pi, yaw pi/2): keep its
                # frame, make its inertial symmetric in the parent's frame (below)
                new_rpy, leaf_rot[child] = rpy, _rot(rpy)
        else:
            continue
        dang = float(np.abs(_rot(new_rpy) - _rot(rpy)).max())  # not the angles: roll pi == -pi
        if np.abs(new_xyz - xyz).max() > tol or dang > tol:
            raise RobotError(
                f"symmetrize: joint '{name}' is {np.abs(new_xyz - xyz).max():.3g} m / "
                f"{dang:.3g} rad from the mirror of its partner"
            )
        dpos = max(dpos, float(np.abs(new_xyz - xyz).max()))
        _set_origin(j, new_xyz, new_rpy)
        if side_of(name, sides) == 1 and j.get("type") == "revolute":
            other = jmap[partner_name(name, sides)]
            al, ar = _vec(other.find("axis").get("xyz")), _vec(j.find("axis").get("xyz"))
            ma = _M @ al
            s = 1.0 if ma @ ar > 0 else -1.0
            j.find("axis").set("xyz", " ".join(_fmt(v) for v in s * ma))
            lo, hi = float(other.find("limit").get("lower")), float(other.find("limit").get("upper"))
            if s > 0:  # the mirror flips this joint's angle
                lo, hi = -hi, -lo
            j.find("limit").set("lower", _fmt(lo))
            j.find("limit").set("upper", _fmt(hi))
    for name, link in links.items():
        ine = _inertial(link)
        if ine is None:
            continue
        m, c, I = ine
        if name in loose:
            continue
        if side_of(name, sides) == 1:
            o = links.get(partner_name(name, sides))
            if o is None or _inertial(o) is None:
                raise RobotError(f"symmetrize: link '{name}' has no partner with an inertial")
            m2, c2, I2 = _inertial(o)
            new = (m2, _M @ c2, _M @ I2 @ _M)
        elif name in leaf_rot:  # symmetric in the parent's frame, written in its own
            R = leaf_rot[name]
            cp, Ip = R @ c, R @ I @ R.T
            new = (m, R.T @ (0.5 * (cp + _M @ cp)), R.T @ (0.5 * (Ip + _M @ Ip @ _M)) @ R)
        elif side_of(name, sides) is None:
            new = (m, 0.5 * (c + _M @ c), 0.5 * (I + _M @ I @ _M))
        else:
            new = (m, c, I)
        scale = max(np.abs(I).max(), 1e-12)
        if (
            abs(new[0] - m) > tol * max(m, 1.0)
            or np.abs(new[1] - c).max() > tol
            or np.abs(new[2] - I).max() > max(inertia_tol * scale, 1e-5)
        ):
            raise RobotError(
                f"symmetrize: link '{name}' differs from the mirror of its partner: mass "
                f"{m:.6g} vs {new[0]:.6g} kg, CoM by {np.abs(new[1] - c).max():.3g} m, inertia "
                f"by {np.abs(new[2] - I).max() / scale:.1%} of its largest entry (allowed: "
                f"{tol} m, {inertia_tol:.0%})"
            )
        dpos = max(dpos, float(np.abs(new[1] - c).max()))
        dmom = max(dmom, float(np.abs(new[2] - I).max()))
        _set_inertial(link, *new)
    for left_root, right_root in roots:
        ml, cl, Il = _composite(subtree(left_root), links, child_joint)
        mr, cr, Ir = _composite(subtree(right_root), links, child_joint)
        c, I = _M @ cl, _M @ Il @ _M
        scale = max(np.abs(Ir).max(), 1e-12)
        if (
            abs(ml - mr) > tol * max(mr, 1.0)
            or np.abs(c - cr).max() > tol
            or np.abs(I - Ir).max() > max(inertia_tol * scale, 1e-5)
        ):
            raise RobotError(
                f"symmetrize: the links from '{right_root}' differ from the mirror of their "
                f"partners: mass {mr:.6g} vs {ml:.6g} kg, CoM by {np.abs(c - cr).max():.3g} m"
            )
        for link in subtree(right_root)[1:]:
            if _inertial(links[link]) is not None:
                _set_inertial(links[link], 0.0, np.zeros(3), np.zeros((3, 3)))
        T = _in_body(right_root, child_joint)
        R = T[:3, :3]
        _set_inertial(links[right_root], ml, R.T @ (c - T[:3, 3]), R.T @ I @ R)
        dpos, dmom = max(dpos, float(np.abs(c - cr).max())), max(dmom, float(np.abs(I - Ir).max()))
    return dpos, dmom


def _composite(
    names: list[str], links: dict[str, ET.Element], child_joint: dict[str, ET.Element]
) -> tuple[float, np.ndarray, np.ndarray]:
    """(mass, CoM, inertia about the CoM) of links fixed to one moving body, in its frame."""
    parts = []
    for n in names:
        ine = _inertial(links[n])
        if ine is not None and ine[0] > 0:
            T = _in_body(n, child_joint)
            parts.append((ine[0], T[:3, :3] @ ine[1] + T[:3, 3], T[:3, :3] @ ine[2] @ T[:3, :3].T))
    m = sum(p[0] for p in parts)
    if m <= 0:
        return 0.0, np.zeros(3), np.zeros((3, 3))
    c = sum(p[0] * p[1] for p in parts) / m
    I = sum(p[2] + p[0] * (np.dot(p[1] - c, p[1] - c) * np.eye(3) - np.outer(p[1] - c, p[1] - c)) for p in parts)
    return m, c, I
