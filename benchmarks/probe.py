#!/usr/bin/env python3
"""In-process measurements for benchmarks/run.py, one fresh Python process per call so a
crash or a leak in one measurement cannot touch the others. Prints one JSON object.

    probe.py scene   SCENE.lua W H RUNS        load + render_job timings, ray counts
    probe.py mesh    OBJ SCENE.lua W H RUNS    Mesh.load, mesh.build, render_job
    probe.py bare    SCENE.lua W H SPP RUNS    render_whitted vs trace_primary_bare, same rays
    probe.py cpu     SCENE.lua W H SPP RUNS    the same three on one thread, in CPU seconds

Times are seconds (time.perf_counter), medians over RUNS unless the key says otherwise.
Not a test: it only reports what it measured.
"""
from __future__ import annotations

import json
import statistics
import sys
import time

MIN_SECONDS = 2.0
MAX_RUNS = 41


def _median(xs):
    return statistics.median(xs) if xs else None


def probe_scene(path: str, w: int, h: int, runs: int) -> dict:
    """What `rt SCENE --size WxH` does in process, minus PNG writing: api.load (Lua run,
    OBJ parsing, flattening) then render_job for every gr.render call. A fresh load per run,
    so each render includes the mesh BVH builds the CLI would do."""
    from raytracer import api
    from raytracer.driver import RenderSettings, render_job

    loads, renders, first = [], [], None
    for _ in range(runs):
        t0 = time.perf_counter()
        jobs = api.load(path)
        loads.append(time.perf_counter() - t0)
        secs, rays, kinds, spp = 0.0, 0, {}, []
        for job in jobs:
            r = render_job(job, RenderSettings(width=w, height=h))
            secs += r.seconds
            rays += r.ray_count
            spp.append(r.spp)
            for k, v in r.rays.items():
                kinds[k] = kinds.get(k, 0) + v
        renders.append(secs)
        if first is None:
            first = {"jobs": len(jobs), "rays": rays, "ray_kinds": kinds, "spp": spp,
                     "instances": sum(j.flat.instance_count for j in jobs)}
    out = dict(first or {})
    out.update(load_s=_median(loads), render_s=_median(renders), runs=runs,
               render_all=renders, load_all=loads)
    out["rays_per_s"] = out["rays"] / out["render_s"] if out.get("render_s") else None
    return out


def probe_mesh(obj: str, lua: str, w: int, h: int, runs: int) -> dict:
    """OBJ parse and BVH build of the mesh on their own, then the scene as the CLI runs it."""
    from raytracer import _core, api
    from raytracer.driver import RenderSettings, render_job

    loads, builds = [], []
    tris = None
    for _ in range(runs):
        t0 = time.perf_counter()
        m = _core.Mesh.load(obj)
        t1 = time.perf_counter()
        m.build()
        t2 = time.perf_counter()
        loads.append(t1 - t0)
        builds.append(t2 - t1)
        tris = m.triangle_count
        del m
    # The scene as rt runs it: load (parses the OBJ again), first render (builds the BVH),
    # then renders with the BVH already built.
    t0 = time.perf_counter()
    jobs = api.load(lua)
    scene_load = time.perf_counter() - t0
    job = jobs[0]
    settings = RenderSettings(width=w, height=h, spp=1)
    cold = render_job(job, settings)
    warm = [render_job(job, settings) for _ in range(max(3, runs))]
    return {"triangles": tris, "obj_load_s": _median(loads), "bvh_build_s": _median(builds),
            "obj_load_all": loads, "bvh_build_all": builds, "scene_load_s": scene_load,
            "render_cold_s": cold.seconds, "render_warm_s": _median([r.seconds for r in warm]),
            "rays": cold.ray_count, "ray_kinds": cold.rays}


def _whitted_setup(path: str, w: int, h: int, spp: int, threads: int):
    """What probe_bare and probe_cpu trace: the scene's job, its core scene, camera, the
    film positions of spp samples a pixel, the Whitted options and one radiance buffer,
    warmed up (the scene committed, every BVH built, the memory touched)."""
    import numpy as np

    from raytracer import _core, api
    from raytracer.driver import build_core_scene
    from raytracer.sampling.samplers import CameraSampler

    job = api.load(path)[0]
    scene = build_core_scene(job)
    camera = job.camera(w, h)
    film, _ = CameraSampler(w, spp, 0).samples(np.arange(w * h, dtype=np.uint32), 0, spp)
    xy = np.ascontiguousarray(film[:, :2])
    top, bottom = job.options.get("background", _core.render_settings["background"].default)
    options = _core.IntegratorOptions(ambient=job.ambient, background_top=top, background_bottom=bottom,
                                      max_depth=job.options.get("max_depth"), threads=threads)
    # One radiance buffer for every run, as render_job keeps its batch buffers: a fresh
    # 50 MB array a run would time the kernel zeroing its pages, not the core.
    radiance = np.empty((len(xy), 3), np.float32)
    _core.testing.trace_primary_bare(scene, camera, xy, threads)
    _core.testing.render_whitted(scene, camera, xy, options, out=radiance)
    return job, scene, camera, xy, options, radiance


