#!/usr/bin/env python3
"""BDPT (integrator='bdpt') against Mitsuba 3 on Mitsuba's Cornell box: prints figures, asserts nothing.

    python3 benchmarks/bdpt.py agree [--spp 256]     rt's BDPT against the cached Mitsuba reference
    python3 benchmarks/bdpt.py speed [--spp 4]       seconds per spp: BDPT and the path tracer
    python3 benchmarks/bdpt.py media [--spp 256] [--path-spp 1024]   BDPT against the path
                                                     tracer on the Cornell box with a medium sphere

The scene, size (512x512), max_depth (8), reference and goals (issue 16 item 4: each channel
mean within 1% of Mitsuba's, 4x4 block-mean RMSE under 2% of its mean) are
benchmarks/cornell.py's; the reference is the one `cornell.py ref` made (the most spp in
benchmarks/out/). rt renders in a child process (`_rt`) with integrator='bdpt' set over the
scene's 'path'. `agree` writes docs/images/cornell_bdpt.png (the same sRGB curve as
cornell_rt.png). `media` renders scenes/cornell_medium.lua (benchmarks/media.py's scene: the
box with a sphere of homogeneous scattering medium behind an index-matched boundary) at
512x512, max_depth 8, with BDPT at --spp (seed 0) and the path tracer at --path-spp (seed 1),
each in a child process (cached in benchmarks/out/ unless --fresh), and reports each channel's
mean, the RMSE of 4x4-pixel block means over the path tracer's mean (both images' noise in
it), the regions of benchmarks/media.py and the CPU seconds; against Mitsuba's volpath
reference too when `media.py ref` has made one. It writes docs/images/media_bdpt.png.
`speed` renders both integrators --runs times at --spp in turn, a fresh
process each, and reports the median render seconds per spp (render_job alone, as cornell.py), wall
clock and CPU time (all threads: the fair figure when others share the cores); benchmarks/out/ is
made if missing.
"""
from __future__ import annotations

import argparse
import json
import os
import statistics
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
import child  # noqa: E402  (benchmarks/child.py: the render in a child process)
import cornell  # noqa: E402  (the Cornell benchmark's helpers, reference and goals)
import media  # noqa: E402  (benchmarks/media.py: the medium box's scene, regions and Mitsuba reference)


def render(integrator: str, spp: int, out: Path, seed: int, filt: str = "") -> dict:
    """`filt` an rt filter ('box:0.5') instead of the scene's Gaussian."""
    return child.run(__file__, "_rt", integrator, spp, out, seed, filt)


def _rt_child(integrator: str, spp: str, out: str, seed: str, filt: str = "") -> None:
    child.render_rt(cornell.SCENE, out, int(spp), filt=filt, width=cornell.W, height=cornell.H, seed=int(seed),
                    max_depth=cornell.DEPTH, integrator=integrator)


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
    cornell.OUT.mkdir(parents=True, exist_ok=True)
    times = {"path": [], "bdpt": []}
    cpu = {"path": [], "bdpt": []}
    rays = {}
    for run in range(a.runs):
        for name in times:
            info = render(name, a.spp, cornell.OUT / f"speed_{name}.exr", run)
            times[name].append(info["render_s"] / a.spp)
            cpu[name].append(info["cpu_s"] / a.spp)
            rays[name] = info["rays"] / (a.spp * cornell.W * cornell.H)
    per = {k: statistics.median(v) for k, v in times.items()}
    per_cpu = {k: statistics.median(v) for k, v in cpu.items()}
    print(f"Cornell box {cornell.W}x{cornell.H}, max_depth {cornell.DEPTH}, {a.spp} spp, median of {a.runs} runs "
          f"(load average {os.getloadavg()[0]:.1f})")
    for name, s in per.items():
        print(f"  {name:5} {s:7.2f} s per spp   {cornell.W * cornell.H / s / 1e3:8.1f} k samples/s   "
              f"CPU {per_cpu[name]:7.2f} s per spp   {cornell.W * cornell.H / per_cpu[name] / 1e3:8.1f} k samples/CPU s")
    print(f"  bdpt / path time per spp: {per['bdpt'] / per['path']:.2f}   CPU time: {per_cpu['bdpt'] / per_cpu['path']:.2f}")
    # The rays a sample (camera, extension and shadow rays): at the same cost a ray, BDPT's
    # time a sample over the path tracer's could not be under their ratio.
    print(f"  rays a sample: path {rays['path']:.2f}, bdpt {rays['bdpt']:.2f} (bdpt / path {rays['bdpt'] / rays['path']:.2f}); "
          f"CPU microseconds a ray: path {per_cpu['path'] / rays['path'] / (cornell.W * cornell.H) * 1e6:.3f}, "
          f"bdpt {per_cpu['bdpt'] / rays['bdpt'] / (cornell.W * cornell.H) * 1e6:.3f}")


