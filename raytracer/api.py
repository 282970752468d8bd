"""The Python API the CLI is built on: `load()` a scene script, `render()` it."""
from __future__ import annotations

from pathlib import Path

import numpy as np

from raytracer.lua.runtime import ScriptRun
from raytracer.render import RenderResult, RenderSettings, render_job
from raytracer.scene.assets import AssetCache, asset_search_path
from raytracer.scene.job import RenderJob


def load(scene: str | Path, *, bounds: bool = False, asset_path: list[str] | None = None,
         assets: AssetCache | None = None) -> list[RenderJob]:
    """Run a scene script; returns its gr.render calls (scene, camera, lights), in order."""
    return ScriptRun(scene, bounds=bounds, assets=assets or AssetCache(asset_search_path(asset_path))).run()


def render(scene: str | Path, *, index: int = 0, bounds: bool = False, **overrides) -> np.ndarray:
    """Render the `index`-th gr.render call of a scene script and return (H, W, 3) float32
    linear RGB. `overrides` are RenderSettings fields: width, height, spp, seed,
    max_depth, threads, and the render options (sampler, filter, lens, shutter, ...;
    docs/cli.md, "From Python"). Writes no file."""
    jobs = load(scene, bounds=bounds)
    return render_job(jobs[index], RenderSettings(**overrides)).image


__all__ = ["load", "render", "RenderJob", "RenderResult", "RenderSettings"]
