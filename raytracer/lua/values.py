"""Checking and converting the Lua values scene scripts pass to gr functions. Every
failure is a SceneError in the classic wording ("3-tuple expected") plus what was given."""
from __future__ import annotations

import difflib
import math
import re

import lupa.lua54 as lupa

from raytracer.errors import SceneError
from raytracer.scene.nodes import Where


def is_table(v) -> bool:
    return lupa.lua_type(v) == "table"


def describe(v) -> str:
    """A short description of a Lua value for an error message."""
    if v is None:
        return "nil"
    if isinstance(v, bool):
        return "the boolean " + ("true" if v else "false")
    if isinstance(v, (int, float)):
        return f"the number {v:g}" if isinstance(v, float) else f"the number {v}"
    if isinstance(v, str):
        return f"the string '{v}'" if len(v) <= 40 else f"a string of {len(v)} characters"
    if is_table(v):
        n = len(list(v.keys()))
        return "an empty table" if n == 0 else f"a table of {n} value{'s' if n != 1 else ''}"
    return f"a {lupa.lua_type(v) or type(v).__name__}"


_ARGUMENT = re.compile(r"^argument (\d+)(?: \([^()]*\))?$")   # a whole argument, not a field of one


class NilArgument(SceneError):
    """A gr call got nil for one of its arguments. The bridge (lua/hints.py) adds what the
    scene's source says about it before the error leaves."""

    def __init__(self, message: str, path: str, line: int, *, where: Where, fn: str, position: int,
                 expect: tuple[str, ...], dot_hint: str | None):
        super().__init__(message, path, line)
        self.where, self.fn, self.position, self.expect, self.dot_hint = where, fn, position, expect, dot_hint


def did_you_mean(name: str, candidates) -> str:
    close = difflib.get_close_matches(name, list(candidates), n=1, cutoff=0.6)
    return f" (did you mean '{close[0]}'?)" if close else ""


class Args:
    """Argument checks for one gr call: `Args(where, 'gr.nh_sphere')`."""

    def __init__(self, where: Where, fn: str):
        self.where = where
        self.fn = fn

    def fail(self, message: str) -> SceneError:
        if self.where.via_tail_call:
            message += f" (the {self.fn} call is a tail call, `return {self.fn}(...)`, in a function called here)"
        return SceneError(f"{self.fn}: {message}", self.where.path, self.where.line)

    def nil(self, what: str, expected: str, expect: tuple[str, ...], dot_hint: str | None = None) -> SceneError:
        """The error for nil given as `what`: "WHAT: EXPECTED expected, got nil". `expect`: the
        kinds of value that fit (node, material, light, texture, string, number, table), for
        suggesting a name; dot_hint: what to say when the source shows a dot for the colon."""
        err = self.fail(f"{what}: {expected} expected, got nil")
        m = _ARGUMENT.match(what)
        if m is None:
            return err
        return NilArgument(err.message, err.path, err.line, where=self.where, fn=self.fn, position=int(m.group(1)),
                           expect=expect, dot_hint=dot_hint)

    def number(self, v, what: str) -> float:
        if v is None:
            raise self.nil(what, "number", ("number",))
        if isinstance(v, bool) or not isinstance(v, (int, float)):
            raise self.fail(f"{what}: number expected, got {describe(v)}")
        if not math.isfinite(v):
            raise self.fail(f"{what}: finite number expected, got {v}")
        return float(v)

    def integer(self, v, what: str, minimum: int | None = None) -> int:
        x = self.number(v, what)
        if x != int(x):
            raise self.fail(f"{what}: whole number expected, got {x:g}")
        if minimum is not None and x < minimum:
            raise self.fail(f"{what}: number >= {minimum} expected, got {int(x)}")
        return int(x)

    def string(self, v, what: str) -> str:
        if v is None:
            raise self.nil(what, "string", ("string",))
        if not isinstance(v, str):
            raise self.fail(f"{what}: string expected, got {describe(v)}")
        return v

    def tuple(self, v, n: int, what: str) -> tuple[float, ...]:
        """A Lua list of exactly n finite numbers ({1, 2, 3}, trailing comma allowed)."""
        if v is None:
            raise self.nil(what, f"{n}-tuple", ("table",))
        if not is_table(v):
            raise self.fail(f"{what}: {n}-tuple expected, got {describe(v)}")
        keys = list(v.keys())
        if sorted(k for k in keys if isinstance(k, int) and not isinstance(k, bool)) != list(range(1, n + 1)) \
                or len(keys) != n:
            raise self.fail(f"{what}: {n}-tuple expected, got {describe(v)}")
        return tuple(self.number(v[i], f"{what}[{i}]") for i in range(1, n + 1))

    def rgb_or_number(self, v, what: str) -> tuple[float, float, float]:
        """A colour: {r, g, b}, or one number for grey."""
        if v is None:
            raise self.nil(what, "number", ("table", "number"))
        if is_table(v):
            return self.tuple(v, 3, what)
        x = self.number(v, what)
        return (x, x, x)

    def fields(self, v, known: dict, what: str) -> dict:
        """A table with string keys, each among `known`; returns {key: raw value}."""
        if v is None:
            raise self.nil(what, "table", ("table",))
        if not is_table(v):
            raise self.fail(f"{what}: table expected, got {describe(v)}")
        out = {}
        for k in v.keys():
            if not isinstance(k, str):
                raise self.fail(f"{what}: named fields expected ({', '.join(known)}), got a positional value")
            if k not in known:
                raise self.fail(f"{what}: unknown field '{k}'{did_you_mean(k, known)}; "
                                f"known fields: {', '.join(known)}")
            out[k] = v[k]
        return out
