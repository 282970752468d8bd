#!/usr/bin/env python3
"""rt against Mitsuba 3 on its Cornell box holding a box of heterogeneous smoke (issue 17,
item 7): prints figures, asserts nothing.

    python3 benchmarks/media_grid.py agree [--spp 1024] [--ref-spp 1024] [--width 256] [--filter box]

The scene is scenes/cornell_medium.lua's box (mi.cornell_box()) with, instead of its
sphere, an index-matched box x in [-0.35, 0.35], y in [-0.3, 0.8], z in [0.12, 0.7] whose
medium's density is scenes/grids/smoke.nrrd (40 x 64 x 40 bytes), which the benchmark writes
out as `.npy` for rt and as `.vol` for Mitsuba (the issue's forms): sigma_t = 12 / 255 per
unit of density (12 where the grid is 255), albedo 0.8, isotropic; max_depth 8, Gaussian
filter. Mitsuba renders the same grid as a .vol file (written here) through its
`heterogeneous` medium and `gridvolume` (scalar_rgb volpath, in a child process). Mitsuba's
grid samples are cell-centred, rt's on the nodes of the box's lattice (media/grid.h), so
the .vol's box is rt's grown by half a sample spacing on each side: the two trilinear
densities are then the same inside the box (and the margin is outside the solid, where
neither medium is).

Goals (as benchmarks/media.py's): each channel's image mean within 1% of Mitsuba's, and the
RMSE of 4x4-pixel block means under 3% of Mitsuba's mean (also given without the lamp's
block rows, whose outline the two filters draw differently). `--filter box` gives both
renderers the same pixel filter, a box of radius 0.5 (Mitsuba's `box`, rt's `box:0.5`), so
the lamp's outline is drawn alike and the whole image can be held to the goal. The images go to
benchmarks/out/ (media_grid_*.exr) and docs/images/media_grid_rt.png, _mitsuba.png.
"""
from __future__ import annotations

import argparse
import json
import shutil
import struct
import sys
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
REPO = HERE.parent
sys.path.insert(0, str(HERE))
import child  # noqa: E402  (benchmarks/child.py: the renders in child processes)
import cornell  # noqa: E402  (benchmarks/cornell.py: EXR reading, block means, PNGs)

OUT = HERE / "out"
GRID = REPO / "scenes" / "grids" / "smoke.nrrd"
LO, HI = np.array([-0.35, -0.3, 0.12]), np.array([0.35, 0.8, 0.7])
SIGMA_T_MAX, ALBEDO, DEPTH = 12.0, 0.8, 8
SCALE = SIGMA_T_MAX / 255
MEAN_GOAL, BLOCK_GOAL = 0.01, 0.03

RT_BOX = f"""
local boundary = gr.material{{kd = {{0, 0, 0}}, transmit = 1, ior = 1}}
local smoke = gr.cube('smoke-box')
smoke:scale({HI[0] - LO[0]:.17g}, {HI[1] - LO[1]:.17g}, {HI[2] - LO[2]:.17g})
smoke:translate({LO[0]:.17g}, {LO[1]:.17g}, {LO[2]:.17g})
smoke:set_material(boundary)
smoke:set_medium(gr.medium{{sigma_a = {SCALE * (1 - ALBEDO):.17g}, sigma_s = {SCALE * ALBEDO:.17g}, g = 0,
                           density = 'smoke.npy'}})
room:add_child(smoke)

gr.render(room, 'media_grid.png', 512, 512,
          cornell.eye, cornell.view, cornell.up, cornell.fovy,
          {{0, 0, 0}}, {{}}, cornell.options())
"""


