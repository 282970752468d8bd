"""Rendering one captured gr.render call: build the core scene, then ask the core for
batches of samples: which pixels, which sample indices. The core makes the samples' values,
traces them and splats them into the film it holds (`_core.Integrator.render`, one call a
batch). Python owns what drives sampling: passes, adaptive stops, row bands, progress,
previews and interruption (docs/sampling.md describes the design).

A render is a sequence of progressive passes: pass 1 gives every pixel its first samples,
pass 2 the next ones, and so on (1, 1, 2, 4, 8, ... samples a pixel, doubling up to spp).
After each pass the image is resolved; that is what a preview shows and what Ctrl-C keeps.
With a noise threshold a pixel leaves the passes once its own samples say it is smooth
enough (a decision that depends only on that pixel's earlier samples, never on timing).
"""
from __future__ import annotations

import dataclasses
import math
import time
from dataclasses import dataclass, field, make_dataclass

import numpy as np

from raytracer import _core, denoise, memory, npr, radiosity, settings
from raytracer.errors import RtError, SceneError, warn_scene
from raytracer.imageio.read import read_environment
from raytracer.sampling.film import Film
from raytracer.sampling.filters import FilterSpec, parse_filter
from raytracer.sampling.samplers import CameraSampler
from raytracer.scene.job import RenderJob
from raytracer.scene.materials import light_table, material_table, media_table
from raytracer.settings import SETTINGS, Type

# Samples the core takes per call. Big enough that a call's fixed costs vanish (a call is
# 0.1-0.3 s of tracing), small enough that Ctrl-C, which Python sees between calls, is
# answered within about a second, and that the core's per-batch buffers (about 20 bytes a
# sample, 48 with AOVs) stay small: a fresh process pays about 3.5 ms per MB the first time
# it touches memory here.
BATCH_SAMPLES = 1 << 18
BATCH_FLOATS = 2 + 3         # a sample's film x, y and radiance between tracing and splatting
AOV_FLOATS = 7               # albedo RGB, normal xyz, distance
PASS_CAP = 64                # samples a pixel in one progressive pass, at most
NPR_PIXEL_BYTES = 512        # npr's hatching and painterly passes: float64 images and strokes, a pixel
NPR_BAND_BYTES = 16 * 200    # the outlines' geometry buffer: 16 rays a pixel, 44 bytes each and what edges take


# The Python value of each kind of setting (the Lua layer's and the parsers' results).
_TYPES = {Type.integer: "int", Type.number: "float", Type.choice: "str", Type.background: "tuple | str",
          Type.filter: "FilterSpec", Type.table: "dict", Type.interval: "tuple", Type.boolean: "bool",
          Type.medium: "Medium", Type.colour: "tuple"}

# What the command line (or a script) overrides; None keeps the scene's value. A field a
# render setting (the core's schema, raytracer/settings.py; `lens`: its fields merged over
# the scene's lens table), and the image size, the threads and what a render also makes.
# Both classes are pickled (Dask) by their place here (__module__).
RenderSettings = make_dataclass("RenderSettings", [
    ("width", "int | None", field(default=None)), ("height", "int | None", field(default=None)),
    *[(name, f"{_TYPES[s.type]} | None", field(default=None)) for name, s in SETTINGS.items()],
    ("threads", int, field(default=0)),              # 0: every core
    ("aovs", bool, field(default=False)),            # also resolve albedo, normal, depth (EXR layers)
    ("preview_every", float, field(default=10.0)),   # seconds between calls of render_job's `preview`
    ("radiosity_file", "str | None", field(default=None)),   # radiosity: the solution's file (read if current, else written)
], namespace={"__module__": __name__, "__doc__": "What the command line (or a script) overrides; None keeps the scene's value "
                         "(raytracer.settings.SETTINGS lists the render settings). tonemap and exposure are "
                         "the PNG's (see tone_for), not the render's."})


