#!/usr/bin/env python3
"""What refraction, textures and bumps cost: rays/s of the showcase scene (scenes/showcase.lua)
and of benchmarks/shading.lua (the Whitted
anchor's layout with glass, image and procedural textures, height, noise and normal-map
bumps) next to the Whitted anchor scene itself (../shared/benchmarks/whitted.lua), and the
same shading scene with its textures and bumps stripped (and then its glass made opaque),
so the cost of the texture and bump work is the difference. Prints figures; not a test.

    python3 benchmarks/shading.py [--spp 4] [--runs 3] [--size 512]

Each figure is the median over RUNS of render_job (building the core scene included,
loading the script not), in this process, all cores. rays/s counts primary, shadow and
secondary rays (reflected and refracted) alike.
"""
from __future__ import annotations

import argparse
import re
import statistics
import sys
import tempfile
from pathlib import Path

HERE = Path(__file__).resolve().parent
REPO = HERE.parent
ANCHOR = Path("/work/shared/benchmarks/whitted.lua")
if not ANCHOR.is_file():
    ANCHOR = REPO.parent / "shared" / "benchmarks" / "whitted.lua"
sys.path.insert(0, str(REPO))


def variant(text: str, textures: bool, glass: bool) -> str:
    if not textures:
        text = "\n".join(l for l in text.splitlines()
                         if not re.search(r"(:set_texture|:set_bump)\(", l) or "local function" in l)
        text = re.sub(r"\):set_texture\([^\n]*\)\n", ")\n", text)   # add(...):set_texture(...) one-liners
    if not glass:
        text = re.sub(r"transmit = 1", "transmit = 0", text)
    return text


def measure(path: Path, spp: int, runs: int, size: int) -> dict:
    from raytracer import api
    from raytracer.driver import RenderSettings, render_job

    job = api.load(path, asset_path=[str(HERE)])[0]
    secs, rays = [], None
    for _ in range(runs):
        r = render_job(job, RenderSettings(width=size, height=size, spp=spp))
        secs.append(r.seconds)
        rays = r.rays
    t = statistics.median(secs)
    total = sum(rays.values())
    return {"seconds": t, "rays": total, "rate": total / t, "detail": rays}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--spp", type=int, default=4)
    ap.add_argument("--runs", type=int, default=3)
    ap.add_argument("--size", type=int, default=512)
    args = ap.parse_args()
    src = (HERE / "shading.lua").read_text()
    with tempfile.TemporaryDirectory() as tmp:
        plain = Path(tmp) / "shading_plain.lua"
        plain.write_text(variant(src, textures=False, glass=True))
        opaque = Path(tmp) / "shading_opaque.lua"
        opaque.write_text(variant(src, textures=False, glass=False))
        rows = [("Whitted anchor (shared/benchmarks/whitted.lua)", measure(ANCHOR, args.spp, args.runs, args.size)),
                ("scenes/showcase.lua (CSG glass lens, bumped floor)",
                 measure(REPO / "scenes" / "showcase.lua", args.spp, args.runs, args.size)),
                ("shading.lua: glass + textures + bumps", measure(HERE / "shading.lua", args.spp, args.runs, args.size)),
                ("shading.lua without textures and bumps", measure(plain, args.spp, args.runs, args.size)),
                ("shading.lua without textures, bumps, glass", measure(opaque, args.spp, args.runs, args.size))]
    print(f"{args.size}x{args.size}, {args.spp} spp, median of {args.runs}")
    for name, m in rows:
        d = m["detail"]
        print(f"  {name:48s} {m['seconds']:7.3f} s  {m['rays'] / 1e6:6.2f} M rays  {m['rate'] / 1e6:6.1f} M rays/s"
              f"  (primary {d['primary'] / 1e6:.2f} M, shadow {d['shadow'] / 1e6:.2f} M,"
              f" secondary {d['secondary'] / 1e6:.2f} M)")
    full, plain_m = rows[2][1], rows[3][1]
    # Bumped normals change which lights face a point, so the ray counts differ a little.
    print(f"  textures and bumps: {full['seconds'] / plain_m['seconds']:.2f}x the time of the same scene without "
          f"them; {full['seconds'] / full['rays'] * 1e9:.0f} vs {plain_m['seconds'] / plain_m['rays'] * 1e9:.0f} ns a ray")


if __name__ == "__main__":
    main()
