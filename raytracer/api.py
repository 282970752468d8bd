"""The Python API the CLI is built on: `load()` a scene script, `render()` it.

    import raytracer
    img = raytracer.render("scenes/demo.lua", size=(320, 320), spp=4)     # (H, W, 3) float32
    raytracer.render("scenes/demo.lua", output="demo.png")                # also writes a file
    scene = raytracer.load("scenes/animation/spin.lua", frame=12, frames=48)
    scene[0].width, scene.files, scene.scene_hash

Both are usable from scripts and notebooks: errors in the scene raise `RtError` (its str
is `path:line: message`), nothing is printed, and nothing is written unless asked.
"""
from __future__ import annotations

import dataclasses
import time
from pathlib import Path

import numpy as np

from raytracer.animation import frame_globals
from raytracer.batch.hashing import RecordingAssetCache, file_sha256, files_hash
from raytracer.driver import RenderResult, RenderSettings, render_job, resolve, tone_for
from raytracer.errors import RtError
from raytracer.lua.runtime import ScriptRun
from raytracer.lua.values import did_you_mean
from raytracer.scene.assets import AssetCache, asset_search_path
from raytracer.scene.job import RenderJob


class LoadedScene(list):
    """What a scene script made: a list of its gr.render calls (RenderJob, in order), plus
    `path`, `globals` (the frame, time and frames the script saw), `fps`, `bounds`,
    `asset_path`, `files` (every file it read: the script, Lua modules, meshes), `digests`
    (their sha256) and `scene_hash`."""

    def __init__(self, jobs: list[RenderJob], path: Path, globals: dict, files: list[Path], *, bounds: bool,
                 fps: float, asset_path: tuple[str, ...]):
        super().__init__(jobs)
        self.path = path
        self.globals = globals
        self.files = files
        self.bounds = bounds
        self.fps = fps                    # with bounds and asset_path: enough to load it again elsewhere
        self.asset_path = asset_path
        self.digests = [file_sha256(f) for f in files]
        self.scene_hash = files_hash(self.digests)


def load(scene: str | Path, *, bounds: bool = False, asset_path: list[str] | None = None,
         assets: AssetCache | None = None, frame: int = 1, frames: int = 1,
         fps: float = 24.0) -> LoadedScene:
    """Run a scene script and return its gr.render calls (a LoadedScene, a list of RenderJob).

    frame, frames, fps: the animation globals the script sees (`frame`, `frames`, and
    `time` = (frame - 1) / fps seconds); see docs/animation.md. Meshes are parsed once per
    process however many times a scene is loaded."""
    cache = assets if assets is not None else RecordingAssetCache(asset_search_path(asset_path))
    if isinstance(cache, RecordingAssetCache):
        cache.found = []   # a cache shared by the frames of an animation: this run's files only
    g = frame_globals(frame, frames, fps)
    run = ScriptRun(scene, bounds=bounds, assets=cache, globals=g)
    jobs = run.run()
    files = [f for _, f in run.chunks.values() if f is not None]
    # Every asset lookup goes through find(), also for meshes parsed on an earlier frame.
    files += [f for f in getattr(cache, "found", []) if f not in files]
    folders = tuple(asset_path) if asset_path else tuple(str(d) for d in cache.search_path)
    return LoadedScene(jobs, Path(scene), g, files, bounds=bounds, fps=float(fps), asset_path=folders)


def settings_from(overrides: dict) -> RenderSettings:
    """RenderSettings from keyword overrides; `size=(w, h)` or `size='WxH'` sets both.
    An unknown name raises TypeError with a suggestion."""
    names = [f.name for f in dataclasses.fields(RenderSettings)]
    kw = dict(overrides)
    size = kw.pop("size", None)
    if size is not None:
        if isinstance(size, str):
            import argparse

            from raytracer.cli import _size
            try:
                size = _size(size)
            except argparse.ArgumentTypeError as e:
                raise ValueError(f"size: {e}") from None
        kw["width"], kw["height"] = int(size[0]), int(size[1])
    for k in kw:
        if k not in names:
            raise TypeError(f"render() got an unknown setting '{k}'{did_you_mean(k, names + ['size'])}")
    return RenderSettings(**kw)


