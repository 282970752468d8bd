"""gr.mesh(name, 'file.obj', {subdivide = 'catmull-clark' | 'loop', level = n}): the options
table of the file form, checked here. The schemes and the levels come from the core
(_core.subdivision_schemes, _core.subdivision_levels: shapes/subdivision.h); the limit
surface is made by the asset cache (scene/assets.py, AssetCache.subdivided)."""
from __future__ import annotations

from raytracer import _core
from raytracer.lua.older import MESH_OPTIONS
from raytracer.lua.values import Args, describe

DEFAULT_LEVEL = 3
FILE_MESH_OPTIONS = {**MESH_OPTIONS, "subdivide": "the subdivision scheme: " + " or ".join(_core.subdivision_schemes),
                     "level": "how many times the mesh is refined before it is moved to its limit surface"}


def _or(names) -> str:
    quoted = [f"'{n}'" for n in names]
    return " or ".join(quoted) if len(quoted) < 3 else ", ".join(quoted[:-1]) + " or " + quoted[-1]


def file_mesh_options(a: Args, options, what: str) -> tuple[bool, str | None, int]:
    """(smooth, the subdivision scheme or None, its level)."""
    if options is None:
        return False, None, 0
    f = a.fields(options, FILE_MESH_OPTIONS, what)
    smooth = f.get("smooth", False)
    if not isinstance(smooth, bool):
        raise a.fail(f"options.smooth: true or false expected, got {describe(smooth)}")
    scheme = f.get("subdivide")
    schemes = list(_core.subdivision_schemes)
    if "subdivide" in f and scheme not in schemes:
        raise a.fail(f"options.subdivide: {_or(schemes)} expected, got {describe(scheme)}")
    if smooth and scheme is not None:
        raise a.fail("options.smooth: false or nothing expected with subdivide (a subdivided mesh is shaded with "
                     "its limit surface's normals), got true")
    lo, hi = _core.subdivision_levels
    level = f.get("level", DEFAULT_LEVEL)
    if "level" in f and scheme is None:
        raise a.fail(f"options.level: subdivide = {_or(schemes)} expected beside it, got level alone")
    if isinstance(level, bool) or not isinstance(level, (int, float)) or level != int(level) or not lo <= level <= hi:
        raise a.fail(f"options.level: a whole number from {lo} to {hi} expected, got {describe(level)}")
    return smooth, scheme, int(level)
