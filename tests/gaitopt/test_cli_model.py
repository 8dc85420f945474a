"""`gaitopt model [ROBOT_DIR]`: the printed summary of the bundled robot matches
load_robot / the URDF, and bad input gives one line ``gaitopt model: error: ...`` with exit 2.

Error cases use ``capfd`` (file-descriptor level) so that anything the C++ libraries
write straight to fd 2 (urdfdom prints parse errors there) counts as stderr output too.
"""

from __future__ import annotations

import os
import re
import shutil
import subprocess
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest

from gaitopt.cli import EXIT_USAGE, main
from gaitopt.robot import default_robot_dir, expand_params, load_robot, read_params

ROOT = Path(__file__).resolve().parents[2]
BUNDLED = ROOT / "robots" / "humanoid23"
URDF_NAME = "humanoid23.urdf"

_NUM = r"(-?\d+\.\d+)"
_JOINT_ROW = re.compile(r"^\s*(\d+)\s+([A-Za-z_]\w*)" + rf"\s+{_NUM}" * 6 + r"\s*$")
_BODY_ROW = re.compile(rf"^([A-Za-z_]\w*)\s+{_NUM}\s*$")


def _parse(text: str) -> dict:
    """Header values, the joint table and the body table of `gaitopt model` output."""
    lines = text.splitlines()
    head = {ln.split(None, 1)[0]: ln for ln in lines[:5]}
    out = {
        "nq_nv_nu": tuple(
            int(x) for x in re.search(r"nq = (\d+), nv = (\d+) .* (\d+) actuated joints", head["dofs"]).groups()
        ),
        "mass": float(re.fullmatch(r"mass\s+(\d+\.\d{3}) kg", head["mass"]).group(1)),
        "height": float(re.match(r"height\s+(\d+\.\d+) m", head["height"]).group(1)),
        "com": [float(x) for x in re.findall(r"(\d+\.\d+) m", head["CoM"])],
        "com_ratio": float(re.search(r"\((\d\.\d+) of height\)", head["CoM"]).group(1)),
    }
    rows = [m.groups() for m in map(_JOINT_ROW.match, lines) if m]
    assert [int(r[0]) for r in rows] == list(range(len(rows)))
    out["joints"] = [r[1] for r in rows]
    cols = np.array([[float(x) for x in r[2:]] for r in rows]).T
    for key, col in zip(("lower", "upper", "vel", "torque", "armature", "stand"), cols):
        out[key] = col
    i_body = next(i for i, ln in enumerate(lines) if ln.split()[:1] == ["body"])
    bodies = [_BODY_ROW.match(ln).groups() for ln in lines[i_body + 1 :] if ln.strip()]
    out["bodies"] = {name: float(m) for name, m in bodies}
    return out


def _urdf_joints(urdf: Path) -> list[ET.Element]:
    """Actuated (revolute) joints of a URDF, in document order."""
    return [j for j in ET.parse(urdf).getroot().findall("joint") if j.get("type") == "revolute"]


def _run(capfd, *argv: str) -> tuple[int, str, str]:
    rc = main(list(argv))
    cap = capfd.readouterr()
    return rc, cap.out, cap.err


@pytest.fixture(scope="module")
def spec():
    return load_robot(BUNDLED)


# --------------------------------------------------------------------------- (a) bundled


def test_bundled_robot_summary(spec, capfd):
    rc, out, err = _run(capfd, "model", str(BUNDLED))
    assert rc == 0 and err == ""
    s = _parse(out)
    desc = expand_params(read_params(BUNDLED))

    assert len(s["joints"]) == 23
    assert s["nq_nv_nu"] == (29, 29, 23)
    assert out.splitlines()[2] == "mass       65.000 kg"
    assert s["mass"] == pytest.approx(spec.total_mass, abs=5e-4) and spec.total_mass == 65.0
    assert s["height"] == pytest.approx(1.62, abs=5e-5)
    assert s["height"] == pytest.approx(desc.target_height, abs=5e-5)
    zero_com, stand_com = s["com"]
    assert 0.4 * s["height"] < stand_com < zero_com < 0.7 * s["height"]
    assert s["com_ratio"] == pytest.approx(zero_com / s["height"], abs=1e-3)

    # joints: canonical order everywhere, torque limits == spec.torque_limit exactly
    assert tuple(s["joints"]) == spec.joint_names
    assert s["joints"] == list(read_params(BUNDLED)["joint_order"])
    np.testing.assert_array_equal(s["torque"], spec.torque_limit)
    np.testing.assert_allclose(s["lower"], spec.q_min, atol=5e-4)
    np.testing.assert_allclose(s["upper"], spec.q_max, atol=5e-4)
    np.testing.assert_allclose(s["vel"], spec.v_max, atol=0.05)
    np.testing.assert_allclose(s["armature"], spec.armature, atol=5e-5)
    np.testing.assert_allclose(s["stand"], spec.standing_q, atol=5e-4)

    # ... and equal the URDF that the C++ core read
    joints = _urdf_joints(spec.urdf_path)
    assert [j.get("name") for j in joints] == s["joints"]
    lim = {
        k: np.array([float(j.find("limit").get(k)) for j in joints]) for k in ("lower", "upper", "velocity", "effort")
    }
    np.testing.assert_array_equal(s["torque"], lim["effort"])
    np.testing.assert_allclose(s["lower"], lim["lower"], atol=5e-4)
    np.testing.assert_allclose(s["upper"], lim["upper"], atol=5e-4)
    np.testing.assert_allclose(s["vel"], lim["velocity"], atol=0.05)

    # body masses add up to the printed total and to the URDF's link masses
    urdf_mass = sum(float(m.get("value")) for m in ET.parse(spec.urdf_path).getroot().iter("mass"))
    assert urdf_mass == pytest.approx(65.0, abs=1e-9)
    assert sum(s["bodies"].values()) == pytest.approx(s["mass"], abs=5e-4 * len(s["bodies"]))
    assert all(m > 0 for m in s["bodies"].values())


