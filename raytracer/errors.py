"""Errors a user can cause, each reported as one line: `path:line: message`."""
from __future__ import annotations

import warnings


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


class SceneWarning(UserWarning):
    """A likely mistake in a scene that still renders (geometry that no gr.render reaches).
    Issued through Python's `warnings` at the scene's file and line, so the API's users can
    filter it (`warnings.simplefilter("ignore", SceneWarning)`); `rt` prints it as one line,
    `path:line: warning: message`, also with --quiet (like errors and the script's print)."""


def warn_scene(message: str, path: str, line: int) -> None:
    # No registry: shown once for every script run that has it, not once per process.
    warnings.warn_explicit(message, SceneWarning, path, line, registry=None)
