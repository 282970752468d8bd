"""Rendering one captured gr.render call: build the core scene, hand it film samples in
large batches, reconstruct pixels. Python owns sampling; the core owns tracing."""
from __future__ import annotations

import time
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field

import numpy as np

from raytracer import _core
from raytracer.errors import SceneError
from raytracer.sampling.film import box_filter
from raytracer.sampling.samplers import FilmSampler
from raytracer.scene.job import RenderJob

# The classic "quiet vertical gradient" behind everything (linear RGB), top and bottom.
DEFAULT_BACKGROUND = ((0.24, 0.30, 0.42), (0.03, 0.03, 0.05))
DEFAULT_MAX_DEPTH = 5
BATCH_SAMPLES = 1 << 20      # samples handed to the core per call


@dataclass
class RenderSettings:
    """What the command line (or a script) overrides; None keeps the scene's value."""
    width: int | None = None
    height: int | None = None
    spp: int | None = None
    seed: int | None = None
    max_depth: int | None = None
    background: tuple | None = None   # (top RGB, bottom RGB)
    threads: int = 0          # 0: every core


@dataclass
class RenderResult:
    image: np.ndarray            # (H, W, 3) float32 linear RGB
    width: int
    height: int
    spp: int
    rays: dict = field(default_factory=dict)
    seconds: float = 0.0
    rows_done: int = 0

    @property
    def ray_count(self) -> int:
        return int(sum(self.rays.values()))


def _available_memory() -> int:
    try:
        with open("/proc/meminfo") as f:
            for line in f:
                if line.startswith("MemAvailable:"):
                    return int(line.split()[1]) * 1024
    except OSError:
        pass
    return 1 << 62


def check_memory(job: RenderJob, width: int, height: int, spp: int) -> None:
    """Refuse, before allocating, an image that cannot fit in memory."""
    pixels = width * height
    batch = min(pixels * spp, max(BATCH_SAMPLES, width * spp))
    need = pixels * 3 * 4 * 2 + pixels * 3 + batch * (2 * 4 + 3 * 4) * 2
    have = _available_memory()
    if need > have:
        raise SceneError(f"gr.render: an image of {width}x{height} pixels at {spp} spp needs about "
                         f"{need / 2**30:.1f} GiB, more than the {have / 2**30:.1f} GiB of memory available",
                         job.where.path, job.where.line)


def build_core_scene(job: RenderJob) -> "_core.Scene":
    flat = job.flat
    scene = _core.Scene()
    if len(flat.shape_kinds):
        scene.add_shapes(flat.shape_kinds, flat.shape_matrices, flat.shape_materials)
    for g in flat.mesh_groups:
        scene.add_mesh_instances(g.mesh, g.matrices, g.materials)
    scene.set_materials(flat.material_rows())
    scene.set_lights(np.array([l.row() for l in job.lights], dtype=np.float64).reshape(-1, 9))
    return scene


def render_job(job: RenderJob, settings: RenderSettings | None = None, progress=None,
               rows: tuple[int, int] | None = None) -> RenderResult:
    """Render `job`; `progress(rows)` is called with the rows done after each batch. On
    KeyboardInterrupt the rows finished so far are returned (rows_done says how many).
    `rows=(y0, y1)` renders only image rows y0..y1 (a tile): the result's image and height
    hold just those rows, pixel for pixel the same as those rows of a full render."""
    s = settings or RenderSettings()
    width = s.width or job.width
    height = s.height or job.height
    spp = s.spp or job.options.get("spp", 1)
    seed = s.seed if s.seed is not None else job.options.get("seed", 0)
    max_depth = s.max_depth if s.max_depth is not None else job.options.get("max_depth", DEFAULT_MAX_DEPTH)
    top, bottom = s.background or job.options.get("background", DEFAULT_BACKGROUND)
    r0, r1 = rows if rows is not None else (0, height)
    if not 0 <= r0 < r1 <= height:
        raise ValueError(f"rows {rows} outside the image's 0..{height}")
    check_memory(job, width, r1 - r0, spp)

    start = time.perf_counter()
    scene = build_core_scene(job)
    camera = job.camera(width, height)
    options = {"ambient": job.ambient, "background_top": top, "background_bottom": bottom,
               "max_depth": max_depth, "threads": s.threads}
    sampler = FilmSampler(width, spp, seed)
    image = np.zeros((r1 - r0, width, 3), dtype=np.float32)
    rays = {"primary": 0, "shadow": 0, "secondary": 0}
    rows_per_batch = max(1, BATCH_SAMPLES // (width * spp))
    batches = [(y, min(r1, y + rows_per_batch)) for y in range(r0, r1, rows_per_batch)]

    def reconstruct(y0: int, y1: int, radiance: np.ndarray) -> int:
        image[y0 - r0:y1 - r0] = box_filter(radiance, width, spp)
        return y1 - r0

    # One helper thread makes the next batch's samples and filters the last batch's
    # radiance while the core (GIL released) traces the current one; two sets of buffers
    # alternate between them, allocated once.
    n_max = rows_per_batch * width * spp
    film_buffers = [np.empty((n_max, 2), np.float32) for _ in range(2)]
    radiance_buffers = [np.empty((n_max, 3), np.float32) for _ in range(2)]

    def make_samples(i: int) -> np.ndarray:
        y0, y1 = batches[i]
        return sampler.samples(y0, y1, film_buffers[i % 2][:(y1 - y0) * width * spp])

    rows_done = 0
    with ThreadPoolExecutor(max_workers=1) as helper:
        next_samples = helper.submit(make_samples, 0)
        filtering = None
        try:
            for i, (y0, y1) in enumerate(batches):
                film_xy = next_samples.result()
                if i + 1 < len(batches):
                    next_samples = helper.submit(make_samples, i + 1)
                out = radiance_buffers[i % 2][:len(film_xy)]
                radiance, counts = _core.render_whitted(scene, camera, film_xy, options, out)
                for k in rays:
                    rays[k] += counts[k]
                if filtering is not None:
                    rows_done = filtering.result()
                    if progress:
                        progress(rows_done)
                filtering = helper.submit(reconstruct, y0, y1, radiance)
            rows_done = filtering.result()
            if progress:
                progress(rows_done)
        except KeyboardInterrupt:
            # The last batch handed to the helper has its radiance already: let its filter
            # finish (milliseconds) so rows_done counts every row written into `image`.
            if filtering is not None:
                rows_done = filtering.result()
    return RenderResult(image, width, r1 - r0, spp, rays, time.perf_counter() - start, rows_done)
