"""One CLI style: -o/--out (old --output accepted), --robot everywhere, `gaitopt verify` a real sub-command."""

from __future__ import annotations

import re

import pytest

from gaitopt.cli import build_parser, main
from gaitopt.gaits import synthetic
from gaitopt.robot import modelgen


@pytest.mark.parametrize("cmd, default", [("solve", "gait.h5"), ("library", "library.h5")])
def test_out_flag_and_its_old_spelling(cmd, default):
    p = build_parser()
    assert p.parse_args([cmd]).out == default
    for flag in ("-o", "--out", "--output"):
        assert p.parse_args([cmd, flag, "x.h5"]).out == "x.h5"
    assert not re.search(r"--output(?![-\w])", p._subparsers._group_actions[0].choices[cmd].format_help())


def test_robot_flag_everywhere():
    p = build_parser()
    for argv in (["model"], ["solve"], ["library"], ["verify", "g.h5"], ["inspect", "l.h5"]):
        assert p.parse_args(argv + ["--robot", "robots/rabbit"]).robot == "robots/rabbit", argv
    assert p.parse_args(["model", "robots/rabbit"]).robot_dir == "robots/rabbit"  # the old positional


def test_model_robot_given_twice(capfd):
    assert main(["model", "robots/rabbit", "--robot", "robots/humanoid23"]) == 2
    assert capfd.readouterr().err.startswith("gaitopt model: error: two robots given")


def test_verify_is_a_subcommand(capfd):
    args = build_parser().parse_args(["verify", "g.h5", "--dyn-rtol", "0.1", "--command", "1e-3"])
    assert args.command == "verify" and args.gait == "g.h5" and args.tol_dyn_rtol == 0.1
    assert args.tol_command == 1e-3  # the tolerance "command" does not clash with the sub-command
    assert main(["verify", "g.h5", "--bogus"]) == 2
    assert capfd.readouterr().err.startswith("gaitopt verify: error: unrecognized arguments: --bogus")


def test_module_entry_points(tmp_path, capfd):
    assert modelgen.main(["--robot", "robots/rabbit", "--check"]) == 0
    assert modelgen.main(["robots/rabbit", "-o", str(tmp_path)]) == 0
    assert sorted(p.name for p in tmp_path.iterdir()) == ["rabbit.urdf", "rabbit.xml"]
    assert synthetic.main(["-o", str(tmp_path / "s.h5"), "--robot", "robots/rabbit", "--samples", "8"]) == 0
    assert synthetic.main(["x.h5", "--robot", str(tmp_path / "none")]) == 2
    err = capfd.readouterr().err
    assert err.startswith("python -m gaitopt.gaits.synthetic: error:") and err.count("\n") == 1