@dataclass
class RenderResult:
    image: np.ndarray            # (H, W, 3) float32 linear RGB
    width: int
    height: int
    spp: int                     # the most samples a pixel could take
    rays: dict = field(default_factory=dict)
    seconds: float = 0.0
    passes_done: int = 0
    passes_total: int = 0
    spp_done: int = 0            # samples a pixel had when the last finished pass ended (at most)
    layers: dict = field(default_factory=dict)   # EXR layers: samples, and albedo/normal/depth when asked
    y0: int = 0                  # the rows rendered: y0 .. y0 + height of the full image
    denoised: bool = False       # image is OIDN's (denoise=true); layers['noisy'] the render's own
    denoise_seconds: float = 0.0   # spent denoising (the last image's, and every preview's)
    prepass: dict = field(default_factory=dict)   # radiosity: its solution's figures (seconds, loaded, elements, ...)

    @property
    def complete(self) -> bool:
        return self.passes_done == self.passes_total

    @property
    def ray_count(self) -> int:
        return int(sum(self.rays.values()))


# Every render setting after the overrides, the scene's table and the defaults; and the size.
Resolved = make_dataclass("Resolved", [("width", int), ("height", int),
                                       *[(name, _TYPES[s.type]) for name, s in SETTINGS.items()]],
                          namespace={"__module__": __name__, "__doc__": "Every render option after the settings, the scene's table and "
                                                "the defaults (tonemap, exposure: the PNG's, not the render's)."})


def tone_for(job: RenderJob, settings: RenderSettings | None = None) -> dict:
    """write_image's tone-curve keywords for a job's PNG: the override, else the scene's
    options table, else the classic clamp at exposure 0. EXR files ignore them."""
    r = resolve(job, settings or RenderSettings())
    return {"tonemap": r.tonemap, "exposure": r.exposure}


def resolve(job: RenderJob, s: RenderSettings) -> Resolved:
    """The override, else the scene's options table, else the schema's default under the
    integrator chosen so (max_depth and tonemap differ by integrator)."""
    o = job.options

    def pick(name, integrator):
        v = getattr(s, name)
        return v if v is not None else o.get(name, settings.default(name, integrator))

    integrator = pick("integrator", "whitted")
    values = {name: pick(name, integrator) for name in SETTINGS}
    for name, x in values.items():
        if SETTINGS[name].type == Type.boolean and not isinstance(x, (bool, np.bool_)):
            raise TypeError(f"{name}: True or False expected, got {x!r}")   # an API caller's (the parsers check theirs)
        m = SETTINGS[name].maximum   # the core's limits a parser cannot see (e.g. photons)
        if m is not None and x > m:
            raise SceneError(f"gr.render: {name}: at most {m} expected, got {x}", job.where.path, job.where.line)
    if isinstance(values["filter"], str):
        values["filter"] = parse_filter(values["filter"])
    values["lens"] = {**o.get("lens", {}), **(s.lens or {})}
    values["radiosity"] = {**o.get("radiosity", {}), **(s.radiosity or {})}
    values["mlt"] = {**o.get("mlt", {}), **(s.mlt or {})}
    values["bdpt"] = {**o.get("bdpt", {}), **(s.bdpt or {})}
    values["min_spp"] = min(values["spp"], values["min_spp"])
    return Resolved(width=s.width or job.width, height=s.height or job.height, **values)


def pass_sizes(spp: int, first: int = 1) -> list[int]:
    """Samples a pixel per pass: `first`, then doubling what is done (at most PASS_CAP), up
    to spp in all. Doubling keeps the passes few (each ends with a snapshot of the film);
    the cap keeps the work Ctrl-C can lose, and the time between previews, bounded."""
    sizes, done = [], 0
    while done < spp:
        n = min(spp - done, first if not sizes else min(done, PASS_CAP))
        sizes.append(n)
        done += n
    return sizes


