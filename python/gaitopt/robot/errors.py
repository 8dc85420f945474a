"""The robot layer's one error type."""

from __future__ import annotations

__all__ = ["RobotError"]


class RobotError(Exception):
    """Raised for a missing or malformed robot directory / params file.

    The message is always a single line.
    """

    def __init__(self, message: str):
        super().__init__(" ".join(str(message).split()))
