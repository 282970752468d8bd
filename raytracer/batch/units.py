"""A unit of batch work: one frame of one job's scene, all its gr.render calls. The same
function renders a unit in this process or on a Dask worker; files are written only by
the process that runs the batch, so a worker that dies leaves nothing half-written."""
from __future__ import annotations

import dataclasses
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from raytracer import __version__
from raytracer.access import Access
from raytracer.animation import frame_output
from raytracer.batch.hashing import settings_hash
from raytracer.driver import RenderSettings, render_job, tone_for
from raytracer.loading import load, provenance_for
from raytracer.options import output_names


@dataclass(frozen=True)
class UnitSpec:
    job: str                   # the job's name, for messages and the report
    scene: str                 # absolute path
    frame: int
    frames: int
    fps: float
    animated: bool             # the job has a frame range (names get frame numbers)
    bounds: bool
    asset_path: tuple[str, ...]
    settings: RenderSettings
    output: str | None         # absolute pattern, or None: the script's names
    reference: str | None
    base_dir: str              # where the script's own output names are relative to
    access: Access | None = None   # what the scene may read and write (made by the batch's process)

    @property
    def key(self) -> str:
        """The content key of everything but the files the scene reads (the state file
        keeps those with their hashes): change any of these and the unit is rendered again.
        (Not `access`: it decides whether the unit renders, never its pixels.)"""
        s = {k: v for k, v in vars(self.settings).items() if v is not None and k != "threads"}
        return settings_hash({"rt": __version__, "scene": self.scene, "frame": self.frame, "frames": self.frames,
                              "fps": self.fps, "animated": self.animated, "bounds": self.bounds,
                              "asset_path": list(self.asset_path), "settings": s, "output": self.output,
                              "base_dir": self.base_dir})


@dataclass
class RenderedImage:
    name: str                  # the file to write
    image: np.ndarray
    metadata: dict[str, str]
    seconds: float
    width: int
    height: int
    spp: int
    reference: str | None
    layers: dict = field(default_factory=dict)   # EXR layers (AOVs, samples)
    tone: dict = field(default_factory=dict)     # write_image's tone-curve keywords (PNG)


@dataclass
class UnitResult:
    spec: UnitSpec
    images: list[RenderedImage] = field(default_factory=list)
    deps: list[tuple[str, str]] = field(default_factory=list)   # (file, sha256) the scene read


def names_for(spec: UnitSpec, script_names: list[str], pattern: str | None) -> list[str]:
    """Output (or reference) files of a unit's gr.render calls, as `rt --frames` names them."""
    if pattern is None:
        names = [str(Path(spec.base_dir) / n) for n in script_names]
        return [frame_output(n, spec.frame, spec.animated) for n in names]
    return output_names(frame_output(pattern, spec.frame, spec.animated) if spec.animated else pattern,
                        script_names)


def render_unit(spec: UnitSpec, render_image=None) -> UnitResult:
    """Load the frame's scene and render each gr.render call (on any process).
    `render_image(scene, index, settings) -> (RenderResult, tiles)` renders one image;
    the default renders it here, in one piece."""
    settings = spec.settings
    if settings.threads == 0 and _on_dask_worker():
        settings = RenderSettings(**{**vars(settings), "threads": 1})   # the worker's threads are the parallelism
    scene = load(spec.scene, bounds=spec.bounds, asset_path=list(spec.asset_path), frame=spec.frame,
                 frames=spec.frames, fps=spec.fps, access=spec.access, shutter=settings.shutter)
    script_names = [j.output for j in scene]
    names = names_for(spec, script_names, spec.output)
    if spec.output is None:   # the scene's own names: only where it may write (a job's output: anywhere)
        for job, name in zip(scene, names):
            scene.access.check_write(name, spec.scene, job.where)
    refs = names_for(spec, script_names, spec.reference) if spec.reference else [None] * len(names)
    out = UnitResult(spec, deps=[(str(f), d) for f, d in zip(scene.files, scene.digests)])
    for index, (name, ref) in enumerate(zip(names, refs)):
        t0 = time.perf_counter()
        # EXR files get the AOV layers, as with `rt`.
        image_settings = dataclasses.replace(settings, aovs=name.lower().endswith(".exr"))
        result, tiles = (render_image or _render_here)(scene, index, image_settings)
        if not result.complete:
            raise KeyboardInterrupt
        secs = time.perf_counter() - t0
        meta = provenance_for(scene, index, image_settings, result, secs, tiles)
        meta["rt.job"] = spec.job
        out.images.append(RenderedImage(name, result.image, meta, secs, result.width, result.height,
                                        result.spp, ref, result.layers, tone_for(scene[index], image_settings)))
    return out


def _render_here(scene, index: int, settings: RenderSettings):
    return render_job(scene[index], settings), 1


def _on_dask_worker() -> bool:
    try:
        from distributed import get_worker  # deferred: Dask is optional, and 0.7 s to import
        get_worker()
        return True
    except (ImportError, ValueError):
        return False
