#!/usr/bin/env python3
"""Motion-blur benchmark: prints figures, asserts nothing.

    python3 benchmarks/motion.py [--runs N]

1. The Whitted anchor (/work/shared/benchmarks/whitted.lua, 512x512, 16 spp), a static
   scene: core rays/s (all rays over the time inside the core's batch calls, driver.trace_batch:
   sample values, tracing, splatting). Motion must not
   slow static scenes down; run this at two commits to compare.
2. scenes/motion_blur.lua at 640x360, 64 spp, shutter closed and open: what moving a ball
   (analytic, moved in the intersection callback), a mesh (a motion-blurred Embree instance)
   and nothing else costs, in rays/s.
Each figure is the median of --runs renders (default 5) in this process, after a warm-up.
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


def core_rays_per_second(job, settings, runs: int) -> tuple[float, int]:
    from raytracer import driver as R

    spent = [0.0]
    real = R.trace_batch

    def timed(*a, **k):
        t0 = time.perf_counter()
        try:
            return real(*a, **k)
        finally:
            spent[0] += time.perf_counter() - t0

    R.trace_batch = timed
    try:
        R.render_job(job, settings)   # warm-up
        rates = []
        for _ in range(runs):
            spent[0] = 0.0
            res = R.render_job(job, settings)
            rates.append(res.ray_count / spent[0])
        return statistics.median(rates), res.ray_count
    finally:
        R.trace_batch = real


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--runs", type=int, default=5)
    args = ap.parse_args()
    from raytracer.api import load
    from raytracer.driver import RenderSettings

    anchor = load(str(ANCHOR))[0]
    rate, rays = core_rays_per_second(anchor, RenderSettings(spp=16), args.runs)
    print(f"whitted anchor 512x512 16 spp (static): {rate / 1e6:.1f} M rays/s ({rays / 1e6:.2f} M rays)")
    scene = load(str(HERE.parent / "scenes" / "motion_blur.lua"))[0]
    for name, shutter in (("closed", (0.0, 0.0)), ("open", (0.0, 1.0))):
        rate, rays = core_rays_per_second(scene, RenderSettings(width=640, height=360, spp=64, shutter=shutter),
                                          args.runs)
        print(f"motion_blur 640x360 64 spp, shutter {name}: {rate / 1e6:.1f} M rays/s ({rays / 1e6:.2f} M rays)")


if __name__ == "__main__":
    main()