def pixel_settings(scene: LoadedScene, index: int, settings: RenderSettings) -> dict:
    """The settings that decide an image's pixels (not threads, not where it is written):
    recorded in the file's provenance and hashed by `rt batch`."""
    job = scene[index]
    overrides = {k: v for k, v in dataclasses.asdict(settings).items() if v is not None and k != "threads"}
    return {"index": index, "bounds": scene.bounds, "overrides": overrides, "options": job.options,
            "globals": scene.globals}


def provenance_for(scene: LoadedScene, index: int, settings: RenderSettings, result: RenderResult,
                   seconds: float, tiles: int = 1) -> dict[str, str]:
    from raytracer.imageio.metadata import provenance
    seed = resolve(scene[index], settings).seed
    extra = {"tiles": tiles} if tiles > 1 else {}
    return provenance(scene=str(scene.path), scene_hash=scene.scene_hash, width=result.width,
                      height=result.image.shape[0], spp=result.spp, seed=seed, seconds=seconds,
                      settings=pixel_settings(scene, index, settings), animation=scene.globals, **extra)


def render(scene: str | Path | LoadedScene, *, index: int = 0, output: str | Path | None = None,
           bounds: bool = False, asset_path: list[str] | None = None, frame: int = 1, frames: int = 1,
           fps: float = 24.0, scheduler=None, tiles: int | None = None, **overrides) -> np.ndarray:
    """Render the `index`-th gr.render call of a scene and return it as (H, W, 3) float32
    linear RGB.

    scene: a script path, or what load() returned (then bounds, asset_path and the frame
        arguments are the ones it was loaded with).
    output: also write the image there (.png or .exr, with provenance metadata).
    overrides: RenderSettings fields: size=(w, h) or 'WxH', width, height, spp, seed,
        max_depth, background=((r,g,b), (r,g,b)) or an environment image path, threads
        (0: every core), and the render options (sampler, filter, lens, shutter, min_spp,
        noise_threshold, ...; docs/cli.md, "From Python").
    scheduler: a Dask scheduler address ('tcp://host:8786') or a distributed.Client:
        render on its workers in `tiles` row bands (default 2 per worker); the pixels are
        identical to a local render (docs/distributed.md).
    """
    if not isinstance(scene, LoadedScene):
        scene = load(scene, bounds=bounds, asset_path=asset_path, frame=frame, frames=frames, fps=fps)
    if not 0 <= index < len(scene):
        raise IndexError(f"index {index}: the scene has {len(scene)} gr.render call(s)")
    settings = settings_from(overrides)
    if output is not None:
        from raytracer.imageio.write import check_writable
        if not str(output).lower().endswith((".png", ".exr")):
            raise RtError(f"output: a file name ending in .png or .exr expected, got '{output}'")
        check_writable(output)
        if str(output).lower().endswith(".exr"):
            settings = dataclasses.replace(settings, aovs=True)   # EXR files carry the AOV layers, as with rt
    t0 = time.perf_counter()
    if scheduler is not None:
        from raytracer.distributed import render_tiled
        result, n_tiles = render_tiled(scene, index, settings, scheduler, tiles)
    else:
        result, n_tiles = render_job(scene[index], settings), 1
        if not result.complete:
            raise KeyboardInterrupt   # render_job kept the passes done; a caller of render() wants the stop
    if output is not None:
        from raytracer.imageio.write import write_image
        write_image(output, result.image, layers=result.layers, **tone_for(scene[index], settings),
                    metadata=provenance_for(scene, index, settings, result, time.perf_counter() - t0, n_tiles))
    return result.image


__all__ = ["LoadedScene", "RenderJob", "RenderResult", "RenderSettings", "RtError", "load", "render"]

