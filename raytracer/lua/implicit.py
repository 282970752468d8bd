"""The gr calls of implicit surfaces (gr-api.md section 4, "Implicit surfaces"): a mixin of
GrBindings (lua/gr.py), so each is gr.<name> in Lua like the other constructors."""

from __future__ import annotations

from raytracer.lua.values import Args, describe, is_table
from raytracer.scene.nodes import ShapeData, Where

IMPLICIT_CALLS = ["blob"]
BALL_FIELDS = ("x", "y", "z", "radius", "strength")


class ImplicitCalls:
    def gr_blob(self, w: Where, name=None, balls=None, threshold=None, *extra):
        """gr.blob(name, {{x, y, z, radius, strength}, ...}, threshold): metaballs, the
        surface where the summed Wyvill field equals threshold (ext/shapes/blob.h)."""
        a = Args(w, "gr.blob")
        nm = a.string(name, "argument 1 (name)")
        what = "argument 2 (balls {{x, y, z, radius, strength}, ...})"
        if not is_table(balls) or not len(balls):
            raise a.fail(f"{what}: a non-empty list expected, got {describe(balls)}")
        keys = list(balls.keys())
        if sorted(k for k in keys if isinstance(k, int)) != list(range(1, len(keys) + 1)):
            raise a.fail(f"{what}: a list expected, got a table with named fields")
        entries = []
        for i in range(1, len(keys) + 1):
            ball = a.tuple(balls[i], 5, f"ball {i}")
            if ball[3] <= 0:
                raise a.fail(f"ball {i}: radius (4th number) > 0 expected, got {ball[3]:g}")
            entries.append(ball)
        if not any(b[4] > 0 for b in entries):
            raise a.fail(f"{what}: at least one ball of positive strength expected (the field is never above "
                         "the threshold otherwise)")
        t = a.number(threshold, "argument 3 (threshold)")
        if t <= 0:
            raise a.fail(f"argument 3 (threshold): positive number expected, got {t:g}")
        params = {"count": len(entries), "threshold": t, "balls": entries}
        return nm, self._new(ShapeData("blob", shape_params=params))
