#!/usr/bin/env python3
"""rt against Mitsuba 3 on Mitsuba's own Cornell box: prints figures, asserts nothing.

    python3 benchmarks/cornell.py ref [--spp 4096]        the converged Mitsuba reference (cached)
    python3 benchmarks/cornell.py agree [--spp 1024] [--cycles]   rt's (and Cycles') render against it
    python3 benchmarks/cornell.py speed [--spp 16] [--runs 3]   samples/s and RMSE: Mitsuba, Cycles, rt
    python3 benchmarks/cornell.py outline [--spp 1024]    the light's outline: filters or noise

The scene is scenes/cornell.lua, mi.cornell_box() rebuilt in gr (tests/test_cornell.py
checks its geometry against Mitsuba's dump), at 512x512 with max_depth 8. Mitsuba runs
through /work/shared/benchmarks/cornell.py (variant scalar_rgb), always as a child process;
rt renders in a child process too (`_rt`, below), so neither shares an interpreter with the
other. docs/cornell.md explains every figure.

- ref: `cornell.py ref SPP` (seed 7) into benchmarks/out/cornell_ref_SPP.exr, with a
  sidecar .json recording its spp and time; an existing file is reused. `agree` and `speed`
  use the reference of the most spp found there.
- agree: rt at --spp (seed 0, so its noise is independent of the reference's), EXR, linear.
  Goals (issue 6): each channel's image mean within 1% of the reference's, and the RMSE of
  4x4-pixel block means under 2% of the reference's mean. Also a table of regions (walls,
  light, boxes) to say where a difference is. Writes docs/images/cornell_rt.png,
  cornell_mitsuba.png (the same sRGB curve and exposure) and cornell_diff.png.
- speed: --runs rounds at --spp, each one fresh process per renderer in turn (Mitsuba,
  Cycles with and without its light tree, rt; round i uses seed i in all). The time is the
  render alone: Mitsuba's mi.render() (its scene, BVH included, is loaded before), Cycles'
  bpy.ops.render.render() (which syncs the scene and builds its BVH, as rt's does; bpy's
  import and the bpy scene are made before) and rt's render_job() (which also builds its
  core scene and BVH), none counting interpreter, Lua or import start-up. Samples/s =
  512 * 512 * spp / median render seconds; goal: rt at least 2x Mitsuba. RMSE of each image
  against the reference, mean over the runs, and its channel means; goal: rt's <= Mitsuba's.
- outline: the crop around the light only (cmd_outline), Gaussian and box filters in both.
- Cycles (Blender 5.0's, pip `bpy`), the second anchor: the same box built in bpy from
  ../shared/reference-scenes/cornell_box.json by cycles_cornell.py (which says how each
  setting matches Mitsuba's), rendered in a child process too (`_cycles`), CPU, 2 threads,
  no adaptive sampling, no denoiser, with its light tree (the default) and without. `speed`
  runs it beside the others when bpy is installed (--no-cycles to leave it out); `agree
  --cycles` compares its image with the reference too, as rt's.
--max-depth D renders every renderer at another depth (2: direct light only), for finding
where a disagreement comes from; Mitsuba's dict then gets the same max_depth.
"""
from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
REPO = HERE.parent
sys.path.insert(0, str(REPO))
import child  # noqa: E402  (benchmarks/child.py, beside this file: rt's renders in child processes)

SHARED = Path("/work/shared/benchmarks/cornell.py")
if not SHARED.is_file():
    SHARED = REPO.parent / "shared" / "benchmarks" / "cornell.py"
SCENE = REPO / "scenes" / "cornell.lua"
OUT = HERE / "out"                       # cache, gitignored
IMAGES = REPO / "docs" / "images"
W = H = 512
DEPTH = 8                                # the dict's max_depth

MEAN_GOAL = 0.01        # per-channel relative difference of the image means
BLOCK_GOAL = 0.02       # RMSE of 4x4 block means over the reference's mean
SPEED_GOAL = 3.0        # rt samples/s over Mitsuba's (issue 12)
MITSUBA = "Mitsuba 3 scalar_rgb"
CYCLES = {"Cycles, light tree": True, "Cycles, no light tree": False}   # name: use_light_tree
MARK = "CORNELL_JSON "   # the child's result line: Blender prints to stdout too

