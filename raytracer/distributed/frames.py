"""Whole frames (batch units) over Dask workers; results come back to the client, which
writes the files. With tiles, each image of a unit is split into row bands instead."""
from __future__ import annotations

import uuid

from raytracer.batch.units import UnitSpec, render_unit


def render_units(specs: list[UnitSpec], scheduler, tiles: int | None = None):
    """Yield a UnitResult for each spec as the workers finish them (any order)."""
    from distributed import as_completed

    from raytracer.distributed.client import connected
    with connected(scheduler) as client:
        if tiles:
            for spec in specs:
                yield _tiled_unit(spec, client, tiles)
            return
        token = uuid.uuid4().hex[:12]
        futures = [client.submit(render_unit, spec, key=f"rt-frame-{token}-{i}", pure=False)
                   for i, spec in enumerate(specs)]
        for future in as_completed(futures):
            yield future.result()


def _tiled_unit(spec: UnitSpec, client, tiles: int):
    """A unit whose images are each rendered in `tiles` row bands."""
    import time

    from raytracer.api import load, provenance_for
    from raytracer.batch.units import RenderedImage, UnitResult, names_for
    from raytracer.distributed.tiles import render_tiled
    scene = load(spec.scene, bounds=spec.bounds, asset_path=list(spec.asset_path), frame=spec.frame,
                 frames=spec.frames, fps=spec.fps)
    script_names = [j.output for j in scene]
    names = names_for(spec, script_names, spec.output)
    refs = names_for(spec, script_names, spec.reference) if spec.reference else [None] * len(names)
    out = UnitResult(spec, deps=[(str(f), d) for f, d in zip(scene.files, scene.digests)])
    for index, (name, ref) in enumerate(zip(names, refs)):
        t0 = time.perf_counter()
        result, n = render_tiled(scene, index, spec.settings, client, tiles)
        secs = time.perf_counter() - t0
        meta = provenance_for(scene, index, spec.settings, result, secs, n)
        meta["rt.job"] = spec.job
        out.images.append(RenderedImage(name, result.image, meta, secs, result.width, result.height,
                                        result.spp, ref))
    return out
