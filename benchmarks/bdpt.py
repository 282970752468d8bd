#!/usr/bin/env python3
"""BDPT (integrator='bdpt') against Mitsuba 3 on Mitsuba's Cornell box: prints figures, asserts nothing.

    python3 benchmarks/bdpt.py agree [--spp 256]     rt's BDPT against the cached Mitsuba reference
    python3 benchmarks/bdpt.py speed [--spp 4]       seconds per spp: BDPT and the path tracer

The scene, size (512x512), max_depth (8), reference and goals (issue 16 item 4: each channel
mean within 1% of Mitsuba's, 4x4 block-mean RMSE under 2% of its mean) are
benchmarks/cornell.py's; the reference is the one `cornell.py ref` made (the most spp in
benchmarks/out/). rt renders in a child process (`_rt`) with integrator='bdpt' set over the
scene's 'path'. `agree` writes docs/images/cornell_bdpt.png (the same sRGB curve as
cornell_rt.png). `speed` renders both integrators --runs times at --spp in turn, a fresh
process each, and reports the median render seconds per spp (render_job alone, as cornell.py).
"""
from __future__ import annotations

import argparse
import json
import statistics
import subprocess
import sys
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
import cornell  # noqa: E402  (the Cornell benchmark's helpers, reference and goals)


def render(integrator: str, spp: int, out: Path, seed: int, filt: str = "") -> dict:
    """`filt` an rt filter ('box:0.5') instead of the scene's Gaussian."""
    cmd = [sys.executable, __file__, "_rt", integrator, str(spp), str(out), str(seed), filt]
    p = subprocess.run(cmd, capture_output=True, text=True)
    if p.returncode != 0:
        sys.exit(f"rt render failed:\n{p.stderr}")
    return json.loads(p.stdout.strip().splitlines()[-1])


def _rt_child(integrator: str, spp: str, out: str, seed: str, filt: str = "") -> None:
    from raytracer.api import load
    from raytracer.driver import RenderSettings, render_job
    from raytracer.imageio.write import write_image
    from raytracer.sampling.filters import parse_filter
    job = load(cornell.SCENE)[0]
    settings = RenderSettings(width=cornell.W, height=cornell.H, spp=int(spp), seed=int(seed),
                              max_depth=cornell.DEPTH, integrator=integrator,
                              filter=parse_filter(filt) if filt else None)
    t0 = time.perf_counter()
    result = render_job(job, settings)
    write_image(out, result.image)
    print(json.dumps({"spp": int(spp), "render_s": time.perf_counter() - t0, "rays": result.ray_count}))


def cmd_agree(a) -> None:
    ref_file, ref_spp = cornell.find_ref()
    ref = cornell.load_exr(ref_file)
    cornell.OUT.mkdir(exist_ok=True)
    out = cornell.OUT / f"bdpt_{a.spp}spp.exr"
    if out.is_file() and not a.fresh:
        info = json.loads(out.with_suffix(".json").read_text())
    else:
        info = render("bdpt", a.spp, out, 0)
        out.with_suffix(".json").write_text(json.dumps(info))
    img = cornell.load_exr(out)
    cornell.check_orientation(img, "rt bdpt")
    print(f"Cornell box {cornell.W}x{cornell.H}, max_depth {cornell.DEPTH}: rt BDPT at {a.spp} spp "
          f"({info['render_s']:.0f} s) against Mitsuba 3 at {ref_spp} spp ({ref_file.relative_to(cornell.REPO)})")
    cornell.agreement("bdpt", img, ref)
    if not a.no_images:
        cornell.IMAGES.mkdir(parents=True, exist_ok=True)
        cornell.write_png(cornell.IMAGES / "cornell_bdpt.png", img)
        print("  wrote docs/images/cornell_bdpt.png")


def cmd_speed(a) -> None:
    times = {"path": [], "bdpt": []}
    for run in range(a.runs):
        for name in times:
            info = render(name, a.spp, cornell.OUT / f"speed_{name}.exr", run)
            times[name].append(info["render_s"] / a.spp)
    per = {k: statistics.median(v) for k, v in times.items()}
    print(f"Cornell box {cornell.W}x{cornell.H}, max_depth {cornell.DEPTH}, {a.spp} spp, median of {a.runs} runs")
    for name, s in per.items():
        print(f"  {name:5} {s:7.2f} s per spp   {cornell.W * cornell.H / s / 1e3:8.1f} k samples/s")
    print(f"  bdpt / path time per spp: {per['bdpt'] / per['path']:.2f}")


def main(argv=None) -> None:
    argv = sys.argv[1:] if argv is None else argv
    if argv and argv[0] == "_rt":
        return _rt_child(*argv[1:])
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    sub = p.add_subparsers(dest="cmd", required=True)
    g = sub.add_parser("agree")
    g.add_argument("--spp", type=int, default=256)
    g.add_argument("--fresh", action="store_true", help="render again even if the image is cached")
    g.add_argument("--no-images", action="store_true")
    s = sub.add_parser("speed")
    s.add_argument("--spp", type=int, default=4)
    s.add_argument("--runs", type=int, default=3)
    a = p.parse_args(argv)
    {"agree": cmd_agree, "speed": cmd_speed}[a.cmd](a)


if __name__ == "__main__":
    main()
