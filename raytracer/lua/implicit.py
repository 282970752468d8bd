"""The gr calls of implicit surfaces (gr-api.md section 4, "Implicit surfaces"): a mixin of
GrBindings (lua/gr.py), so each is gr.<name> in Lua like the other constructors."""

from __future__ import annotations

import lupa.lua54 as lupa
import numpy as np

from raytracer.lua.dagview import binary
from raytracer.lua.values import Args, describe, is_table
from raytracer.scene.nodes import ShapeData, Where

IMPLICIT_CALLS = ["blob", "implicit_grid", "implicit", "implicit_points"]
IMPLICIT_OPTIONS = {"bounds": "{{x0, y0, z0}, {x1, y1, z1}}", "resolution": "cells a side, 2 to 256"}
DEFAULT_BOUNDS = ((-1.0, -1.0, -1.0), (1.0, 1.0, 1.0))
DEFAULT_RESOLUTION, MAX_RESOLUTION = 64, 256
MAX_POINTS = 2000   # gr.implicit_points: a dense (2 n + 4)^2 system, 128 MB at the most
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

    # -- gr.implicit: prelude.lua samples f in Lua between these two calls -------------------
    def gr_implicit_grid(self, w: Where, name=None, f=None, options=None, *extra):
        """Checks gr.implicit(name, f, {bounds=, resolution=}) and returns where to sample:
        the samples a side and the bounds' corners."""
        a = Args(w, "gr.implicit")
        a.string(name, "argument 1 (name)")
        if lupa.lua_type(f) != "function":
            raise a.fail(f"argument 2 (f): a function f(x, y, z) expected, got {describe(f)}")
        opts = {} if options is None else a.fields(options, IMPLICIT_OPTIONS, "argument 3 (options)")
        lo, hi = self._bounds(a, opts.get("bounds"), "options.bounds")
        n = opts.get("resolution", DEFAULT_RESOLUTION)
        if not isinstance(n, int) or isinstance(n, bool) or not 2 <= n <= MAX_RESOLUTION:
            raise a.fail(f"options.resolution: a whole number of cells from 2 to {MAX_RESOLUTION} expected, "
                         f"got {describe(n)}")
        return (n + 1, *lo, *hi)

    @staticmethod
    def _bounds(a: Args, bounds, what: str):
        if bounds is None:
            return DEFAULT_BOUNDS
        if not is_table(bounds) or sorted(bounds.keys()) != [1, 2]:
            raise a.fail(f"{what}: two corners {{{{x0, y0, z0}}, {{x1, y1, z1}}}} expected, got {describe(bounds)}")
        lo, hi = a.tuple(bounds[1], 3, f"{what}[1]"), a.tuple(bounds[2], 3, f"{what}[2]")
        if not all(l < h for l, h in zip(lo, hi)):
            raise a.fail(f"{what}: each coordinate of the first corner below the second's expected, got "
                         f"{{{lo[0]:g}, {lo[1]:g}, {lo[2]:g}}} and {{{hi[0]:g}, {hi[1]:g}, {hi[2]:g}}}")
        return lo, hi

    def gr_implicit(self, w: Where, name, packed, n, x0, y0, z0, x1, y1, z1, *extra):
        """The samples f gave (packed by prelude.lua) as the implicit shape's data."""
        samples = binary(packed, "<f8")
        if len(samples) != n**3:   # prelude.lua packs exactly n^3
            raise AssertionError(f"gr.implicit: {len(samples)} samples for a grid of {n}^3")
        if not np.isfinite(samples).all():
            raise Args(w, "gr.implicit").fail("f(x, y, z) returned an infinite value; finite numbers expected")
        return name, self._implicit_shape(n, (x0, y0, z0), (x1, y1, z1), samples)

    def _implicit_shape(self, n: int, lo, hi, samples: np.ndarray) -> int:
        params = {"nx": n, "ny": n, "nz": n, **dict(zip(("min_x", "min_y", "min_z"), lo)),
                  **dict(zip(("max_x", "max_y", "max_z"), hi)), "samples": np.ascontiguousarray(samples, np.float64)}
        return self._new(ShapeData("implicit", shape_params=params))

    # -- gr.implicit_points: an interpolating implicit surface -------------------------------
    def gr_implicit_points(self, w: Where, name=None, points=None, normals=None, options=None, *extra):
        """gr.implicit_points(name, points, normals [, {resolution=, bounds=}]): the smooth
        surface through the points with those outward normals (Turk and O'Brien 2002): f is a
        sum of r^3 radial functions about the points and about a point a little outside each,
        plus a linear term, with f = 0 at the points and f = offset at the outside ones,
        solved with numpy; then sampled on a grid as gr.implicit is."""
        a = Args(w, "gr.implicit_points")
        nm = a.string(name, "argument 1 (name)")
        p = self._points(a, points, "argument 2 (points)")
        nrm = self._points(a, normals, "argument 3 (normals)")
        if len(nrm) != len(p):
            raise a.fail(f"argument 3 (normals): one normal a point expected ({len(p)}), got {len(nrm)}")
        length = np.linalg.norm(nrm, axis=1)
        if not (length > 0).all():
            raise a.fail(f"argument 3 (normals)[{int(np.argmin(length > 0)) + 1}]: a non-zero vector expected")
        nrm = nrm / length[:, None]
        opts = {} if options is None else a.fields(options, IMPLICIT_OPTIONS, "argument 4 (options)")
        n = opts.get("resolution", DEFAULT_RESOLUTION)
        if not isinstance(n, int) or isinstance(n, bool) or not 2 <= n <= MAX_RESOLUTION:
            raise a.fail(f"options.resolution: a whole number of cells from 2 to {MAX_RESOLUTION} expected, "
                         f"got {describe(n)}")
        size = float(np.linalg.norm(p.max(0) - p.min(0)))
        if size == 0:
            raise a.fail("argument 2 (points): points that are not all the same expected")
        if "bounds" in opts:
            lo, hi = self._bounds(a, opts["bounds"], "options.bounds")
        else:
            lo, hi = tuple(p.min(0) - 0.15 * size), tuple(p.max(0) + 0.15 * size)
        offset = 0.01 * size
        centres = np.concatenate([p, p + offset * nrm])
        values = np.concatenate([np.zeros(len(p)), np.full(len(p), offset)])
        k = len(centres)
        system = np.zeros((k + 4, k + 4))
        system[:k, :k] = _distances(centres, centres) ** 3
        system[:k, k] = system[k, :k] = 1
        system[:k, k + 1:] = centres
        system[k + 1:, :k] = centres.T
        try:
            weights = np.linalg.solve(system, np.concatenate([values, np.zeros(4)]))
        except np.linalg.LinAlgError:
            raise a.fail("argument 2 (points): no surface fits them (repeated points, or all on one "
                         "line?)") from None
        axes = [np.linspace(lo[i], hi[i], n + 1) for i in range(3)]
        zz, yy, xx = np.meshgrid(axes[2], axes[1], axes[0], indexing="ij")   # x fastest
        grid = np.stack([xx.ravel(), yy.ravel(), zz.ravel()], axis=1)
        samples = np.empty(len(grid))
        step = max(16, 4_000_000 // k)   # grid points a chunk: its distances are 32 MB
        for s in range(0, len(grid), step):
            g = grid[s:s + step]
            samples[s:s + step] = _distances(g, centres) ** 3 @ weights[:k] + weights[k] + g @ weights[k + 1:]
        return nm, self._implicit_shape(n + 1, lo, hi, samples)

    @staticmethod
    def _points(a: Args, v, what: str) -> np.ndarray:
        if not is_table(v) or not len(v):
            raise a.fail(f"{what}: a non-empty list of {{x, y, z}} expected, got {describe(v)}")
        count = len(list(v.keys()))
        if count > MAX_POINTS:
            raise a.fail(f"{what}: at most {MAX_POINTS} points (the fit solves a dense system of twice as "
                         f"many), got {count}")
        return np.array([a.tuple(v[i], 3, f"{what}[{i}]") for i in range(1, count + 1)], np.float64)


def _distances(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """|a_i - b_j| for every pair, by |a|^2 + |b|^2 - 2 a.b: one matrix product, no (N, M, 3)
    array of differences."""
    d2 = (a * a).sum(1)[:, None] + (b * b).sum(1)[None, :] - 2 * (a @ b.T)
    return np.sqrt(np.maximum(d2, 0))
