#!/usr/bin/env python3
"""The radiosity integrator on the Cornell box: its speed and its agreement with Mitsuba 3.

    python3 benchmarks/radiosity_cornell.py [--spp 16] [--runs 3] [--no-images]

Renders scenes/cornell.lua at 512x512 with integrator='radiosity' (the scene's own
settings otherwise), `--runs` times in this process, and reports for the best run the
solve (the pre-pass: meshing, direct light, subdivision, shooting, refinement) and the
camera pass apart, wall and CPU seconds, with the solution's figures. Then a second camera
view of the same scene (the eye moved, looking at the box's centre) with the solution read
back from the file the first view wrote (RenderSettings.radiosity_file): it costs the camera
pass and reading the file only. Goals (issue 16): the solve under 2 s, a view under 0.5 s.

Agreement: against the converged Mitsuba reference of benchmarks/cornell.py (`python3
benchmarks/cornell.py ref` makes it; the one of the most spp found is used): each channel's
image mean within 2% of the reference's and the RMSE of 4x4-pixel block means under 4% of
the reference's mean, with cornell.py's table of regions. Writes docs/images/
cornell_radiosity.png and cornell_radiosity_diff.png (|radiosity - Mitsuba| of the block
means, white at 10% of the image mean) unless --no-images.
"""
from __future__ import annotations

import argparse
import shutil
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent))
sys.path.insert(0, str(HERE))

from cornell import IMAGES, REGIONS, SCENE, block_means, find_ref, load_exr, rmse, write_png  # noqa: E402

from raytracer.api import load  # noqa: E402
from raytracer.driver import RenderSettings, render_job  # noqa: E402

MEAN_GOAL, BLOCK_GOAL = 0.02, 0.04
SOLVE_GOAL, VIEW_GOAL = 2.0, 0.5
# The second view: the same room (scenes/lib/cornell_box.lua), the eye up, left and nearer,
# looking at the room's centre.
SECOND_VIEW = """local cornell = require 'lib.cornell_box'
gr.render(cornell.room(), 'second.png', 512, 512, {-0.6, 0.4, 3.2}, {0.6, -0.4, -3.2}, cornell.up, cornell.fovy,
          {0, 0, 0}, {}, cornell.options())
"""


def timed(scene: Path, settings: RenderSettings):
    t0, c0 = time.perf_counter(), time.process_time()
    r = render_job(load(scene)[0], settings)
    return r, time.perf_counter() - t0, time.process_time() - c0


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--spp", type=int, default=16)
    p.add_argument("--runs", type=int, default=3)
    p.add_argument("--no-images", action="store_true")
    a = p.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        runs = []
        for i in range(a.runs):
            file = str(Path(tmp) / f"cornell_{i}.rad")
            s = RenderSettings(width=512, height=512, spp=a.spp, integrator="radiosity", radiosity_file=file)
            runs.append(timed(SCENE, s) + (file,))
        r, wall, cpu, file = min(runs, key=lambda x: x[1])
        pre = r.prepass
        print(f"Cornell box 512x512, integrator 'radiosity', {a.spp} spp, best of {a.runs} runs:")
        print(f"  solve: {pre['seconds']:.3f} s wall ({pre['patches']} patches of {pre['patch_size']:.3f}, "
              f"{pre['elements']} elements, {pre['vertices']} vertices, {pre['shots']} shots, "
              f"{pre['rays'] / 1e6:.1f} M rays, unshot {pre['unshot']:.2e})  goal < {SOLVE_GOAL:g} s  "
              f"{'PASS' if pre['seconds'] < SOLVE_GOAL else 'FAIL'}")
        view = wall - pre["seconds"]
        print(f"  camera pass (the rest of render_job): {view:.3f} s wall; whole render {wall:.3f} s wall, "
              f"{cpu:.3f} s CPU  goal < {VIEW_GOAL:g} s  {'PASS' if view < VIEW_GOAL else 'FAIL'}")
        shutil.copytree(SCENE.parent / "lib", Path(tmp) / "lib")
        second = Path(tmp) / "cornell_second_view.lua"
        second.write_text(SECOND_VIEW)
        s = RenderSettings(width=512, height=512, spp=a.spp, integrator="radiosity", radiosity_file=file)
        r2, wall2, cpu2 = min((timed(second, s) for _ in range(a.runs)), key=lambda x: x[1])
        print(f"  a second view, the solution read back (loaded: {r2.prepass['loaded']}, "
              f"{r2.prepass['seconds']:.3f} s): {wall2:.3f} s wall, {cpu2:.3f} s CPU  goal < {VIEW_GOAL:g} s  "
              f"{'PASS' if wall2 < VIEW_GOAL else 'FAIL'}")
        if not a.no_images:
            write_png(IMAGES / "cornell_radiosity_second_view.png", r2.image)
    img = r.image.astype(np.float64)
    ref_file, ref_spp = find_ref()
    ref = load_exr(ref_file)
    m_ref, m_img = ref.mean(axis=(0, 1)), img.mean(axis=(0, 1))
    rel = m_img / m_ref - 1
    block = rmse(block_means(img), block_means(ref)) / ref.mean()
    print(f"  against Mitsuba 3 at {ref_spp} spp: channel means radiosity/Mitsuba - 1: "
          + ", ".join(f"{v:+.3%}" for v in rel))
    for name, (x0, x1, y0, y1) in REGIONS.items():
        q, t = ref[y0:y1, x0:x1].mean(axis=(0, 1)), img[y0:y1, x0:x1].mean(axis=(0, 1))
        print(f"    {name:28}" + "".join(f" {t[c] / q[c] - 1:+8.2%}" for c in range(3)))
    worst = float(np.abs(rel).max())
    print(f"  channel means within {MEAN_GOAL:.0%}: worst {worst:.3%}  {'PASS' if worst <= MEAN_GOAL else 'FAIL'}")
    print(f"  4x4 block-mean RMSE under {BLOCK_GOAL:.0%} of the mean: {block:.3%}  "
          f"{'PASS' if block < BLOCK_GOAL else 'FAIL'}")
    if not a.no_images:
        write_png(IMAGES / "cornell_radiosity.png", img)
        diff = np.abs(block_means(img) - block_means(ref)).mean(axis=2) / (0.1 * ref.mean())
        diff = np.repeat(np.repeat(diff, 4, axis=0), 4, axis=1)
        from raytracer.imageio.write import write_image
        write_image(IMAGES / "cornell_radiosity_diff.png", np.repeat(diff[..., None], 3, axis=2).astype(np.float32))
        print("  wrote docs/images/cornell_radiosity.png, cornell_radiosity_diff.png, "
              "cornell_radiosity_second_view.png")


if __name__ == "__main__":
    main()