def check_memory(job: RenderJob, width: int, height: int, spp: int, npr_passes: bool = False) -> None:
    """Refuse, before allocating, an image that cannot fit in memory (raytracer/memory.py:
    the least of MemAvailable, ulimit -v, a cgroup's limit and RT_MEMORY_LIMIT)."""
    pixels = width * height
    batch = min(pixels * spp, max(BATCH_SAMPLES, width))
    # Film sums and their snapshot (4 + 3 + 8 doubles each, and 4 for denoising's beauty),
    # resolved images and layers, the core's per-sample buffers.
    need = pixels * (2 * 19 * 8 + 6 * 3 * 4) + batch * (BATCH_FLOATS + AOV_FLOATS) * 4
    if npr_passes:   # npr's passes: a few float64 images, and a band of the outlines' rays
        need += pixels * NPR_PIXEL_BYTES + width * npr.BAND_ROWS * NPR_BAND_BYTES
    refused = memory.refusal(need, f"gr.render: an image of {width}x{height} pixels at {spp} spp")
    if refused:
        raise SceneError(refused, job.where.path, job.where.line)


def build_core_scene(job: RenderJob, tonemap: str | None = None, fog=None) -> _core.Scene:
    """The core's scene of `job`. tonemap: the output curve the image will be written with
    (the resolved one); 'auto' image textures are read as stored under the linear 'clamp'
    and decoded from sRGB under the others (default: the job's own resolved curve). fog:
    the medium filling space (the resolved `medium`; default: the job's own)."""
    flat = job.flat
    if flat.released:
        raise RuntimeError("this job's shapes were handed to a core scene already (FlatScene.single_use): "
                           "load the scene again to build another")
    scene = _core.Scene()
    if len(flat.shape_kinds):
        scene.add_shapes(flat.shape_kinds, flat.shape_matrices, flat.shape_materials, flat.shape_params,
                         flat.shape_end_matrices, flat.shape_param_start, flat.shape_steps)
        if flat.single_use:   # the core holds its own copy now (see FlatScene.single_use)
            flat.shape_matrices = flat.shape_end_matrices = flat.shape_params = None
            flat.released = True
    for i, c in enumerate(flat.csg_groups):
        end = flat.csg_end_matrices[i] if i < len(flat.csg_end_matrices) else None
        scene.add_csg(c.nodes, c.root, c.leaf_kinds, c.leaf_matrices, c.leaf_materials, c.leaf_params,
                      c.leaf_meshes, c.matrices, end, flat.csg_steps[i] if i < len(flat.csg_steps) else None)
    for g in flat.mesh_groups:
        scene.add_mesh_instances(g.mesh, g.matrices, g.materials, g.end_matrices, g.steps)
    media, medium_ids, fog_index = media_table(flat.materials, fog if fog is not None else job.options.get("medium"))
    scene.set_media([m.as_core() for m in media], fog_index,
                    [None if m.density is None else m.density.values for m in media])
    materials, textures = material_table(flat.materials, medium_ids)
    scene.set_materials(materials)
    if tonemap is None:
        tonemap = resolve(job, RenderSettings()).tonemap
    scene.set_textures([t.as_core(linear_output=tonemap == "clamp") for t in textures])
    scene.set_lights(light_table(job.lights))
    return scene


def core_shutter(shutter: tuple[float, float]) -> tuple[float, float]:
    """The one place the shutter becomes the core's time: rays carry the fraction of the
    shutter interval elapsed, 0 at open and 1 at close, which is what Embree's RTCRay.time
    and the core's motion (ext/motion/motion.h) take. Node motion (n:motion) spans the whole
    shutter, so its open and close values say only whether it is open (close > open)."""
    return (0.0, 1.0) if shutter[1] > shutter[0] else (0.0, 0.0)


