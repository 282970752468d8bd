#!/usr/bin/env python3
"""Radiosity on the surfaces without a map (CSG solids, blobs, implicit surfaces, planes:
ext/integrators/radiosity_surfels.cpp) against the path tracer, on the Cornell box with
tests/test_radiosity_solids.py's additions: prints each image's channel means over the
path tracer's, minus one, and the same inside a region. Asserts nothing.

    python3 benchmarks/radiosity_solids.py [--size 64] [--spp 16] [--path-spp 512]

The scenes are the tests' own (imported from tests/), so the figures in docs/benchmarks.md
are the tests' cases at a larger size.
"""
from __future__ import annotations

import argparse
import sys
import tempfile
import time
import warnings
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO / "tests"))

# A red slab with a notch across the middle of the box, through its ceiling and floor (and
# its light): the clusters along those walls straddle them, part of each outside the room.
PIERCING = """
local slab = gr.cube('slab')
slab:translate(-0.5, -0.5, -0.5)
slab:scale(0.03, 2.5, 1.6)
local notch = gr.sphere('notch')
notch:scale(0.3, 0.3, 0.3)
notch:translate(0, 0, 0.8)
local cut = gr.difference('pierced', slab, notch)
cut:set_material(gr.material{kd = {0.570068, 0.0430135, 0.0443706}})
root:add_child(cut)
"""


# 2,025 small CSG solids (a ball less a cube, each much smaller than a patch) on a floor
# under a rectangle light: each one cluster.
CARPET = """
root = gr.node('root')
local m = gr.material{kd = {0.6, 0.5, 0.4}}
for i = 0, 44 do for j = 0, 44 do
  local c = gr.cube('c')
  c:translate(-0.5, -0.5, -0.5)
  local s = gr.difference('d', gr.sphere('s'), c)
  s:set_material(m)
  s:scale(0.08, 0.08, 0.08)
  s:translate(-2 + i * 0.09, 0.08, -2 + j * 0.09)
  root:add_child(s)
end end
local f = gr.rectangle('f')
f:scale(3, 1, 3)
f:set_material(m)
root:add_child(f)
local l = gr.rectangle('l')
l:rotate('x', 180)
l:translate(0, 3, 0)
l:set_material(gr.material{kd = {0, 0, 0}, emission = {4, 4, 4}})
root:add_child(l)
gr.render(root, 'carpet.png', SIZE, SIZE, {0, 4, 6}, {0, -4, -6}, {0, 1, 0}, 45, {0, 0, 0}, {},
          {background = {0, 0, 0}})
"""


def compare(scene: Path, spp: int, path_spp: int, region=None) -> tuple[float, list, list]:
    """Radiosity's seconds, and its channel means over the path tracer's minus one (the whole
    image, and inside `region`)."""
    from raytracer.api import load
    from raytracer.driver import RenderSettings, render_job

    img = {}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        for integ, n in (("radiosity", spp), ("path", path_spp)):
            t = time.perf_counter()
            img[integ] = render_job(load(scene)[0], RenderSettings(integrator=integ, spp=n, seed=3)).image[..., :3]
            if integ == "radiosity":
                took = time.perf_counter() - t
    r, p = img["radiosity"], img["path"]
    whole = list(r.mean(axis=(0, 1)) / p.mean(axis=(0, 1)) - 1)
    part = list(r[region].mean(axis=(0, 1)) / p[region].mean(axis=(0, 1)) - 1) if region else []
    return took, whole, part


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--size", type=int, default=64)
    ap.add_argument("--spp", type=int, default=16)
    ap.add_argument("--path-spp", type=int, default=512)
    a = ap.parse_args()
    from test_radiosity_shapes import BALL, ROUNDED
    from test_radiosity_solids import DENTED, PLANE

    lib = (REPO / "scenes" / "lib" / "cornell_box.lua").read_text()
    k = a.size / 32
    ball = tuple(slice(int(lo * k), int(hi * k)) for lo, hi in BALL)
    cases = [("CSG ball (cut flat below)", ROUNDED, ball), ("red CSG slab on the red wall", DENTED, None),
             ("blue plane over the floor", PLANE, None), ("red CSG slab through the ceiling", PIERCING, None)]
    print(f"Cornell box {a.size}x{a.size}: radiosity at {a.spp} spp against the path tracer at {a.path_spp}")
    print(f"  {'case':32} {'solve+render s':>14}  {'image R, G, B / path - 1':>28}  region")
    with tempfile.TemporaryDirectory() as d:
        (Path(d) / "lib").mkdir()
        (Path(d) / "lib" / "cornell_box.lua").write_text(lib)
        for name, extra, region in cases:
            scene = Path(d) / "box.lua"
            scene.write_text(f"""
local cornell = require 'lib.cornell_box'
root = gr.node('root')
root:add_child(cornell.room())
{extra}
gr.render(root, 'box.png', {a.size}, {a.size}, cornell.eye, cornell.view, cornell.up, cornell.fovy,
          {{0, 0, 0}}, {{}}, cornell.options({{filter = 'box'}}))
""")
            took, whole, part = compare(scene, a.spp, a.path_spp, region)
            print(f"  {name:32} {took:14.2f}  {percent(whole):>28}  {percent(part)}")
        scene = Path(d) / "carpet.lua"
        scene.write_text(CARPET.replace("SIZE", str(2 * a.size)))
        took, whole, _ = compare(scene, a.spp, a.path_spp // 2)
        print(f"Carpet of 2,025 CSG solids {2 * a.size}x{2 * a.size}, the path tracer at {a.path_spp // 2} spp")
        print(f"  {'carpet':32} {took:14.2f}  {percent(whole):>28}")


def percent(xs) -> str:
    return " ".join(f"{x:+.2%}" for x in xs)


if __name__ == "__main__":
    main()
