#!/usr/bin/env python3
"""The modelling chapter's surfaces against spheres (issue 18's speed goal): prints
figures, never fails. Not a test.

    python3 benchmarks/surfaces.py [--runs 3] [--threads 0]

Each scene renders 512x512 at 1 spp beside a scene of as many spheres at the same places
and sizes, in one run, and the figure is the ratio of their rays a second (goal: each at
least a quarter of its spheres'):
- 1,000 blobs of 10 balls each (gr.blob), on a 10 x 10 x 10 lattice;
- the Utah teapot's 32 patches (gr.patches, one node) against 32 spheres along its body;
- a sampled field (gr.implicit, 64 cells a side) against one sphere;
- a Catmull-Clark mesh of 10,000 faces at level 3 (gr.mesh's subdivide: 1,000 octagonal
  prisms on the lattice, 8 quads and 2 octagons each; 1,536,000 triangles) against 10,000
  spheres, one at each face's centre.
Render time is RenderResult.seconds (core scene and BVH build, tracing and shading, film),
the median of --runs runs, each after a fresh load of the script.
"""
from __future__ import annotations

import argparse
import math
import statistics
import sys
import tempfile
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))

CAMERA = ("gr.render(root, 'bench.png', 512, 512, {0, 0, 24}, {0, 0, -24}, {0, 1, 0}, 40, {0.2, 0.2, 0.2}, "
          "{gr.light({10, 20, 30}, {0.8, 0.8, 0.8}, {1, 0, 0})})\n")
MATERIAL = "local m = gr.material({0.7, 0.5, 0.3}, {0.3, 0.3, 0.3}, 20)\nlocal root = gr.node('root')\n"


def lattice(body: str) -> str:
    """A 10^3 lattice of `body` (Lua making node b at x, y, z) under root."""
    return (MATERIAL + "for i = 0, 999 do\n  local x, y, z = i % 10 - 4.5, (i // 10) % 10 - 4.5, i // 100 - 4.5\n"
            + body + "  b:set_material(m)\n  root:add_child(b)\nend\n" + CAMERA)


BLOBS = lattice("  local balls = {}\n  for k = 0, 9 do\n"
                "    local a = k * 0.628\n"
                "    balls[#balls + 1] = {x + 0.25 * math.cos(a), y + 0.25 * math.sin(a), z + 0.1 * (k % 3), 0.2, 1}\n"
                "  end\n  local b = gr.blob('b' .. i, balls, 0.3)\n")
BLOB_SPHERES = lattice("  local b = gr.nh_sphere('b' .. i, {x, y, z}, 0.4)\n")
TEAPOT = (MATERIAL + f"local b = gr.patches('teapot', '{REPO / 'scenes' / 'teapot.bpt'}')\n"
          "b:rotate('x', -90)\nb:scale(2.5, 2.5, 2.5)\nb:translate(0, -3.5, 0)\nb:set_material(m)\nroot:add_child(b)\n" + CAMERA)
TEAPOT_SPHERES = (MATERIAL + "for i = 0, 31 do\n  local a = i * 0.196\n"
                  "  local b = gr.nh_sphere('s' .. i, {5 * math.cos(a) * (i % 2 == 0 and 1 or 0.6), -3.5 + 0.24 * i, 0}, 1.2)\n"
                  "  b:set_material(m)\n  root:add_child(b)\nend\n" + CAMERA)
FIELD = (MATERIAL + "local b = gr.implicit('f', function(x, y, z) return x * x + y * y + z * z - 0.8 "
         "+ 0.1 * math.sin(8 * x) end)\nb:scale(5, 5, 5)\nb:set_material(m)\nroot:add_child(b)\n" + CAMERA)
FIELD_SPHERE = MATERIAL + "local b = gr.nh_sphere('s', {0, 0, 0}, 4.5)\nb:set_material(m)\nroot:add_child(b)\n" + CAMERA


