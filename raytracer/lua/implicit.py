"""The gr calls of implicit surfaces (gr-api.md section 4, "Implicit surfaces"): a mixin of
GrBindings (lua/gr.py), so each is gr.<name> in Lua like the other constructors."""

from __future__ import annotations

from raytracer.lua.values import Args, describe, is_table
from raytracer.scene.nodes import ShapeData, Where

IMPLICIT_CALLS = ["blob"]
SEGMENT_FIELDS = {"segment": "{{x, y, z}, {x, y, z}}", "radius": "number > 0", "strength": "number"}


class ImplicitCalls:
    def gr_blob(self, w: Where, name=None, balls=None, threshold=None, *extra):
        """gr.blob(name, entries, threshold): metaballs, the surface where the summed Wyvill
        field equals threshold (ext/shapes/blob.h). An entry is a point ball
        {x, y, z, radius, strength} or a line segment {segment = {a, b}, radius =, strength =}."""
        a = Args(w, "gr.blob")
        nm = a.string(name, "argument 1 (name)")
        what = "argument 2 (balls {{x, y, z, radius, strength}, ...})"
        if not is_table(balls) or not len(balls):
            raise a.fail(f"{what}: a non-empty list expected, got {describe(balls)}")
        keys = list(balls.keys())
        if sorted(k for k in keys if isinstance(k, int)) != list(range(1, len(keys) + 1)):
            raise a.fail(f"{what}: a list expected, got a table with named fields")
        entries = [self._blob_entry(a, balls[i], i) for i in range(1, len(keys) + 1)]
        if not any(e[7] > 0 for e in entries):
            raise a.fail(f"{what}: at least one ball of positive strength expected (the field is never above "
                         "the threshold otherwise)")
        t = a.number(threshold, "argument 3 (threshold)")
        if t <= 0:
            raise a.fail(f"argument 3 (threshold): positive number expected, got {t:g}")
        params = {"count": len(entries), "threshold": t, "balls": entries}
        return nm, self._new(ShapeData("blob", shape_params=params))

    @staticmethod
    def _blob_entry(a: Args, entry, i: int) -> tuple[float, ...]:
        """One entry as the core's 8 numbers: ends a and b (equal for a point), radius, strength."""
        if is_table(entry) and any(isinstance(k, str) for k in entry.keys()):
            f = a.fields(entry, SEGMENT_FIELDS, f"ball {i}")
            for key in SEGMENT_FIELDS:
                if key not in f:
                    raise a.fail(f"ball {i}: a segment needs {key} = {SEGMENT_FIELDS[key]}")
            ends = f["segment"]
            if not is_table(ends) or sorted(ends.keys()) != [1, 2]:
                raise a.fail(f"ball {i}: segment: two points {{{{x, y, z}}, {{x, y, z}}}} expected, "
                             f"got {describe(ends)}")
            p0 = a.tuple(ends[1], 3, f"ball {i}: segment[1]")
            p1 = a.tuple(ends[2], 3, f"ball {i}: segment[2]")
            radius = a.number(f["radius"], f"ball {i}: radius")
            strength = a.number(f["strength"], f"ball {i}: strength")
            if radius <= 0:
                raise a.fail(f"ball {i}: radius > 0 expected, got {radius:g}")
        else:
            x, y, z, radius, strength = a.tuple(entry, 5, f"ball {i}")
            p0 = p1 = (x, y, z)
            if radius <= 0:
                raise a.fail(f"ball {i}: radius (4th number) > 0 expected, got {radius:g}")
        return (*p0, *p1, radius, strength)