def _rt_medium_child(integrator: str, spp: str, out: str, seed: str) -> None:
    """scenes/cornell_medium.lua under `integrator` at 512x512, max_depth 8."""
    child.render_rt(media.SCENE, out, int(spp), width=media.W, height=media.H, seed=int(seed), max_depth=media.DEPTH,
                    integrator=integrator)


def medium_render(integrator: str, spp: int, seed: int, fresh: bool) -> tuple[Path, dict]:
    out = cornell.OUT / f"media_{integrator}_{spp}spp.exr"
    if out.is_file() and out.with_suffix(".json").is_file() and not fresh:
        return out, json.loads(out.with_suffix(".json").read_text())
    cornell.OUT.mkdir(parents=True, exist_ok=True)
    info = child.run(__file__, "_rt_medium", integrator, spp, out, seed)
    out.with_suffix(".json").write_text(json.dumps(info))
    return out, info


def cmd_media(a) -> None:
    b_file, b_info = medium_render("bdpt", a.spp, 0, a.fresh)
    p_file, p_info = medium_render("path", a.path_spp, 1, a.fresh)
    bdpt, path = cornell.load_exr(b_file), cornell.load_exr(p_file)
    print(f"Cornell box with a medium sphere (scenes/cornell_medium.lua), {media.W}x{media.H}, max_depth {media.DEPTH}:")
    for name, info in (("bdpt", b_info), ("path", p_info)):
        print(f"  rt {name:4} {info['spp']:5} spp: {info['render_s']:7.1f} s, {info['cpu_s']:7.1f} CPU s "
              f"({info['cpu_s'] / info['spp']:.3f} CPU s per spp)")
    m_b, m_p = bdpt.mean(axis=(0, 1)), path.mean(axis=(0, 1))
    print(f"\n  {'channel':8} {'path mean':>10} {'bdpt mean':>10} {'bdpt/path - 1':>14}")
    for c, name in enumerate("RGB"):
        print(f"  {name:8} {m_p[c]:10.5f} {m_b[c]:10.5f} {m_b[c] / m_p[c] - 1:+14.4%}")
    block = cornell.rmse(cornell.block_means(bdpt), cornell.block_means(path)) / path.mean()
    print(f"  4x4 block-mean RMSE / path mean: {block:.4f}   per-pixel RMSE / mean: "
          f"{cornell.rmse(bdpt, path) / path.mean():.4f} (both images' noise)")
    print(f"\n  {'region':30} {'path RGB':>27} {'bdpt/path - 1 (R, G, B)':>28}")
    for name, (x0, x1, y0, y1) in media.REGIONS.items():
        r, t = path[y0:y1, x0:x1].mean(axis=(0, 1)), bdpt[y0:y1, x0:x1].mean(axis=(0, 1))
        print(f"  {name:30} {r[0]:8.4f} {r[1]:8.4f} {r[2]:8.4f}  " + "".join(f" {t[c] / r[c] - 1:+8.2%}" for c in range(3)))
    if list(media.OUT.glob("media_ref_*.exr")):
        ref_file, ref_spp = media.find_ref()
        ref = cornell.load_exr(ref_file)
        for name, img in (("bdpt", bdpt), ("path", path)):
            print(f"\n  rt {name} against Mitsuba 3 volpath at {ref_spp} spp:")
            media.agreement(img, ref)
    if not a.no_images:
        cornell.IMAGES.mkdir(parents=True, exist_ok=True)
        cornell.write_png(cornell.IMAGES / "media_bdpt.png", bdpt)
        print("\n  wrote docs/images/media_bdpt.png")


def main(argv=None) -> None:
    argv = sys.argv[1:] if argv is None else argv
    if argv and argv[0] == "_rt":
        return _rt_child(*argv[1:])
    if argv and argv[0] == "_rt_medium":
        return _rt_medium_child(*argv[1:])
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    sub = p.add_subparsers(dest="cmd", required=True)
    g = sub.add_parser("agree")
    g.add_argument("--spp", type=int, default=256)
    g.add_argument("--fresh", action="store_true", help="render again even if the image is cached")
    g.add_argument("--no-images", action="store_true")
    s = sub.add_parser("speed")
    s.add_argument("--spp", type=int, default=4)
    s.add_argument("--runs", type=int, default=3)
    m = sub.add_parser("media")
    m.add_argument("--spp", type=int, default=256)
    m.add_argument("--path-spp", type=int, default=1024)
    m.add_argument("--fresh", action="store_true", help="render again even if the images are cached")
    m.add_argument("--no-images", action="store_true")
    a = p.parse_args(argv)
    {"agree": cmd_agree, "speed": cmd_speed, "media": cmd_media}[a.cmd](a)


if __name__ == "__main__":
    main()
