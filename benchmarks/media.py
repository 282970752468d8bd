#!/usr/bin/env python3
"""rt against Mitsuba 3 on its Cornell box with a sphere of homogeneous medium (issue 17,
item 6): prints figures, asserts nothing.

    python3 benchmarks/media.py ref [--spp 1024]     the converged Mitsuba reference (cached)
    python3 benchmarks/media.py agree [--spp 1024]   rt's render against it
    python3 benchmarks/media.py speed [--spp 16] [--runs 3]   samples/s and RMSE: Mitsuba, rt

The scene is scenes/cornell_medium.lua: scenes/cornell.lua's box (mi.cornell_box()) with a
sphere of centre (0, 0.1, 0.3) and radius 0.35 inside an index-matched boundary, holding a
homogeneous medium of sigma_t 2.5, albedo 0.8, isotropic; 512x512, max_depth 8, Gaussian
filter. Mitsuba's is the same dict with volpath and a null-BSDF sphere
(benchmarks/media_mitsuba.py, scalar_rgb), always in a child process; rt renders in a child
too (benchmarks/cornell.py's `_rt`).

- ref: Mitsuba at --spp (seed 7) into benchmarks/out/media_ref_SPP.exr with a .json of its
  time; an existing file is reused, `agree` and `speed` take the one of the most spp.
- agree: rt at --spp (seed 0; --reuse takes the image an earlier run left). Goals: each channel's image mean within 1% of Mitsuba's,
  and the RMSE of 4x4-pixel block means under 2.5% of Mitsuba's mean. Writes
  docs/images/media_rt.png and media_mitsuba.png (the same sRGB curve).
- speed: --runs rounds at --spp, a fresh process per renderer (round i seeds both with i),
  timing the render alone (rt's render_job builds its scene and BVH too), wall and CPU
  seconds (CPU time is what a machine shared with other work leaves comparable). Samples/s =
  512 * 512 * spp / median seconds; goal: rt at least 2x Mitsuba at equal or lower RMSE
  against the reference (mean over the runs).
"""
from __future__ import annotations

import argparse
import json
import statistics
import subprocess
import sys
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
REPO = HERE.parent
sys.path.insert(0, str(HERE))
import cornell  # noqa: E402  (benchmarks/cornell.py: EXR reading, block means, rt's child)

SCENE = REPO / "scenes" / "cornell_medium.lua"
MITSUBA = HERE / "media_mitsuba.py"
OUT = HERE / "out"
IMAGES = REPO / "docs" / "images"
W = H = 512
DEPTH = 8
MEAN_GOAL, BLOCK_GOAL, SPEED_GOAL = 0.01, 0.025, 2.0

# Regions of the 512x512 image (x0, x1, y0, y1), row 0 at the top: the sphere projects to
# a disc of radius about 80 pixels around (256, 226).
REGIONS = {
    "sphere, right of the box": (270, 320, 180, 270),
    "sphere over the large box": (200, 250, 180, 215),
    "large box, through the sphere": (200, 250, 240, 300),
    "back wall": (330, 390, 115, 200),
    "floor under the sphere": (150, 240, 450, 495),
    "light": (222, 290, 67, 79),
    "red wall (left)": (20, 95, 150, 350),
    "green wall (right)": (417, 492, 150, 350),
}


def mitsuba(spp: int, out: Path, seed: int) -> dict:
    cmd = [sys.executable, str(MITSUBA), "render", str(spp), str(out), str(seed), str(W)]
    p = subprocess.run(cmd, capture_output=True, text=True, check=True)
    return json.loads(p.stdout.strip().splitlines()[-1])


def rt(spp: int, out: Path, seed: int) -> dict:
    return cornell.rt_render(spp, out, seed, DEPTH, SCENE)


def find_ref() -> tuple[Path, int]:
    found = sorted((int(p.stem.split("_")[-1]), p) for p in OUT.glob("media_ref_*.exr") if p.stem.split("_")[-1].isdigit())
    if not found:
        sys.exit("no Mitsuba reference: run `python3 benchmarks/media.py ref` first")
    spp, p = found[-1]
    return p, spp


def cmd_ref(a) -> None:
    path = OUT / f"media_ref_{a.spp}.exr"
    if path.is_file():
        print(f"reference: {path.relative_to(REPO)} (cached)")
        return
    OUT.mkdir(exist_ok=True)
    print(f"rendering the Mitsuba reference at {a.spp} spp (seed 7; minutes) ...", flush=True)
    info = mitsuba(a.spp, path, 7)
    path.with_suffix(".json").write_text(json.dumps({**info, "seed": 7}, indent=1))
    print(f"reference: {path.relative_to(REPO)}, {info['render_s']:.0f} s")