def core_options(job: RenderJob, r: Resolved, threads: int, sampler: CameraSampler,
                 scene: _core.Scene, radiosity_file: str | None = None,
                 prepass: dict | None = None) -> _core.IntegratorOptions:
    """The options the core's integrator is built from. What is built once a render (under
    'path', 'photon' and 'bdpt' the environment's importance sampling; under 'photon' the caustic
    photon map of `scene`; under 'radiosity' the solution, solved or read from radiosity_file,
    its figures into `prepass`) is built here, not for every batch. The area lights are the
    scene's own: the core finds them from its primitives and materials."""
    options = _core.IntegratorOptions(ambient=job.ambient, max_depth=r.max_depth, threads=threads,
                                      seed=sampler.seed, sampler=sampler.kind)
    physical = r.integrator in ("path", "photon", "bdpt", "mlt")
    if isinstance(r.background, str):
        options.environment = read_environment(r.background, job.where)
        if physical:
            options.environment_sampler = _core.EnvironmentSampling(options.environment)
    else:
        options.background_top, options.background_bottom = r.background
    if r.integrator in ("bdpt", "mlt") and any(light.radius > 0 for light in job.lights):
        warn_scene(f"integrator '{r.integrator}' treats spherical point lights (radius > 0) as point lights at their "
                   "centres: hard shadows", job.where.path, job.where.line)
    look = npr.resolve(r.npr)
    options.toon_bands = npr.toon_bands(look, r.integrator)
    if look is not None and look.shading == "toon" and not options.toon_bands:
        warn_scene(f"npr shading 'toon' quantises the Whitted integrator's Phong terms: integrator "
                   f"'{r.integrator}' shades as it always does", job.where.path, job.where.line)
    if r.integrator == "photon":
        options.caustics = _core.CausticPhotons(scene, r.photons, r.max_depth, sampler.seed, threads)
        options.photon_k = r.photon_k
    if r.integrator == "radiosity":
        solved = radiosity.solve(scene, r.radiosity, sampler.seed, threads, radiosity_file, core_shutter(r.shutter))
        radiosity.warn_unsupported(job, solved.solution, r.background)
        options.radiosity = sol = solved.solution
        options.radiosity_gathers = radiosity.gathers(r.spp)
        if prepass is not None:
            prepass.update(seconds=solved.seconds, loaded=solved.loaded, patches=sol.patches,
                           clusters=sol.clusters, elements=sol.elements, vertices=sol.vertices, shots=sol.shots,
                           rays=sol.rays, unshot=sol.unshot, converged=sol.converged, patch_size=sol.patch_size)
    if r.integrator == "mlt":
        m = r.mlt
        options.mlt_mutations_per_pixel = m.get("mutations_per_pixel", r.spp)
        options.mlt_large_step = m.get("large_step", settings.SETTINGS["mlt"].fields["large_step"].default)
        options.mlt_bootstrap = m.get("bootstrap", settings.SETTINGS["mlt"].fields["bootstrap"].default)
        options.mlt_chains = m.get("chains", 0)
        options.mlt_direct = mlt_direct_spp(r)
        options.mlt_shutter = core_shutter(r.shutter)
    if r.integrator == "bdpt" and r.bdpt.keys() & {"s", "t"}:
        options.bdpt_s, options.bdpt_t = bdpt_strategy(job, r.bdpt)
        options.bdpt_weighted = r.bdpt.get("weighted", False)
    return options


def bdpt_strategy(job: RenderJob, table: dict) -> tuple[int, int]:
    """The one strategy (s, t) the bdpt table asks for (a debugging aid, docs/integrators.md):
    both given, and one that BDPT runs."""
    if not table.keys() >= {"s", "t"}:
        raise SceneError(f"gr.render: options.bdpt: s and t together expected, got only {next(iter(table.keys() & {'s', 't'}))}",
                         job.where.path, job.where.line)
    s, t = table["s"], table["t"]
    if s + t < 2 or (s, t) == (1, 1):
        raise SceneError(f"gr.render: options.bdpt: a strategy BDPT runs expected (s + t >= 2, not s = t = 1), "
                         f"got s = {s}, t = {t}", job.where.path, job.where.line)
    return s, t


def filter_margin(spec: FilterSpec) -> int:
    """Rows of samples beyond a band that still reach it through the filter."""
    return max(0, math.ceil(spec.radius - 0.5))