# Regions of the 512x512 image, (x0, x1, y0, y1) in pixels, row 0 at the top, from the
# camera's projection (focal length 256 / tan(fovy / 2) = 716.7 pixels): the room's front
# edge is at x, y = 9 and 503, the back wall's at 110 and 402, the light at x 216-296,
# y 64-82. Each stays a few pixels inside its surface.
REGIONS = {
    "red wall (left)": (20, 95, 150, 350),
    "green wall (right)": (417, 492, 150, 350),
    "back wall": (150, 390, 115, 200),
    "ceiling": (130, 380, 20, 55),
    "light": (222, 290, 67, 79),
    "floor, front left": (40, 130, 450, 495),
    "large box, front faces": (150, 240, 260, 380),
    "small box, front faces": (270, 370, 360, 460),
    "floor, small box's shadow": (395, 440, 450, 490),
}


# ---------------------------------------------------------------------------- images

def load_exr(path: Path) -> np.ndarray:
    """(H, W, 3) float64 linear RGB, row 0 the top: OpenEXR lists scanlines from the data
    window's top (increasing y), which is how both renderers write them."""
    import OpenEXR
    with OpenEXR.File(str(path)) as f:
        ch = f.channels()
        if "RGB" in ch or "RGBA" in ch:
            rgb = np.asarray(ch["RGB" if "RGB" in ch else "RGBA"].pixels)[..., :3]
        else:
            rgb = np.stack([np.asarray(ch[c].pixels) for c in "RGB"], axis=-1)
    return rgb.astype(np.float64)