def agreement(img: np.ndarray, ref: np.ndarray) -> tuple[float, float]:
    m_ref, m_img = ref.mean(axis=(0, 1)), img.mean(axis=(0, 1))
    rel = m_img / m_ref - 1
    print(f"  {'channel':8} {'Mitsuba mean':>13} {'rt mean':>10} {'rt/Mitsuba - 1':>15}")
    for c, name in enumerate("RGB"):
        print(f"  {name:8} {m_ref[c]:13.5f} {m_img[c]:10.5f} {rel[c]:+15.4%}")
    block = cornell.rmse(cornell.block_means(img), cornell.block_means(ref)) / ref.mean()
    print(f"  per-pixel RMSE / mean: {cornell.rmse(img, ref) / ref.mean():.4f} (both images' noise)")
    print(f"\n  {'region':30} {'Mitsuba RGB':>27} {'rt/Mitsuba - 1 (R, G, B)':>28}")
    for name, (x0, x1, y0, y1) in REGIONS.items():
        r, t = ref[y0:y1, x0:x1].mean(axis=(0, 1)), img[y0:y1, x0:x1].mean(axis=(0, 1))
        d = "".join(f" {t[c] / r[c] - 1:+8.2%}" for c in range(3))
        print(f"  {name:30} {r[0]:8.4f} {r[1]:8.4f} {r[2]:8.4f}  {d}")
    worst = float(np.abs(rel).max())
    print(f"\n  channel means within {MEAN_GOAL:.0%}: worst {worst:.3%}  {'PASS' if worst <= MEAN_GOAL else 'FAIL'}")
    print(f"  4x4 block-mean RMSE under {BLOCK_GOAL:.1%} of the mean: {block:.3%}  "
          f"{'PASS' if block < BLOCK_GOAL else 'FAIL'}")
    return worst, block


def cmd_agree(a) -> None:
    ref_file, ref_spp = find_ref()
    ref = cornell.load_exr(ref_file)
    out = OUT / f"media_rt_{a.spp}.exr"
    if a.reuse and out.is_file() and out.with_suffix(".json").is_file():
        info = json.loads(out.with_suffix(".json").read_text())
    else:
        info = rt(a.spp, out, 0)
        out.with_suffix(".json").write_text(json.dumps(info))
    img = cornell.load_exr(out)
    print(f"Cornell box with a medium sphere, {W}x{H}, max_depth {DEPTH}: rt at {a.spp} spp "
          f"({info['render_s']:.1f} s) against Mitsuba 3 scalar_rgb volpath at {ref_spp} spp "
          f"({ref_file.relative_to(REPO)})")
    agreement(img, ref)
    if not a.no_images:
        IMAGES.mkdir(parents=True, exist_ok=True)
        cornell.write_png(IMAGES / "media_rt.png", img)
        cornell.write_png(IMAGES / "media_mitsuba.png", ref)
        print("  wrote docs/images/media_rt.png, media_mitsuba.png")


def cmd_speed(a) -> None:
    ref_file, ref_spp = find_ref()
    ref = cornell.load_exr(ref_file)
    OUT.mkdir(exist_ok=True)
    times: dict[str, list] = {"Mitsuba 3 scalar_rgb volpath": [], "rt path": []}
    cpu: dict[str, list] = {k: [] for k in times}
    errors: dict[str, list] = {k: [] for k in times}
    for i in range(a.runs):
        for name, fn in zip(times, (mitsuba, rt)):
            out = OUT / f"media_speed_{name.split()[0]}_{i}.exr"
            info = fn(a.spp, out, i)
            times[name].append(info["render_s"])
            cpu[name].append(info["render_cpu_s"])
            errors[name].append(cornell.rmse(cornell.load_exr(out), ref))
    print(f"Cornell box with a medium sphere, {W}x{H}, {a.spp} spp, max_depth {DEPTH}, {a.runs} runs "
          f"(reference: Mitsuba {ref_spp} spp)")
    rate = {}
    for name in times:
        t = statistics.median(times[name])
        rate[name] = W * H * a.spp / t
        print(f"  {name:30} median {t:7.2f} s ({statistics.median(cpu[name]):7.2f} CPU s)  "
              f"{rate[name] / 1e6:6.3f} Msamples/s  RMSE {statistics.mean(errors[name]):.5f}")
    mi_name, rt_name = list(times)
    ratio = rate[rt_name] / rate[mi_name]
    lower = statistics.mean(errors[rt_name]) <= statistics.mean(errors[mi_name])
    by_cpu = statistics.median(cpu[mi_name]) / statistics.median(cpu[rt_name])
    print(f"  by CPU time (what a loaded machine leaves comparable): rt {by_cpu:.2f}x Mitsuba")
    print(f"  rt / Mitsuba samples/s: {ratio:.2f}x (goal {SPEED_GOAL:g}x)  "
          f"{'PASS' if ratio >= SPEED_GOAL and lower else 'FAIL'}; RMSE {'<=' if lower else '>'} Mitsuba's")


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    sub = p.add_subparsers(dest="cmd", required=True)
    r = sub.add_parser("ref")
    r.add_argument("--spp", type=int, default=1024)
    g = sub.add_parser("agree")
    g.add_argument("--spp", type=int, default=1024)
    g.add_argument("--no-images", action="store_true")
    g.add_argument("--reuse", action="store_true", help="rt's image of an earlier run at this spp, if there is one")
    s = sub.add_parser("speed")
    s.add_argument("--spp", type=int, default=16)
    s.add_argument("--runs", type=int, default=3)
    a = p.parse_args()
    {"ref": cmd_ref, "agree": cmd_agree, "speed": cmd_speed}[a.cmd](a)


if __name__ == "__main__":
    main()