def render_job(job: RenderJob, settings: RenderSettings | None = None, progress=None, rows=None,
               preview=None) -> RenderResult:
    """Render `job`, or with rows=(y0, y1) only those rows (identical to the same rows of the
    full render: the band also traces the rows within the filter's reach). `progress(rows)`
    is called with a row-equivalent count of the work done; `preview(result)` with the image
    of the passes done, at most every settings.preview_every seconds. On KeyboardInterrupt
    the image of the finished passes is returned (passes_done says how many)."""
    s = settings or RenderSettings()
    r = resolve(job, s)
    width, height, spp = r.width, r.height, r.spp
    y0, y1 = rows if rows is not None else (0, height)
    if not (0 <= y0 < y1 <= height):
        raise ValueError(f"rows {rows} outside the image's 0..{height}")
    check_memory(job, width, y1 - y0, spp, r.npr is not None and rows is None)
    ks = job.flat.keyframe_shutter
    if ks is not None and tuple(ks) != tuple(r.shutter):
        raise RtError(f"the scene's keyframed motion was made for the shutter {ks[0]:g},{ks[1]:g} but renders with "
                      f"{r.shutter[0]:g},{r.shutter[1]:g}: load it with shutter= as rendered (raytracer.load)")

    start = time.perf_counter()
    scene = build_core_scene(job, r.tonemap, r.medium)
    camera = job.camera(width, height, r.lens)
    if camera["path"] and r.integrator in ("bdpt", "mlt"):   # its light tracing sees the camera at one place
        warn_scene(f"integrator '{r.integrator}' does not blur a moving camera (gr.camera_path): it stands where "
                   "it is at the frame's time", job.where.path, job.where.line)
        camera["path"] = None
    sampler = CameraSampler(width, spp, r.seed, r.sampler, core_shutter(r.shutter),
                            lens=r.lens.get("type") == "thin" and r.lens.get("aperture", 0) > 0)
    prepass = {}
    integrator = _core.Integrator(scene, camera, core_options(job, r, s.threads, sampler, scene, s.radiosity_file,
                                                              prepass),
                                  _core.IntegratorKind[r.integrator])
    if r.integrator == "mlt":
        direct = mlt_direct(job, r, s, scene, camera, sampler)
        result = render_mlt(job, r, s, integrator, direct, (y0, y1), start, progress, preview)
        if result.passes_done and r.npr is not None and rows is None:
            result.image = npr.finish(result.image, npr.resolve(r.npr), scene, camera,
                                      0.5 * sum(core_shutter(r.shutter)), s.threads, r.exposure)
        return result
    margin = filter_margin(r.filter)
    b0, b1 = max(0, y0 - margin), min(height, y1 + margin)   # rows whose samples are traced
    adaptive = r.noise_threshold > 0 and r.min_spp < spp
    if r.denoise and (y0, y1) == (0, height):
        denoise.check(s.threads)   # a missing or broken pyoidn is said now, not after the render
    # Denoising reads the primary hits' albedo and normal and a box-filtered beauty.
    film = Film(width, b0, b1, r.filter, aovs=s.aovs or r.denoise, stats=adaptive, beauty=r.denoise)
    sizes = pass_sizes(spp, r.min_spp if adaptive else 1)
    active = np.arange(b0 * width, b1 * width, dtype=np.uint32)   # pixels still sampling
    rays = {"primary": 0, "shadow": 0, "secondary": 0}
    total_work = (b1 - b0) * width * spp
    work_done = 0
    result = RenderResult(np.zeros((y1 - y0, width, 3), np.float32), width, y1 - y0, spp,
                          passes_total=len(sizes), y0=y0, prepass=prepass)
    last_preview, previewed = time.perf_counter(), 0

    def maybe_preview() -> None:
        """Show the last finished pass once preview_every has gone by since the last preview."""
        nonlocal last_preview, previewed
        if (preview and film.snap_passes > previewed and film.snap_spp < spp
                and time.perf_counter() - last_preview >= s.preview_every):
            resolve_film(film, r, y0, y1, s.threads, result)
            result.passes_done, result.spp_done = film.snap_passes, film.snap_spp
            preview(result)
            previewed, last_preview = film.snap_passes, time.perf_counter()

    def batch_done(samples: int) -> None:
        nonlocal work_done
        work_done += samples
        if progress:
            progress(int(height * work_done / total_work))
        maybe_preview()

    try:
        first = 0
        for p, size in enumerate(sizes):
            if adaptive and p:
                # The next pass's pixels are those whose own statistics are still noisy.
                active = film.unconverged(active, r.noise_threshold)
                if not len(active):
                    break
            trace_pass(integrator, film, sampler, active, first, size, rays, batch_done)
            first += size
            film.snapshot(p + 1, first)   # the pass is complete: what previews and Ctrl-C see from now on
            maybe_preview()
    except KeyboardInterrupt:
        pass   # the film's snapshot holds the passes finished
    result.passes_done, result.spp_done = film.snap_passes, film.snap_spp
    if result.passes_done and not len(active):
        result.passes_done = result.passes_total   # every pixel converged early: nothing left
    if result.passes_done:
        resolve_film(film, r, y0, y1, s.threads, result)
        if r.npr is not None and rows is None:   # tiles get them once assembled (distributed/tiles.py)
            result.image = npr.finish(result.image, npr.resolve(r.npr), scene, camera,
                                      0.5 * sum(core_shutter(r.shutter)), s.threads, r.exposure)
    result.rays = rays
    result.seconds = time.perf_counter() - start
    return result


