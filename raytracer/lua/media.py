"""The gr calls of participating media (gr-api.md section 4, "Participating media and volume
rendering"): gr.medium and n:set_medium, a mixin of GrBindings (lua/gr.py); and the check of
the render option `medium=` (fog), which lua/render_options.py asks for."""

from __future__ import annotations

from raytracer import _core
from raytracer.lua.values import Args, is_table
from raytracer.scene import grids
from raytracer.scene.assets import not_found
from raytracer.scene.materials import Density, Medium
from raytracer.scene.nodes import Where
from raytracer.textures import Texture

MEDIA_CALLS = ["medium", "set_medium"]
MEDIUM_FIELDS = {"sigma_a": 0, "sigma_s": 0, "g": 0, "density": 0}
PROCEDURAL_SAMPLES = 64   # a procedural density's grid: samples along each axis of its box


def _rgb_text(c) -> str:
    return "{" + ", ".join(f"{x:g}" for x in c) + "}"


class MediaCalls:
    def gr_medium(self, w: Where, spec=None, *extra):
        """gr.medium{sigma_a=, sigma_s=, g=, density=}: a medium. The coefficients are per
        scene unit (a number or {r, g, b}); density, a number, scales both, and a grid
        (_density_grid) scales them point by point over the box of the solid it fills."""
        a = Args(w, "gr.medium")
        f = a.fields(spec, MEDIUM_FIELDS, "argument 1 (medium)")
        sigma = {}
        for name in ("sigma_a", "sigma_s"):
            sigma[name] = a.rgb_or_number(f[name], name) if name in f else (0.0, 0.0, 0.0)
            if min(sigma[name]) < 0:
                raise a.fail(f"{name}: numbers >= 0 expected (per scene unit), got {_rgb_text(sigma[name])}")
        g = a.number(f["g"], "g") if "g" in f else 0.0
        if not -1 < g < 1:
            raise a.fail(f"g: a number between -1 and 1 (exclusive) expected (the Henyey-Greenstein asymmetry), "
                         f"got {g:g}")
        density, grid = 1.0, None
        if "density" in f:
            v = f["density"]
            if isinstance(v, (int, float)) and not isinstance(v, bool):
                density = a.number(v, "density")
                if density < 0:
                    raise a.fail(f"density: a number >= 0 expected, got {density:g}")
            else:
                grid = self._density_grid(a, w, v)
        scaled = {k: tuple(x * density for x in v) for k, v in sigma.items()}
        if max(max(v) for v in scaled.values()) * (1.0 if grid is None else float(grid.max(initial=0))) > 1e15:
            raise a.fail("sigma_a, sigma_s: coefficients (times density) up to 1e15 per scene unit expected")
        return self._new(Medium(sigma_a=scaled["sigma_a"], sigma_s=scaled["sigma_s"], g=g,
                                density=None if grid is None else Density(grid)))

    def _density_grid(self, a: Args, w: Where, v):
        """The density grid (nz, ny, nx) of gr.medium's density= value: a table {nx, ny, nz,
        values...}, a grid file (.npy, .nrrd, .vdb), or a procedural texture (gr.noise, ...)."""
        try:
            if isinstance(v, str):
                file, grid = grids.split_name(v)   # 'smoke.vdb#heat': the file's grid 'heat'
                path, looked = self.rt.assets.find(file, [self.rt.dir_of(w), self.rt.scene_dir], self.rt.reads,
                                                   "gr.medium", w)   # only where it may read (raytracer/access.py)
                if path is None:
                    raise a.fail(f"density: {not_found('grid file', file, looked)}")
                return grids.read_grid(path, "density", grid=grid)
            if is_table(v) and list(v.keys()) == ["__ref"]:   # one of our objects (prelude.lua's gr.medium)
                v = v["__ref"]
            elif is_table(v):
                n = len(v)
                if sorted(v.keys()) != list(range(1, n + 1)):
                    raise a.fail("density: a table {nx, ny, nz, values...} (a list) expected, "
                                 "got a table with other keys")
                return grids.from_table(list(v.values()), "density")
        except grids.GridError as e:
            raise a.fail(str(e)) from None
        obj, given = self._lookup(v)
        if isinstance(obj, Texture):
            if obj.kind == "image":
                raise a.fail("density: a procedural texture (gr.noise, gr.marble, gr.wood, gr.checker) expected, "
                             "got an image texture")
            return _core.texture_density(obj.as_core(), PROCEDURAL_SAMPLES)
        raise a.fail(f"density: a number, a table {{nx, ny, nz, values...}}, a grid file {grids.SUFFIXES} or a "
                     f"procedural texture expected, got {given}")


    def gr_set_medium(self, w: Where, node=None, medium=None, *extra):
        """n:set_medium(m): the inside of the closed solid n is medium m; n's material is its
        boundary (an index-matched one, transmit=1 and ior=1, is invisible)."""
        a = Args(w, "set_medium")
        n = self._self_node(a, node, "set_medium")
        if not n.is_geometry:
            raise a.fail(f"a geometry node (a closed solid) expected, got the plain node '{n.name}'")
        m = self._obj(a, medium, Medium, "argument 1 (medium)", "medium")
        self.media_of[n.id] = m

    def option_medium(self, a: Args, v, what: str) -> Medium:
        """The gr.medium of a render option's Lua value (options.medium)."""
        obj, given = self._lookup(v)   # prelude.lua's gr.render sent it through ref()
        if isinstance(obj, Medium):
            if obj.density is not None:
                raise a.fail(f"{what}: a homogeneous medium expected (a density grid fills a solid: "
                             f"n:set_medium), got a medium with a density grid")
            return obj
        raise a.fail(f"{what}: a medium (gr.medium) expected, got {given}")
