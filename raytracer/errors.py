"""Errors a user can cause, each reported as one line: `path:line: message`."""
from __future__ import annotations


class RtError(Exception):
    """A user-facing error: bad input, never a bug. The CLI prints `str(err)` and exits 2."""

    def __init__(self, message: str, path: str | None = None, line: int | None = None):
        super().__init__(message)
        self.message = message
        self.path = path
        self.line = line

    def __str__(self) -> str:
        if self.path is None:
            return self.message
        if self.line is None or self.line <= 0:
            return f"{self.path}: {self.message}"
        return f"{self.path}:{self.line}: {self.message}"


class SceneError(RtError):
    """An error in a scene script, located at the line of the call that caused it."""
