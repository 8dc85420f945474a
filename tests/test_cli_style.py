"""Every command speaks one command-line style (gaitopt.cliargs, docs/architecture.md).

For each entry point (the console scripts of pyproject.toml and the ``python -m`` modules
the docs name), the parser that ``main(["--help"])`` builds is captured and checked: it is a
:class:`gaitopt.cliargs.Parser` (one-line errors, defaults in help, ``--version``), every
option has a help text, output is ``-o/--out`` and parallelism ``-j/--jobs`` wherever the
concept exists, and a bad option is one line on stderr with exit status 2.
"""

from __future__ import annotations

import argparse
import importlib
from pathlib import Path

import pytest
import tomllib

from gaitopt.cliargs import Parser, version_string

REPO = Path(__file__).resolve().parents[1]
SCRIPTS = tomllib.loads((REPO / "pyproject.toml").read_text())["project"]["scripts"]
#: modules run as ``python -m`` that are not console scripts
MODULES = [
    "eval.rating",
    "eval.tradeoff",
    "eval.controllers.walkcheck",
    "gaitopt.gaits.synthetic",
    "gaitopt.kernels",
    "gaitopt.robot.modelgen",
    "gaitopt.robot.regenerate",
    "rl.policy_meta",
]
ENTRY = sorted({v.split(":")[0] for v in SCRIPTS.values()} | set(MODULES))
#: options that name the same idea as -o/--out or -j/--jobs under another spelling
FORBIDDEN = {
    "--output": "-o/--out",
    "--workers": "-j/--jobs",
    "--threads": "-j/--jobs",
    "--n-jobs": "-j/--jobs",
    "--procs": "-j/--jobs",
}


def _parsers(module: str, monkeypatch) -> list[argparse.ArgumentParser]:
    """The parser (and its sub-parsers) that ``module.main(["--help"])`` builds."""
    seen: list[argparse.ArgumentParser] = []
    original = argparse.ArgumentParser.parse_known_args

    def capture(self, args=None, namespace=None):
        seen.append(self)
        raise SystemExit(0)

    monkeypatch.setattr(argparse.ArgumentParser, "parse_known_args", capture)
    _run(importlib.import_module(module), ["--help"])
    monkeypatch.setattr(argparse.ArgumentParser, "parse_known_args", original)
    assert seen, f"{module}.main built no parser"
    out = [seen[0]]
    for a in seen[0]._actions:
        if isinstance(a, argparse._SubParsersAction):
            out += list(dict.fromkeys(a.choices.values()))
    return out


def _run(mod, argv: list[str]) -> int:
    """``mod.main(argv)``'s exit status, whether it returns it or raises SystemExit."""
    try:
        return mod.main(argv)
    except SystemExit as e:
        return 0 if e.code is None else e.code


def test_every_script_names_a_main():
    for name, target in SCRIPTS.items():
        module, _, func = target.partition(":")
        assert callable(getattr(importlib.import_module(module), func)), name


@pytest.mark.parametrize("module", ENTRY)
def test_one_style(module, monkeypatch):
    for p in _parsers(module, monkeypatch):
        assert isinstance(p, Parser), f"{p.prog}: not a gaitopt.cliargs.Parser"
        for a in p._actions:
            if isinstance(a, (argparse._HelpAction, argparse._SubParsersAction)) or a.help == argparse.SUPPRESS:
                continue
            assert a.help, f"{p.prog} {'/'.join(a.option_strings) or a.dest}: no help text"
            for flag in a.option_strings:
                assert flag not in FORBIDDEN, f"{p.prog}: {flag} is spelled {FORBIDDEN[flag]}"
            if "--out" in a.option_strings:
                assert "-o" in a.option_strings, f"{p.prog}: --out without -o"
            if "--jobs" in a.option_strings:
                assert "-j" in a.option_strings, f"{p.prog}: --jobs without -j"
        assert any("--version" in a.option_strings for a in p._actions), f"{p.prog}: no --version"


@pytest.mark.parametrize("module", ENTRY)
def test_version_and_bad_option(module, capsys):
    mod = importlib.import_module(module)
    assert _run(mod, ["--version"]) == 0
    assert capsys.readouterr().out.strip().endswith(version_string())
    rc = _run(mod, ["--no-such-option-anywhere"])
    err = capsys.readouterr().err
    assert rc == 2, err
    lines = err.strip().splitlines()
    # the bad option, or a missing required argument, in one line
    assert len(lines) == 1 and ": error: " in lines[0], err


def test_defaults_are_shown():
    p = Parser(prog="x")
    p.add_argument("--n", type=int, default=3, help="count")
    p.add_argument("--m", default=None, help="maybe")
    p.add_argument("--kind", default="a", choices=["a", "b"], help="which")
    text = p.format_help()
    assert "count (default: 3)" in text and "which (default: a)" in text
    assert "maybe (default" not in text and "{a,b}" in text
