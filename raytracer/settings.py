"""The render settings as the core defines them (`_core.render_settings`,
ext/integrators/settings.h): for each, its name, value type (`_core.SettingType`), default
under each integrator, bounds, choices (a `_core` enum's member names), flag and one-line
doc. The driver's defaults (driver.py), the checks of gr.render's options table
(lua/render_options.py) and the text parsers of the `rt` flags and manifest fields
(options.py) all read them here, so none keeps its own copy.

Light to import (the core only, which `import raytracer` has loaded): `rt info` and
`rt diff` import options.py, which imports this."""
from __future__ import annotations

from raytracer import _core

SETTINGS: dict[str, _core.RenderSetting] = _core.render_settings   # gr.render's options, in the docs' order
LENS: dict[str, _core.RenderSetting] = SETTINGS["lens"].fields      # the lens table's fields
Type = _core.SettingType


def default(name: str, integrator: str = "whitted"):
    """The default of setting `name` under `integrator`, as a script would give it (a
    filter's name, a tone curve's name); None: the scene's own (a lens field)."""
    return SETTINGS[name].defaults[integrator]


def within(s: _core.RenderSetting, x: float) -> bool:
    if s.minimum is not None and (x < s.minimum or (s.minimum_exclusive and x == s.minimum)):
        return False
    return s.maximum is None or x <= s.maximum


def bounds(s: _core.RenderSetting) -> str:
    """The bounds in words: '>= 0', '> 0', 'above 0 and at most 360'."""
    low, high = s.minimum, s.maximum
    if low is not None and high is not None:
        return f"{'above' if s.minimum_exclusive else 'from'} {low:g} {'and at most' if s.minimum_exclusive else 'to'} {high:g}"
    if low is not None:
        return f"{'>' if s.minimum_exclusive else '>='} {low:g}"
    return f"<= {high:g}" if high is not None else ""


def flags() -> dict[str, _core.RenderSetting]:
    """Flag name (an `rt` flag's and a manifest field's, `max_depth` for --max-depth) -> the
    setting it sets: each setting with a flag, and each lens field (`lens` sets its type)."""
    out = {}
    for s in SETTINGS.values():
        for t in [s, *s.fields.values()]:
            if t.flag:
                out[t.flag] = t
    return out
