"""The Python API the CLI is built on: `load()` a scene script (loading.py), `render()` it.

    import raytracer
    img = raytracer.render("scenes/demo.lua", size=(320, 320), spp=4)     # (H, W, 3) float32
    raytracer.render("scenes/demo.lua", output="demo.png")                # also writes a file
    tree = raytracer.api.explain("scenes/demo.lua", 160, 100)            # one pixel's ray tree (rt explain)
    scene = raytracer.load("scenes/animation/spin.lua", frame=12, frames=48)
    scene[0].width, scene.files, scene.scene_hash

Both are usable from scripts and notebooks: errors in the scene raise `RtError` (its str
is `path:line: message`), nothing is printed, and nothing is written unless asked.
"""
from __future__ import annotations

import argparse
import dataclasses
import time
from pathlib import Path

import numpy as np

from raytracer import options
from raytracer.distributed import render_tiled
from raytracer.driver import RenderResult, RenderSettings, render_job, tone_for
from raytracer.errors import RtError
from raytracer.explain import tree as explain_tree
from raytracer.imageio.write import check_writable, write_image
from raytracer.loading import LoadedScene, load, provenance_for
from raytracer.lua.values import did_you_mean
from raytracer.scene.job import RenderJob


def settings_from(overrides: dict) -> RenderSettings:
    """RenderSettings from keyword overrides; `size=(w, h)` or `size='WxH'` sets both.
    An unknown name raises TypeError with a suggestion."""
    names = [f.name for f in dataclasses.fields(RenderSettings)]
    kw = dict(overrides)
    size = kw.pop("size", None)
    if size is not None:
        if isinstance(size, str):
            try:
                size = options.size(size)
            except argparse.ArgumentTypeError as e:
                raise ValueError(f"size: {e}") from None
        kw["width"], kw["height"] = int(size[0]), int(size[1])
    for k in kw:
        if k not in names:
            raise TypeError(f"render() got an unknown setting '{k}'{did_you_mean(k, names + ['size'])}")
    return RenderSettings(**kw)


def render(scene: str | Path | LoadedScene, *, index: int = 0, output: str | Path | None = None,
           bounds: bool = False, asset_path: list[str] | None = None, frame: int = 1, frames: int = 1,
           fps: float = 24.0, scheduler=None, tiles: int | None = None, allow_read: list[str] | None = None,
           **overrides) -> np.ndarray:
    """Render the `index`-th gr.render call of a scene and return it as (H, W, 3) float32
    linear RGB.

    scene: a script path, or what load() returned (then bounds, asset_path, allow_read and
        the frame arguments are the ones it was loaded with).
    output: also write the image there (.png or .exr, with provenance metadata); missing
        folders are made. It may be anywhere: the caller names it, not the scene.
    allow_read: more folders the scene may read, beyond its own folder, the current
        directory and the asset path (docs/cli.md, "What a scene may read and write").
    overrides: RenderSettings fields: size=(w, h) or 'WxH', width, height, spp, seed,
        max_depth, background=((r,g,b), (r,g,b)) or an environment image path, threads
        (0: every core), and the render options (sampler, filter, lens, shutter, min_spp,
        noise_threshold, ...; docs/cli.md, "From Python").
    scheduler: a Dask scheduler address ('tcp://host:8786') or a distributed.Client:
        render on its workers in `tiles` row bands (default 2 per worker); the pixels are
        identical to a local render (docs/distributed.md).
    """
    if not isinstance(scene, LoadedScene):
        scene = load(scene, bounds=bounds, asset_path=asset_path, frame=frame, frames=frames, fps=fps,
                     allow_read=allow_read, shutter=overrides.get("shutter"))
    if not 0 <= index < len(scene):
        raise IndexError(f"index {index}: the scene has {len(scene)} gr.render call(s)")
    settings = settings_from(overrides)
    if output is not None:
        if not str(output).lower().endswith((".png", ".exr")):
            raise RtError(f"output: a file name ending in .png or .exr expected, got '{output}'")
        check_writable(output, make_folders=True)
        if str(output).lower().endswith(".exr"):
            settings = dataclasses.replace(settings, aovs=True)   # EXR files carry the AOV layers, as with rt
    t0 = time.perf_counter()
    if scheduler is not None:
        result, n_tiles = render_tiled(scene, index, settings, scheduler, tiles)
    else:
        result, n_tiles = render_job(scene[index], settings), 1
        if not result.complete:
            raise KeyboardInterrupt   # render_job kept the passes done; a caller of render() wants the stop
    if output is not None:
        write_image(output, result.image, layers=result.layers, **tone_for(scene[index], settings), make_folders=True,
                    metadata=provenance_for(scene, index, settings, result, time.perf_counter() - t0, n_tiles))
    return result.image


def explain(scene: str | Path | LoadedScene, x: int, y: int, *, index: int = 0, bounds: bool = False,
            asset_path: list[str] | None = None, frame: int = 1, frames: int = 1, fps: float = 24.0,
            allow_read: list[str] | None = None, **overrides) -> dict:
    """The ray tree of pixel (x, y) (0, 0 the top-left corner) of the `index`-th gr.render
    call, as its integrator traces it (raytracer/explain.py; `rt explain`): plain data, each
    sample's rays, hits, shadow rays and terms. Arguments as render()'s; overrides are
    RenderSettings fields (spp: the samples explained, integrator, seed, lens, ...)."""
    if not isinstance(scene, LoadedScene):
        scene = load(scene, bounds=bounds, asset_path=asset_path, frame=frame, frames=frames, fps=fps,
                     allow_read=allow_read, keep_sources=True,   # the instances' names and lines
                     shutter=overrides.get("shutter"))
    if not 0 <= index < len(scene):
        raise IndexError(f"index {index}: the scene has {len(scene)} gr.render call(s)")
    return explain_tree(scene[index], x, y, settings_from(overrides))


# load and LoadedScene (with provenance_for) live in loading.py, below the batch units and the
# Dask workers that use them too; they are this API's as well.
# explain is not among them: raytracer.explain is its module (raytracer/explain.py).
__all__ = ["LoadedScene", "RenderJob", "RenderResult", "RenderSettings", "RtError", "load", "render"]

