"""The 11th argument of gr.render, the render-options table (gr-api.md section 3), checked
field by field into plain Python values for raytracer/driver.py. Every field has a CLI
flag of the same name (raytracer/cli.py) that overrides it."""
from __future__ import annotations

from raytracer import _core
from raytracer.lua.values import Args, did_you_mean, is_table
from raytracer.sampling.filters import parse_filter
from raytracer.sampling.samplers import SAMPLERS
from raytracer.scene.job import LENS_TYPES

RENDER_OPTIONS = {
    "spp": "samples per pixel (the most, with a noise threshold)",
    "seed": "random seed",
    "max_depth": "whitted: mirror bounces; path: longest path in segments",
    "background": "background colour, {top=, bottom=} gradient or environment image path",
    "integrator": "'whitted', 'path' or 'photon'",
    "sampler": "'sobol' or 'stratified'",
    "filter": "reconstruction filter 'NAME[:RADIUS]'",
    "tonemap": "'clamp', 'srgb' or 'filmic'",
    "exposure": "exposure in stops",
    "lens": "{type=, aperture=, focal_distance=, fov=}",
    "shutter": "{open, close}",
    "min_spp": "adaptive sampling: samples before a pixel may stop",
    "noise_threshold": "adaptive sampling: relative noise at which a pixel stops",
    "photons": "photon mapping: photons emitted for the caustic map",
    "photon_k": "photon mapping: photons in each caustic estimate",
}
LENS_FIELDS = {"type": 0, "aperture": 0, "focal_distance": 0, "fov": 0}
INTEGRATORS = tuple(_core.IntegratorKind.__members__)
TONEMAPS = ("clamp", "srgb", "filmic")


def choice(a: Args, v, choices, what: str) -> str:
    s = a.string(v, what)
    if s not in choices:
        names = ", ".join(f"'{c}'" for c in choices)
        raise a.fail(f"{what}: one of {names} expected, got '{s}'{did_you_mean(s, choices)}")
    return s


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


def lens(a: Args, v, what: str = "options.lens") -> dict:
    f = a.fields(v, LENS_FIELDS, what)
    out: dict = {}
    if "type" in f:
        out["type"] = choice(a, f["type"], tuple(LENS_TYPES), f"{what}.type")
    if "aperture" in f:
        out["aperture"] = a.number(f["aperture"], f"{what}.aperture")
        if out["aperture"] < 0:
            raise a.fail(f"{what}.aperture: a lens diameter >= 0 expected, got {out['aperture']:g}")
    if "focal_distance" in f:
        out["focal_distance"] = a.number(f["focal_distance"], f"{what}.focal_distance")
        if out["focal_distance"] <= 0:
            raise a.fail(f"{what}.focal_distance: a distance > 0 expected, got {out['focal_distance']:g}")
    if "fov" in f:
        out["fov"] = a.number(f["fov"], f"{what}.fov")
        if not 0 < out["fov"] <= 360:
            raise a.fail(f"{what}.fov: degrees above 0 and at most 360 expected, got {out['fov']:g}")
    return out


def shutter(a: Args, v, what: str = "options.shutter") -> tuple[float, float]:
    t0, t1 = a.tuple(v, 2, what)
    if t1 < t0:
        raise a.fail(f"{what}: {{open, close}} with close >= open expected, got {{{t0:g}, {t1:g}}}")
    return (t0, t1)


def parse(a: Args, options) -> dict:
    f = a.fields(options, RENDER_OPTIONS, "argument 11 (options)")
    opts: dict = {}
    for name in ("spp", "min_spp", "photons", "photon_k"):
        if name in f:
            opts[name] = a.integer(f[name], f"options.{name}", 1)
    for name in ("seed", "max_depth"):
        if name in f:
            opts[name] = a.integer(f[name], f"options.{name}", 0)
    if "background" in f:
        opts["background"] = background(a, f["background"])
    if "integrator" in f:
        opts["integrator"] = choice(a, f["integrator"], INTEGRATORS, "options.integrator")
    if "sampler" in f:
        opts["sampler"] = choice(a, f["sampler"], tuple(SAMPLERS), "options.sampler")
    if "filter" in f:
        try:
            opts["filter"] = parse_filter(a.string(f["filter"], "options.filter"))
        except ValueError as e:
            raise a.fail(f"options.filter: {e}") from None
    if "tonemap" in f:
        opts["tonemap"] = choice(a, f["tonemap"], TONEMAPS, "options.tonemap")
    if "exposure" in f:
        opts["exposure"] = a.number(f["exposure"], "options.exposure")
    if "lens" in f:
        opts["lens"] = lens(a, f["lens"])
    if "shutter" in f:
        opts["shutter"] = shutter(a, f["shutter"])
    if "noise_threshold" in f:
        opts["noise_threshold"] = a.number(f["noise_threshold"], "options.noise_threshold")
        if opts["noise_threshold"] < 0:
            raise a.fail(f"options.noise_threshold: a number >= 0 expected, got {opts['noise_threshold']:g}")
    return opts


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