MLT_ROUNDS = 16   # snapshots of an MLT render (previews, Ctrl-C): the chains' steps in 16 rounds


def mlt_direct_spp(r: Resolved) -> int:
    """The samples a pixel of MLT's pass for what the camera sees directly: mlt.direct, else
    the mutations a pixel."""
    return r.mlt.get("direct", r.mlt.get("mutations_per_pixel", r.spp))


def mlt_direct(job: RenderJob, r: Resolved, s: RenderSettings, scene: _core.Scene, camera: dict,
               sampler: CameraSampler) -> tuple[_core.Integrator, CameraSampler] | None:
    """integrator='mlt' with mlt={direct=N}, N > 0 (the default: the mutations a pixel): the
    paths of one segment (the emitters and background the camera sees directly) are left out
    of the chains (ext/integrators/bdpt.h, skip_direct) and drawn by the path tracer at
    max_depth 1 with N stratified camera samples a pixel, as Veach and Guibas draw direct
    light by standard means beside their chains. A lamp in view would otherwise take a large share
    of the chains' mutations (39% in the Cornell box) and still be noisy at its edges. The integrator and sampler of that pass, or None."""
    n = mlt_direct_spp(r)
    if n == 0:
        return None
    one = dataclasses.replace(r, integrator="path", max_depth=1)
    pass_sampler = CameraSampler(r.width, n, r.seed, r.sampler, core_shutter(r.shutter),
                                 lens=sampler.dims >= 4)
    options = core_options(job, one, s.threads, pass_sampler, scene)
    return _core.Integrator(scene, camera, options, _core.IntegratorKind.path), pass_sampler


