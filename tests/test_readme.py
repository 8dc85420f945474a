"""The README's quick-start block stays true: two command lines (main job, tests), the
test line is what CI runs, the main job runs `gaitopt solve` on the bundled robot, and
every `gaitopt <subcommand>` the README mentions exists in the CLI."""

from __future__ import annotations

import argparse
import re
import shlex
from pathlib import Path

import pytest

from gaitopt.cli import CliError, build_parser
from gaitopt.robot import DEFAULT_ROBOT, PARAMS_FILE

ROOT = Path(__file__).resolve().parents[1]
README = (ROOT / "README.md").read_text(encoding="utf-8")
CI_RUN = ROOT / ".ci" / "run"

_FENCE = re.compile(r"^```[^\n]*\n(.*?)^```[ \t]*$", re.M | re.S)
_INLINE = re.compile(r"`([^`\n]+)`")
# `gaitopt` in command position: start of a line / code span or after a shell separator
_INVOCATION = re.compile(r"(?:^|&&|\|\||[;|(])\s*(gaitopt(?![\w.\-/])(?:[ \t]+[^\s&|;)]+)*)", re.M)


def _blocks() -> list[str]:
    return _FENCE.findall(README)


def _command_lines(block: str) -> list[str]:
    return [ln.strip() for ln in block.splitlines() if ln.strip() and not ln.lstrip().startswith("#")]


def _subcommands() -> dict[str, argparse.ArgumentParser]:
    parser = build_parser()
    (sub,) = [a for a in parser._actions if isinstance(a, argparse._SubParsersAction)]
    return dict(sub.choices)


def _invocations() -> list[list[str]]:
    """`gaitopt ...` command lines in the README's code (fenced blocks and inline spans),
    as argument lists without the program name."""
    code = _blocks() + _INLINE.findall(_FENCE.sub("", README))
    found = []
    for text in code:
        for m in _INVOCATION.finditer(text):
            argv = shlex.split(m.group(1))[1:]
            found.append([a for a in argv if not (a.startswith("[") and a.endswith("]"))])
    return found


def test_first_block_has_exactly_two_command_lines():
    blocks = _blocks()
    assert blocks, "README has no fenced code block"
    lines = _command_lines(blocks[0])
    assert len(lines) == 2, lines


def test_test_line_is_verbatim_in_ci_run():
    test_line = _command_lines(_blocks()[0])[1]
    assert "pytest" in test_line and "ctest" in test_line
    ci_lines = [ln.rstrip() for ln in CI_RUN.read_text(encoding="utf-8").splitlines()]
    assert test_line in ci_lines, f".ci/run does not run the README's test line:\n{test_line}"


def test_main_line_ends_with_gaitopt_solve_on_bundled_robot():
    """The main job is `gaitopt solve` on the bundled robot (no --robot elsewhere)."""
    main_line = _command_lines(_blocks()[0])[0]
    last = shlex.split(main_line.split("&&")[-1])
    assert last[:2] == ["gaitopt", "solve"], main_line
    args = build_parser().parse_args(last[1:])
    assert args.robot is None  # the bundled robot
    assert (ROOT / "robots" / DEFAULT_ROBOT / PARAMS_FILE).is_file()


def test_readme_mentions_real_subcommands():
    invocations = _invocations()
    assert ["model", "robots/humanoid23"] in invocations  # the parser found the examples
    known = _subcommands()
    for argv in invocations:
        assert argv and argv[0] in known, f"README mentions `gaitopt {' '.join(argv)}`; subcommands are {sorted(known)}"
        try:
            build_parser().parse_args(argv)
        except CliError as e:  # pragma: no cover - message for the failure report
            pytest.fail(f"README's `gaitopt {' '.join(argv)}` does not parse: {e}")
