"""The 11th argument of gr.render, the render-options table (gr-api.md section 3), checked
field by field into plain Python values for raytracer/driver.py. The fields, their types,
bounds and choices are the core's schema (raytracer/settings.py, ext/integrators/settings.h);
every field has a CLI flag of the same name (raytracer/cli.py) that overrides it."""
from __future__ import annotations

from raytracer import settings
from raytracer.lua.values import Args, describe, did_you_mean, is_table
from raytracer.sampling.filters import parse_filter

Type = settings.Type


def choice(a: Args, v, choices, what: str) -> str:
    s = a.string(v, what)
    if s not in choices:
        names = ", ".join(f"'{c}'" for c in choices)
        raise a.fail(f"{what}: one of {names} expected, got '{s}'{did_you_mean(s, choices)}")
    return s


def number(a: Args, s, v, what: str) -> float:
    """A number within setting s's bounds."""
    x = a.number(v, what)
    if not settings.within(s, x):
        raise a.fail(f"{what}: {s.noun} {settings.bounds(s)} expected, got {x:g}")
    return x


def background(a: Args, bg, what: str = "options.background"):
    """(top RGB, bottom RGB) for a colour or gradient; a str path for an environment image."""
    if isinstance(bg, str):
        if not bg.lower().endswith((".exr", ".png", ".jpg", ".jpeg")):
            raise a.fail(f"{what}: an environment image path ending in .exr, .png, .jpg or .jpeg expected, "
                         f"got '{bg}'")
        return bg
    if is_table(bg) and any(isinstance(k, str) for k in bg.keys()):
        g = a.fields(bg, {"top": 0, "bottom": 0}, what)
        return (a.tuple(g.get("top"), 3, f"{what}.top"), a.tuple(g.get("bottom"), 3, f"{what}.bottom"))
    c = a.rgb_or_number(bg, what)
    return (c, c)


def table(a: Args, s, v, what: str) -> dict:
    """A table setting (the lens): each field given, checked as its own setting."""
    f = a.fields(v, s.fields, what)
    return {name: value(a, s.fields[name], f[name], f"{what}.{name}") for name in s.fields if name in f}


def shutter(a: Args, v, what: str = "options.shutter") -> tuple[float, float]:
    t0, t1 = a.tuple(v, 2, what)
    if t1 < t0:
        raise a.fail(f"{what}: {{open, close}} with close >= open expected, got {{{t0:g}, {t1:g}}}")
    return (t0, t1)


def value(a: Args, s, v, what: str, medium=None):
    """The Lua value v of render setting s, checked by its type. medium(v, what): the
    gr.medium object a Lua value is (lua/media.py), or a SceneError."""
    if s.type == Type.integer:
        x = a.integer(v, what, s.minimum)
        if s.maximum is not None and x > s.maximum:
            raise a.fail(f"{what}: at most {int(s.maximum)} expected, got {x}")
        return x
    if s.type == Type.number:
        return number(a, s, v, what)
    if s.type == Type.choice:
        return choice(a, v, s.choices, what)
    if s.type == Type.filter:
        try:
            return parse_filter(a.string(v, what))
        except ValueError as e:
            raise a.fail(f"{what}: {e}") from None
    if s.type == Type.background:
        return background(a, v, what)
    if s.type == Type.table:
        return table(a, s, v, what)
    if s.type == Type.interval:
        return shutter(a, v, what)
    if s.type == Type.boolean:
        if not isinstance(v, bool):
            raise a.fail(f"{what}: true or false expected, got {describe(v)}")
        return v
    if s.type == Type.colour:
        return a.rgb_or_number(v, what)
    if s.type == Type.medium and medium is not None:
        return medium(a, v, what)
    raise TypeError(f"no check for a setting of type {s.type!r}")   # a new SettingType needs one here


def parse(a: Args, options, medium=None) -> dict:
    f = a.fields(options, settings.SETTINGS, "argument 11 (options)")
    return {name: value(a, s, f[name], f"options.{name}", medium) for name, s in settings.SETTINGS.items()
            if name in f}


SPHERE_LIGHT_FIELDS = {"radius": 0, "samples": 0}
DEFAULT_LIGHT_SAMPLES = 16


def sphere_light_fields(a: Args, shape) -> tuple[float, int]:
    """gr.light's optional 4th argument {radius = r, samples = n}: (radius, samples); a
    missing table or radius 0 is the classic point light."""
    if shape is None:
        return 0.0, 1
    f = a.fields(shape, SPHERE_LIGHT_FIELDS, "argument 4 (sphere)")
    radius = a.number(f["radius"], "argument 4 (sphere).radius") if "radius" in f else 0.0
    if radius < 0:
        raise a.fail(f"argument 4 (sphere).radius: a radius >= 0 expected, got {radius:g}")
    samples = a.integer(f["samples"], "argument 4 (sphere).samples", 1) if "samples" in f else DEFAULT_LIGHT_SAMPLES
    return radius, (samples if radius > 0 else 1)