def render_mlt(job: RenderJob, r: Resolved, s: RenderSettings, integrator: _core.Integrator,
               direct: tuple[_core.Integrator, CameraSampler] | None, rows: tuple[int, int],
               start: float, progress, preview) -> RenderResult:
    """integrator='mlt' (ext/integrators/mlt.h): the Markov chains splat anywhere in the
    image, so the whole image is rendered (a band of rows is cut from it), in MLT_ROUNDS
    rounds of the chains' steps, each ending with a snapshot. How the steps are cut into
    rounds changes nothing in the image. `direct` (mlt_direct) is traced first, into the
    film's filtered sums; the chains' splats go beside them. No AOVs: the splats have no
    primary hits."""
    y0, y1 = rows
    if r.denoise:
        warn_scene("integrator 'mlt' has no albedo and normal layers: not denoised", job.where.path, job.where.line)
    if r.noise_threshold > 0:
        warn_scene("integrator 'mlt' does not sample adaptively: noise_threshold ignored", job.where.path,
                   job.where.line)
    film = Film(r.width, 0, r.height, r.filter, stats=False)
    mpp = r.mlt.get("mutations_per_pixel", r.spp)
    rays = {"primary": 0, "shadow": 0, "secondary": 0}
    if direct is not None:
        one, pass_sampler = direct
        trace_pass(one, film, pass_sampler, np.arange(r.width * r.height, dtype=np.uint32), 0, pass_sampler.spp, rays)
    counts = integrator.render_mlt(film.core, 0)   # the bootstrap
    total = counts["steps_total"]
    for name in rays:
        rays[name] += counts[name]
    result = RenderResult(np.zeros((y1 - y0, r.width, 3), np.float32), r.width, y1 - y0, mpp,
                          passes_total=MLT_ROUNDS, y0=y0)
    last_preview = time.perf_counter()
    try:
        for k in range(MLT_ROUNDS):
            counts = integrator.render_mlt(film.core, total * (k + 1) // MLT_ROUNDS - total * k // MLT_ROUNDS)
            for name in rays:
                rays[name] += counts[name]
            film.snapshot(k + 1, mpp * (k + 1) // MLT_ROUNDS)
            if progress:
                progress(r.height * (k + 1) // MLT_ROUNDS)
            if preview and k + 1 < MLT_ROUNDS and time.perf_counter() - last_preview >= s.preview_every:
                result.image, result.passes_done, result.spp_done = film.image(y0, y1), k + 1, film.snap_spp
                preview(result)
                last_preview = time.perf_counter()
    except KeyboardInterrupt:
        pass   # the film's snapshot holds the rounds finished
    result.passes_done, result.spp_done = film.snap_passes, film.snap_spp
    if result.passes_done:
        result.image, result.layers = film.image(y0, y1), film.layers(y0, y1)
    result.rays = rays
    result.seconds = time.perf_counter() - start
    return result


def resolve_film(film: Film, r: Resolved, y0: int, y1: int, threads: int, result: RenderResult) -> None:
    """The image and layers of rows y0..y1 of the film's last snapshot into `result`. With
    denoise the image is OIDN's and the layers keep the noisy image ('noisy', and 'noisy_box',
    OIDN's input, when the filter is not the box); a band of the image is denoised only
    once it is assembled (distributed/tiles.py), since OIDN looks across rows."""
    result.image, result.layers = film.image(y0, y1), film.layers(y0, y1)
    if not r.denoise:
        return
    result.layers["noisy"] = result.image
    if not film.boxed:
        result.layers["noisy_box"] = film.box_image(y0, y1)
    if (y0, y1) == (0, r.height):
        t0 = time.perf_counter()
        result.image = denoise.denoise_layers(result.layers, threads)
        result.denoised = True
        result.denoise_seconds += time.perf_counter() - t0


def trace_pass(integrator: _core.Integrator, film: Film, sampler: CameraSampler, pixels: np.ndarray, first: int,
               per_pixel: int, rays: dict, batch_done=None) -> None:
    """Samples first .. first + per_pixel - 1 of each of `pixels`, in batches of whole pixels
    (a pixel's samples of a pass in one batch: the box filter sums them as one run; batch
    sizes change nothing in the image), their ray counts added to `rays`;
    batch_done(samples in it) after each batch."""
    per_batch = max(1, BATCH_SAMPLES // per_pixel)
    for k in range(0, len(pixels), per_batch):
        batch = pixels[k:k + per_batch]
        counts = trace_batch(integrator, film, sampler, batch, first, per_pixel)
        for name in rays:
            rays[name] += counts[name]
        if batch_done:
            batch_done(len(batch) * per_pixel)


def trace_batch(integrator: _core.Integrator, film: Film, sampler: CameraSampler, pixels: np.ndarray, first: int,
                per_pixel: int) -> dict:
    """Samples first .. first + per_pixel - 1 of each of `pixels`, traced and splatted into
    the film by one core call (the GIL released); the ray counts."""
    return integrator.render(film.core, sampler.core, pixels, first, per_pixel)