def test_default_and_relative_path_give_the_same_summary(capfd, monkeypatch, tmp_path):
    rc, explicit, _ = _run(capfd, "model", str(BUNDLED))
    assert rc == 0
    monkeypatch.delenv("GAITOPT_ROBOTS", raising=False)
    assert default_robot_dir() == BUNDLED.resolve()
    monkeypatch.chdir(tmp_path)  # the README's relative path works from any directory
    for argv in (["model"], ["model", "robots/humanoid23"]):
        rc, out, err = _run(capfd, *argv)
        assert (rc, out, err) == (0, explicit, ""), argv


# --------------------------------------------------------------------------- (b) bad input


def _copy_robot(tmp_path: Path) -> Path:
    d = tmp_path / "humanoid23"
    shutil.copytree(BUNDLED, d)
    return d


def _edit_urdf(d: Path, edit) -> None:
    tree = ET.parse(d / URDF_NAME)
    edit(tree.getroot())
    tree.write(d / URDF_NAME)


def _truncate(d):
    data = (d / URDF_NAME).read_bytes()
    (d / URDF_NAME).write_bytes(data[: len(data) // 3])


def _garbage(d):
    (d / URDF_NAME).write_text("this is <not a URDF\n")


def _empty(d):
    (d / URDF_NAME).write_text("")


def _dangling_parent(d):  # well-formed XML, but not a valid URDF model
    def edit(r):
        j = next(j for j in r.findall("joint") if j.get("name") == "right_elbow_pitch")
        j.find("parent").set("link", "no_such_link")

    _edit_urdf(d, edit)


def _rename_joint(d):
    def edit(r):
        next(j for j in r.findall("joint") if j.get("name") == "left_knee_pitch").set("name", "left_knee")

    _edit_urdf(d, edit)


def _delete_joint(d):  # the leaf joint and the subtree it carries
    def edit(r):
        for el in list(r):
            if el.get("name") in ("right_elbow_pitch", "right_forearm", "right_hand_joint", "right_hand"):
                r.remove(el)

    _edit_urdf(d, edit)


def _fix_joint(d):  # no longer actuated
    def edit(r):
        next(j for j in r.findall("joint") if j.get("name") == "torso_pitch").set("type", "fixed")

    _edit_urdf(d, edit)


@pytest.mark.parametrize(
    "corrupt, needle",
    [
        (_truncate, "malformed URDF"),
        (_garbage, "malformed URDF"),
        (_empty, "malformed URDF"),
        (_dangling_parent, "no_such_link"),
        (_rename_joint, "missing: left_knee_pitch"),
        (_delete_joint, "missing: right_elbow_pitch"),
        (_fix_joint, "missing: torso_pitch"),
    ],
    ids=lambda v: getattr(v, "__name__", "").lstrip("_") or None,
)
def test_bad_robot_dir(tmp_path, capfd, corrupt, needle):
    d = _copy_robot(tmp_path)
    corrupt(d)
    rc, out, err = _run(capfd, "model", str(d))
    assert rc == EXIT_USAGE and out == ""
    assert err.endswith("\n") and err.count("\n") == 1, err
    assert err.startswith("gaitopt model: error: ") and needle in err, err


@pytest.mark.parametrize(
    "argv, needle",
    [
        (["model", "{tmp}/no_such_robot"], "robot directory not found"),
        (["model", "--bogus"], "unrecognized arguments: --bogus"),
        (["--bogus"], "gaitopt: error:"),
        (["frobnicate"], "invalid choice"),
        (["model", "a", "b"], "unrecognized arguments: b"),
        ([], "required"),
    ],
    ids=["missing-path", "unknown-option", "unknown-global-option", "unknown-command", "extra-arg", "no-command"],
)
def test_bad_arguments(tmp_path, capfd, argv, needle):
    rc, out, err = _run(capfd, *[a.format(tmp=tmp_path) for a in argv])
    assert rc == EXIT_USAGE and out == ""
    prefix = "gaitopt model: error: " if argv[:1] == ["model"] else "gaitopt: error: "
    assert err.count("\n") == 1 and err.startswith(prefix) and needle in err, err


def test_subprocess_malformed_urdf_one_line_exit_2(tmp_path):
    d = _copy_robot(tmp_path)
    _truncate(d)
    env = dict(
        os.environ,
        PYTHONPATH=os.pathsep.join([str(ROOT / "python")] + [p for p in [os.environ.get("PYTHONPATH")] if p]),
    )
    r = subprocess.run(
        [sys.executable, "-m", "gaitopt.cli", "model", str(d)], capture_output=True, text=True, env=env, timeout=60
    )
    assert r.returncode == EXIT_USAGE
    assert r.stdout == ""
    assert "Traceback" not in r.stderr
    assert len(r.stderr.splitlines()) == 1, r.stderr
    assert r.stderr.startswith("gaitopt model: error: ") and "malformed URDF" in r.stderr
