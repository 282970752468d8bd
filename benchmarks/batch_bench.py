#!/usr/bin/env python3
"""The two speed goals of batch, animation and distributed rendering (issue 5). Prints
figures; asserts nothing about time.

    python3 benchmarks/batch_bench.py            # both, about a minute on 2 cores
    python3 benchmarks/batch_bench.py --only anim|tiles

1. Animation, assets loaded once: `rt mesh_spin.lua --frames 1-60` (a 1,003,520-triangle
   OBJ turning, 512x512, 1 spp) in one process. Goal: the total wall time is under 1.2x the
   sum of the frames' render times (each frame's rt.render_time: core scene, BVH, tracing).
   Also printed: the OBJ parse, which happens once; parsed for every frame it would add
   about 59 times that.
2. Tiles: scenes/demo.lua at 2048x2048, 1 and 4 spp, in 16 row bands on a 2-worker
   LocalCluster (1 thread each) against one local process with one thread. Goal: faster,
   and the pixels identical. The cluster's start-up is shown apart and not counted. Each
   side is timed --runs times, alternating, and the best is shown (the machine is shared).
"""
from __future__ import annotations

import argparse
import sys
import tempfile
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
REPO = HERE.parent
sys.path.insert(0, str(HERE))

SPIN = """\
local clay = gr.material({0.7, 0.6, 0.5}, {0.5, 0.5, 0.5}, 30)
local root = gr.node('root')
local m = gr.mesh('ico', '%s')
m:set_material(clay)
m:rotate('y', 360 * (frame - 1) / frames)
m:rotate('x', 20)
root:add_child(m)
gr.render(root, 'spin.png', 512, 512, {0, 0, 3.2}, {0, 0, -1}, {0, 1, 0}, 45,
          {0.1, 0.1, 0.1}, {gr.light({-4, 5, 6}, {0.9, 0.9, 0.9}, {1, 0, 0})})
"""


def bench_animation(cache: Path) -> None:
    from run import (
        mesh_files,  # the suite's cached 1M-triangle mesh (generated on first use)
    )

    from raytracer import _core, cli
    from raytracer.imageio.metadata import read_metadata
    from raytracer.scene.assets import clear_mesh_cache
    print("1. 60-frame animation of a 1,003,520-triangle mesh, 512x512, 1 spp, one process")
    obj = mesh_files(cache, 224) / "ico.obj"
    with tempfile.TemporaryDirectory() as tmp:
        scene = Path(tmp) / "mesh_spin.lua"
        scene.write_text(SPIN % obj)
        t0 = time.perf_counter()
        _core.Mesh.load(str(obj))
        parse = time.perf_counter() - t0
        clear_mesh_cache()
        argv = [str(scene), "--frames", "1-60", "-o", str(Path(tmp) / "f_%04d.png"), "-q"]
        print(f"   command: rt {' '.join(argv)}")
        t0 = time.perf_counter()
        assert cli.main(argv) == 0
        total = time.perf_counter() - t0
        frames = sorted(Path(tmp).glob("f_*.png"))
        renders = [float(read_metadata(f)["rt.render_time"]) for f in frames]
    s = sum(renders)
    print(f"   frames written                 {len(frames)}")
    print(f"   total wall time                {total:.2f} s")
    print(f"   sum of frame render times      {s:.2f} s  (min {min(renders):.3f}, max {max(renders):.3f} s)")
    print(f"   ratio total / sum              {total / s:.3f}  (goal < 1.2: {'PASS' if total / s < 1.2 else 'FAIL'})")
    print(f"   OBJ parse (once)               {parse:.2f} s; parsed per frame it would add about "
          f"{59 * parse:.1f} s (ratio {(total + 59 * parse) / s:.2f})")


def bench_tiles(runs: int) -> None:
    import numpy as np
    from distributed import Client, LocalCluster

    import raytracer
    from raytracer.distributed import render_tiled
    from raytracer.driver import RenderSettings, render_job
    print("2. scenes/demo.lua at 2048x2048: 16 tiles on a 2-worker LocalCluster vs 1 local thread")
    scene = raytracer.load(REPO / "scenes" / "demo.lua")
    t0 = time.perf_counter()
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1",
                      dashboard_address=None, silence_logs=50) as cluster, Client(cluster) as client:
        print(f"   LocalCluster start-up          {time.perf_counter() - t0:.2f} s (not counted)")
        client.run(lambda: __import__("raytracer.api"))   # rt imported on the workers, as on a warm cluster
        for spp in (1, 4):
            settings = RenderSettings(width=2048, height=2048, spp=spp, threads=1)
            t_local = t_tiles = float("inf")
            for _ in range(runs):   # alternating, best of `runs` each: the machine is shared
                t0 = time.perf_counter()
                local = render_job(scene[0], settings)
                t_local = min(t_local, time.perf_counter() - t0)
                t0 = time.perf_counter()
                tiled, n = render_tiled(scene, 0, settings, client, tiles=16)
                t_tiles = min(t_tiles, time.perf_counter() - t0)
            same = np.array_equal(local.image, tiled.image)
            print(f"   {spp} spp: local, 1 thread     {t_local:.2f} s  (best of {runs})")
            print(f"   {spp} spp: {n} tiles, 2 workers   {t_tiles:.2f} s  (speed-up {t_local / t_tiles:.2f}x; "
                  f"goal faster: {'PASS' if t_tiles < t_local else 'FAIL'})")
            print(f"   {spp} spp: pixels identical    {same}  ({'PASS' if same else 'FAIL'})")


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--only", choices=["anim", "tiles"])
    ap.add_argument("--runs", type=int, default=3, help="tiles: best of this many runs of each side (default 3)")
    ap.add_argument("--cache", type=Path, default=Path(tempfile.gettempdir()) / "rt-bench-cache",
                    help="where the generated 1M-triangle mesh is kept (shared with run.py)")
    args = ap.parse_args()
    if args.only in (None, "anim"):
        bench_animation(args.cache)
    if args.only in (None, "tiles"):
        bench_tiles(args.runs)
    return 0


if __name__ == "__main__":
    sys.exit(main())
