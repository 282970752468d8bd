"""Errors a user can cause, each reported as one line: `path:line: message`."""
from __future__ import annotations

import re
import warnings

# Control characters a scene's text may carry into a message (a name with a carriage
# return or an ANSI escape would rewrite the terminal's line): shown as escapes instead.
_CONTROL = re.compile(r"[\x00-\x1f\x7f-\x9f]")
_NAMED = {"\r": "\\r", "\n": "\\n", "\t": "\\t"}


def printable(text: str, keep: str = "") -> str:
    """text with its control characters escaped (\\r, \\x1b), for one line on a terminal;
    those in `keep` (a script's print keeps its tabs and newlines) pass through."""

    def escape(m: re.Match) -> str:
        c = m.group()
        return c if c in keep else _NAMED.get(c, f"\\x{ord(c):02x}")

    return _CONTROL.sub(escape, text)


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
