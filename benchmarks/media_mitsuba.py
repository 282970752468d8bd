#!/usr/bin/env python3
"""Mitsuba 3 (scalar_rgb, volpath) on its Cornell box with a sphere of homogeneous medium,
for benchmarks/media.py, which always runs this as a child process (so Mitsuba never shares
an interpreter with rt):

    python3 benchmarks/media_mitsuba.py render SPP OUT.exr [SEED] [WIDTH]

The scene is mi.cornell_box() at WIDTH x WIDTH (default 512) with its integrator replaced
by volpath (max_depth 8, the dict's) and one more shape (issue 17, item 6): a sphere of
centre (0, 0.1, 0.3) and radius 0.35 with a null BSDF (an index-matched boundary) holding
a homogeneous medium of sigma_t 2.5 and albedo 0.8 with an isotropic phase function.
Prints one JSON line: load and render wall seconds and render CPU seconds."""
import json
import sys
import time

SIGMA_T, ALBEDO = 2.5, 0.8
CENTRE, RADIUS = (0.0, 0.1, 0.3), 0.35
DEPTH = 8


def scene_dict(width: int):
    import mitsuba as mi
    d = mi.cornell_box()
    d["sensor"]["film"]["width"] = d["sensor"]["film"]["height"] = width
    d["integrator"] = {"type": "volpath", "max_depth": DEPTH}
    d["medium-sphere"] = {
        "type": "sphere", "center": list(CENTRE), "radius": RADIUS,
        "bsdf": {"type": "null"},
        "interior": {"type": "homogeneous", "sigma_t": SIGMA_T, "albedo": ALBEDO,
                     "phase": {"type": "isotropic"}},
    }
    return d


def render(spp: int, out: str, seed: int = 0, width: int = 512) -> None:
    import mitsuba as mi
    mi.set_variant("scalar_rgb")
    t1 = time.perf_counter()
    scene = mi.load_dict(scene_dict(width))
    t2 = time.perf_counter()
    c0 = time.process_time()
    img = mi.render(scene, spp=spp, seed=seed)
    t3, c1 = time.perf_counter(), time.process_time()
    mi.util.write_bitmap(out, img)
    print(json.dumps({"spp": spp, "load_s": t2 - t1, "render_s": t3 - t2, "render_cpu_s": c1 - c0}), flush=True)


if __name__ == "__main__":
    if len(sys.argv) < 4 or sys.argv[1] != "render":
        sys.exit(__doc__)
    render(int(sys.argv[2]), sys.argv[3], int(sys.argv[4]) if len(sys.argv) > 4 else 0,
           int(sys.argv[5]) if len(sys.argv) > 5 else 512)
