"""One command-line style for every entry point of the toolkit.

Every parser is a :class:`Parser`: errors are one line (``prog: error: ...``, exit 2), each
option's ``--help`` line shows its default (and argparse shows its choices), and
``--version`` prints the package version.  The shared concepts have one spelling:
:func:`add_out` (``-o/--out``) and :func:`add_jobs` (``-j/--jobs``, worker processes or
threads).
"""

from __future__ import annotations

import argparse
from importlib.metadata import PackageNotFoundError, version
from typing import Any

from gaitopt import __version__

__all__ = ["HelpFormatter", "Parser", "add_jobs", "add_out", "version_string"]


def version_string(prog: str | None = None) -> str:
    """``"<prog> <version>"`` of the installed package (the source tree's when not installed)."""
    try:
        v = version("gaitopt")
    except PackageNotFoundError:  # pragma: no cover - running from a bare source tree
        v = __version__
    return f"{prog} {v}" if prog else v


class HelpFormatter(argparse.RawDescriptionHelpFormatter):
    """Keeps descriptions as written; appends ``(default: X)`` to each option's help.

    Nothing is appended where the help already states its default, where the default is
    ``None`` (no value: the help says what happens) or ``False`` (a flag that is off).
    """

    def _get_help_string(self, action: argparse.Action) -> str:
        h = action.help or ""
        d = action.default
        if (
            d is argparse.SUPPRESS
            or d is None
            or d is False
            or "default" in h
            or not (action.option_strings or action.nargs in ("?", "*"))
        ):
            return h
        return h + " (default: %(default)s)"


class Parser(argparse.ArgumentParser):
    """``argparse.ArgumentParser`` with one-line errors, defaults in help and ``--version``."""

    def __init__(self, *args: Any, version: bool = True, **kwargs: Any) -> None:
        kwargs.setdefault("formatter_class", HelpFormatter)
        super().__init__(*args, **kwargs)
        if version:
            self.add_argument(
                "--version", action="version", version=version_string(self.prog), help="print the version and exit"
            )

    def error(self, message: str):  # argparse prints the usage too; keep it one line
        self.exit(2, f"{self.prog}: error: {message}\n")


def add_out(
    p: argparse.ArgumentParser, help: str, *, default: str | None = None, required: bool = False, **kwargs: Any
) -> argparse.Action:
    """``-o/--out``: where the command writes."""
    return p.add_argument("-o", "--out", default=default, required=required, help=help, **kwargs)


def add_jobs(
    p: argparse.ArgumentParser,
    help: str = "parallel workers (default: all cores)",
    *,
    default: int | None = None,
    **kwargs: Any,
) -> argparse.Action:
    """``-j/--jobs``: how many processes or threads a command runs at once."""
    return p.add_argument("-j", "--jobs", type=int, default=default, help=help, **kwargs)
