"""The gr calls of the modelling extension (gr-api.md "Modelling"): the unit primitives past
the classic sphere and cube, the quadric, and CSG. A mixin of GrBindings (lua/gr.py)."""

from __future__ import annotations

from raytracer.lua.values import Args
from raytracer.scene.nodes import SHAPES, NodeRef, ShapeData, Where

MODELLING_CALLS = ["cylinder", "cone", "torus", "disc", "rectangle", "plane", "quadric",
                   "union", "intersection", "difference"]
QUADRIC_COEFFICIENTS = tuple("abcdefghij")   # a x^2 + b y^2 + c z^2 + d xy + e xz + f yz + g x + h y + i z + j
DEFAULT_TORUS_RADIUS = 0.25


class ModellingCalls:
    def gr_cylinder(self, w: Where, name=None, *extra):
        return self._unit_shape(w, "gr.cylinder", name)

    def gr_cone(self, w: Where, name=None, *extra):
        return self._unit_shape(w, "gr.cone", name)

    def gr_disc(self, w: Where, name=None, *extra):
        return self._unit_shape(w, "gr.disc", name)

    def gr_rectangle(self, w: Where, name=None, *extra):
        return self._unit_shape(w, "gr.rectangle", name)

    def gr_plane(self, w: Where, name=None, *extra):
        return self._unit_shape(w, "gr.plane", name)

    def gr_torus(self, w: Where, name=None, r=None, *extra):
        a = Args(w, "gr.torus")
        nm = a.string(name, "argument 1 (name)")
        tube = DEFAULT_TORUS_RADIUS if r is None else a.number(r, "argument 2 (tube radius)")
        if tube <= 0:
            raise a.fail(f"argument 2 (tube radius): positive number expected, got {tube:g}")
        return nm, self._new(ShapeData("torus", shape_params={"tube_radius": tube}))

    def gr_quadric(self, w: Where, name=None, coefficients=None, box=None, *extra):
        a = Args(w, "gr.quadric")
        nm = a.string(name, "argument 1 (name)")
        f = a.fields(coefficients, dict.fromkeys(QUADRIC_COEFFICIENTS), "argument 2 (coefficients {a=, ..., j=})")
        q = [a.number(f[k], f"coefficient {k}") if k in f else 0.0 for k in QUADRIC_COEFFICIENTS]
        if not any(q[:9]):
            raise a.fail("argument 2 (coefficients): at least one of a..i non-zero expected, got only j "
                         "(that is no surface)")
        lo, hi = (-1.0, -1.0, -1.0), (1.0, 1.0, 1.0)
        if box is not None:
            b = a.fields(box, {"min": 0, "max": 0}, "argument 3 (clip box {min=, max=})")
            lo = a.tuple(b["min"], 3, "box.min") if "min" in b else lo
            hi = a.tuple(b["max"], 3, "box.max") if "max" in b else hi
            if not all(x < y for x, y in zip(lo, hi)):
                raise a.fail(f"argument 3 (clip box): min < max on every axis expected, got "
                             f"min {{{', '.join(f'{x:g}' for x in lo)}}}, max {{{', '.join(f'{x:g}' for x in hi)}}}")
        box_params = {f"{end}_{axis}": v for end, corner in (("min", lo), ("max", hi)) for axis, v in zip("xyz", corner)}
        return nm, self._new(ShapeData("quadric", shape_params={**dict(zip(QUADRIC_COEFFICIENTS, q)), **box_params}))

    def _csg(self, w: Where, op: str, name, left, right, extra):
        a = Args(w, "gr." + op)
        if extra:
            raise a.fail(f"two operands expected (gr.{op}(a, b) or gr.{op}(name, a, b)), got {2 + int(extra)}")
        nm = op if name is None else a.string(name, "argument 1 (name)")
        first = 1 if name is None else 2
        operands = []
        for i, ref in enumerate((left, right)):
            n = self._obj(a, ref, NodeRef, f"argument {first + i} (operand {i + 1})", "node")
            if n.is_geometry and not SHAPES[n.shape].solid:
                why = ("which bounds no volume (use a thin box or cylinder)" if SHAPES[n.shape].flat
                       else "which CSG cannot use as an operand yet")
                raise a.fail(f"argument {first + i} (operand {i + 1}): a solid expected, got the {n.shape} "
                             f"'{n.name}', {why}")
            operands.append(n)
        return nm, self._new(ShapeData("csg", op=op, operands=tuple(operands)))

    def gr_union(self, w: Where, name=None, left=None, right=None, extra=0, *rest):
        return self._csg(w, "union", name, left, right, extra)

    def gr_intersection(self, w: Where, name=None, left=None, right=None, extra=0, *rest):
        return self._csg(w, "intersection", name, left, right, extra)

    def gr_difference(self, w: Where, name=None, left=None, right=None, extra=0, *rest):
        return self._csg(w, "difference", name, left, right, extra)
