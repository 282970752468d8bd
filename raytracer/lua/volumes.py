"""gr.volume (gr-api.md section 4, docs/volumes.md): direct volume rendering of a scalar grid
in the unit cube of its model frame, a mixin of GrBindings (lua/gr.py). The grid comes from a
file or a table (raytracer/scene/grids.py); the node's shape data carries it with its transfer
function and step as the core's volume kind reads them (ext/shapes/volume.h)."""

from __future__ import annotations

import numpy as np

from raytracer.lua.values import Args, describe, is_table
from raytracer.scene.assets import not_found
from raytracer.scene.grids import SUFFIXES, GridError, from_table, read_grid, split_name
from raytracer.scene.nodes import ShapeData, Where

VOLUME_CALLS = ["volume"]
VOLUME_OPTIONS = {"transfer": "a list of {value, r, g, b, alpha}", "step": "model units from 0.0001 to 1"}
MIN_STEP, MAX_STEP = 1e-4, 1.0
MAX_POINTS = 256


def default_step(shape: tuple[int, int, int]) -> float:
    """Half the finest spacing of the grid's samples across the unit cube (0.5 for one sample)."""
    n = max(shape)
    return 0.5 / (n - 1) if n > 1 else 0.5


class VolumeCalls:
    def gr_volume(self, w: Where, name=None, grid=None, options=None, *extra):
        """gr.volume(name, grid, {transfer=, step=}): grid a file name (.npy, .nrrd, .vdb) or a
        table {nx, ny, nz, values...}; transfer control points {value, r, g, b, alpha},
        values ascending, alpha per model unit of length."""
        a = Args(w, "gr.volume")
        nm = a.string(name, "argument 1 (name)")
        values = self._volume_grid(a, w, grid)
        if options is None:
            raise a.fail("argument 3 (options): a table {transfer = {{value, r, g, b, alpha}, ...}, step = } "
                         "expected, got nil")
        opts = a.fields(options, VOLUME_OPTIONS, "argument 3 (options)")
        points = self._transfer(a, opts.get("transfer"))
        step = opts.get("step")
        if step is None:
            step = default_step(values.shape)
        else:
            step = a.number(step, "options.step")
            if not MIN_STEP <= step <= MAX_STEP:
                raise a.fail(f"options.step: a number from {MIN_STEP:g} to {MAX_STEP:g} (model units) expected, "
                             f"got {step:g}")
        nz, ny, nx = values.shape
        data = np.concatenate([values.ravel().astype(np.float64), points.ravel()])
        params = {"nx": nx, "ny": ny, "nz": nz, "step": float(step), "points": len(points), "data": data}
        return nm, self._new(ShapeData("volume", shape_params=params))

    def _volume_grid(self, a: Args, w: Where, grid) -> np.ndarray:
        what = "argument 2 (grid)"
        try:
            if isinstance(grid, str):
                file, name = split_name(grid)   # 'scan.vdb#ct': the file's grid 'ct'
                path, looked = self.rt.assets.find(file, [self.rt.dir_of(w), self.rt.scene_dir], self.rt.reads,
                                                   "gr.volume", w)   # only where it may read (raytracer/access.py)
                if path is None:
                    raise a.fail(f"{what}: " + not_found("grid file", file, looked))
                return read_grid(path, what, nonnegative=False, grid=name)
            if is_table(grid):
                keys = list(grid.keys())
                if sorted(k for k in keys if isinstance(k, int)) != list(range(1, len(keys) + 1)):
                    raise a.fail(f"{what}: a list {{nx, ny, nz, values...}} expected, got a table with named fields")
                return from_table([grid[i] for i in range(1, len(keys) + 1)], what, nonnegative=False)
        except GridError as e:
            raise a.fail(str(e)) from None
        raise a.fail(f"{what}: a file name {SUFFIXES} or a table {{nx, ny, nz, values...}} expected, "
                     f"got {describe(grid)}")

    @staticmethod
    def _transfer(a: Args, transfer) -> np.ndarray:
        what = "options.transfer"
        if transfer is None:
            raise a.fail(f"{what}: a list of {{value, r, g, b, alpha}} expected, got nil")
        if not is_table(transfer) or not len(transfer):
            raise a.fail(f"{what}: a non-empty list of {{value, r, g, b, alpha}} expected, got {describe(transfer)}")
        keys = list(transfer.keys())
        if sorted(k for k in keys if isinstance(k, int)) != list(range(1, len(keys) + 1)):
            raise a.fail(f"{what}: a list expected, got a table with named fields")
        if len(keys) > MAX_POINTS:
            raise a.fail(f"{what}: at most {MAX_POINTS} control points expected, got {len(keys)}")
        points = np.array([a.tuple(transfer[i], 5, f"{what}[{i}] {{value, r, g, b, alpha}}")
                           for i in range(1, len(keys) + 1)], np.float64)
        for i, (v, r, g, b, alpha) in enumerate(points, 1):
            if min(r, g, b) < 0:
                raise a.fail(f"{what}[{i}]: colours >= 0 expected, got {{{r:g}, {g:g}, {b:g}}}")
            if alpha < 0:
                raise a.fail(f"{what}[{i}]: alpha (5th number, per unit length) >= 0 expected, got {alpha:g}")
            if i > 1 and not v > points[i - 2, 0]:
                raise a.fail(f"{what}[{i}]: values in ascending order expected, got {points[i - 2, 0]:g} "
                             f"then {v:g}")
        return points