def rt_scene() -> Path:
    """scenes/cornell_medium.lua up to its sphere, then the smoke box, beside copies of the
    grid and of the box's module (scenes/lib/cornell_box.lua)."""
    text = (REPO / "scenes" / "cornell_medium.lua").read_text()
    text = text[:text.index("-- The sphere:")] + RT_BOX
    (OUT / "lib").mkdir(parents=True, exist_ok=True)
    from raytracer.scene.grids import read_nrrd
    # rt's .npy is indexed a[x, y, z] (raytracer/scene/grids.py); the reader gives (nz, ny, nx).
    np.save(OUT / "smoke.npy", np.transpose(read_nrrd(GRID, "smoke"), (2, 1, 0)))
    shutil.copy(REPO / "scenes" / "lib" / "cornell_box.lua", OUT / "lib" / "cornell_box.lua")
    path = OUT / "media_grid.lua"
    path.write_text(text)
    return path


def write_vol(path: Path, grid: np.ndarray, lo, hi) -> None:
    """Mitsuba's binary volume format (version 3, float32, one channel, x fastest)."""
    nz, ny, nx = grid.shape
    head = b"VOL" + bytes([3]) + struct.pack("<iiiii", 1, nx, ny, nz, 1) + struct.pack("<6f", *lo, *hi)
    path.write_bytes(head + np.ascontiguousarray(grid, "<f4").tobytes())


def _mitsuba_child(spp: int, out: str, seed: int, width: int, filt: str) -> None:
    import mitsuba as mi
    mi.set_variant("scalar_rgb")
    from raytracer.scene.grids import read_nrrd
    grid = read_nrrd(GRID, "smoke")
    nz, ny, nx = grid.shape
    h = (HI - LO) / (np.array([nx, ny, nz]) - 1)   # the node spacing
    vlo, vhi = LO - h / 2, HI + h / 2               # cell-centred samples on rt's nodes
    vol = OUT / "smoke.vol"
    write_vol(vol, grid, vlo, vhi)
    T = mi.ScalarTransform4f
    d = mi.cornell_box()
    d["sensor"]["film"]["width"] = d["sensor"]["film"]["height"] = width
    d["integrator"] = {"type": "volpath", "max_depth": DEPTH}
    if filt == "box":
        d["sensor"]["film"]["rfilter"] = {"type": "box"}
    centre, half = (LO + HI) / 2, (HI - LO) / 2
    d["smoke-box"] = {
        "type": "cube", "to_world": T().translate(centre.tolist()).scale(half.tolist()),
        "bsdf": {"type": "null"},
        "interior": {"type": "heterogeneous", "albedo": ALBEDO, "scale": SCALE, "phase": {"type": "isotropic"},
                     "sigma_t": {"type": "gridvolume", "filename": str(vol),
                                 "to_world": T().translate(vlo.tolist()).scale((vhi - vlo).tolist())}},
    }
    scene = mi.load_dict(d)
    t0, c0 = time.perf_counter(), time.process_time()
    img = mi.render(scene, spp=spp, seed=seed)
    t1, c1 = time.perf_counter(), time.process_time()
    mi.util.write_bitmap(out, img)
    print(json.dumps({"spp": spp, "render_s": t1 - t0, "render_cpu_s": c1 - c0}), flush=True)


def _rt_child(spp: int, out: str, seed: int, width: int, filt: str) -> None:
    child.render_rt(rt_scene(), out, spp, cpu_key="render_cpu_s", filt="box:0.5" if filt == "box" else "",
                    width=width, height=width, seed=seed)


def render(which: str, spp: int, out: Path, seed: int, width: int, filt: str) -> dict:
    return child.run(__file__, f"_{which}", spp, out, seed, width, filt, who=which)