def check_orientation(img: np.ndarray, who: str) -> None:
    """Refuse a flipped image: the red wall is on the left, the light at the top."""
    left, right = img[:, 20:60].mean(axis=(0, 1)), img[:, 452:492].mean(axis=(0, 1))
    top, bottom = img[:H // 2].mean(), img[H // 2:].mean()
    ok = left[0] > left[1] and right[1] > right[0] and img[67:79, 222:290].mean() > 5 * img.mean()
    if not ok:
        sys.exit(f"{who}: not the Cornell box the right way round (left {left}, right {right}, "
                 f"top {top:.3f}, bottom {bottom:.3f})")


def block_means(img: np.ndarray, b: int = 4) -> np.ndarray:
    h, w = img.shape[0] // b * b, img.shape[1] // b * b
    return img[:h, :w].reshape(h // b, b, w // b, b, 3).mean(axis=(1, 3))


def rmse(a: np.ndarray, b: np.ndarray) -> float:
    return float(np.sqrt(np.mean((a - b) ** 2)))


def write_png(path: Path, img: np.ndarray) -> None:
    from raytracer.imageio.write import write_image
    write_image(path, img.astype(np.float32), tonemap="srgb", exposure=0.0)


# ---------------------------------------------------------------------------- renderers

def mitsuba_render(spp: int, out: Path, seed: int, depth: int) -> dict:
    """One Mitsuba render as a child process: the shared script's `render`, or at another
    max_depth the same steps with the dict's max_depth changed (`_mitsuba`, below)."""
    if depth == DEPTH:
        cmd = [sys.executable, str(SHARED), "render", str(spp), str(out), str(seed)]
    else:
        cmd = [sys.executable, __file__, "_mitsuba", str(spp), str(out), str(seed), str(depth)]
    p = subprocess.run(cmd, capture_output=True, text=True, check=True)
    return json.loads(p.stdout.strip().splitlines()[-1])


def rt_render(spp: int, out: Path, seed: int, depth: int, scene: Path, *extra: str) -> dict:
    return child.run(__file__, "_rt", spp, out, seed, depth, scene, *extra)


def bpy_python(a) -> str | None:
    """The interpreter for Cycles' child, if it has bpy: --bpy-python, $RT_BPY_PYTHON or this
    one (bpy pins numpy < 2, so it may live in a venv of its own; docs/cornell.md)."""
    py = a.bpy_python or os.environ.get("RT_BPY_PYTHON") or sys.executable
    probe = "import importlib.util, sys; sys.exit(importlib.util.find_spec('bpy') is None)"
    return py if subprocess.run([py, "-c", probe], capture_output=True).returncode == 0 else None


def cycles_render(py: str, spp: int, out: Path, seed: int, depth: int, light_tree: bool = True) -> dict:
    cmd = [py, __file__, "_cycles", str(spp), str(out), str(seed), str(depth), "tree" if light_tree else "notree"]
    p = subprocess.run(cmd, capture_output=True, text=True)
    found = [ln[len(MARK):] for ln in p.stdout.splitlines() if ln.startswith(MARK)]
    if p.returncode != 0 or not found:
        sys.exit(f"Cycles render failed:\n{p.stdout[-2000:]}\n{p.stderr[-3000:]}")
    return json.loads(found[-1])


def _cycles_child(spp: int, out: str, seed: int, depth: int, tree: str = "tree") -> None:
    sys.path.insert(0, str(HERE))
    from cycles_cornell import render
    info = render(out, spp, seed, depth, light_tree=tree == "tree", width=W, height=H, threads=2)
    print(MARK + json.dumps(info), flush=True)


def _rt_child(spp: int, out: str, seed: int, depth: int, scene: str, filt: str = "", rows: str = "") -> None:
    """`filt` an rt filter ('box:0.5') instead of the scene's; `rows` 'y0,y1' renders only
    those rows (render_job's band: the same pixels as the full image's)."""
    band = tuple(map(int, rows.split(","))) if rows else None
    child.render_rt(scene, out, spp, cpu_key="render_cpu_s", filt=filt, rows=band, width=W, height=H, seed=seed,
                    max_depth=depth)


def _mitsuba_child(spp: int, out: str, seed: int, depth: int, filt: str = "gaussian", crop: str = "") -> None:
    """The shared script's render with the dict's max_depth set to `depth`; `filt` 'box'
    replaces its Gaussian (stddev 0.5, radius 2) by a box of radius 0.5 (rt's box:0.5), and
    `crop` 'x,y,w,h' renders only that part of the film (the same pixels as the full image's)."""
    import importlib.util
    spec = importlib.util.spec_from_file_location("mitsuba_cornell", SHARED)
    m = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(m)
    import mitsuba as mi
    mi.set_variant("scalar_rgb")
    d = m.scene_dict()
    d["integrator"]["max_depth"] = depth
    if filt == "box":
        d["sensor"]["film"]["rfilter"] = {"type": "box"}
    if crop:
        x, y, w, h = map(int, crop.split(","))
        d["sensor"]["film"].update(crop_offset_x=x, crop_offset_y=y, crop_width=w, crop_height=h)
    scene = mi.load_dict(d)
    t0, c0 = time.perf_counter(), time.process_time()
    img = mi.render(scene, spp=spp, seed=seed)
    t1, c1 = time.perf_counter(), time.process_time()
    mi.util.write_bitmap(out, img)
    print(json.dumps({"spp": spp, "render_s": t1 - t0, "render_cpu_s": c1 - c0}))


# ---------------------------------------------------------------------------- reference

def ref_path(spp: int, depth: int = DEPTH, filt: str = "gaussian") -> Path:
    if filt == "box":
        return OUT / f"cornell_ref_box_{spp}.exr"
    return OUT / (f"cornell_ref_{spp}.exr" if depth == DEPTH else f"cornell_ref_{spp}_depth{depth}.exr")


def make_ref(spp: int, depth: int = DEPTH, filt: str = "gaussian") -> Path:
    """`filt` 'box': Mitsuba with a box filter of radius 0.5 (`_mitsuba_child`), for rt's
    box:0.5, so that the light's outline is drawn alike (docs/cornell.md); max_depth 8 only."""
    if filt == "box" and depth != DEPTH:
        sys.exit("a box-filtered reference is made at max_depth 8 only")
    path = ref_path(spp, depth, filt)
    if path.is_file():
        print(f"reference: {path.relative_to(REPO)} (cached)")
        return path
    OUT.mkdir(exist_ok=True)
    print(f"rendering the Mitsuba reference at {spp} spp, max_depth {depth} (seed 7; minutes) ...", flush=True)
    if filt == "box":
        cmd = ["nice", "-n", "10", sys.executable, __file__, "_mitsuba", str(spp), str(path), "7", str(depth), "box"]
        p = subprocess.run(cmd, capture_output=True, text=True, check=True)
        info = json.loads(p.stdout.strip().splitlines()[-1])
    elif depth == DEPTH:
        cmd = ["nice", "-n", "10", sys.executable, str(SHARED), "ref", str(spp)]
        p = subprocess.run(cmd, capture_output=True, text=True, check=True,
                           env={**os.environ, "CORNELL_REF": str(path)})
        info = json.loads(p.stdout.strip().splitlines()[-1])
    else:
        info = mitsuba_render(spp, path, 7, depth)
    info.update(seed=7, max_depth=depth, filter=filt)
    path.with_suffix(".json").write_text(json.dumps(info, indent=1))
    print(f"reference: {path.relative_to(REPO)}, {info['render_s']:.0f} s")
    return path


def find_ref(depth: int = DEPTH, filt: str = "gaussian") -> tuple[Path, int]:
    """The cached reference of the most spp at this depth (and filter: 'box' for
    `ref --filter box`'s)."""
    found = []
    if filt == "box":
        found = [(int(p.stem.split("_")[3]), p) for p in OUT.glob("cornell_ref_box_*.exr")
                 if p.stem.split("_")[3].isdigit()]
    else:
        pattern = "cornell_ref_*.exr" if depth == DEPTH else f"cornell_ref_*_depth{depth}.exr"
        for p in OUT.glob(pattern):
            parts = p.stem.split("_")
            if (depth == DEPTH) == (len(parts) == 3) and parts[2].isdigit():
                found.append((int(parts[2]), p))
    if not found:
        flags = (" --filter box" if filt == "box" else "") + ("" if depth == DEPTH else f" --max-depth {depth}")
        sys.exit(f"no Mitsuba reference at max_depth {depth} in {OUT}: run "
                 f"`python3 benchmarks/cornell.py ref{flags}` first")
    spp, p = max(found)
    return p, spp


# ---------------------------------------------------------------------------- commands

def cmd_ref(a) -> None:
    make_ref(a.spp, a.max_depth, a.filter)


def agreement(who: str, img: np.ndarray, ref: np.ndarray) -> tuple[float, float]:
    """Print `who`'s channel means and regions against the reference; (worst mean, block RMSE)."""
    print(f"  {'channel':8} {'Mitsuba mean':>13} {who + ' mean':>10} {who + '/Mitsuba - 1':>15}")
    m_ref, m_img = ref.mean(axis=(0, 1)), img.mean(axis=(0, 1))
    rel = m_img / m_ref - 1
    for c, name in enumerate("RGB"):
        print(f"  {name:8} {m_ref[c]:13.5f} {m_img[c]:10.5f} {rel[c]:+15.4%}")
    block = rmse(block_means(img), block_means(ref)) / ref.mean()
    full = rmse(img, ref) / ref.mean()
    print(f"  per-pixel RMSE / mean: {full:.4f} (includes both images' noise)")
    print()
    print(f"  {'region':28} {'Mitsuba RGB':>27} {who + '/Mitsuba - 1 (R, G, B)':>30}")
    for name, (x0, x1, y0, y1) in REGIONS.items():
        r, t = ref[y0:y1, x0:x1].mean(axis=(0, 1)), img[y0:y1, x0:x1].mean(axis=(0, 1))
        d = "".join(f" {t[c] / r[c] - 1:+8.2%}" if r[c] > 1e-6 else f" {'(dark)':>8}" for c in range(3))
        print(f"  {name:28} {r[0]:8.4f} {r[1]:8.4f} {r[2]:8.4f}  {d}")
    print()
    worst = float(np.abs(rel).max())
    print(f"  channel means within {MEAN_GOAL:.0%}: worst {worst:.3%}  {'PASS' if worst <= MEAN_GOAL else 'FAIL'}")
    print(f"  4x4 block-mean RMSE under {BLOCK_GOAL:.0%} of the mean: {block:.3%}  "
          f"{'PASS' if block < BLOCK_GOAL else 'FAIL'}")
    return worst, block


def cmd_agree(a) -> None:
    ref_file, ref_spp = find_ref(a.max_depth)
    ref = load_exr(ref_file)
    check_orientation(ref, "Mitsuba reference")
    OUT.mkdir(exist_ok=True)
    out = OUT / f"rt_{a.spp}spp_depth{a.max_depth}.exr"
    info = rt_render(a.spp, out, 0, a.max_depth, a.scene)
    img = load_exr(out)
    check_orientation(img, "rt")
    print(f"Cornell box {W}x{H}, max_depth {a.max_depth}: rt at {a.spp} spp ({info['render_s']:.1f} s) "
          f"against Mitsuba 3 scalar_rgb at {ref_spp} spp ({ref_file.relative_to(REPO)})")
    agreement("rt", img, ref)
    if a.max_depth == DEPTH and not a.no_images:
        IMAGES.mkdir(parents=True, exist_ok=True)
        write_png(IMAGES / "cornell_rt.png", img)
        write_png(IMAGES / "cornell_mitsuba.png", ref)
        # |rt - Mitsuba| of the 4x4 block means, scaled so 10% of the image mean is white
        diff = np.abs(block_means(img) - block_means(ref)).mean(axis=2) / (0.1 * ref.mean())
        diff = np.repeat(np.repeat(diff, 4, axis=0), 4, axis=1)
        from raytracer.imageio.write import write_image
        write_image(IMAGES / "cornell_diff.png", np.repeat(diff[..., None], 3, axis=2).astype(np.float32))
        print("  wrote docs/images/cornell_rt.png, cornell_mitsuba.png, cornell_diff.png")
    if not a.cycles:
        return
    py = bpy_python(a)
    if py is None:
        sys.exit("bpy is not installed: pip install bpy, or --bpy-python (docs/cornell.md)")
    cy_out = OUT / f"cycles_{a.spp}spp_depth{a.max_depth}.exr"
    info = cycles_render(py, a.spp, cy_out, 0, a.max_depth)
    cy = load_exr(cy_out)
    check_orientation(cy, "Cycles")
    print()
    print(f"Cycles {info['blender']} (light tree, max_bounces {info['max_bounces']}) at {a.spp} spp "
          f"({info['render_s']:.1f} s), the same reference")
    agreement("Cycles", cy, ref)
    print("  Cycles/rt - 1 of the channel means: "
          + ", ".join(f"{v:+.3%}" for v in cy.mean(axis=(0, 1)) / img.mean(axis=(0, 1)) - 1))
    side = OUT / "cornell_side_by_side.png"
    gap = np.ones((H, 8, 3))
    write_png(side, np.concatenate([ref, gap, img, gap, cy], axis=1))
    print(f"  wrote {side.relative_to(REPO)}: Mitsuba {ref_spp} spp | rt {a.spp} | Cycles {a.spp}")


def cmd_speed(a) -> None:
    ref_file, ref_spp = find_ref(a.max_depth)
    ref = load_exr(ref_file)
    m_ref = ref.mean(axis=(0, 1))
    OUT.mkdir(exist_ok=True)
    py = None if a.no_cycles else bpy_python(a)
    cycles = CYCLES if py else {}
    if py is None and not a.no_cycles:
        print("bpy is not installed: Cycles left out (pip install bpy, or --bpy-python; docs/cornell.md)")
    runs = {MITSUBA: [], **{name: [] for name in cycles}, "rt": []}

    def measure(name, info, path):
        img = load_exr(path)
        runs[name].append((info, rmse(img, ref), img.mean(axis=(0, 1)) / m_ref - 1))

    for i in range(a.runs):     # one render of each, in this order, run after run
        m = OUT / f"speed_mitsuba_{a.spp}_{i}.exr"
        measure(MITSUBA, mitsuba_render(a.spp, m, i, a.max_depth), m)
        for name, tree in cycles.items():
            c = OUT / f"speed_cycles{'' if tree else '_notree'}_{a.spp}_{i}.exr"
            measure(name, cycles_render(py, a.spp, c, i, a.max_depth, tree), c)
        r = OUT / f"speed_rt_{a.spp}_{i}.exr"
        measure("rt", rt_render(a.spp, r, i, a.max_depth, a.scene), r)
    print(f"Cornell box {W}x{H}, max_depth {a.max_depth}, {a.spp} spp, {a.runs} runs each (alternating); "
          f"RMSE against Mitsuba at {ref_spp} spp, mean RGB {ref.mean():.4f}")
    print(f"  {'renderer':22} {'render s (median)':>18} {'CPU s':>7} {'Msamples/s':>11} {'RMSE':>9} "
          f"{'RMSE/mean':>10}  {'mean/ref - 1 (R, G, B)':>24}")
    rate, err = {}, {}
    for name, rs in runs.items():
        secs = statistics.median(r["render_s"] for r, _, _ in rs)
        cpu = statistics.median(r["render_cpu_s"] for r, _, _ in rs)
        rate[name] = W * H * a.spp / secs
        err[name] = statistics.mean(e for _, e, _ in rs)
        rel = np.mean([m for _, _, m in rs], axis=0)
        print(f"  {name:22} {secs:18.3f} {cpu:7.2f} {rate[name] / 1e6:11.3f} {err[name]:9.5f} "
              f"{err[name] / ref.mean():10.4f}  {rel[0]:+8.2%}{rel[1]:+8.2%}{rel[2]:+8.2%}")
    for name in cycles:
        setup = statistics.median(r["setup_s"] for r, _, _ in runs[name])
        print(f"  {name}: of its render s, {setup:.3f} s (median) before its first sample (Cycles' "
              f"session, scene sync, BVH)")
    ratio = rate["rt"] / rate[MITSUBA]
    print(f"  rt samples/s over Mitsuba's: {ratio:.2f}x (goal >= {SPEED_GOAL:g}x)  {'PASS' if ratio >= SPEED_GOAL else 'FAIL'}")
    for name in cycles:
        print(f"  rt samples/s over {name}'s: {rate['rt'] / rate[name]:.2f}x; "
              f"{name} over Mitsuba's: {rate[name] / rate[MITSUBA]:.2f}x")
    ok = err["rt"] <= err[MITSUBA]
    print(f"  RMSE rt {err['rt']:.5f} vs Mitsuba {err[MITSUBA]:.5f} (goal: rt's <= Mitsuba's)  "
          f"{'PASS' if ok else 'FAIL'}")


# The light and its outline, in 4x4 blocks: (x, y, w, h) on the 512x512 film.
OUTLINE = (192, 56, 128, 36)


def cmd_outline(a) -> None:
    """Is the block-mean RMSE at the light's outline noise or the pixel filters? Renders the
    crop around the light: Mitsuba at the reference's spp with another seed (its own noise),
    Mitsuba with a box filter, rt with the same box filter; each pair's contribution to the
    whole image's block-mean RMSE / mean (the blocks outside the crop counted as equal)."""
    ref_file, ref_spp = find_ref(DEPTH)
    ref = load_exr(ref_file)
    x, y, w, h = OUTLINE
    crop = lambda img: img[y:y + h, x:x + w]
    OUT.mkdir(exist_ok=True)
    c = ",".join(map(str, OUTLINE))
    runs = {}
    for name, filt, seed in (("gaussian", "gaussian", 11), ("box", "box", 11)):
        f = OUT / f"outline_mitsuba_{name}_{ref_spp}.exr"
        if not f.is_file():
            print(f"Mitsuba, {name} filter, {ref_spp} spp, the crop ...", flush=True)
            subprocess.run([sys.executable, __file__, "_mitsuba", str(ref_spp), str(f), str(seed), str(DEPTH),
                            filt, c], capture_output=True, text=True, check=True)
        runs[f"mitsuba {name}"] = load_exr(f)
    rt_file = OUT / f"outline_rt_box_{a.spp}.exr"
    rt_render(a.spp, rt_file, 0, DEPTH, a.scene, "box:0.5", f"{y},{y + h}")
    runs["rt box"] = load_exr(rt_file)[:, x:x + w]
    full = OUT / f"rt_{a.spp}spp_depth{DEPTH}.exr"
    mean = ref.mean()

    def share(p, q):
        d = block_means(p) - block_means(q)
        return float(np.sqrt((d ** 2).sum() / (W // 4 * H // 4 * 3)) / mean)

    print(f"The light's outline, pixels x {x}-{x + w - 1}, y {y}-{y + h - 1}: its part of the whole image's "
          f"4x4 block-mean RMSE / mean")
    if full.is_file():
        print(f"  rt (gaussian, {a.spp} spp, from agree) vs Mitsuba reference (gaussian) "
              f"{share(crop(load_exr(full)), crop(ref)):8.4%}")
    print(f"  Mitsuba seed 11 vs Mitsuba seed 7, both gaussian, {ref_spp} spp   "
          f"{share(runs['mitsuba gaussian'], crop(ref)):8.4%}   (the reference's own noise)")
    print(f"  rt box:0.5 {a.spp} spp vs Mitsuba box {ref_spp} spp                 "
          f"{share(runs['rt box'], runs['mitsuba box']):8.4%}   (the same filter in both)")
    print(f"  Mitsuba box vs Mitsuba gaussian                          "
          f"{share(runs['mitsuba box'], runs['mitsuba gaussian']):8.4%}   (what a filter change does here)")


def main(argv=None) -> None:
    children = {"_rt": _rt_child, "_mitsuba": _mitsuba_child, "_cycles": _cycles_child}
    if argv is None and len(sys.argv) > 1 and sys.argv[1] in children:   # child processes
        x = sys.argv[2:]
        children[sys.argv[1]](int(x[0]), x[1], int(x[2]), int(x[3]), *x[4:])
        return
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    sub = p.add_subparsers(dest="cmd", required=True)
    for name, spp, helptext in (("ref", 4096, "render or reuse the converged Mitsuba reference"),
                                ("agree", 1024, "rt against the reference: means and block RMSE"),
                                ("outline", 1024, "the light's outline: noise or the pixel filters"),
                                ("speed", 16, "samples/s and RMSE of each renderer")):
        s = sub.add_parser(name, help=helptext)
        s.add_argument("--spp", type=int, default=spp)
        s.add_argument("--max-depth", type=int, default=DEPTH,
                       help="path length of every renderer (2: direct light only); default 8")
        s.add_argument("--scene", type=Path, default=SCENE, help=argparse.SUPPRESS)
        s.add_argument("--bpy-python", help="Python with bpy for Cycles (default $RT_BPY_PYTHON, or this one)")
        if name == "ref":
            s.add_argument("--filter", choices=("gaussian", "box"), default="gaussian",
                           help="box: a box of radius 0.5 instead of the scene's Gaussian (for rt's box:0.5)")
        if name == "speed":
            s.add_argument("--runs", type=int, default=3)
            s.add_argument("--no-cycles", action="store_true", help="leave Cycles out")
        if name == "agree":
            s.add_argument("--no-images", action="store_true", help="do not write docs/images/cornell_*.png")
            s.add_argument("--cycles", action="store_true",
                           help="Cycles too: its means and regions, out/cornell_side_by_side.png")
    a = p.parse_args(argv)
    {"ref": cmd_ref, "agree": cmd_agree, "speed": cmd_speed, "outline": cmd_outline}[a.cmd](a)


if __name__ == "__main__":
    main()
