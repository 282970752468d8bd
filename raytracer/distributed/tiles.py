"""One image in row bands over Dask workers. A band rendered alone is, pixel for pixel,
the same rows of a full render (the jitter is a function of the global sample index), so
the assembled image is bit-identical to a local render. Each band is one Dask task: when
a worker dies, the scheduler runs its tasks again elsewhere, and the client takes each
band's result exactly once (checked: every row is covered once). The bands' layers (the
EXR's AOVs) are assembled too; with denoise the client denoises the assembled image, since
the denoiser looks across band edges, so the result is a local render's, bit for bit."""
from __future__ import annotations

import socket
import time
import uuid
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from raytracer import denoise, npr
from raytracer.access import Access
from raytracer.distributed.client import connected, worker_count
from raytracer.driver import RenderResult, RenderSettings, build_core_scene, core_shutter, render_job, resolve
from raytracer.errors import RtError
from raytracer.loading import LoadedScene, load


@dataclass(frozen=True)
class TileSpec:
    scene: str                  # absolute path, the same on every worker
    scene_hash: str             # what the client loaded; a worker seeing other files refuses
    bounds: bool
    asset_path: tuple[str, ...]
    frame: int
    frames: int
    fps: float
    index: int
    settings: RenderSettings
    rows: tuple[int, int]
    access: Access | None = None   # what the scene may read: the client's policy


def split_rows(height: int, tiles: int) -> list[tuple[int, int]]:
    """`tiles` row bands as even as possible (fewer when the image has fewer rows)."""
    n = max(1, min(tiles, height))
    edges = [round(i * height / n) for i in range(n + 1)]
    return [(edges[i], edges[i + 1]) for i in range(n)]


# Scenes loaded on this worker process, newest last: the tiles of one image share one load.
_LOADED: dict[tuple, LoadedScene] = {}
_KEEP = 4


def _scene_for(spec: TileSpec) -> LoadedScene:
    key = (spec.scene, spec.scene_hash, spec.bounds, spec.asset_path, spec.frame, spec.frames, spec.fps, spec.access,
           spec.settings.shutter)
    scene = _LOADED.pop(key, None)
    if scene is None:
        scene = load(spec.scene, bounds=spec.bounds, asset_path=list(spec.asset_path), frame=spec.frame,
                     frames=spec.frames, fps=spec.fps, access=spec.access, shutter=spec.settings.shutter)
        if scene.scene_hash != spec.scene_hash:
            raise RtError(f"the files this worker ({socket.gethostname()}) reads differ from the client's "
                          f"(scene hash {scene.scene_hash[:12]} != {spec.scene_hash[:12]})", spec.scene)
    _LOADED[key] = scene
    while len(_LOADED) > _KEEP:
        _LOADED.pop(next(iter(_LOADED)))
    return scene


def render_tile(spec: TileSpec) -> tuple[tuple[int, int], np.ndarray, dict, dict, float, tuple[bool, float]]:
    """On a worker: the band's pixels, layers, ray counts, seconds, and whether it is denoised
    (a band that is the whole image is) with the seconds that took."""
    settings = spec.settings
    if settings.threads == 0:
        settings = RenderSettings(**{**vars(settings), "threads": 1})   # the worker's threads are the parallelism
    result = render_job(_scene_for(spec)[spec.index], settings, rows=spec.rows)
    return spec.rows, result.image, result.layers, result.rays, result.seconds, (result.denoised,
                                                                                 result.denoise_seconds)


def render_tiled(scene: LoadedScene, index: int, settings: RenderSettings, scheduler, tiles: int | None = None
                 ) -> tuple[RenderResult, int]:
    """Render `scene[index]` (a LoadedScene) in row bands on the scheduler's workers."""
    from distributed import as_completed  # deferred: Dask is optional, and 0.7 s to import
    job = scene[index]
    r = resolve(job, settings)
    width, height, spp = r.width, r.height, r.spp
    if r.denoise:
        denoise.check(settings.threads)   # here, before the workers render
    with connected(scheduler) as client:
        bands = split_rows(height, tiles or 2 * worker_count(client))
        base = {"scene": str(Path(scene.path).resolve()), "scene_hash": scene.scene_hash, "bounds": scene.bounds,
                "asset_path": scene.asset_path, "frame": scene.globals["frame"],
                "frames": scene.globals["frames"], "fps": scene.fps, "index": index, "settings": settings,
                "access": scene.access}
        token = uuid.uuid4().hex[:12]
        futures = [client.submit(render_tile, TileSpec(**base, rows=b), key=f"rt-tile-{token}-{i}", pure=False)
                   for i, b in enumerate(bands)]
        image = np.zeros((height, width, 3), np.float32)
        layers: dict[str, np.ndarray] = {}
        denoised = (False, 0.0)
        covered = np.zeros(height, np.int32)
        rays: dict[str, int] = {}
        seconds = 0.0
        for future in as_completed(futures, loop=client.loop):
            (y0, y1), band, band_layers, band_rays, secs, denoised = future.result()
            image[y0:y1] = band
            for name, a in band_layers.items():
                if name not in layers:
                    layers[name] = np.zeros((height, *a.shape[1:]), a.dtype)
                layers[name][y0:y1] = a
            covered[y0:y1] += 1
            for k, v in band_rays.items():
                rays[k] = rays.get(k, 0) + int(v)
            seconds += secs
        if not (covered == 1).all():
            raise RuntimeError(f"tiles covered rows {np.flatnonzero(covered != 1)[:5]}... "
                               f"{'twice' if covered.max() > 1 else 'never'}")
    # Every band finished (a stopped band raises instead), so the image is complete.
    result = RenderResult(image, width, height, spp, rays, seconds, passes_done=1, passes_total=1, spp_done=spp,
                          layers=layers, denoised=denoised[0], denoise_seconds=denoised[1])
    if r.denoise and not result.denoised:
        t0 = time.perf_counter()
        result.image = denoise.denoise_layers(layers, settings.threads)
        result.denoised, result.denoise_seconds = True, time.perf_counter() - t0
    if r.npr is not None:   # the lines and strokes look across the bands' edges
        result.image = npr.finish(result.image, npr.resolve(r.npr), build_core_scene(job, r.tonemap, r.medium),
                                  job.camera(width, height, r.lens), 0.5 * sum(core_shutter(r.shutter)),
                                  settings.threads, r.exposure)
    return result, len(bands)

