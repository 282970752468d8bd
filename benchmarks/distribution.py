#!/usr/bin/env python3
"""Distribution-effect benchmark: prints figures, asserts nothing.

    python3 benchmarks/distribution.py [--runs N] [--size WxH]

The Whitted anchor (/work/shared/benchmarks/whitted.lua, 512x512, 16 spp, pinhole, box
filter) next to the same scene at 64 spp with depth of field (thin lens, aperture 40,
focused at 450, on the mirror ball), with the box and the Mitchell filter, and with soft
shadows too (both lights made spheres of radius 60, 4 shadow rays a point each), and with
a glossy mirror on top of that (every reflective material given roughness 0.3, one glossy
ray a hit: at 64 spp the pixel's samples already spread over the lobe): rays/s of
each (all rays: primary, shadow, mirror) and their ratio to the anchor's (the goal: within
25%, distribution effects cost only the rays they add), and Python's share of the time.

Python's share, two ways:
- wall: the part of render_job's wall time spent outside the core's batch calls
  (driver.trace_batch: one call makes a batch's samples, traces and splats them), wall -
  (sum of those calls) over wall.
- CPU: the CPU time of everything Python does outside those calls, over the process's CPU
  time. On a machine whose cores the tracer fills, that CPU is taken from tracing. The main
  thread's CPU clock (time.thread_time) outside the calls measures it (inside them the main
  thread is one of the core's workers).
Each figure is the median of --runs renders (default 3) in this process.
"""
from __future__ import annotations

import argparse
import statistics
import sys
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent))
ANCHOR = Path("/work/shared/benchmarks/whitted.lua")
if not ANCHOR.is_file():
    ANCHOR = HERE.parent.parent / "shared" / "benchmarks" / "whitted.lua"


def measure(job, settings, runs: int) -> dict:
    from raytracer import driver as R

    timings = {"core": 0.0, "core_cpu": 0.0}
    real = R.trace_batch

    def timed(*a, **k):
        t0, c0 = time.perf_counter(), time.thread_time()
        try:
            return real(*a, **k)
        finally:
            timings["core"] += time.perf_counter() - t0
            timings["core_cpu"] += time.thread_time() - c0

    rows = []
    R.render_job(job, settings)   # warm-up: BVH build paths, page faults
    for _ in range(runs):
        for k in timings:
            timings[k] = 0.0
        R.trace_batch = timed
        try:
            t0, p0, m0 = time.perf_counter(), time.process_time(), time.thread_time()
            r = R.render_job(job, settings)
            wall, cpu, main = time.perf_counter() - t0, time.process_time() - p0, time.thread_time() - m0
        finally:
            R.trace_batch = real
        python_cpu = main - timings["core_cpu"]
        rows.append({"wall": wall, "rays": r.ray_count, "cpu_share": python_cpu / cpu, **timings})
    med = lambda k: statistics.median(x[k] for x in rows)
    wall = med("wall")
    return {"wall": wall, "rays": rows[0]["rays"], "rays_per_s": rows[0]["rays"] / wall, "core": med("core"),
            "python_share": statistics.median((x["wall"] - x["core"]) / x["wall"] for x in rows),
            "cpu_share": med("cpu_share")}


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--runs", type=int, default=3)
    ap.add_argument("--size", default="512x512")
    args = ap.parse_args()
    w, h = (int(x) for x in args.size.lower().split("x"))

    import dataclasses

    from raytracer import _core
    from raytracer.api import load
    from raytracer.driver import RenderSettings
    from raytracer.sampling.filters import parse_filter

    job = load(str(ANCHOR))[0]
    soft = dataclasses.replace(job, lights=[dataclasses.replace(l, radius=60.0, samples=4) for l in job.lights])
    dof = {"type": "thin", "aperture": 40.0, "focal_distance": 450.0}
    glossy_flat = dataclasses.replace(soft.flat, materials=[
        dataclasses.replace(m, roughness=0.3, glossy_samples=1) if max(m.reflect) > 0 else m
        for m in soft.flat.materials])
    glossy = dataclasses.replace(soft, flat=glossy_flat)
    cases = [
        ("Whitted anchor, 16 spp, pinhole, box", RenderSettings(width=w, height=h, spp=16)),
        ("DOF, 64 spp, thin lens, box", RenderSettings(width=w, height=h, spp=64,
                                                       lens={"type": "thin", "aperture": 40.0, "focal_distance": 450.0})),
        ("DOF, 64 spp, thin lens, mitchell", RenderSettings(width=w, height=h, spp=64, filter=parse_filter("mitchell"),
                                                            lens=dof)),
        ("DOF + soft shadows, 64 spp, box", RenderSettings(width=w, height=h, spp=64, lens=dof), soft),
        ("DOF + soft shadows + glossy, 64 spp, box", RenderSettings(width=w, height=h, spp=64, lens=dof), glossy),
    ]
    print(f"command: python3 benchmarks/distribution.py --runs {args.runs} --size {args.size}")
    print(f"scene: {ANCHOR} at {w}x{h}, {_core.default_threads()} threads, median of {args.runs}")
    print()
    print("| case | wall s | rays | rays/s | vs anchor | core s | Python share: wall | CPU |")
    print("|---|---|---|---|---|---|---|---|")
    anchor = None
    for name, s, *scene in cases:
        m = measure(scene[0] if scene else job, s, args.runs)
        anchor = anchor or m["rays_per_s"]
        print(f"| {name} | {m['wall']:.3f} | {m['rays'] / 1e6:.2f} M | {m['rays_per_s'] / 1e6:.2f} M "
              f"| {m['rays_per_s'] / anchor:.2f} | {m['core']:.3f} "
              f"| {100 * m['python_share']:.1f}% | {100 * m['cpu_share']:.1f}% |", flush=True)
    print()
    print("goals: rays/s of the distribution cases within 25% of the anchor's (0.75 or more); "
          "Python share under 15%")
    return 0


if __name__ == "__main__":
    sys.exit(main())
