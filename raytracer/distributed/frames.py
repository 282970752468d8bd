"""Whole frames (batch units) over Dask workers; results come back to the client, which
writes the files. With tiles, each image of a unit is split into row bands instead."""
from __future__ import annotations

import uuid

from raytracer.batch.units import UnitSpec, render_unit
from raytracer.distributed.client import connected
from raytracer.distributed.tiles import render_tiled


def render_units(specs: list[UnitSpec], scheduler, tiles: int | None = None):
    """Yield a UnitResult for each spec as the workers finish them (any order)."""
    from distributed import as_completed  # deferred: Dask is optional, and 0.7 s to import
    with connected(scheduler) as client:
        if tiles:
            for spec in specs:
                yield _tiled_unit(spec, client, tiles)
            return
        token = uuid.uuid4().hex[:12]
        futures = [client.submit(render_unit, spec, key=f"rt-frame-{token}-{i}", pure=False)
                   for i, spec in enumerate(specs)]
        for future in as_completed(futures, loop=client.loop):
            yield future.result()


def _tiled_unit(spec: UnitSpec, client, tiles: int):
    """A unit whose images are each rendered in `tiles` row bands on the workers."""
    return render_unit(spec, lambda scene, index, settings: render_tiled(scene, index, settings, client, tiles))
