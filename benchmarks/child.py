"""The benchmarks' child processes: every render runs in a fresh process of its own
(`python3 BENCHMARK.py _rt ARGS`, so that no two renderers share an interpreter), which
renders, writes its image and prints its figures as the last line of its output, one JSON
object.

- run(script, *args): the parent's side: the child's figures (a failed child ends the
  benchmark with the child's stderr).
- render_rt(scene, out, spp, ...): an rt child's side: the scene's first job through
  render_job, timed alone, its EXR written, its figures printed.
"""
from __future__ import annotations

import json
import subprocess
import sys
import time


def run(script, *args, who: str = "rt") -> dict:
    """`python3 SCRIPT ARGS` (each arg as text) in a fresh process: the JSON of its output's
    last line. `who` names the renderer in the message when it fails."""
    cmd = [sys.executable, str(script), *map(str, args)]
    p = subprocess.run(cmd, capture_output=True, text=True)
    if p.returncode != 0:
        sys.exit(f"{who} render failed:\n{p.stderr}")
    return json.loads(p.stdout.strip().splitlines()[-1])


def render_rt(scene, out, spp: int, cpu_key: str = "cpu_s", filt: str = "", rows=None, **settings) -> None:
    """Render `scene`'s first job with RenderSettings(spp=spp, **settings) (`filt` an rt
    filter such as 'box:0.5' instead of the scene's; `rows` (y0, y1): only those rows, as
    render_job's band), write the image to `out` (EXR), and print its figures: spp,
    render_s and `cpu_key` (the render alone, wall and CPU seconds of every thread: loading
    the script is not counted; `cpu_key` the name the benchmark's cached .json files use)
    and rays."""
    from raytracer.api import load
    from raytracer.driver import RenderSettings, render_job
    from raytracer.imageio.write import write_image
    from raytracer.sampling.filters import parse_filter
    job = load(scene)[0]
    settings = RenderSettings(spp=spp, filter=parse_filter(filt) if filt else None, **settings)
    t0, c0 = time.perf_counter(), time.process_time()
    result = render_job(job, settings, rows=rows)
    seconds, cpu = time.perf_counter() - t0, time.process_time() - c0
    write_image(out, result.image)
    print(json.dumps({"spp": spp, "render_s": seconds, cpu_key: cpu, "rays": result.ray_count}), flush=True)
