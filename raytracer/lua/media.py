"""The gr calls of participating media (gr-api.md section 4, "Participating media and volume
rendering"): gr.medium and n:set_medium, a mixin of GrBindings (lua/gr.py); and the check of
the render option `medium=` (fog), which lua/render_options.py asks for."""

from __future__ import annotations

from raytracer.lua.values import Args, describe
from raytracer.scene.materials import Medium
from raytracer.scene.nodes import Where

MEDIA_CALLS = ["medium", "set_medium"]
MEDIUM_FIELDS = {"sigma_a": 0, "sigma_s": 0, "g": 0, "density": 0}


def _rgb_text(c) -> str:
    return "{" + ", ".join(f"{x:g}" for x in c) + "}"


class MediaCalls:
    def gr_medium(self, w: Where, spec=None, *extra):
        """gr.medium{sigma_a=, sigma_s=, g=, density=}: a homogeneous medium. The
        coefficients are per scene unit (a number or {r, g, b}); density, a number, scales
        both (a density grid is not implemented yet)."""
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
        density = 1.0
        if "density" in f:
            if not isinstance(f["density"], (int, float)) or isinstance(f["density"], bool):
                raise a.fail(f"density: a number expected (density grids are not implemented yet), "
                             f"got {describe(f['density'])}")
            density = a.number(f["density"], "density")
            if density < 0:
                raise a.fail(f"density: a number >= 0 expected, got {density:g}")
        scaled = {k: tuple(x * density for x in v) for k, v in sigma.items()}
        if max(max(v) for v in scaled.values()) > 1e15:
            raise a.fail("sigma_a, sigma_s: coefficients (times density) up to 1e15 per scene unit expected")
        return self._new(Medium(sigma_a=scaled["sigma_a"], sigma_s=scaled["sigma_s"], g=g))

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
            return obj
        raise a.fail(f"{what}: a medium (gr.medium) expected, got {given}")
