#!/usr/bin/env python3
"""Denoising (render option `denoise`) on the Cornell box: prints figures, asserts nothing.

    python3 benchmarks/denoise.py [--spp 16] [--against 128] [--runs 1] [--threads 2]

scenes/cornell.lua at 512x512 (its Gaussian filter, max_depth 8) rendered by rt at --spp with
denoise=true and at --against spp without, each against the converged Mitsuba 3 reference of
benchmarks/cornell.py (benchmarks/out/cornell_ref_SPP.exr, the most spp found: `cornell.py
ref` makes one; a copy is fine). The RMSE is over the rows below the lamp (from row 88: the
lamp covers rows 64-82, and its outline is a step whose pixels the filters draw differently,
docs/cornell.md "outline"), all three channels, linear radiance. Also shown, from the same
--spp render: the noisy image itself, OIDN given rt's Gaussian-filtered image instead of the
box-filtered beauty it is given (why the film keeps one), and OIDN without its albedo and
normal guides. Times: the render (render_job's seconds, denoising included, and the
process's CPU seconds over all threads, which a shared machine's load moves less) and the
denoising alone (RenderResult.denoise_seconds: the first in the process, which loads OIDN's
weights), median over --runs (seeds 0, 1, ...); and the same denoising again, warm, in
wall and CPU seconds (the CPU seconds hold still on a shared machine).
Goal (issue 15 item 11): --spp denoised closer to the reference than --against undenoised.
"""
from __future__ import annotations

import argparse
import statistics
import sys
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
REPO = HERE.parent
sys.path.insert(0, str(REPO))
sys.path.insert(0, str(HERE))

from cornell import DEPTH, OUT, SCENE, H, W, find_ref, load_exr  # noqa: E402  (benchmarks/cornell.py)

BELOW_LAMP = 88   # first row counted


def rmse(a: np.ndarray, b: np.ndarray) -> float:
    return float(np.sqrt(np.mean((a[BELOW_LAMP:] - b[BELOW_LAMP:]) ** 2)))


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--spp", type=int, default=16, help="samples per pixel of the denoised render")
    p.add_argument("--against", type=int, default=128, help="samples per pixel of the undenoised one")
    p.add_argument("--runs", type=int, default=1, help="renders of each, seeds 0, 1, ... (medians)")
    p.add_argument("--threads", type=int, default=2)
    a = p.parse_args()

    from raytracer import denoise
    from raytracer.api import load
    from raytracer.driver import RenderSettings, render_job
    from raytracer.imageio.write import write_image

    ref_file, ref_spp = find_ref(DEPTH)
    ref = load_exr(ref_file)
    job = load(SCENE)[0]
    rows = {}
    cpu = []   # denoising the same image again (OIDN loaded and warm): wall and CPU seconds

    def add(name, image, seconds=None, denoise_s=None, cpu_s=None):
        rows.setdefault(name, []).append((rmse(image.astype(np.float64), ref), seconds, denoise_s, cpu_s))

    def timed(settings):
        c0 = time.process_time()
        r = render_job(job, settings)
        return r, time.process_time() - c0

    for seed in range(a.runs):
        base = dict(width=W, height=H, max_depth=DEPTH, seed=seed, threads=a.threads)
        r, c = timed(RenderSettings(spp=a.spp, denoise=True, **base))
        add(f"{a.spp} spp, denoised", r.image, r.seconds, r.denoise_seconds, c)
        if seed == 0:   # to look at: benchmarks/out/denoise_*.png (gitignored)
            OUT.mkdir(exist_ok=True)
            write_image(OUT / f"denoise_{a.spp}spp.png", r.image, tonemap="srgb")
            write_image(OUT / f"denoise_{a.spp}spp_noisy.png", r.layers["noisy"], tonemap="srgb")
        add(f"{a.spp} spp, not denoised (the noisy layer)", r.layers["noisy"])
        add(f"{a.spp} spp, box-filtered beauty (OIDN's input)", r.layers["noisy_box"])
        t0 = time.perf_counter()
        add(f"{a.spp} spp, OIDN given the Gaussian-filtered image",
            denoise.denoise(r.layers["noisy"], r.layers["albedo"], r.layers["normal"], a.threads), None,
            time.perf_counter() - t0)
        t0, c0 = time.perf_counter(), time.process_time()
        denoise.denoise(r.layers["noisy_box"], r.layers["albedo"], r.layers["normal"], a.threads)
        cpu.append((time.perf_counter() - t0, time.process_time() - c0))
        flat = np.zeros_like(r.layers["albedo"])
        add(f"{a.spp} spp, OIDN without albedo and normal",
            denoise.denoise(r.layers["noisy_box"], flat + 1, flat, a.threads))
        r, c = timed(RenderSettings(spp=a.against, **base))
        add(f"{a.against} spp, not denoised", r.image, r.seconds, None, c)
        if seed == 0:
            write_image(OUT / f"denoise_{a.against}spp_noisy.png", r.image, tonemap="srgb")

    print(f"Cornell box {W}x{H}, max_depth {DEPTH}, Gaussian filter; RMSE over rows {BELOW_LAMP}-{H - 1} "
          f"against Mitsuba 3 at {ref_spp} spp ({ref_file.name}); {a.threads} threads, {a.runs} run(s)")
    print(f"  {'image':52} {'RMSE':>8} {'render s':>9} {'denoise s':>10} {'render CPU s':>13}")
    med = lambda xs: statistics.median(xs) if all(x is not None for x in xs) else None
    fmt = lambda x, f: f"{x:{f}}" if x is not None else ""
    for name, runs in rows.items():
        e, s, d, c = (med([r[i] for r in runs]) for i in range(4))
        print(f"  {name:52} {e:8.5f} {fmt(s, '9.2f'):>9} {fmt(d, '10.3f'):>10} {fmt(c, '13.2f'):>13}")
    wall, proc = (statistics.median(c[i] for c in cpu) for i in (0, 1))
    print(f"  denoising {W}x{H} again, OIDN warm: {wall:.3f} s wall, {proc:.3f} s CPU (all threads)")
    den, plain = med([r[0] for r in rows[f"{a.spp} spp, denoised"]]), med([r[0] for r in rows[f"{a.against} spp, not denoised"]])
    print(f"goal: {a.spp} spp denoised ({den:.5f}) closer than {a.against} spp ({plain:.5f}): "
          f"{'PASS' if den < plain else 'FAIL'}")


if __name__ == "__main__":
    main()