def cmd_agree(a) -> None:
    OUT.mkdir(exist_ok=True)
    tag = "" if a.filter == "gaussian" else f"_{a.filter}"
    ref_file = OUT / f"media_grid_mitsuba_{a.width}_{a.ref_spp}{tag}.exr"
    if not ref_file.is_file():
        print(f"rendering Mitsuba at {a.ref_spp} spp (seed 7) ...", flush=True)
        info = render("mitsuba", a.ref_spp, ref_file, 7, a.width, a.filter)
        ref_file.with_suffix(".json").write_text(json.dumps(info))
    ref_info = json.loads(ref_file.with_suffix(".json").read_text())
    out = OUT / f"media_grid_rt_{a.width}_{a.spp}{tag}.exr"
    print(f"rendering rt at {a.spp} spp (seed 0) ...", flush=True)
    info = render("rt", a.spp, out, 0, a.width, a.filter)
    ref, img = cornell.load_exr(ref_file), cornell.load_exr(out)
    print(f"Cornell box with a box of grid smoke, {a.width}x{a.width}, max_depth {DEPTH}, {a.filter} filter: "
          f"rt at {a.spp} spp "
          f"({info['render_s']:.1f} s, {info['render_cpu_s']:.1f} CPU s) against Mitsuba 3 scalar_rgb volpath at "
          f"{a.ref_spp} spp ({ref_info['render_s']:.1f} s, {ref_info['render_cpu_s']:.1f} CPU s)")
    m_ref, m_img = ref.mean(axis=(0, 1)), img.mean(axis=(0, 1))
    rel = m_img / m_ref - 1
    for c, name in enumerate("RGB"):
        print(f"  {name}: Mitsuba {m_ref[c]:.5f}  rt {m_img[c]:.5f}  rt/Mitsuba - 1 {rel[c]:+.4%}")
    # The box's own pixels: the middle of the image, where the smoke is.
    w = a.width
    box = (slice(int(0.3 * w), int(0.62 * w)), slice(int(0.38 * w), int(0.62 * w)))
    rb = img[box].mean(axis=(0, 1)) / ref[box].mean(axis=(0, 1)) - 1
    print(f"  the smoke's pixels (rows 30-62%, columns 38-62%): rt/Mitsuba - 1 "
          f"{rb[0]:+.3%} {rb[1]:+.3%} {rb[2]:+.3%}")
    block = cornell.rmse(cornell.block_means(img), cornell.block_means(ref)) / ref.mean()
    worst = float(np.abs(rel).max())
    print(f"  channel means within {MEAN_GOAL:.0%}: worst {worst:.3%}  {'PASS' if worst <= MEAN_GOAL else 'FAIL'}")
    print(f"  4x4 block-mean RMSE under {BLOCK_GOAL:.0%} of the mean: {block:.3%}  "
          f"{'PASS' if block < BLOCK_GOAL else 'FAIL'}")
    # The lamp (rows up to 19% of the image) is a bright step whose outline each renderer's
    # filter draws its own way (docs/cornell.md): at a low resolution its few blocks weigh
    # on the RMSE of all of them, so it is also given without them.
    top = int(0.19 * w) // 4
    rest = cornell.rmse(cornell.block_means(img)[top:], cornell.block_means(ref)[top:]) / ref.mean()
    print(f"  the same below the lamp's rows (block rows {top} and down): {rest:.3%}  "
          f"{'PASS' if rest < BLOCK_GOAL else 'FAIL'}")
    images = REPO / "docs" / "images"
    cornell.write_png(images / f"media_grid_rt{tag}.png", img)
    cornell.write_png(images / f"media_grid_mitsuba{tag}.png", ref)
    print(f"  wrote docs/images/media_grid_rt{tag}.png, media_grid_mitsuba{tag}.png")


def main(argv=None) -> None:
    argv = sys.argv[1:] if argv is None else argv
    if argv and argv[0] in ("_mitsuba", "_rt"):
        (_mitsuba_child if argv[0] == "_mitsuba" else _rt_child)(int(argv[1]), argv[2], int(argv[3]), int(argv[4]), argv[5])
        return
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    sub = p.add_subparsers(dest="cmd", required=True)
    s = sub.add_parser("agree")
    s.add_argument("--spp", type=int, default=1024)
    s.add_argument("--ref-spp", type=int, default=1024)
    s.add_argument("--width", type=int, default=256)
    s.add_argument("--filter", choices=("gaussian", "box"), default="gaussian",
                   help="box: both renderers use a box of radius 0.5 (default: each its Gaussian)")
    a = p.parse_args(argv)
    cmd_agree(a)


if __name__ == "__main__":
    main()