def prisms() -> tuple[str, list[tuple[float, float, float]]]:
    """The OBJ text of 1,000 octagonal prisms (radius 0.35, height 0.5) on the lattice, and
    the centres of their 10,000 faces."""
    lines, centres = [], []
    ring = [(math.cos(k * math.pi / 4), math.sin(k * math.pi / 4)) for k in range(8)]
    for i in range(1000):
        x, y, z = i % 10 - 4.5, (i // 10) % 10 - 4.5, i // 100 - 4.5
        base = 16 * i + 1
        for h in (-0.25, 0.25):
            lines += [f"v {x + 0.35 * c:.6f} {y + h} {z + 0.35 * s:.6f}" for c, s in ring]
        lines.append("f " + " ".join(str(base + k) for k in range(8)))           # the bottom, facing -y
        lines.append("f " + " ".join(str(base + 8 + k) for k in reversed(range(8))))   # the top
        for k in range(8):
            a, b = base + k, base + (k + 1) % 8
            lines.append(f"f {a} {a + 8} {b + 8} {b}")
            mid = math.pi / 8 * (2 * k + 1)
            centres.append((x + 0.35 * math.cos(math.pi / 8) * math.cos(mid), y,
                            z + 0.35 * math.cos(math.pi / 8) * math.sin(mid)))
        centres += [(x, y - 0.25, z), (x, y + 0.25, z)]
    return "\n".join(lines) + "\n", centres


def subdivided(folder: Path) -> tuple[str, str]:
    """The subdivided prisms' scene and its 10,000 spheres' (radius 0.13 each)."""
    text, centres = prisms()
    (folder / "prisms.obj").write_text(text)
    mesh = (MATERIAL + "local b = gr.mesh('prisms', 'prisms.obj', {subdivide = 'catmull-clark', level = 3})\n"
            "b:set_material(m)\nroot:add_child(b)\n" + CAMERA)
    spheres = MATERIAL + "local c = {\n" + "".join(f"{{{x:.4f}, {y:.4f}, {z:.4f}}},\n" for x, y, z in centres) + "}\n" \
        + "for i, p in ipairs(c) do\n  local b = gr.nh_sphere('s' .. i, p, 0.13)\n  b:set_material(m)\n" \
        "  root:add_child(b)\nend\n" + CAMERA
    return mesh, spheres


def measure(text: str, folder: Path, runs: int, threads: int) -> tuple[float, int, float]:
    import raytracer
    from raytracer.driver import RenderSettings, render_job

    path = folder / "bench.lua"
    path.write_text(text)
    times, rays = [], 0
    for _ in range(runs):
        job = raytracer.load(path)[0]
        r = render_job(job, RenderSettings(width=512, height=512, threads=threads))
        times.append(r.seconds)
        rays = r.ray_count
    return statistics.median(times), rays, times[0]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=3)
    ap.add_argument("--threads", type=int, default=0)
    ap.add_argument("--only", default="", help="run only the scenes whose label contains this")
    args = ap.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        mesh, mesh_spheres = subdivided(Path(tmp))
        for label, scene, spheres in (("1,000 blobs of 10 balls", BLOBS, BLOB_SPHERES),
                                      ("the teapot's 32 patches", TEAPOT, TEAPOT_SPHERES),
                                      ("a sampled field, 64^3 cells", FIELD, FIELD_SPHERE),
                                      ("Catmull-Clark, 10,000 faces at level 3", mesh, mesh_spheres)):
            if args.only and args.only not in label:
                continue
            s, rays, first = measure(scene, Path(tmp), args.runs, args.threads)
            s0, rays0, _ = measure(spheres, Path(tmp), args.runs, args.threads)
            ratio = (rays / s) / (rays0 / s0)
            print(f"{label}: {rays / s / 1e6:.2f} M rays/s ({s:.3f} s); its spheres {rays0 / s0 / 1e6:.2f} M rays/s "
                  f"({s0:.3f} s); ratio {ratio:.2f} (goal >= 0.25: {'PASS' if ratio >= 0.25 else 'FAIL'})")
            if "Catmull" in label:   # a mesh's BVH is built once a process: in the first run only
                print(f"  its first run, building the mesh's BVH: {first:.3f} s, ratio {(rays / first) / (rays0 / s0):.2f}")


if __name__ == "__main__":
    main()
