#!/usr/bin/env python3
"""Modelling benchmark: prints figures, never fails. Not a test.

    python3 benchmarks/modelling.py [--runs 3] [--threads 0]

1. A scene of 10,000 analytic primitives against one of 100, rendered at 512x512 (1 spp)
   with the same camera, lights and kind mix: sphere, cube, cylinder, cone, torus, disc,
   rectangle, quadric and a CSG solid (sphere minus cube) in equal shares, at random
   positions and turns in the same volume, over one infinite plane. Two ways of sizing:
   - equal covered area (the goal's figure): each primitive scaled by (100 / N)^(1/2), so
     the primitives of both scenes cover about the same share of the picture and the
     shading work is alike; what grows is the number of primitives the BVH sorts through.
     The goal is a time ratio <= 3x (the BVH, not a loop, pays).
   - equal filled volume (for information): scaled by (100 / N)^(1/3); the 10,000 then
     cover most of the picture (surface area grows as N^(1/3)), so far more rays hit and
     are shaded and shadowed than in the sparse 100, and the ratio measures that too.
2. rays/s for scenes/shapes.lua and scenes/csg.lua at 512x512.

Render time is RenderResult.seconds (core scene and BVH build, tracing and shading, film),
the median of --runs runs, each after a fresh load of the script.
"""
from __future__ import annotations

import argparse
import statistics
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(REPO))

KINDS = ["sphere", "cube", "cylinder", "cone", "torus", "disc", "rectangle", "quadric", "csg"]
CTOR = {
    "sphere": "gr.sphere('p')",
    "cube": "gr.cube('p')",
    "cylinder": "gr.cylinder('p')",
    "cone": "gr.cone('p')",
    "torus": "gr.torus('p', 0.3)",
    "disc": "gr.disc('p')",
    "rectangle": "gr.rectangle('p')",
    "quadric": "gr.quadric('p', {a = 1, b = -0.5, c = 1, j = -0.15})",
    "csg": "gr.difference('p', gr.sphere('s'), gr.nh_box('b', {0, 0, 0}, 1))",
}


def scene_text(n: int, exponent: float = 1 / 2, seed: int = 1) -> str:
    rng = np.random.default_rng(seed)
    size = 0.45 * (100 / n) ** exponent
    lines = [
        "local root = gr.node('root')",
        "local floor = gr.plane('floor'); floor:translate(0, -4.5, 0)",
        "floor:set_material(gr.material({0.5, 0.5, 0.5}, {0, 0, 0}, 1)); root:add_child(floor)",
        "local mats = {}",
    ]
    for k in range(len(KINDS)):
        c = rng.uniform(0.2, 0.9, 3)
        lines.append(f"mats[{k + 1}] = gr.material({{{c[0]:.3f}, {c[1]:.3f}, {c[2]:.3f}}}, {{0.4, 0.4, 0.4}}, 30)")
    for i in range(n):
        k = i % len(KINDS)
        x, y, z = rng.uniform(-4, 4, 3)
        ax, ay = rng.uniform(0, 360, 2)
        lines.append(f"do local p = {CTOR[KINDS[k]]}; p:set_material(mats[{k + 1}]); p:scale({size:.4f}, {size:.4f}, "
                     f"{size:.4f}); p:rotate('x', {ax:.1f}); p:rotate('y', {ay:.1f}); p:translate({x:.3f}, "
                     f"{y:.3f}, {z:.3f}); root:add_child(p) end")
    lines.append("gr.render(root, 'bench.png', 512, 512, {0, 2, 14}, {0, -2, -14}, {0, 1, 0}, 45, {0.2, 0.2, 0.2}, "
                 "{gr.light({-8, 12, 12}, {0.8, 0.8, 0.8}, {1, 0, 0}), gr.light({8, 6, 10}, {0.3, 0.3, 0.3}, {1, 0, 0})})")
    return "\n".join(lines) + "\n"


def measure(path: str, runs: int, threads: int) -> tuple[float, float, int, int]:
    """(median render seconds, median CPU seconds of the render, rays, instances). The CPU
    time (every thread of the process) moves far less than the wall time when other jobs
    share the machine."""
    from raytracer import api
    from raytracer.driver import RenderSettings, render_job
    times, cpu, rays, count = [], [], 0, 0
    for _ in range(runs):
        job = api.load(path)[0]
        c0 = time.process_time()
        r = render_job(job, RenderSettings(width=512, height=512, threads=threads))
        cpu.append(time.process_time() - c0)
        times.append(r.seconds)
        rays, count = r.ray_count, job.flat.instance_count
    return statistics.median(times), statistics.median(cpu), rays, count


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--runs", type=int, default=3)
    ap.add_argument("--threads", type=int, default=0)
    args = ap.parse_args()
    print(f"command: python3 benchmarks/modelling.py --runs {args.runs} --threads {args.threads}")
    with tempfile.TemporaryDirectory() as tmp:
        for label, exponent, goal in [("equal covered area", 1 / 2, True), ("equal filled volume", 1 / 3, False)]:
            results, cpus = {}, {}
            for n in (100, 10_000):
                p = Path(tmp) / f"mixed_{n}.lua"
                p.write_text(scene_text(n, exponent))
                secs, cpu, rays, count = measure(str(p), args.runs, args.threads)
                results[n], cpus[n] = secs, cpu
                print(f"{label}: {n:>6} mixed primitives ({count} instances incl. floor): render {secs:.3f} s "
                      f"(CPU {cpu:.3f} s), {rays / 1e6:.2f} M rays, {rays / secs / 1e6:.1f} M rays/s "
                      f"(median of {args.runs})")
            ratio = results[10_000] / results[100]
            verdict = (": PASS" if ratio <= 3 else ": FAIL") if goal else " (no goal)"
            print(f"{label}: ratio 10,000 / 100: {ratio:.2f}x{' (goal <= 3x)' if goal else ''}{verdict}; "
                  f"CPU time ratio {cpus[10_000] / cpus[100]:.2f}x")
    for name in ("shapes", "csg"):
        secs, _, rays, count = measure(str(REPO / "scenes" / f"{name}.lua"), args.runs, args.threads)
        print(f"scenes/{name}.lua 512x512: render {secs:.3f} s, {rays / 1e6:.2f} M rays, "
              f"{rays / secs / 1e6:.1f} M rays/s (median of {args.runs})")


if __name__ == "__main__":
    main()
