"""Loading a scene script: `load()` runs it with the animation globals and returns a
`LoadedScene`, its gr.render calls plus what the image's provenance and `rt batch` need (the
files it read and their hashes); `provenance_for` makes that metadata for one image.

Everything that renders a loaded scene builds on this module: the API (api.py re-exports it),
`rt` (cli.py), the batch units (batch/units.py) and the Dask workers (distributed/), so it
imports none of them."""
from __future__ import annotations

import ctypes
import dataclasses
import gc
from pathlib import Path

from raytracer.access import Access
from raytracer.animation import frame_globals
from raytracer.batch.hashing import RecordingAssetCache, file_sha256, files_hash
from raytracer.driver import RenderResult, RenderSettings, resolve
from raytracer.imageio.metadata import provenance
from raytracer.lua.reach import warn_unreached
from raytracer.lua.runtime import ScriptRun
from raytracer.scene.assets import AssetCache, asset_search_path
from raytracer.scene.job import RenderJob


class LoadedScene(list):
    """What a scene script made: a list of its gr.render calls (RenderJob, in order), plus
    `path`, `globals` (the frame, time and frames the script saw), `fps`, `bounds`,
    `asset_path`, `access` (what it was allowed to read: raytracer/access.py), `files` (every
    file it read: the script, Lua modules, meshes), `digests` (their sha256) and `scene_hash`."""

    def __init__(self, jobs: list[RenderJob], path: Path, globals: dict, files: list[Path], *, bounds: bool,
                 fps: float, asset_path: tuple[str, ...], access: Access | None = None):
        super().__init__(jobs)
        self.path = path
        self.globals = globals
        self.files = files
        self.bounds = bounds
        self.fps = fps                    # with bounds and asset_path: enough to load it again elsewhere
        self.asset_path = asset_path
        self.access = access
        self.digests = [file_sha256(f) for f in files]
        self.scene_hash = files_hash(self.digests)


def load(scene: str | Path, *, bounds: bool = False, asset_path: list[str] | None = None,
         assets: AssetCache | None = None, frame: int = 1, frames: int = 1,
         fps: float = 24.0, keep_sources: bool = False, allow_read: list[str] | None = None,
         access: Access | None = None, shutter: tuple[float, float] | None = None) -> LoadedScene:
    """Run a scene script and return its gr.render calls (a LoadedScene, a list of RenderJob).

    The script may read files in its own folder, the folders of the Lua files it loads, the
    current directory, the asset path and the folders in allow_read, as with `rt`
    (docs/cli.md, "What a scene may read and write"); `access` is the policy itself
    (raytracer.access.Access: what `rt` and `rt batch` pass), widened by allow_read.

    frame, frames, fps: the animation globals the script sees (`frame`, `frames`, and
    `time` = (frame - 1) / fps seconds); see docs/animation.md. shutter: the render's shutter
    when it overrides the script's (the steps of keyframed nodes' motion blur are made as the
    script runs: scene/keyframe_steps.py). Meshes are parsed once per
    process however many times a scene is loaded. keep_sources keeps the script's DAG (its
    Lua state) for the instances' names and lines (FlatScene.instance_source, rt explain);
    otherwise it is freed here, and its memory with it."""
    cache = assets if assets is not None else RecordingAssetCache(asset_search_path(asset_path))
    if isinstance(cache, RecordingAssetCache):
        cache.found = []   # a cache shared by the frames of an animation: this run's files only
    access = Access.make(allow_read, by="python") if access is None else access.widened(read=allow_read)
    g = frame_globals(frame, frames, fps)
    run = ScriptRun(scene, bounds=bounds, assets=cache, globals=g, access=access, shutter=shutter)
    jobs = run.run()
    warn_unreached(run.gr.dag)   # once per script run, not per render
    files = [f for _, f in run.chunks.values() if f is not None]
    # Every asset lookup goes through find(), also for meshes parsed on an earlier frame.
    files += [f for f in getattr(cache, "found", []) if f not in files]
    folders = tuple(asset_path) if asset_path else tuple(str(d) for d in cache.search_path)
    loaded = LoadedScene(jobs, Path(scene), g, files, bounds=bounds, fps=float(fps), asset_path=folders,
                         access=access)
    if keep_sources:
        loaded.sources = run.gr.dag
    else:
        release(run)
    return loaded


def release(run: ScriptRun) -> None:
    """Frees a finished script's Lua state now, and gives its memory back to the system
    (a 10^6-node DAG is hundreds of MB in many small blocks, which malloc keeps otherwise)."""
    run.release()
    del run
    gc.collect()
    try:
        ctypes.CDLL(None).malloc_trim(0)
    except (OSError, AttributeError):   # not glibc
        pass


def pixel_settings(scene: LoadedScene, index: int, settings: RenderSettings) -> dict:
    """The settings that decide an image's pixels (not threads, not where it is written):
    recorded in the file's provenance and hashed by `rt batch`."""
    job = scene[index]
    overrides = {k: v for k, v in dataclasses.asdict(settings).items() if v is not None and k != "threads"}
    return {"index": index, "bounds": scene.bounds, "overrides": overrides, "options": job.options,
            "globals": scene.globals}


def provenance_for(scene: LoadedScene, index: int, settings: RenderSettings, result: RenderResult,
                   seconds: float, tiles: int = 1) -> dict[str, str]:
    """The provenance metadata of the `index`-th image of `scene` (imageio/metadata.py). The
    image of an interrupted render says it is partial and has the samples it finished."""
    seed = resolve(scene[index], settings).seed
    extra = {"tiles": tiles} if tiles > 1 else {}
    if not result.complete:
        extra.update(partial=True, spp_requested=result.spp)
    if result.denoised:
        from raytracer.denoise import version  # deferred: pyoidn, only for a denoised image
        extra.update(denoised="true", denoiser=version(), denoise_time=f"{result.denoise_seconds:.3f}")
    return provenance(scene=str(scene.path), scene_hash=scene.scene_hash, width=result.width,
                      height=result.image.shape[0], spp=result.spp if result.complete else result.spp_done,
                      seed=seed, seconds=seconds, settings=pixel_settings(scene, index, settings),
                      animation=scene.globals, **extra)
