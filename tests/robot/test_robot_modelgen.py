"""The committed URDF/MJCF are exactly what the generator produces."""

from __future__ import annotations

import shutil

from gaitopt.robot import default_robot_dir, modelgen


def test_fresh_generation_matches_committed(tmp_path):
    src = default_robot_dir()
    paths = modelgen.write_files(src, out_dir=tmp_path)
    assert {p.name for p in paths} == {"humanoid23.urdf", "humanoid23.xml"}
    for p in paths:
        assert p.read_bytes() == (src / p.name).read_bytes(), f"{p.name} is stale: regenerate"
    # atomic write leaves no temporary files behind
    assert sorted(x.name for x in tmp_path.iterdir()) == sorted(p.name for p in paths)


def test_generation_is_deterministic():
    src = default_robot_dir()
    assert modelgen.generate(src) == modelgen.generate(src)


def test_check_cli(tmp_path, capsys):
    src = default_robot_dir()
    work = tmp_path / "humanoid23"
    shutil.copytree(src, work)
    assert modelgen.main([str(work), "--check"]) == 0
    urdf = work / "humanoid23.urdf"
    original = urdf.read_bytes()
    edited = original.replace(b"<mass value=", b'<mass value="1" old=', 1)
    assert edited != original
    urdf.write_bytes(edited)
    assert modelgen.main([str(work), "--check"]) == 1
    assert "humanoid23.urdf" in capsys.readouterr().err
    assert modelgen.main([str(work)]) == 0
    assert modelgen.main([str(work), "--check"]) == 0
    assert urdf.read_bytes() == (src / "humanoid23.urdf").read_bytes()