def probe_bare(path: str, w: int, h: int, spp: int, runs: int) -> dict:
    """The core's whole Whitted trace (_core.testing.render_whitted: primary, shadow and mirror rays,
    shading) against trace_primary_bare (the same primary rays through the same Embree
    scene, closest hit only), both on every core, on the same film positions."""
    from raytracer import _core
    from raytracer.driver import RenderSettings, build_core_scene, render_job

    job, scene, camera, xy, options, radiance = _whitted_setup(path, w, h, spp, threads=0)
    bare, core = [], []
    counts = None
    # Interleaved, so both see the same machine; short timings get more runs (about
    # MIN_SECONDS of core time in all, at most MAX_RUNS), since the medians of a few
    # 30 ms runs on a shared 2-core machine are mostly noise.
    while len(core) < runs or (sum(core) < MIN_SECONDS and len(core) < MAX_RUNS):
        n, hits, secs = _core.testing.trace_primary_bare(scene, camera, xy, 0)
        bare.append(secs)
        t0 = time.perf_counter()
        _, counts = _core.testing.render_whitted(scene, camera, xy, options, out=radiance)
        core.append(time.perf_counter() - t0)
    total = int(sum(counts.values()))
    # Diagnostic: the same trace with the lights taken away (no shadow rays), to split the
    # core's time into shadow rays and everything else (shading, ray bookkeeping).
    dark = build_core_scene(job)
    dark.set_lights([])
    _core.testing.render_whitted(dark, camera, xy, options, out=radiance)
    unlit = []
    for _ in range(len(core)):
        t0 = time.perf_counter()
        _core.testing.render_whitted(dark, camera, xy, options, out=radiance)
        unlit.append(time.perf_counter() - t0)
    end_to_end = [render_job(job, RenderSettings(width=w, height=h, spp=spp)) for _ in range(max(3, len(core) // 2))]
    e2e = _median([r.seconds for r in end_to_end])
    return {"primary": int(n), "hits": int(hits), "bare_s": _median(bare), "bare_all": bare,
            "bare_rays_per_s": n / _median(bare), "core_s": _median(core), "core_all": core,
            "core_rays": total, "ray_kinds": {k: int(v) for k, v in counts.items()},
            "core_rays_per_s": total / _median(core),
            "core_primary_per_s": counts["primary"] / _median(core),
            "core_unlit_s": _median(unlit),
            "render_job_s": e2e, "render_job_rays_per_s": end_to_end[0].ray_count / e2e,
            "runs": len(core), "threads": _core.default_threads()}


def probe_cpu(path: str, w: int, h: int, spp: int, runs: int) -> dict:
    """bare, core and render_job as probe_bare has them, but on one thread and timed by that
    thread's CPU seconds (time.thread_time), the least of RUNS: figures a busy machine moves
    far less than wall times, for comparing builds (A/B) rather than for the goals."""
    from raytracer import _core
    from raytracer.driver import RenderSettings, render_job

    job, scene, camera, xy, options, radiance = _whitted_setup(path, w, h, spp, threads=1)
    bare, core, e2e = [], [], []
    counts = None
    for _ in range(runs):
        t0 = time.thread_time()
        n, _, _ = _core.testing.trace_primary_bare(scene, camera, xy, 1)
        bare.append(time.thread_time() - t0)
        t0 = time.thread_time()
        _, counts = _core.testing.render_whitted(scene, camera, xy, options, out=radiance)
        core.append(time.thread_time() - t0)
        t0 = time.thread_time()
        render_job(job, RenderSettings(width=w, height=h, spp=spp, threads=1))
        e2e.append(time.thread_time() - t0)
    total = int(sum(counts.values()))
    return {"primary": int(n), "core_rays": total, "bare_cpu_s": min(bare), "core_cpu_s": min(core),
            "render_job_cpu_s": min(e2e), "core_over_bare": (total / min(core)) / (n / min(bare)), "runs": runs}


def main(argv: list[str]) -> int:
    kind, args = argv[0], argv[1:]
    if kind == "scene":
        out = probe_scene(args[0], int(args[1]), int(args[2]), int(args[3]))
    elif kind == "mesh":
        out = probe_mesh(args[0], args[1], int(args[2]), int(args[3]), int(args[4]))
    elif kind == "bare":
        out = probe_bare(args[0], int(args[1]), int(args[2]), int(args[3]), int(args[4]))
    elif kind == "cpu":
        out = probe_cpu(args[0], int(args[1]), int(args[2]), int(args[3]), int(args[4]))
    else:
        print(f"probe.py: unknown probe '{kind}'", file=sys.stderr)
        return 2
    print(json.dumps(out))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
