"""The text forms of render settings, parsed and checked once for every place that reads
them: the `rt` flags (cli.py), `raytracer.render(size='WxH')` (api.py) and the fields of an
`rt batch` manifest (batch/manifest.py, batch/command.py). Each parser takes the text and
returns the value, or raises argparse.ArgumentTypeError with a one-line reason (argparse
prints it after the flag's name; the others put it after a file name and line).

The render settings' parsers follow the core's schema (raytracer/settings.py): a setting's
value type, bounds and choices pick its parser. This module is imported by `rt` before it
knows what to do, so it loads nothing heavy: `rt info` and `rt diff` do not need the Lua
runtime or the render stack (the core, which the schema comes from, `import raytracer` has
loaded already)."""
from __future__ import annotations

import argparse
import math
import re
from pathlib import Path

from raytracer import settings
from raytracer.sampling.filters import parse_filter


def size(text: str) -> tuple[int, int]:
    """'WxH' -> (width, height), both at least 1."""
    m = re.fullmatch(r"\s*(\d+)\s*[xX]\s*(\d+)\s*", text)
    if not m or int(m.group(1)) < 1 or int(m.group(2)) < 1:
        raise argparse.ArgumentTypeError(f"expected WIDTHxHEIGHT with both at least 1, like 512x384, got '{text}'")
    return int(m.group(1)), int(m.group(2))


def whole(low: int = 0, high: int | None = None):
    """A parser of whole numbers >= low (written without a sign), and <= high if given."""
    def check(text: str) -> int:
        if not re.fullmatch(r"\d+", text.strip()) or int(text) < low:
            raise argparse.ArgumentTypeError(f"expected a whole number >= {low}, got '{text}'")
        if high is not None and int(text) > high:
            raise argparse.ArgumentTypeError(f"expected a whole number from {low} to {high}, got '{text}'")
        return int(text)
    return check


positive = whole(1)
natural = whole(0)
MAX_THREADS = 4096   # --threads: more than any machine has (each is a thread of the process)
threads = whole(0, MAX_THREADS)


def background(text: str):
    """'R,G,B', 'R,G,B:R,G,B' (top:bottom) -> (top, bottom); an image path stays a path."""
    if text.lower().endswith((".exr", ".png", ".jpg", ".jpeg")):
        return text   # an environment image
    parts = text.split(":")
    try:
        colours = [tuple(float(x) for x in part.split(",")) for part in parts]
    except ValueError:
        colours = []
    if len(colours) not in (1, 2) or any(len(c) != 3 or not all(math.isfinite(x) for x in c) for c in colours):
        raise argparse.ArgumentTypeError(f"expected R,G,B, R,G,B:R,G,B (top:bottom) of finite numbers or an "
                                         f"image path (.exr, .png, .jpg), got '{text}'")
    return (colours[0], colours[-1])


def number(text: str) -> float:
    """A finite number."""
    try:
        x = float(text)
    except ValueError:
        x = float("nan")
    if x != x or x in (float("inf"), float("-inf")):
        raise argparse.ArgumentTypeError(f"expected a number, got '{text}'")
    return x


def at_least(low: float, strict: bool):
    """A parser of numbers >= low (> low when strict)."""
    def check(text: str) -> float:
        x = number(text)
        if x < low or (strict and x == low):
            raise argparse.ArgumentTypeError(f"expected a number {'>' if strict else '>='} {low:g}, got '{text}'")
        return x
    return check


def bounded(s):
    """A parser of numbers within setting s's bounds. Its message says 'a number' (a flag's
    text is one) unless the range is closed on both sides, which is told in the setting's
    unit ('degrees above 0 and at most 360')."""
    noun = s.noun if s.minimum is not None and s.maximum is not None else "a number"

    def check(text: str) -> float:
        x = number(text)
        if not settings.within(s, x):
            raise argparse.ArgumentTypeError(f"expected {noun} {settings.bounds(s)}, got '{text}'")
        return x
    return check


def filter_spec(text: str):
    """'NAME[:RADIUS]' -> sampling.filters.FilterSpec."""
    try:
        return parse_filter(text)
    except ValueError as e:
        raise argparse.ArgumentTypeError(str(e)) from None


def choice(choices):
    """A parser that accepts one of `choices`."""
    def check(text: str) -> str:
        if text not in choices:
            # Deferred: lua.values loads the Lua package (lupa, numpy); only a wrong name needs it.
            from raytracer.lua.values import did_you_mean
            raise argparse.ArgumentTypeError(f"expected one of {', '.join(choices)}, got '{text}'"
                                             f"{did_you_mean(text, choices)}")
        return text
    return check


def shutter(text: str) -> tuple[float, float]:
    parts = text.split(",")
    try:
        t = tuple(float(x) for x in parts)
    except ValueError:
        t = ()
    if len(t) != 2 or t[1] < t[0]:
        raise argparse.ArgumentTypeError(f"expected OPEN,CLOSE with CLOSE >= OPEN, like 0,1, got '{text}'")
    return t


BOOLEANS = {"true": True, "yes": True, "on": True, "1": True, "false": False, "no": False, "off": False, "0": False}


def boolean(text: str) -> bool:
    """'true' or 'false' (also yes/no, on/off, 1/0; any case)."""
    x = BOOLEANS.get(text.strip().lower())
    if x is None:
        raise argparse.ArgumentTypeError(f"expected true or false, got '{text}'")
    return x


def setting_parser(s):
    """The parser of the text of render setting s (a _core.RenderSetting)."""
    T = settings.Type
    if s.type == T.integer:
        return whole(int(s.minimum or 0), None if s.maximum is None else int(s.maximum))
    if s.type == T.number:
        return number if s.minimum is None and s.maximum is None else bounded(s)
    if s.type == T.choice:
        return choice(s.choices)
    return {T.background: background, T.filter: filter_spec, T.interval: shutter, T.boolean: boolean}[s.type]


def render_option_types() -> dict:
    """The render settings a flag (`--sampler`) or a manifest field (`sampler = ...`) sets,
    by flag name (the lens fields' own: `lens` is its type, `aperture`, ...) -> the parser
    of its text, in the schema's order."""
    return {flag: setting_parser(s) for flag, s in settings.flags().items()}


def output_names(override: str | None, script_names: list[str]) -> list[str]:
    """The file each gr.render call writes, given -o (or a manifest's output)."""
    if override is None:
        return script_names
    if len(script_names) == 1:
        return [override.replace("%d", "1") if "%d" in override else override]
    if "%d" in override:
        return [override.replace("%d", str(i)) for i in range(1, len(script_names) + 1)]
    p = Path(override)
    return [str(p.with_name(f"{p.stem}-{i}{p.suffix}")) for i in range(1, len(script_names) + 1)]
